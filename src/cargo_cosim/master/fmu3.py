"""An FMI 3.0 co-simulation FMU as a master :class:`~cargo_cosim.master.component.Component`, on FMPy.

The same shape as :mod:`cargo_cosim.master.fmu2`: life-cycle calls through :class:`fmpy.fmi3.FMU3Slave`, per-step
calls as ``functools.partial`` objects of the raw ctypes function pointers with their arguments bound. What FMI
3.0 changes (the signatures of ``fmi3FunctionTypes.h``; the co-simulation chapter of the FMI 3.0 standard for
``fmi3DoStep``) and how it is handled:

- ``fmi3GetFloat64(instance, vr, nvr, values, nValues)``: one more argument, ``nValues`` (= ``nvr`` for the
  scalars the master exchanges), bound like the others.
- Master value types (:class:`~cargo_cosim.ssp.flat.VariableType`) and the FMI 3.0 types that carry them:
  Real = Float64 (a ``double`` buffer, bound directly) or Float32 (through a ``float`` scratch buffer: widening is
  exact, a set rounds to the FMU's Float32 as the FMU would store it); Integer = Int32 (an ``int`` buffer, bound
  directly) or Int8/UInt8/Int16/UInt16 (through a scratch buffer of that type, every value fits an ``int``
  exactly); Boolean (``fmi3Boolean`` is a one-byte C ``bool``, the master's Boolean buffers hold ``int``: through
  a ``bool`` scratch buffer, converted 0/1 both ways); String (``fmi3String``, bound directly); Enumeration
  (FMI 3.0 enumerations travel as Int64: through an ``int64`` scratch buffer). Int64, UInt32 and UInt64 do not fit
  the master's ``int`` buffers exactly; Binary and Clock variables and arrays (``<Dimension>``) are not exchanged:
  such variables are listed in :attr:`Fmu3Component.unsupported` with the reason and refused by the checks that
  name them.
  The converting calls have no raw form for the native loop except Boolean (a ``NativeCall`` with the scratch
  buffer: the C loop converts the same way); the others are ``PythonCall`` objects that make the loop fall back to
  the Python backend, with the reason.
- ``fmi3DoStep(instance, t, h, noSetFMUStatePriorToCurrentPoint, &eventHandlingNeeded, &terminateSimulation,
  &earlyReturn, &lastSuccessfulTime)``: the four outputs land in one :class:`StepOutputs` struct per instance.
  The FMU is instantiated with ``eventModeUsed = false`` and ``earlyReturnAllowed = false``: without Event Mode
  the FMU handles its events inside the step, so ``eventHandlingNeeded`` asks nothing of the master, and it must
  not return early.
  ``terminateSimulation`` true (status ok/warning): the bound step returns fmi3Discard and :meth:`terminated`
  says yes, so the engine ends the run normally, as it does for FMI 2.0's discard + fmi2Terminated (engine module
  doc); the step itself completed (no early return, :meth:`step_completed`), so the last row is at the step's
  end on the grid, where FMPy's ``simulate_fmu`` records it too (:meth:`last_successful_time` keeps the FMU's
  ``lastSuccessfulTime``).
  ``earlyReturn`` true although not allowed: the step returns discard with a message, the run fails (exit 1).
- Structural parameters (causality ``structuralParameter``) among the start values are set first, between
  ``fmi3EnterConfigurationMode`` and ``fmi3ExitConfigurationMode`` (:meth:`Fmu3Component.set_start_values`).
"""

from __future__ import annotations

import ctypes
import functools
import sys
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from ..errors import SimulationError, SspError
from ..ssp.flat import ScalarValue, VariableType
from .component import (
    BoundCall,
    Causality,
    DoStep,
    Fmi3Conversion,
    Fmi3DoStepAddress,
    Fmi3GetSetAddress,
    NativeCall,
    PythonCall,
    Status,
    Variability,
    VariableInfo,
    buffer_type,
    fmi_type,
)
from .fmu2 import _address, _declared_float, _to_buffer_value
from .fmu_cache import unpacked_fmu

