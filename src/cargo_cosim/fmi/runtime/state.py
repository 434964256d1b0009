"""FMU state snapshots for fmi2GetFMUstate / fmi2SetFMUstate / fmi2(De)SerializeFMUstate.

How pythonfmu 0.7 does it (pythonfmu-export, PySlaveInstance.cpp): ``fmi2GetFMUstate`` calls the instance's
``_get_fmu_state()`` and keeps the returned Python object as the opaque ``fmi2FMUstate`` (one reference, dropped
by ``fmi2FreeFMUstate``); ``fmi2SetFMUstate`` passes that object back to ``_set_fmu_state(state)``;
serialization calls the class's ``_fmu_state_to_bytes(state)`` / ``_fmu_state_from_bytes(bytes)``. Its default
snapshot is a dict of the registered variables only (JSON), which loses everything a model keeps outside them:
integrator state, the road generator's RNG and internal grid position.

Here a snapshot is an immutable :class:`Snapshot` holding deep copies of the variables *and* of the model's
internal state (``model_state()`` of the model class); restoring deep-copies again, so one snapshot can be
restored any number of times (rollback). Serialized snapshots are pickles behind a header naming the model,
read back by an unpickler that only accepts numpy arrays/scalars, plain builtins and classes of the FMU's own
bundled package, so a byte string from elsewhere cannot run code.
"""

from __future__ import annotations

import copy
import io
import pickle
from dataclasses import dataclass
from typing import Any, Dict

_MAGIC = b"cargo-cosim-fmu-state/1\n"

_ALLOWED_GLOBALS = {
    ("numpy", "ndarray"),
    ("numpy", "dtype"),
    ("numpy.core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"),
    ("numpy._core.multiarray", "_reconstruct"),
    ("numpy._core.multiarray", "scalar"),
    ("numpy.random._pickle", "__bit_generator_ctor"),
    ("numpy.random._pickle", "__generator_ctor"),
    ("numpy.random._pickle", "__randomstate_ctor"),
    ("builtins", "complex"),
    ("builtins", "set"),
    ("builtins", "frozenset"),
    ("builtins", "slice"),
    ("collections", "OrderedDict"),
}


@dataclass(frozen=True)
class Snapshot:
    """Complete state of one FMU instance: model identifier, variable values, internal model state, flags."""

    model: str
    variables: Dict[str, Any]
    internal: Any
    flags: Dict[str, Any]


def take(model: str, variables: Dict[str, Any], internal: Any, flags: Dict[str, Any]) -> Snapshot:
    """A snapshot that shares no mutable object with the running model."""
    return Snapshot(model, dict(variables), copy.deepcopy(internal), dict(flags))


def restore_copy(snapshot: Snapshot) -> Any:
    """A private deep copy of the snapshot's internal state, so the snapshot itself stays reusable."""
    return copy.deepcopy(snapshot.internal)


class _RestrictedUnpickler(pickle.Unpickler):
    def __init__(self, data: bytes, own_package: str) -> None:
        super().__init__(io.BytesIO(data))
        self._own_package = own_package

    def find_class(self, module: str, name: str):
        if (module, name) in _ALLOWED_GLOBALS or module == self._own_package or module.startswith(
            self._own_package + "."
        ):
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"FMU state refers to {module}.{name}, which a state may not contain")


def to_bytes(snapshot: Snapshot) -> bytes:
    """Serialize ``snapshot`` (header + pickle protocol 4)."""
    if not isinstance(snapshot, Snapshot):
        raise TypeError(f"not an FMU state of this FMU: {type(snapshot).__name__}")
    return _MAGIC + pickle.dumps(snapshot, protocol=4)


def from_bytes(data: bytes, own_package: str) -> Snapshot:
    """Inverse of :func:`to_bytes`; raises ``ValueError`` for bytes that are not a state of this FMU family."""
    data = bytes(data)
    if not data.startswith(_MAGIC):
        raise ValueError("serialized FMU state has an unknown header (not written by a cargo-cosim FMU)")
    try:
        snapshot = _RestrictedUnpickler(data[len(_MAGIC):], own_package).load()
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, TypeError) as exc:
        raise ValueError(f"serialized FMU state is corrupt or foreign: {exc}") from None
    if not isinstance(snapshot, Snapshot):
        raise ValueError("serialized FMU state does not contain a snapshot")
    return snapshot
