"""The small protocol between the master and one simulation unit (an FMU instance or an in-memory fake).

The master never calls an FMU by name of function: it asks each component once, before the run, for *bound calls*
(zero-argument callables for a batched get/set on preallocated buffers, a ``do_step(t, h, no_set_prior)``
callable) and then runs a loop of those calls. For an FMU the bound calls are the raw ``fmi2GetReal`` /
``fmi2SetReal`` / ``fmi2DoStep`` ctypes function pointers with their arguments bound (``functools.partial``), so
the per-step cost is the FMI calls themselves; a fake component binds Python closures over the same buffers, so
tests of the loop (Jacobi delay, Gauss-Seidel order, time grid) exercise exactly the code that runs FMUs.

Every bound call returns an FMI 2.0 status code (:class:`Status`); values above ``WARNING`` stop the run.
"""

from __future__ import annotations

import ctypes
import enum
from typing import Any, Callable, Mapping, Protocol, Sequence, runtime_checkable

from ..variables import Causality, ScalarValue, Variability, Variable, VariableType

__all__ = ["BoundCall", "Causality", "Component", "DoStep", "Status", "Variability", "VariableInfo", "buffer_type",
           "fmi_type"]

BoundCall = Callable[[], int]
"""A zero-argument call that reads/writes a preallocated buffer and returns an FMI status code."""

DoStep = Callable[[float, float, int], int]
"""``do_step(current_time_s, step_size_s, no_set_fmu_state_prior) -> status``."""


class Status(enum.IntEnum):
    """FMI 2.0 ``fmi2Status`` values (FMI 2.0.4 section 2.1.3)."""

    OK = 0
    WARNING = 1
    DISCARD = 2
    ERROR = 3
    FATAL = 4
    PENDING = 5

    @classmethod
    def label(cls, code: int) -> str:
        try:
            return cls(code).name.lower()
        except ValueError:
            return f"illegal status {code}"


VariableInfo = Variable
"""What the master knows about one variable of a component: the shared :class:`~cargo_cosim.variables.Variable`."""


_BUFFER_TYPES: Mapping[VariableType, Any] = {
    VariableType.REAL: ctypes.c_double, VariableType.STRING: ctypes.c_char_p,
    VariableType.INT64: ctypes.c_int64, VariableType.UINT64: ctypes.c_uint64,
    # Binary values are Python bytes (an FMU's fmi3Binary pointers are valid only until its next call)
    VariableType.BINARY: ctypes.py_object,
}


def buffer_type(var_type: VariableType) -> Any:
    """The ctypes element type of a value buffer for ``var_type``: fmi2Real (double), fmi2Integer, fmi2Boolean
    (both int), fmi2String (char*), and the FMI 3.0 types no FMI 2.0 one holds (``VariableType``'s doc)."""
    return _BUFFER_TYPES.get(var_type, ctypes.c_int)  # Integer, Enumeration, Boolean (fmi2Boolean is an int)


def fmi_type(var_type: VariableType) -> VariableType:
    """The FMI call family that reads/writes ``var_type`` (Enumeration values travel as Integer)."""
    return VariableType.INTEGER if var_type is VariableType.ENUMERATION else var_type


@runtime_checkable
class Component(Protocol):
    """One simulation unit, driven through the FMI 2.0 co-simulation life cycle by the master.

    Life-cycle methods raise :class:`cargo_cosim.errors.SimulationError` naming the component, the call and the
    status when the unit reports an error; bound calls return the status instead (checked in the loop).
    """

    name: str
    variables: Mapping[str, VariableInfo]

    def instantiate(self) -> None: ...

    def set_start_values(self, values: Mapping[str, ScalarValue]) -> None: ...

    def setup_experiment(self, start_time_s: float, stop_time_s: float) -> None: ...

    def enter_initialization_mode(self) -> None: ...

    def exit_initialization_mode(self) -> None: ...

    def bind_get(self, var_type: VariableType, value_references: Sequence[int], buffer: Any) -> BoundCall: ...

    def bind_set(self, var_type: VariableType, value_references: Sequence[int], buffer: Any) -> BoundCall: ...

    def bind_do_step(self) -> DoStep: ...

    def terminate(self) -> None: ...

    def free(self) -> None: ...

    def unload(self) -> None:
        """Release what ``free`` left (an FMU's shared library); called after every component is freed."""
        ...
