"""The small protocol between the master and one simulation unit (an FMU instance or an in-memory fake).

The master never calls an FMU by name of function: it asks each component once, before the run, for *bound calls*
(zero-argument callables for a batched get/set on preallocated buffers, a ``do_step(t, h, no_set_prior)``
callable) and then runs a loop of those calls. For an FMU the bound calls are the raw ``fmi2GetReal`` /
``fmi2SetReal`` / ``fmi2DoStep`` ctypes function pointers with their arguments bound (``functools.partial``), so
the per-step cost is the FMI calls themselves; each comes as a :class:`NativeCall` that also declares the same
call as C addresses (:data:`NativeAddress`), which the native stepping loop (:mod:`cargo_cosim.master.native`)
calls instead. A fake component binds Python closures over the same buffers, so tests of the loop (Jacobi delay,
Gauss-Seidel order, time grid) exercise exactly the code that runs FMUs.

Every bound call returns an FMI 2.0 status code (:class:`Status`); values above ``WARNING`` stop the run.
"""

from __future__ import annotations

import ctypes
import enum
from dataclasses import dataclass
from typing import Any, Callable, Mapping, NamedTuple, Optional, Protocol, Sequence, Tuple, Union, runtime_checkable

from ..variables import Causality, ScalarValue, Variability, Variable, VariableType

__all__ = ["BoundCall", "Causality", "Component", "DoStep", "Fmi2DoStepAddress", "Fmi2GetSetAddress",
           "Fmi3Conversion", "Fmi3DoStepAddress", "Fmi3GetSetAddress", "NativeAddress", "NativeCall", "PythonCall",
           "Status", "Variability", "VariableInfo", "buffer_type", "fmi_type"]

BoundCall = Callable[[], int]
"""A zero-argument call that reads/writes a preallocated buffer and returns an FMI status code (a plain callable,
a :class:`NativeCall` or a :class:`PythonCall`)."""

DoStep = Callable[[float, float, int], int]
"""``do_step(current_time_s, step_size_s, no_set_fmu_state_prior) -> status``."""


class Fmi2GetSetAddress(NamedTuple):
    """``fmi2Get<Type>/fmi2Set<Type>(instance, vr, nvr, value)`` (FMI 2.0.4 section 2.1.7) as C addresses."""

    function: int
    instance: int
    value_references: int  # the address of nvr fmi2ValueReference
    n: int
    buffer: int


class Fmi2DoStepAddress(NamedTuple):
    """``fmi2DoStep(instance, t, h, fmi2True)`` (FMI 2.0.4 section 4.2.2) as C addresses."""

    function: int
    instance: int


class Fmi3Conversion(enum.IntEnum):
    """How an FMI 3.0 get/set meets the master's buffer: directly, or for Boolean through a ``bool`` scratch
    buffer converted 0/1 after a get or before a set (:mod:`cargo_cosim.master.fmu3`)."""

    DIRECT = 0
    BOOL_GET = 1
    BOOL_SET = 2


class Fmi3GetSetAddress(NamedTuple):
    """``fmi3Get<Type>/fmi3Set<Type>(instance, vr, nvr, values, nValues)`` (fmi3FunctionTypes.h) as C addresses;
    ``scratch``: the bool buffer of a converting call, 0 for a direct one."""

    function: int
    instance: int
    value_references: int
    n: int
    buffer: int
    scratch: int
    conversion: Fmi3Conversion


class Fmi3DoStepAddress(NamedTuple):
    """``fmi3DoStep(instance, t, h, true, &eventHandlingNeeded, &terminateSimulation, &earlyReturn,
    &lastSuccessfulTime)`` as C addresses; ``outputs``: the step's output struct (``Step3Out`` of
    ``master/native/step_loop.h``)."""

    function: int
    instance: int
    outputs: int


NativeAddress = Union[Fmi2GetSetAddress, Fmi2DoStepAddress, Fmi3GetSetAddress, Fmi3DoStepAddress]
"""A bound call in the form the native stepping loop calls it."""


@dataclass(frozen=True, eq=False)
class NativeCall:
    """A bound call (get/set or doStep) that is a raw FMI function with its arguments bound: Python calls
    ``call``; the native loop calls ``native``, the same function with the same arguments as C addresses.
    ``keepalive``: the ctypes objects those addresses point into (kept as long as the call)."""

    call: Callable[..., int]
    native: NativeAddress
    keepalive: Tuple[object, ...] = ()

    def __call__(self, *args: Any) -> int:
        return self.call(*args)


@dataclass(frozen=True, eq=False)
class PythonCall:
    """A bound call that only Python can make (it converts values on the way); ``reason`` says why, for the
    note when the native loop cannot be used."""

    call: Callable[..., int]
    reason: str
    keepalive: Tuple[object, ...] = ()

    def __call__(self, *args: Any) -> int:
        return self.call(*args)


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
    @property
    def messages(self) -> Sequence[str]:
        """The unit's recent warning and error log messages, oldest first (a failure's record quotes them)."""
        ...

    def last_message(self) -> Optional[str]:
        """The unit's last warning or error log message, None if there was none."""
        ...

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