# FMI 3.0 type -> (master type, raw call family, element type of the FMU's buffer, bound directly?)
_FMI3_TYPES: Dict[str, Tuple[VariableType, str, Any, bool]] = {
    "Float64": (VariableType.REAL, "Float64", ctypes.c_double, True),
    "Float32": (VariableType.REAL, "Float32", ctypes.c_float, False),
    "Int32": (VariableType.INTEGER, "Int32", ctypes.c_int32, True),
    "Int16": (VariableType.INTEGER, "Int16", ctypes.c_int16, False),
    "UInt16": (VariableType.INTEGER, "UInt16", ctypes.c_uint16, False),
    "Int8": (VariableType.INTEGER, "Int8", ctypes.c_int8, False),
    "UInt8": (VariableType.INTEGER, "UInt8", ctypes.c_uint8, False),
    "Boolean": (VariableType.BOOLEAN, "Boolean", ctypes.c_bool, False),
    "String": (VariableType.STRING, "String", ctypes.c_char_p, True),
    "Enumeration": (VariableType.ENUMERATION, "Int64", ctypes.c_int64, False),
}
_NOT_EXCHANGED = {"Int64": "Int64 values do not fit the master's 32-bit Integer exactly",
                  "UInt32": "UInt32 values do not fit the master's 32-bit Integer exactly",
                  "UInt64": "UInt64 values do not fit the master's 32-bit Integer exactly",
                  "Binary": "Binary variables are not exchanged by the master",
                  "Clock": "clocks are not supported (scheduled execution and clocked partitions)"}


# fmi3GetFloat64TYPE & co. (instance, valueReferences, nValueReferences, values, nValues) with addresses
_GET_SET_BY_ADDRESS = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t,
                                       ctypes.c_void_p, ctypes.c_size_t)
# fmi3DoStepTYPE (fmi3FunctionTypes.h) with the instance and the output pointers as addresses
_DO_STEP_BY_ADDRESS = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool,
                                       ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)


class StepOutputs(ctypes.Structure):
    """The output arguments of ``fmi3DoStep`` (``fmi3Boolean`` is C ``bool``); the C loop writes the same struct."""

    _fields_ = [("event_handling_needed", ctypes.c_bool), ("terminate_simulation", ctypes.c_bool),
                ("early_return", ctypes.c_bool), ("last_successful_time_s", ctypes.c_double)]


def read_variables3(model_description: Any) -> Tuple[Dict[str, VariableInfo], Dict[str, str]]:
    """(name -> :class:`VariableInfo`, name -> why it is not exchanged) from an FMI 3.0 ``fmpy`` description."""
    out: Dict[str, VariableInfo] = {}
    unsupported: Dict[str, str] = {}
    depends: Dict[str, Optional[Tuple[str, ...]]] = {}
    for unknown in getattr(model_description, "outputs", None) or ():
        deps = unknown.dependencies
        depends[unknown.variable.name] = None if deps is None else tuple(v.name for v in deps)
    for mv in model_description.modelVariables:
        if getattr(mv, "dimensions", None):
            unsupported[mv.name] = "array variables (<Dimension>) are not exchanged by the master yet"
            continue
        entry = _FMI3_TYPES.get(mv.type)
        if entry is None:
            unsupported[mv.name] = _NOT_EXCHANGED.get(mv.type, f"FMI 3.0 type {mv.type} is not supported")
            continue
        unit = mv.unit
        if unit is None and mv.declaredType is not None:
            unit = getattr(mv.declaredType, "unit", None)
        out[mv.name] = VariableInfo(
            name=mv.name,
            value_reference=int(mv.valueReference),
            type=entry[0],
            causality=Causality(mv.causality or "local"),
            variability=Variability(mv.variability or "continuous"),
            unit=unit,
            depends_on=depends.get(mv.name),
            description=mv.description or "",
            nominal=_declared_float(mv, "nominal"),
            max=_declared_float(mv, "max"),
        )
    return out, unsupported


