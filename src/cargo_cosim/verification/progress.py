"""Progress of ``cargo-cosim verify`` run by run, so that a section of several minutes never looks hung.

The checks report each simulation they start through :func:`step` (a context manager around the run); the suite
listens with :func:`listening` and shows, per section, a progress bar on a terminal or one line per run
otherwise. Without a listener :func:`step` costs nothing and the checks run as before (tests, the API).
"""

from __future__ import annotations

import contextlib
import time
from typing import Callable, Iterator, Optional

Listener = Callable[[str, float, bool], None]
"""Called after each run with its label, its wall time [s] and whether it completed without an exception."""

_listener: Optional[Listener] = None


@contextlib.contextmanager
def listening(listener: Listener) -> Iterator[None]:
    """Send every :func:`step` inside the block to ``listener``."""
    global _listener
    previous, _listener = _listener, listener
    try:
        yield
    finally:
        _listener = previous


@contextlib.contextmanager
def step(label: str) -> Iterator[None]:
    """One run of a check (a master run, a host run, a reference solve), reported when it ends."""
    if _listener is None:
        yield
        return
    started = time.perf_counter()
    ok = False
    try:
        yield
        ok = True
    finally:
        _listener(label, time.perf_counter() - started, ok)


__all__ = ["Listener", "listening", "step"]
