"""An FMI 2.0 co-simulation FMU as a master :class:`~cargo_cosim.master.component.Component`, on FMPy.

Life-cycle calls go through :class:`fmpy.fmi2.FMU2Slave` (which raises on a bad status; we re-raise as
:class:`SimulationError` naming the component). The per-step calls bypass FMPy's Python wrapper: ``bind_get`` /
``bind_set`` / ``bind_do_step`` return :class:`~cargo_cosim.master.component.NativeCall` objects: a
``functools.partial`` of the raw ctypes function pointer (``fmi2GetReal(c, vr, nvr, value)`` etc., FMI 2.0.4
section 2.1.7 and 4.2.2) with the instance pointer, the value-reference array, its length and the value buffer
already bound, so a step costs one C-level call each, and the same call as C addresses for the native loop.
"""

from __future__ import annotations

import ctypes
import functools
import sys
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from ..errors import SimulationError, SspError
from ..ssp.fmuinfo import variables_of
from ..variables import ScalarValue, VariableType, coerce
from .component import (
    BoundCall,
    DoStep,
    Fmi2DoStepAddress,
    Fmi2GetSetAddress,
    NativeCall,
    Status,
    VariableInfo,
    buffer_type,
    fmi_type,
)
from .fmu_base import FmuComponentBase

_FMI2_LAST_SUCCESSFUL_TIME, _FMI2_TERMINATED = 2, 3  # fmi2StatusKind (FMI 2.0.4 section 4.2.3)

# FMI call family per variable type: (getter, setter) names of the raw functions in FMU2Slave._functions
_RAW_NAMES = {
    VariableType.REAL: ("fmi2GetReal", "fmi2SetReal"),
    VariableType.INTEGER: ("fmi2GetInteger", "fmi2SetInteger"),
    VariableType.BOOLEAN: ("fmi2GetBoolean", "fmi2SetBoolean"),
    VariableType.STRING: ("fmi2GetString", "fmi2SetString"),
}


def read_variables(model_description: Any) -> Dict[str, VariableInfo]:
    """Map FMU variable name -> :class:`VariableInfo` from an ``fmpy`` model description: the reading of
    :func:`cargo_cosim.ssp.fmuinfo.variables_of`, one variable model for the SSP resolver and the master."""
    return variables_of(model_description)


def _declared_float(mv: Any, attribute: str) -> Optional[float]:
    """``nominal``/``max`` of a Real/Integer variable as declared on it or on its declared type, else None (the
    FMI 3.0 adapter's reading; FMI 2.0 variables come from ``ssp.fmuinfo``, which reads them the same way)."""
    for source in (mv, mv.declaredType):
        value = getattr(source, attribute, None) if source is not None else None
        if value is not None:
            try:
                return float(value)
            except (TypeError, ValueError):
                return None
    return None


# FMPy's logger proxy (fmpy.logging.addLoggerProxy, which formats the printf arguments) keeps ONE global
# pointer to the Python logger: the last one registered receives the messages of every FMU in the process. So
# all components share one logger, and the componentEnvironment (a key into _LOGGING) tells whose message it is.
_LOGGING: Dict[int, "Fmu2Component"] = {}
_NEXT_LOG_KEY = [1]


def _dispatch_log(environment: Any, instance_name: Any, status: int, category: Any, message: Any) -> None:
    component = _LOGGING.get(int(environment or 0))
    if component is not None:
        component._log(environment, instance_name, status, category, message)  # noqa: SLF001 -- our own class
    elif status >= 1:  # a message from an instance already gone (or a foreign environment): do not lose it
        name = instance_name.decode("utf-8", "replace") if isinstance(instance_name, bytes) else instance_name
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        print(f"[{Status.label(status)}] {name}: {text}", file=sys.stderr)


_SHARED_LOGGER: Any = None


def _shared_logger() -> Any:
    global _SHARED_LOGGER
    if _SHARED_LOGGER is None:
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE  # noqa: PLC0415 -- FMPy is loaded only when an FMU is opened

        _SHARED_LOGGER = fmi2CallbackLoggerTYPE(_dispatch_log)
    return _SHARED_LOGGER