class Fmu3Component:
    """One instance of an FMI 3.0 co-simulation FMU (module doc for the type mapping and ``fmi3DoStep``)."""

    fmi_version = "3.0"  # the engine names the FMI 3.0 functions in its messages

    def __init__(self, name: str, fmu_path: Path, unpack_memo: Optional[Dict[Path, Path]] = None) -> None:
        from fmpy import read_model_description  # noqa: PLC0415 - FMPy is loaded when an FMU is opened

        self.name = name
        self.fmu_path = Path(fmu_path)
        self._folder = unpacked_fmu(self.fmu_path, unpack_memo)
        try:
            md = read_model_description(str(self._folder))
        except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exception (status, load)
            raise SspError(f"{self.fmu_path}: cannot read modelDescription.xml: {exc}") from None
        if md.fmiVersion != "3.0":
            raise SspError(f"{self.fmu_path}: fmiVersion {md.fmiVersion!r} is not supported (expected '3.0')")
        if md.coSimulation is None:
            raise SspError(f"{self.fmu_path}: the FMU does not support co-simulation (no <CoSimulation>)")
        self.model_description = md
        self.variables: Mapping[str, VariableInfo]
        self.variables, self.unsupported = read_variables3(md)
        self._fmi3_type = {mv.name: mv.type for mv in md.modelVariables if mv.name in self.variables}
        # FMI 3.0 value references are unique within an FMU (section 2.4.7), so one map finds each one's type
        # (the master asks Enumeration values with the Integer family: fmi_type)
        self._by_vr = {info.value_reference: self._fmi3_type[info.name] for info in self.variables.values()}
        self._slave: Any = None  # FMPy's FMU3Slave from instantiate() on
        self._instance: Any = None
        self._raw: Dict[str, Any] = {}
        self._terminated = False
        self._start_stop: Tuple[float, Optional[float]] = (0.0, None)
        self._outputs = StepOutputs()
        self.messages: List[str] = []

    # -- messages ---------------------------------------------------------------------------------------------
    def _fail(self, call: str, exc: BaseException) -> SimulationError:
        status = getattr(exc, "status", None)
        labels: Dict[Any, str] = {2: "discard", 3: "error", 4: "fatal"}
        label = labels.get(status, str(exc))
        said = self.last_message()
        return SimulationError(f"component {self.name!r}: {call} failed ({label})" + (f": {said}" if said else ""))

    def _log(self, environment: Any, status: int, category: Any, message: Any) -> None:
        """fmi3LogMessageCallback: as :meth:`Fmu2Component._log` (warnings echoed, errors kept for the failure)."""
        if status >= 1:
            text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
            self.messages.append(text)
            del self.messages[:-20]
            if status < Status.ERROR:
                shown = text if text.startswith(f"{self.name}: ") else f"{self.name}: {text}"
                print(f"[{Status.label(status)}] {shown}", file=sys.stderr)

    def last_message(self) -> Optional[str]:
        return self.messages[-1] if self.messages else None

    # -- life cycle -------------------------------------------------------------------------------------------
    def instantiate(self) -> None:
        from fmpy.fmi3 import FMU3Slave  # noqa: PLC0415 - FMPy is loaded when an FMU is opened

        md = self.model_description
        try:
            slave = FMU3Slave(guid=md.instantiationToken, unzipDirectory=str(self._folder),
                              modelIdentifier=md.coSimulation.modelIdentifier, instanceName=self.name)
        except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exception (status, load)
            raise SimulationError(f"component {self.name!r}: cannot load the FMU's binary: {exc}") from None
        self._slave = slave
        try:  # FMPy keeps the callback object alive on the slave (slave.logMessage)
            slave.instantiate(loggingOn=False, eventModeUsed=False, earlyReturnAllowed=False, logMessage=self._log)
        except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exception (status, load)
            raise self._fail("fmi3InstantiateCoSimulation", exc) from None
        self._instance = slave.component
        self._raw = dict(slave._functions)  # noqa: SLF001 -- the raw ctypes pointers are FMPy's documented layer

    def set_start_values(self, values: Mapping[str, ScalarValue]) -> None:
        """Set start values in the Instantiated state; structural parameters first, in Configuration Mode
        (fmi3EnterConfigurationMode / fmi3ExitConfigurationMode: FMI 3.0 lets a fixed structural parameter change
        only there)."""
        structural: Dict[str, ScalarValue] = {}
        others: Dict[str, ScalarValue] = {}
        for var_name, value in values.items():
            info = self.variables.get(var_name)
            if info is None:
                why = self.unsupported.get(var_name)
                raise SspError(f"component {self.name!r} ({self.fmu_path.name}): "
                               + (f"variable {var_name!r}: {why}" if why else f"no variable {var_name!r}"))
            (structural if info.causality is Causality.STRUCTURAL_PARAMETER else others)[var_name] = value
        if structural:
            try:
                self._slave.enterConfigurationMode()
            except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exception (status, load)
                raise self._fail("fmi3EnterConfigurationMode", exc) from None
            self._set_values(structural)
            try:
                self._slave.exitConfigurationMode()
            except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exception (status, load)
                raise self._fail("fmi3ExitConfigurationMode", exc) from None
        self._set_values(others)

    def _set_values(self, values: Mapping[str, ScalarValue]) -> None:
        groups: Dict[VariableType, List[Tuple[VariableInfo, ScalarValue]]] = {}
        for var_name, value in values.items():
            info = self.variables[var_name]
            groups.setdefault(fmi_type(info.type), []).append((info, value))
        for var_type, items in groups.items():
            buf = (buffer_type(var_type) * len(items))()
            for i, (info, value) in enumerate(items):
                buf[i] = _to_buffer_value(var_type, value, f"{self.name}.{info.name}")
            status = self.bind_set(var_type, [info.value_reference for info, _ in items], buf)()
            if status > 1:
                names = ", ".join(info.name for info, _ in items)
                raise SimulationError(f"component {self.name!r}: setting start values of {names} failed "
                                      f"(status {status})")

    def setup_experiment(self, start_time_s: float, stop_time_s: float) -> None:
        """FMI 3.0 has no fmi2SetupExperiment: start and stop time go to fmi3EnterInitializationMode."""
        self._start_stop = (float(start_time_s), float(stop_time_s))

    def enter_initialization_mode(self) -> None:
        start, stop = self._start_stop
        try:
            self._slave.enterInitializationMode(startTime=start, stopTime=stop)
        except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exception (status, load)
            raise self._fail("fmi3EnterInitializationMode", exc) from None

    def exit_initialization_mode(self) -> None:
        try:
            self._slave.exitInitializationMode()
        except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exception (status, load)
            raise self._fail("fmi3ExitInitializationMode", exc) from None

    def terminate(self) -> None:
        if self._slave is not None and self._instance is not None and not self._terminated:
            self._terminated = True
            try:
                self._slave.terminate()
            except Exception as exc:  # noqa: BLE001 - FMPy raises bare Exception (status, load)
                raise self._fail("fmi3Terminate", exc) from None

    def free(self) -> None:
        """fmi3FreeInstance. The shared library stays loaded until :meth:`unload`."""
        if self._slave is not None and self._instance is not None:
            instance, self._instance = self._instance, None
            self._raw = {}
            self._slave.fmi3FreeInstance(instance)

    def unload(self) -> None:
        slave, self._slave = self._slave, None
        if slave is not None:
            slave.freeLibrary()

    # -- bound calls for the loop -----------------------------------------------------------------------------
    def _bind(self, direction: str, var_type: VariableType, value_references: Sequence[int], buffer: Any,
              ) -> BoundCall:
        kinds = [self._by_vr[int(vr)] for vr in value_references]
        if len(set(kinds)) > 1:  # mixed FMI 3.0 types behind one master type: one call per element
            calls = [self._bind_one(direction, kinds[i], [vr], buffer, i) for i, vr in enumerate(value_references)]

            def mixed() -> int:
                return max(call() for call in calls)

            reason = next((c.reason for c in calls if isinstance(c, PythonCall)),
                          f"component {self.name!r}: FMI 3.0 types {' and '.join(sorted(set(kinds)))} in one batch "
                          "are exchanged one by one in Python")
            return PythonCall(mixed, reason)
        return self._bind_one(direction, kinds[0], value_references, buffer, 0)

    def _bind_one(self, direction: str, fmi3_type: str, value_references: Sequence[int], buffer: Any,
                  offset: int) -> BoundCall:
        _, family, element, direct = _FMI3_TYPES[fmi3_type]
        n = len(value_references)
        vr_array = (ctypes.c_uint32 * n)(*value_references)
        raw = self._raw[f"fmi3{direction}{family}"]
        # as the doStep (bind_do_step): the function with every pointer argument an address, bound once
        by_address = _GET_SET_BY_ADDRESS(_address(raw))
        inst, vrs = _address(self._instance), ctypes.addressof(vr_array)
        call: Callable[[], int]
        if direct and offset == 0:
            # the native loop: fn(inst, vr, n, buffer, n); no conversion
            native3 = Fmi3GetSetAddress(_address(raw), _address(self._instance), ctypes.addressof(vr_array), n,
                                        ctypes.addressof(buffer), 0, Fmi3Conversion.DIRECT)
            return NativeCall(functools.partial(by_address, inst, vrs, n, ctypes.addressof(buffer), n), native3,
                              (vr_array, buffer))
        scratch = (element * n)()
        instance = self._instance
        stop = offset + n
        into = ctypes.addressof(scratch)
        # slices of ctypes arrays are Python lists: bool -> int and int -> bool convert on assignment (0/1)
        if direction == "Get":
            def get() -> int:
                status = by_address(inst, vrs, n, into, n)
                buffer[offset:stop] = scratch[:]
                return status
            call = get
        else:
            def put() -> int:
                scratch[:] = buffer[offset:stop]
                return by_address(inst, vrs, n, into, n)
            call = put
        reason = (f"component {self.name!r}: FMI 3.0 {fmi3_type} values are converted in Python "
                  "(the C loop exchanges Float64, Int32 and Boolean)")
        if fmi3_type == "Boolean" and offset == 0:
            # the C loop converts int <-> bool through the same scratch buffer
            native3 = Fmi3GetSetAddress(_address(raw), _address(instance), ctypes.addressof(vr_array), n,
                                        ctypes.addressof(buffer), ctypes.addressof(scratch),
                                        Fmi3Conversion.BOOL_GET if direction == "Get" else Fmi3Conversion.BOOL_SET)
            return NativeCall(call, native3, (vr_array, scratch))
        return PythonCall(call, reason, (vr_array, scratch))

    def bind_get(self, var_type: VariableType, value_references: Sequence[int], buffer: Any) -> BoundCall:
        return self._bind("Get", var_type, value_references, buffer)

    def bind_set(self, var_type: VariableType, value_references: Sequence[int], buffer: Any) -> BoundCall:
        return self._bind("Set", var_type, value_references, buffer)

    # -- stepping and termination (module doc) ----------------------------------------------------------------
    @property
    def default_step_size_s(self) -> Optional[float]:
        de = self.model_description.defaultExperiment
        step = getattr(de, "stepSize", None) if de is not None else None
        return None if step is None else float(step)

    def terminated(self) -> bool:
        """``terminateSimulation`` of the last ``fmi3DoStep``: the FMU asks to end the simulation."""
        return bool(self._outputs.terminate_simulation)

    def step_completed(self) -> bool:
        """True when the terminating step completed (no early return): the engine puts the last row at the step's
        end on the grid."""
        return bool(self._outputs.terminate_simulation and not self._outputs.early_return)

    def last_successful_time(self) -> Optional[float]:
        """``lastSuccessfulTime`` of the last ``fmi3DoStep`` [s]."""
        return float(self._outputs.last_successful_time_s)

    def bind_do_step(self) -> DoStep:
        raw = self._raw["fmi3DoStep"]
        instance, out = self._instance, self._outputs
        # the same function through a prototype whose pointer arguments are plain addresses: ctypes converts an
        # int to c_void_p faster than it type-checks a POINTER(c_bool) object (a step of the Python loop)
        step = _DO_STEP_BY_ADDRESS(_address(raw))
        inst = _address(instance)
        base = ctypes.addressof(out)
        event, terminate, early, last = (base + f.offset for f in (
            StepOutputs.event_handling_needed, StepOutputs.terminate_simulation, StepOutputs.early_return,
            StepOutputs.last_successful_time_s))
        messages = self.messages
        refs = (raw, step)

        def do_step(t: float, h: float, no_set_prior: int) -> int:
            status = step(inst, t, h, no_set_prior, event, terminate, early, last)  # c_bool takes the int
            if status <= 1 and (out.terminate_simulation or out.early_return):
                if out.early_return and not out.terminate_simulation:
                    messages.append("fmi3DoStep returned earlyReturn = true although the master instantiated the "
                                    "FMU with earlyReturnAllowed = false")
                return int(Status.DISCARD)
            return status

        return NativeCall(do_step, Fmi3DoStepAddress(_address(raw), _address(instance), ctypes.addressof(out)),
                          (out, refs))
