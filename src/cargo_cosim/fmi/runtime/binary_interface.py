"""The declared interface between the FMU's C binary (``cargo_cosim/fmi/binary``) and the model object.

The linux64 binary of a cargo-cosim Python FMU is ours (``fmi/binary/fmi2_python.c``): it embeds Python, imports
the model module from ``resources/``, builds the model with :meth:`Fmi2Model.fmi2_instantiate` and then calls the
methods below, and nothing else: no attribute of a Python object is read by name, no module global is handed
over. ``CARGO_FMI2_METHODS`` in ``fmi/binary/cargo_fmi2.h`` lists the same names; ``tests/fmus/
test_fmus_binary.py`` keeps the two lists equal and checks that :class:`~.slave.CargoSlave` implements every one.

Conventions of every method the binary calls:

- it does not raise for bad input; it logs the problem with fmi2Error (the binary then returns fmi2Error). An
  exception that escapes anyway is logged by the binary with its type and text, as fmi2Error;
- value references arrive as a ``tuple`` of ``int``; values to set as a ``tuple``; values read are returned as
  a ``list`` of exactly as many items (``float``, ``int``, ``bool`` or ``str``);
- what it logs is appended, during the call, to the list returned by :meth:`Fmi2Model.fmi2_messages` as
  ``(status, category, text)`` tuples: ``status`` an ``int`` fmi2Status (0 OK ... 4 fatal), ``category`` a
  ``str`` of the modelDescription's LogCategories, ``text`` the complete message. The binary forwards and
  removes them after each call.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol, runtime_checkable

# value kinds of fmi2_reader / fmi2_writer (cargo_fmi2.h: KIND_REAL, KIND_INTEGER, KIND_BOOLEAN)
KIND_REAL, KIND_INTEGER, KIND_BOOLEAN = 0, 1, 2

# one logged message as the binary reads it: (fmi2Status as int, category, text)
LogMessage = tuple[int, str, str]
ValueReferences = tuple[int, ...]


@runtime_checkable
class Fmi2Model(Protocol):
    """What the FMU binary calls, one method per FMI 2.0 co-simulation function that reaches the model."""

    @classmethod
    def fmi2_instantiate(cls, instance_name: str, resources: str, visible: bool) -> Fmi2Model:
        """fmi2Instantiate and fmi2Reset: a new model object (``resources``: the resources folder, a path)."""
        ...

    def fmi2_messages(self) -> list[LogMessage]:
        """The list this object appends its log messages to (the same list object for the object's life)."""
        ...

    def setup_experiment(self, start_time: float, stop_time: float | None, tolerance: float | None) -> None:
        """fmi2SetupExperiment (None: not defined by the host)."""
        ...

    def enter_initialization_mode(self) -> None:
        """fmi2EnterInitializationMode."""
        ...

    def exit_initialization_mode(self) -> None:
        """fmi2ExitInitializationMode: check the parameters and set up the model (errors are logged)."""
        ...

    def do_step(self, current_time: float, step_size: float) -> bool:
        """fmi2DoStep: True when the step was taken, False when refused (the reason logged with fmi2Error)."""
        ...

    def terminate(self) -> None:
        """fmi2Terminate."""
        ...

    def get_real(self, vrs: Sequence[int]) -> list[float]:
        """fmi2GetReal of value references without a bound reader (see :meth:`fmi2_reader`)."""
        ...

    def get_integer(self, vrs: Sequence[int]) -> list[int]:
        """fmi2GetInteger, as :meth:`get_real`."""
        ...

    def get_boolean(self, vrs: Sequence[int]) -> list[bool]:
        """fmi2GetBoolean, as :meth:`get_real`."""
        ...

    def get_string(self, vrs: Sequence[int]) -> list[str]:
        """fmi2GetString (always through this method)."""
        ...

    def set_real(self, vrs: Sequence[int], values: Sequence[float]) -> None:
        """fmi2SetReal of value references without a bound writer (see :meth:`fmi2_writer`)."""
        ...

    def set_integer(self, vrs: Sequence[int], values: Sequence[int]) -> None:
        """fmi2SetInteger, as :meth:`set_real`."""
        ...

    def set_boolean(self, vrs: Sequence[int], values: Sequence[bool]) -> None:
        """fmi2SetBoolean, as :meth:`set_real`."""
        ...

    def set_string(self, vrs: Sequence[int], values: Sequence[str]) -> None:
        """fmi2SetString (always through this method)."""
        ...

    def fmi2_reader(self, kind: int, vrs: ValueReferences) -> Callable[[], list[Any]] | None:
        """A callable returning the values of ``vrs`` (of ``kind``, KIND_*) each time it is called, bound once
        per value-reference array; None when the array is an error (the binary then calls ``get_*``, which logs
        it on every call)."""
        ...

    def fmi2_writer(self, kind: int, vrs: ValueReferences) -> Callable[[tuple[Any, ...]], None] | None:
        """A callable setting ``vrs`` to the values it is given, as :meth:`fmi2_reader`."""
        ...

    def fmi2_get_state(self) -> object:
        """fmi2GetFMUstate: a snapshot object that shares nothing mutable with the model (kept by the binary)."""
        ...

    def fmi2_set_state(self, state: object) -> None:
        """fmi2SetFMUstate: restore a snapshot of :meth:`fmi2_get_state` (refused with fmi2Error if foreign)."""
        ...

    def fmi2_state_to_bytes(self, state: object) -> bytes:
        """fmi2SerializedFMUstateSize / fmi2SerializeFMUstate."""
        ...

    def fmi2_state_from_bytes(self, data: bytes) -> object:
        """fmi2DeSerializeFMUstate (never raises: bad bytes give a state that fmi2_set_state refuses)."""
        ...