class Fmu2Component(FmuComponentBase):
    """One instance of an FMI 2.0 co-simulation FMU (life cycle and FMU state: :mod:`.fmu_base`).

    ``unpack_memo`` maps FMU file -> unpacked folder so that several instances of one file share one unpack.
    """

    fmi_version = "2.0"

    def __init__(self, name: str, fmu_path: Path, unpack_memo: Optional[Dict[Path, Path]] = None) -> None:
        super().__init__(name, fmu_path, unpack_memo)
        self.variables: Mapping[str, VariableInfo] = read_variables(self.model_description)
        self._callbacks: Any = None

    def _make_callbacks(self) -> Any:
        from fmpy import calloc, free  # noqa: PLC0415 -- FMPy is loaded only when an FMU is opened
        from fmpy.fmi2 import (  # noqa: PLC0415
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
        )

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = _shared_logger()
        key = _NEXT_LOG_KEY[0]
        _NEXT_LOG_KEY[0] += 1
        _LOGGING[key] = self
        self._log_key = key
        callbacks.componentEnvironment = ctypes.c_void_p(key)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:  # FMPy's proxy formats the printf-style arguments of the message
            from fmpy.logging import addLoggerProxy  # noqa: PLC0415

            addLoggerProxy(ctypes.byref(callbacks))
        except Exception:  # noqa: BLE001  # pragma: no cover - without the proxy the raw message is still logged
            pass
        self._callbacks = callbacks  # the FMU keeps a pointer to it: it must outlive the instance
        return callbacks

    def _log(self, component: object, instance_name: object, status: int, category: object,
             message: object) -> None:
        """fmi2CallbackLogger: :meth:`FmuComponentBase._keep_message`."""
        self._keep_message(status, message)

    def instantiate(self) -> None:
        from fmpy.fmi2 import FMU2Slave  # noqa: PLC0415 -- as above

        md = self.model_description
        try:
            slave = FMU2Slave(
                guid=md.guid,
                unzipDirectory=str(self._folder),
                modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName=self.name,
            )
        except Exception as exc:  # noqa: BLE001 -- FMPy raises bare Exceptions (or OSError) for a bad binary
            raise SimulationError(f"component {self.name!r}: cannot load the FMU's binary: {exc}") from None
        self._slave = slave
        try:
            slave.instantiate(loggingOn=False, callbacks=self._make_callbacks())
        except Exception as exc:  # noqa: BLE001 -- FMPy raises FMICallException
            raise self._fail("fmi2Instantiate", exc) from None
        self._instance = slave.component
        self._raw = dict(slave._functions)  # noqa: SLF001 -- the raw ctypes pointers are FMPy's documented layer

    def set_start_values(self, values: Mapping[str, ScalarValue]) -> None:
        groups: Dict[VariableType, List[Tuple[VariableInfo, ScalarValue]]] = {}
        for var_name, value in values.items():
            info = self.variables.get(var_name)
            if info is None:
                raise SspError(f"component {self.name!r} ({self.fmu_path.name}): no variable {var_name!r}")
            groups.setdefault(fmi_type(info.type), []).append((info, value))
        for var_type, items in groups.items():
            buf = (buffer_type(var_type) * len(items))()
            for i, (info, value) in enumerate(items):
                buf[i] = _to_buffer_value(var_type, value, f"{self.name}.{info.name}")
            call = self.bind_set(var_type, [info.value_reference for info, _ in items], buf)
            status = call()
            if status > 1:
                raise self._start_values_failed([info.name for info, _ in items], status)

    def setup_experiment(self, start_time_s: float, stop_time_s: float) -> None:
        try:
            self._slave.setupExperiment(startTime=start_time_s, stopTime=stop_time_s)
        except Exception as exc:  # noqa: BLE001 -- FMPy raises FMICallException
            raise self._fail("fmi2SetupExperiment", exc) from None

    def enter_initialization_mode(self) -> None:
        try:
            self._slave.enterInitializationMode()
        except Exception as exc:  # noqa: BLE001 -- FMPy raises FMICallException
            raise self._fail("fmi2EnterInitializationMode", exc) from None

    def unload(self) -> None:
        """:meth:`FmuComponentBase.unload`, and no instance of ours is left to log."""
        _LOGGING.pop(getattr(self, "_log_key", 0), None)
        super().unload()

    def _free_instance(self, instance: Any) -> None:
        self._slave.fmi2FreeInstance(instance)

    def _deserialize(self, data: bytes) -> ctypes.c_void_p:
        return self._slave.deSerializeFMUstate(data)

    # -- bound calls for the loop -----------------------------------------------------------------------------
    def _bind(self, raw_name: str, value_references: Sequence[int], buffer: Any) -> NativeCall:
        n = len(value_references)
        vr_array = (ctypes.c_uint * n)(*value_references)
        raw = self._raw[raw_name]
        # Python calls the partial; the native loop (cargo_cosim.master.native) the same function by address
        native = Fmi2GetSetAddress(_address(raw), _address(self._instance), ctypes.addressof(vr_array), n,
                                   ctypes.addressof(buffer))
        return NativeCall(functools.partial(raw, self._instance, vr_array, n, buffer), native, (vr_array, buffer))

    def bind_get(self, var_type: VariableType, value_references: Sequence[int], buffer: Any) -> BoundCall:
        return self._bind(_RAW_NAMES[fmi_type(var_type)][0], value_references, buffer)

    def bind_set(self, var_type: VariableType, value_references: Sequence[int], buffer: Any) -> BoundCall:
        return self._bind(_RAW_NAMES[fmi_type(var_type)][1], value_references, buffer)

    # -- termination (FMI 2.0.4 section 4.2.3: fmi2DoStep returned fmi2Discard; fmi2GetBooleanStatus) -----------
    def terminated(self) -> bool:
        """``fmi2GetBooleanStatus(fmi2Terminated)``: the FMU asks to end the simulation (after fmi2Discard).
        False when the FMU does not answer with a status of ok/warning."""
        value = ctypes.c_int(0)
        status = self._raw["fmi2GetBooleanStatus"](self._instance, _FMI2_TERMINATED, ctypes.byref(value))
        return status <= Status.WARNING and bool(value.value)

    def last_successful_time(self) -> Optional[float]:
        """``fmi2GetRealStatus(fmi2LastSuccessfulTime)`` [s], None when the FMU does not answer."""
        value = ctypes.c_double(0.0)
        status = self._raw["fmi2GetRealStatus"](self._instance, _FMI2_LAST_SUCCESSFUL_TIME, ctypes.byref(value))
        return float(value.value) if status <= Status.WARNING else None

    def bind_do_step(self) -> DoStep:
        raw = self._raw["fmi2DoStep"]
        return NativeCall(functools.partial(raw, self._instance), Fmi2DoStepAddress(_address(raw),
                                                                                     _address(self._instance)))


def _address(pointer: Any) -> int:
    """The C address of a ctypes function pointer, of a c_void_p, or an int address itself (FMPy's instance)."""
    if isinstance(pointer, int):
        return pointer
    return ctypes.cast(pointer, ctypes.c_void_p).value or 0


def _to_buffer_value(var_type: VariableType, value: ScalarValue, where: str) -> Union[float, int, bytes]:
    """A typed start value (:func:`cargo_cosim.variables.coerce`) as the ctypes buffer of ``var_type`` holds it
    (fmi2Boolean and Enumeration values are ints, fmi2String UTF-8 bytes, Binary bytes); a bad type names the
    variable."""
    try:
        if isinstance(value, str) and var_type is not VariableType.STRING:
            raise ValueError("a start value is typed, not text")
        typed = coerce(value, var_type)
    except (TypeError, ValueError):
        raise SspError(f"{where}: start value {value!r} does not fit the variable's type {var_type.value}") from None
    if var_type is VariableType.STRING:
        return str(typed).encode("utf-8")
    if var_type is VariableType.BOOLEAN:
        return 1 if typed else 0
    assert isinstance(typed, (float, int, bytes))  # Real, Integer/Enumeration/Int64/UInt64, Binary
    return typed
