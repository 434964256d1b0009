"""Post-processors per component kind: what a generic runner records and how it summarises a kind it recognises.

``run_ssp`` runs any SSP system. For a component it knows nothing about it records every output and prints the
statistics; a *post-processor*, registered by the package that defines a kind of component (the cargo product
registers the cargo-securing verdict, :mod:`cargo_cosim.cargo`), may attach to a component and say:

- ``record``: the ``component.variable`` names it needs recorded besides what the user asked for (they are
  recorded, not shown: the output file and the statistics keep the user's choice, or every output);
- ``snapshot``: the parameters it needs read after initialization (``SimulationResult.snapshot``);
- ``sink``: a :class:`~cargo_cosim.master.sinks.Sink` that sees every block of rows once (bounded memory);
- ``finish(snapshot, stop_time_s)``: after the run, a :class:`Finding` (the lines to print and, optionally, the
  run's figure for that kind) or None (no rows).

:func:`attach_all` asks every registered post-processor about every component, components in system order and
post-processors in registration order; the runner keeps that order for the records, the sinks and the printed
findings, and the first finding that draws a figure draws ``--plot``'s.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Protocol, Sequence, Tuple

import numpy as np

from ..master.component import Component
from ..master.sinks import Sink
from ..ssp.flat import FlatSystem

PlotFunction = Callable[[Path, np.ndarray, Sequence[str], np.ndarray, Sequence[Optional[str]], str], Path]
"""``plot(path, time_s, names, values, units, title) -> path``: the run's figure (format from the suffix)."""


@dataclass(frozen=True)
class Finding:
    """What a post-processor concluded from one run of its component."""

    text: str
    plot: Optional[PlotFunction] = None


@dataclass(frozen=True)
class Attachment:
    """One post-processor attached to one component (module doc)."""

    component: str
    record: Tuple[str, ...]
    snapshot: Tuple[str, ...]
    sink: Sink
    finish: Callable[[Mapping[str, float], Optional[float]], Optional[Finding]]


class PostProcessor(Protocol):
    """Recognises one kind of component; ``kind`` names it (one registration per kind)."""

    @property
    def kind(self) -> str: ...

    def attach(self, system: FlatSystem, component: Component) -> Optional[Attachment]:
        """An attachment for ``component`` if it is of this kind, else None."""
        ...


_REGISTERED: Dict[str, PostProcessor] = {}


def register(post_processor: PostProcessor) -> None:
    """Register ``post_processor`` for its kind (registering the same kind again replaces it)."""
    _REGISTERED[post_processor.kind] = post_processor


def unregister(kind: str) -> None:
    """Withdraw the post-processor of ``kind`` (nothing happens if none is registered)."""
    _REGISTERED.pop(kind, None)


def registered() -> Tuple[PostProcessor, ...]:
    """The registered post-processors, in registration order."""
    return tuple(_REGISTERED.values())


def attach_all(system: FlatSystem, components: Sequence[Component]) -> List[Attachment]:
    """Every attachment of every registered post-processor to ``components`` (order: module doc)."""
    out: List[Attachment] = []
    for component in components:
        for post_processor in registered():
            attachment = post_processor.attach(system, component)
            if attachment is not None:
                out.append(attachment)
    return out
