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
  exactly); Int64 = Int64 (an ``int64`` buffer, bound directly) or UInt32 (through a ``uint32`` scratch buffer,
  every value fits an int64 exactly); UInt64 = UInt64 (a ``uint64`` buffer, bound directly): 64-bit values never
  pass through a double; Boolean (``fmi3Boolean`` is a one-byte C ``bool``, the master's Boolean buffers hold
  ``int``: through a ``bool`` scratch buffer, converted 0/1 both ways); String (``fmi3String``, bound directly);
  Enumeration (FMI 3.0 enumerations travel as Int64: through an ``int64`` scratch buffer); Binary
  (``fmi3GetBinary`` gives a size and a pointer per value, valid until the FMU's next call: copied into Python
  ``bytes`` at once; ``fmi3SetBinary`` gets pointers into ``bytes`` the master keeps alive for the call).
  Arrays (``<Dimension>``) of every one of these types are exchanged element by element (:class:`ArrayElement`,
  :meth:`Fmu3Component._bind_element`: the adapter keeps the whole array and gets or sets it whole, its copy
  starting at the modelDescription's start values, or, for an array a structural parameter resized, read from the
  FMU once before its first set). An ``<Alias>`` of an array (FMI 3.0 section 2.4.7.1: another name of the same
  variable) names the base's elements: the same element value references (and the one copy, kept by the array's
  value reference), so an element is one variable to the master's checks and counts once among a resized
  array's start values. Clock
  variables are not exchanged: they are listed in :attr:`Fmu3Component.unsupported` with the reason and refused by
  the checks that name them.
  The converting calls have no raw form for the native loop except Boolean (a ``NativeCall`` with the scratch
  buffer: the C loop converts the same way); the others (and the 64-bit and Binary ones, whose copies the C loop
  does not do) are ``PythonCall`` objects that make the loop fall back to the Python backend, with the reason.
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
  An array whose ``<Dimension valueReference>`` names one has the size of that value (FMI 3.0 section 2.4.7.6):
  the component is built with its start values and lists the elements at that size
  (:func:`cargo_cosim.ssp.fmuinfo.array_shapes`; computed from the values, no FMU call); setting a different
  value later is refused. The modelDescription's start values of a resized array are for its old size, so the
  adapter reads the array from the FMU once before it first sets it (Initialization Mode on, where FMI 3.0 allows
  ``fmi3Get``), and refuses start values (set in the Instantiated state, where it does not) for some but not all of
  its elements.
- Life cycle and FMU state (``fmi3GetFMUState`` & co.): :mod:`cargo_cosim.master.fmu_base`, shared with FMI 2.0.
"""

from __future__ import annotations

import ctypes
import functools
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Set, Tuple

from ..errors import SimulationError, SspError
from ..ssp.flat import ScalarValue, VariableType, element_names
from ..ssp.fmuinfo import array_shapes, array_start_texts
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
from .fmu_base import FmuComponentBase

# FMI 3.0 type -> (master type, raw call family, element type of the FMU's buffer, bound directly?)
_FMI3_TYPES: Dict[str, Tuple[VariableType, str, Any, bool]] = {
    "Float64": (VariableType.REAL, "Float64", ctypes.c_double, True),
    "Float32": (VariableType.REAL, "Float32", ctypes.c_float, False),
    "Int32": (VariableType.INTEGER, "Int32", ctypes.c_int32, True),
    "Int16": (VariableType.INTEGER, "Int16", ctypes.c_int16, False),
    "UInt16": (VariableType.INTEGER, "UInt16", ctypes.c_uint16, False),
    "Int8": (VariableType.INTEGER, "Int8", ctypes.c_int8, False),
    "UInt8": (VariableType.INTEGER, "UInt8", ctypes.c_uint8, False),
    "Int64": (VariableType.INT64, "Int64", ctypes.c_int64, True),
    "UInt32": (VariableType.INT64, "UInt32", ctypes.c_uint32, False),
    "UInt64": (VariableType.UINT64, "UInt64", ctypes.c_uint64, True),
    "Boolean": (VariableType.BOOLEAN, "Boolean", ctypes.c_bool, False),
    "String": (VariableType.STRING, "String", ctypes.c_char_p, True),
    "Enumeration": (VariableType.ENUMERATION, "Int64", ctypes.c_int64, False),
    "Binary": (VariableType.BINARY, "Binary", ctypes.c_void_p, False),
}
_NOT_EXCHANGED = {"Clock": "clocks are not supported (scheduled execution and clocked partitions)"}


# fmi3GetFloat64TYPE & co. (instance, valueReferences, nValueReferences, values, nValues) with addresses
_GET_SET_BY_ADDRESS = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t,
                                       ctypes.c_void_p, ctypes.c_size_t)
# fmi3DoStepTYPE (fmi3FunctionTypes.h) with the instance and the output pointers as addresses
_DO_STEP_BY_ADDRESS = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool,
                                       ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)
# fmi3GetBinaryTYPE / fmi3SetBinaryTYPE (instance, vr, nvr, valueSizes, values, nValues) with addresses
_BINARY_BY_ADDRESS = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t,
                                      ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t)


class StepOutputs(ctypes.Structure):
    """The output arguments of ``fmi3DoStep`` (``fmi3Boolean`` is C ``bool``); the C loop writes the same struct."""

    _fields_ = [("event_handling_needed", ctypes.c_bool), ("terminate_simulation", ctypes.c_bool),
                ("early_return", ctypes.c_bool), ("last_successful_time_s", ctypes.c_double)]


@dataclass(frozen=True)
class ArrayElement:
    """One element of an FMI 3.0 array variable, which the master exchanges as a variable of its own (named by
    :func:`~cargo_cosim.ssp.flat.element_names`) under a value reference of the adapter's (:data:`ELEMENT_BASE`
    and up: FMI value references are 32-bit, so these never meet an FMU's)."""

    value_reference: int  # the array's
    index: int  # row-major position in the array
    n_values: int  # the array's element count
    fmi3_type: str
    start: Tuple[ScalarValue, ...]  # the array's start values (zeros, empty Strings or Binaries where it declares none)
    array: str = ""  # the array's name
    # "" when the array has its modelDescription size, so ``start`` holds the FMU's own start values; else the
    # structural parameters that resized it ("n = 4"): the modelDescription's start values are for another size,
    # and the adapter reads the FMU's values instead (:meth:`Fmu3Component._bind_element`)
    resized_by: str = ""


ELEMENT_BASE = 1 << 32


def _starts(mv: Any, n: int, master_type: VariableType, texts: Optional[Sequence[str]] = None,
            ) -> Tuple[ScalarValue, ...]:
    """The start values of an array (FMI 3.0: the ``start`` attribute lists them row-major; a String or Binary
    array has one ``<Start value>`` child per element, ``texts``), else n zeros (empty Strings and Binaries)."""
    if master_type in (VariableType.STRING, VariableType.BINARY):
        texts = list(texts or ())
        texts = texts if len(texts) == n else texts[:1] * n if len(texts) == 1 else [""] * n
        if master_type is VariableType.STRING:
            return tuple(texts)
        return tuple(bytes.fromhex(t) for t in texts)  # xs:hexBinary, as the FMU's XML was validated
    texts = str(mv.start).split() if getattr(mv, "start", None) not in (None, "") else []
    if len(texts) != n:
        texts = texts[:1] * n if len(texts) == 1 else ["0"] * n  # FMI 3.0: one start value sets every element
    if master_type is VariableType.REAL:
        return tuple(float(t) for t in texts)
    if master_type is VariableType.BOOLEAN:
        return tuple(t in ("true", "1") for t in texts)
    return tuple(int(t) for t in texts)


def read_variables3(model_description: Any, structural: Optional[Mapping[str, ScalarValue]] = None,
                    text_starts: Optional[Mapping[str, Sequence[str]]] = None,
                    ) -> Tuple[Dict[str, VariableInfo], Dict[str, str], Dict[int, ArrayElement]]:
    """(name -> :class:`VariableInfo`, name -> why it is not exchanged, element value reference ->
    :class:`ArrayElement`) from an FMI 3.0 ``fmpy`` description; an array is listed element by element, with
    the size that the structural parameters' values in ``structural`` give
    (:func:`cargo_cosim.ssp.fmuinfo.array_shapes`: computed from the values the master sets, no FMU call).
    ``text_starts``: the ``<Start>`` texts of the String and Binary arrays
    (:func:`cargo_cosim.ssp.fmuinfo.array_start_texts`; FMPy keeps the first only)."""
    out: Dict[str, VariableInfo] = {}
    unsupported: Dict[str, str] = {}
    elements: Dict[int, ArrayElement] = {}
    shapes = array_shapes(model_description, structural)
    try:  # the sizes the modelDescription's start values are written for
        declared = array_shapes(model_description)
    except SspError:  # a structural start value that is no size (``structural`` gives the one used): none
        declared = {}

    def names(name: str) -> List[str]:  # a dependency on an array is one on each of its elements
        return element_names(name, shapes.get(name, ()))

    depends: Dict[str, Optional[Tuple[str, ...]]] = {}
    for unknown in getattr(model_description, "outputs", None) or ():
        deps = unknown.dependencies
        depends[unknown.variable.name] = None if deps is None else tuple(e for v in deps for e in names(v.name))
    # an array's element value references by its name: an alias's elements are the base's (module doc)
    element_vrs: Dict[str, List[int]] = {}
    for mv in model_description.modelVariables:
        entry = _FMI3_TYPES.get(mv.type)
        if entry is None:
            unsupported[mv.name] = _NOT_EXCHANGED.get(mv.type, f"FMI 3.0 type {mv.type} is not supported")
            continue
        base = getattr(mv, "alias", None)  # FMPy lists an <Alias> after every variable, as a copy of its base
        base_name = None if base is None else str(base.name)
        shape = shapes[mv.name]
        unit = mv.unit
        if unit is None and mv.declaredType is not None:
            unit = getattr(mv.declaredType, "unit", None)
        info = VariableInfo(
            name=mv.name,
            value_reference=int(mv.valueReference),
            type=entry[0],
            causality=Causality(mv.causality or "local"),
            variability=Variability(mv.variability or "continuous"),
            unit=unit,
            depends_on=depends.get(base_name or mv.name),
            description=mv.description or "",
            nominal=_declared_float(mv, "nominal"),
            max=_declared_float(mv, "max"),
            alias_of=base_name,
        )
        if not shape:
            out[mv.name] = info
            continue
        if base_name is not None:  # the base's elements under other names: one array, one copy in the adapter
            for element, of, vr in zip(element_names(mv.name, shape), element_names(base_name, shape),
                                       element_vrs.get(base_name, ())):
                out[element] = replace(info, name=element, value_reference=vr, alias_of=of)
            continue
        n = math.prod(shape)
        start = _starts(mv, n, entry[0], (text_starts or {}).get(mv.name))
        resized_by = "" if shape == declared.get(mv.name) else ", ".join(
            f"{d.variable.name} = {(structural or {}).get(d.variable.name, d.variable.start)}"
            for d in mv.dimensions if d.variable is not None)
        for index, element in enumerate(element_names(mv.name, shape)):
            vr = ELEMENT_BASE + len(elements)
            elements[vr] = ArrayElement(int(mv.valueReference), index, n, mv.type, start, mv.name, resized_by)
            out[element] = replace(info, name=element, value_reference=vr)
            element_vrs.setdefault(mv.name, []).append(vr)
    return out, unsupported, elements


def _copy_binaries(sizes: Any, pointers: Any) -> List[bytes]:
    """The values an ``fmi3GetBinary`` left in ``sizes``/``pointers``, copied at once: the FMU owns that memory
    only until its next call."""
    return [ctypes.string_at(at, size) if size and at else b"" for size, at in zip(sizes, pointers)]


def _slot_bytes(buffer: Any, i: int) -> bytes:
    """``buffer[i]`` of a master Binary buffer (``py_object``) as bytes; a slot never written is the empty value."""
    try:
        return bytes(buffer[i])
    except ValueError:
        return b""


def _point_at(values: Sequence[bytes], sizes: Any, pointers: Any) -> None:
    """Fill an ``fmi3SetBinary``'s ``valueSizes``/``values`` with ``values``: a ``c_char_p`` of bytes points
    into the bytes object itself, which the caller keeps alive for the call."""
    for i, value in enumerate(values):
        sizes[i] = len(value)
        pointers[i] = ctypes.cast(ctypes.c_char_p(value), ctypes.c_void_p).value


class Fmu3Component(FmuComponentBase):
    """One instance of an FMI 3.0 co-simulation FMU (module doc for the type mapping and ``fmi3DoStep``)."""

    fmi_version = "3.0"  # the engine names the FMI 3.0 functions in its messages

    def __init__(self, name: str, fmu_path: Path, unpack_memo: Optional[Dict[Path, Path]] = None,
                 start_values: Optional[Mapping[str, ScalarValue]] = None) -> None:
        """``start_values``: the values :meth:`set_start_values` will set (the FlatComponent's); its structural
        parameters size the arrays (FMI 3.0: an array sized by a structural parameter has, after Configuration
        Mode, the size of the value set there), so :attr:`variables` lists each array's elements at that size."""
        super().__init__(name, fmu_path, unpack_memo)
        md = self.model_description
        self.variables: Mapping[str, VariableInfo]
        text_arrays = any(mv.type in ("String", "Binary") and getattr(mv, "shape", None) for mv in md.modelVariables)
        try:
            self.variables, self.unsupported, self._elements = read_variables3(
                md, start_values, array_start_texts(self._folder) if text_arrays else None)
        except SspError as exc:  # a structural value that is no size
            raise SspError(f"component {name!r} ({self.fmu_path.name}): {exc}") from None
        given = start_values or {}
        # structural parameter -> the size its arrays were listed at (set_start_values must set that value)
        self._sized_by: Dict[str, int] = {
            d.variable.name: int(str(given.get(d.variable.name, d.variable.start)))
            for mv in md.modelVariables for d in getattr(mv, "dimensions", None) or () if d.variable is not None}
        fmi3_type = {mv.name: mv.type for mv in md.modelVariables}
        # FMI 3.0 value references are unique within an FMU (section 2.4.7), so one map finds each one's type
        # (the master asks Enumeration values with the Integer family: fmi_type)
        self._by_vr = {info.value_reference: fmi3_type[info.name] for info in self.variables.values()
                       if info.value_reference < ELEMENT_BASE}
        self._by_vr.update({vr: element.fmi3_type for vr, element in self._elements.items()})
        self._shadows: Dict[int, Any] = {}  # array value reference -> all its values (see _bind_element)
        self._binary_shadows: Dict[int, List[bytes]] = {}  # the same for Binary arrays (_bind_binary_element)
        # the arrays a structural parameter resized (ArrayElement.resized_by): value reference -> element names
        self._resized: Dict[int, List[str]] = {}
        for info in self.variables.values():
            element = self._elements.get(info.value_reference)
            if element is not None and element.resized_by and info.alias_of is None:  # an alias's are the base's
                self._resized.setdefault(element.value_reference, []).append(info.name)
        self._unread: Set[int] = set(self._resized)  # resized arrays whose shadow does not hold the FMU's values
        self._may_get = False  # fmi3Get{VariableType} is allowed from Initialization Mode on
        if start_values:
            self._check_resized_starts(start_values)
        self._start_stop: Tuple[float, Optional[float]] = (0.0, None)
        self._outputs = StepOutputs()

    def _log(self, environment: object, status: int, category: object, message: object) -> None:
        """fmi3LogMessageCallback: :meth:`FmuComponentBase._keep_message`."""
        self._keep_message(status, message)

    # -- life cycle -------------------------------------------------------------------------------------------
    def instantiate(self) -> None:
        from fmpy.fmi3 import FMU3Slave  # noqa: PLC0415 -- FMPy is loaded only when an FMU is opened

        md = self.model_description
        try:
            slave = FMU3Slave(guid=md.instantiationToken, unzipDirectory=str(self._folder),
                              modelIdentifier=md.coSimulation.modelIdentifier, instanceName=self.name)
        except Exception as exc:  # noqa: BLE001 -- FMPy raises bare Exceptions (or OSError) for a bad binary
            raise SimulationError(f"component {self.name!r}: cannot load the FMU's binary: {exc}") from None
        self._slave = slave
        try:  # FMPy keeps the callback object alive on the slave (slave.logMessage)
            slave.instantiate(loggingOn=False, eventModeUsed=False, earlyReturnAllowed=False, logMessage=self._log)
        except Exception as exc:  # noqa: BLE001 -- FMPy raises FMICallException
            raise self._fail("fmi3InstantiateCoSimulation", exc) from None
        self._instance = slave.component
        self._raw = dict(slave._functions)  # noqa: SLF001 -- the raw ctypes pointers are FMPy's documented layer
        # a new instance has its own values: the copies of the arrays start anew (bound calls are built after this)
        self._shadows, self._binary_shadows = {}, {}
        self._unread, self._may_get = set(self._resized), False

    def set_start_values(self, values: Mapping[str, ScalarValue]) -> None:
        """Set start values in the Instantiated state; structural parameters first, in Configuration Mode
        (fmi3EnterConfigurationMode / fmi3ExitConfigurationMode: FMI 3.0 lets a fixed structural parameter change
        only there)."""
        self._check_resized_starts(values)
        structural: Dict[str, ScalarValue] = {}
        others: Dict[str, ScalarValue] = {}
        for var_name, value in values.items():
            info = self.variables.get(var_name)
            if info is None:
                why = self.unsupported.get(var_name)
                raise SspError(f"component {self.name!r} ({self.fmu_path.name}): "
                               + (f"variable {var_name!r}: {why}" if why else f"no variable {var_name!r}"))
            if info.causality is Causality.STRUCTURAL_PARAMETER:
                structural[var_name] = value
                if var_name in self._sized_by and self._sized_by[var_name] != value:
                    # the elements were listed at the size of the value given at construction
                    raise SspError(f"component {self.name!r}: structural parameter {var_name} = {value!r} differs "
                                   f"from {self._sized_by[var_name]}, the size its arrays were listed at "
                                   "(give Fmu3Component the start values)")
            else:
                others[var_name] = value
        if structural:
            try:
                self._slave.enterConfigurationMode()
            except Exception as exc:  # noqa: BLE001 -- FMPy raises FMICallException
                raise self._fail("fmi3EnterConfigurationMode", exc) from None
            self._set_values(structural)
            try:
                self._slave.exitConfigurationMode()
            except Exception as exc:  # noqa: BLE001 -- FMPy raises FMICallException
                raise self._fail("fmi3ExitConfigurationMode", exc) from None
        named = {self.variables[n].base_name for n in others}
        for vr, names in self._resized.items():
            if names[0] in named:  # all its elements are given (_check_resized_starts): no read needed
                self._unread.discard(vr)
        self._set_values(others)

    def _check_resized_starts(self, values: Mapping[str, ScalarValue]) -> None:
        """Refuse start values for some but not all elements of a resized array (all or none is fine): start
        values are set in the Instantiated state, where FMI 3.0 allows ``fmi3Set{VariableType}`` but no
        ``fmi3Get{VariableType}`` (section 2.3, "State Machine and Semantics", state Instantiated), and an array is
        set whole, so the master would have to invent the other elements' values (the modelDescription's start
        values are for another size)."""
        named = {self.variables[n].base_name if n in self.variables else n for n in values}  # aliases too
        for names in self._resized.values():
            given = [name for name in names if name in named]
            if given and len(given) < len(names):
                element = self._elements[self.variables[names[0]].value_reference]
                family = _FMI3_TYPES[element.fmi3_type][1]
                raise SspError(
                    f"component {self.name!r} ({self.fmu_path.name}): start values for {', '.join(given)} but not "
                    f"for the other elements of the array {element.array!r} (size {element.n_values}, set by the "
                    f"structural parameter {element.resized_by}): FMI 3.0 sets an array whole and allows no "
                    f"fmi3Get{family} before Initialization Mode, so the FMU's values of the others are unknown "
                    f"there; give all {element.n_values} elements or none")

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
                raise self._start_values_failed([info.name for info, _ in items], status)

    def setup_experiment(self, start_time_s: float, stop_time_s: float) -> None:
        """FMI 3.0 has no fmi2SetupExperiment: start and stop time go to fmi3EnterInitializationMode."""
        self._start_stop = (float(start_time_s), float(stop_time_s))

    def enter_initialization_mode(self) -> None:
        start, stop = self._start_stop
        try:
            self._slave.enterInitializationMode(startTime=start, stopTime=stop)
        except Exception as exc:  # noqa: BLE001 -- FMPy raises FMICallException
            raise self._fail("fmi3EnterInitializationMode", exc) from None
        self._may_get = True

    def _free_instance(self, instance: Any) -> None:
        self._slave.fmi3FreeInstance(instance)

    def _deserialize(self, data: bytes) -> ctypes.c_void_p:
        return self._slave.deserializeFMUState(data)

    # -- bound calls for the loop -----------------------------------------------------------------------------
    def _bind(self, direction: str, var_type: VariableType, value_references: Sequence[int], buffer: Any) -> BoundCall:
        kinds = [self._by_vr[int(vr)] for vr in value_references]
        arrays = any(int(vr) >= ELEMENT_BASE for vr in value_references)
        if len(set(kinds)) > 1 or arrays:  # mixed FMI 3.0 types behind one master type, or array elements
            calls = [self._bind_element(direction, int(vr), buffer, i) if int(vr) >= ELEMENT_BASE
                     else self._bind_one(direction, kinds[i], [vr], buffer, i) for i, vr in enumerate(value_references)]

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
        if fmi3_type == "Binary":
            return self._bind_binary(direction, raw, vr_array, buffer, offset)
        # as the doStep (bind_do_step): the function with every pointer argument an address, bound once
        by_address = _GET_SET_BY_ADDRESS(_address(raw))
        inst, vrs = _address(self._instance), ctypes.addressof(vr_array)
        wide = fmi3_type in ("Int64", "UInt64")  # the C loop copies 32-bit ints only (module doc)
        if direct and offset == 0:
            partial = functools.partial(by_address, inst, vrs, n, ctypes.addressof(buffer), n)
            if wide:
                return PythonCall(partial, f"component {self.name!r}: FMI 3.0 {fmi3_type} values are exchanged in "
                                  "Python (the C loop copies 32-bit Integers)", (vr_array, buffer))
            # the native loop: fn(inst, vr, n, buffer, n); no conversion
            native3 = Fmi3GetSetAddress(_address(raw), inst, vrs, n, ctypes.addressof(buffer), 0, Fmi3Conversion.DIRECT)
            return NativeCall(partial, native3, (vr_array, buffer))
        scratch = (element * n)()
        instance = self._instance
        stop = offset + n
        into = ctypes.addressof(scratch)
        call: BoundCall
        # slices of ctypes arrays are Python lists: bool -> int and int -> bool convert on assignment (0/1)
        if direction == "Get":
            def get() -> int:
                status: int = by_address(inst, vrs, n, into, n)
                buffer[offset:stop] = scratch[:]
                return status
            call = get
        else:
            def put() -> int:
                scratch[:] = buffer[offset:stop]
                status: int = by_address(inst, vrs, n, into, n)
                return status
            call = put
        reason = (f"component {self.name!r}: FMI 3.0 {fmi3_type} values are converted in Python "
                  "(the C loop exchanges Float64, Int32 and Boolean)")
        if fmi3_type == "Boolean" and offset == 0:
            # the C loop converts int <-> bool through the same scratch buffer
            native = Fmi3GetSetAddress(_address(raw), _address(instance), ctypes.addressof(vr_array), n,
                                       ctypes.addressof(buffer), ctypes.addressof(scratch),
                                       Fmi3Conversion.BOOL_GET if direction == "Get" else Fmi3Conversion.BOOL_SET)
            return NativeCall(call, native, (vr_array, scratch))
        return PythonCall(call, reason, (vr_array, scratch))

    def _bind_element(self, direction: str, element_vr: int, buffer: Any, offset: int) -> BoundCall:
        """One array element at ``buffer[offset]``. FMI 3.0 gets and sets an array whole (``nValues`` = its size):
        the adapter keeps the array's values (from its start values, refreshed by every get) and sets them all
        with the one element changed; a resized array's values are read from the FMU before its first set
        (:meth:`_read_before_first_set`). Converted in Python (no native form)."""
        element = self._elements[element_vr]
        if element.fmi3_type == "Binary":
            return self._bind_binary_element(direction, element, buffer, offset)
        text = element.fmi3_type == "String"
        _, family, ctype, _ = _FMI3_TYPES[element.fmi3_type]
        fn = _GET_SET_BY_ADDRESS(_address(self._raw[f"fmi3{direction}{family}"]))
        shadow = self._shadows.get(element.value_reference)
        if shadow is None:
            start = [str(v).encode("utf-8") for v in element.start] if text else element.start
            shadow = self._shadows[element.value_reference] = (ctype * element.n_values)(*start)
        vr_array = (ctypes.c_uint32 * 1)(element.value_reference)
        # a get of Strings lands in a scratch array: the FMU's char pointers are valid only until its next call, so
        # the shadow keeps copies (bytes objects the ctypes array holds)
        scratch = (ctype * element.n_values)() if text else shadow
        inst, vrs, n, index = (_address(self._instance), ctypes.addressof(vr_array), element.n_values,
                               element.index)
        call: BoundCall
        if direction == "Get":
            into = ctypes.addressof(scratch)

            def get() -> int:
                status: int = fn(inst, vrs, 1, into, n)
                if text and status <= Status.WARNING:
                    for i in range(n):
                        shadow[i] = scratch[i] or b""
                buffer[offset] = shadow[index]
                return status
            call = get
        else:
            values = ctypes.addressof(shadow)

            def put() -> int:
                value = buffer[offset]
                shadow[index] = (value or b"") if text else value  # a NULL String sets the empty one
                status: int = fn(inst, vrs, 1, values, n)
                return status
            call = put
            if element.resized_by:
                read_fn = _GET_SET_BY_ADDRESS(_address(self._raw[f"fmi3Get{family}"]))
                into = ctypes.addressof(scratch)

                def read() -> int:  # the FMU's values of the whole array into the shadow
                    status: int = read_fn(inst, vrs, 1, into, n)
                    if text and status <= Status.WARNING:
                        for i in range(n):
                            shadow[i] = scratch[i] or b""
                    return status
                call = self._read_before_first_set(element, read, put)
        return PythonCall(call, f"component {self.name!r}: FMI 3.0 array elements are exchanged in Python "
                          "(the C loop has no array access)", (vr_array, shadow, scratch))

    def _read_before_first_set(self, element: ArrayElement, read: Callable[[], int],
                               put: Callable[[], int]) -> Callable[[], int]:
        """``put`` of an element of a resized array, preceded once per instance by ``read`` (the whole array from
        the FMU into the adapter's copy): the modelDescription's start values are for another size, and the FMU's
        own values of the elements nobody sets must survive the whole-array set. Connections are set from
        Initialization Mode on (the engine: start values, ``fmi3EnterInitializationMode``, then the connected
        inputs), where FMI 3.0 allows ``fmi3Get{VariableType}`` (section 2.3, state Initialization Mode); start
        values, set before, give every element or none (:meth:`_check_resized_starts`). An array whose start
        values are the FMU's (not resized) is bound without this check."""
        unread, vr, messages = self._unread, element.value_reference, self.messages
        family = _FMI3_TYPES[element.fmi3_type][1]

        def read_once_then_put() -> int:
            if vr in unread:
                if not self._may_get:
                    messages.append(f"the array {element.array!r} (resized by {element.resized_by}) would be set "
                                    "before Initialization Mode without all its elements")
                    return int(Status.ERROR)
                status = read()
                if status > Status.WARNING:
                    messages.append(f"fmi3Get{family} of the array {element.array!r} (read once before its first "
                                    f"set: resized by {element.resized_by}) failed (status {status})")
                    return status
                unread.discard(vr)
            return put()
        return read_once_then_put

    def _bind_binary_element(self, direction: str, element: ArrayElement, buffer: Any, offset: int) -> BoundCall:
        """One element of a Binary array at ``buffer[offset]`` (Python ``bytes``), as :meth:`_bind_element`: the
        adapter keeps every element's bytes and gets or sets the array whole (``nValues`` = its size)."""
        n, index = element.n_values, element.index
        values = self._binary_shadows.setdefault(element.value_reference,
                                                   [v if isinstance(v, bytes) else b"" for v in element.start])
        fn = _BINARY_BY_ADDRESS(_address(self._raw[f"fmi3{direction}Binary"]))
        vr_array = (ctypes.c_uint32 * 1)(element.value_reference)
        sizes, pointers = (ctypes.c_size_t * n)(), (ctypes.c_void_p * n)()
        inst, vrs, at_sizes, at_pointers = (_address(self._instance), ctypes.addressof(vr_array),
                                            ctypes.addressof(sizes), ctypes.addressof(pointers))
        call: BoundCall
        if direction == "Get":
            def get() -> int:
                status: int = fn(inst, vrs, 1, at_sizes, at_pointers, n)
                if status <= Status.WARNING:
                    values[:] = _copy_binaries(sizes, pointers)
                buffer[offset] = values[index]
                return status
            call = get
        else:
            def put() -> int:
                values[index] = _slot_bytes(buffer, offset)
                _point_at(values, sizes, pointers)
                status: int = fn(inst, vrs, 1, at_sizes, at_pointers, n)
                return status
            call = put
            if element.resized_by:
                read_fn = _BINARY_BY_ADDRESS(_address(self._raw["fmi3GetBinary"]))

                def read() -> int:  # the FMU's values of the whole array into the adapter's copy
                    status: int = read_fn(inst, vrs, 1, at_sizes, at_pointers, n)
                    if status <= Status.WARNING:
                        values[:] = _copy_binaries(sizes, pointers)
                    return status
                call = self._read_before_first_set(element, read, put)
        return PythonCall(call, f"component {self.name!r}: FMI 3.0 array elements are exchanged in Python "
                          "(the C loop has no array access)", (vr_array, sizes, pointers))

    def _bind_binary(self, direction: str, raw: Any, vr_array: Any, buffer: Any, offset: int) -> BoundCall:
        """``fmi3GetBinary``/``fmi3SetBinary`` on ``buffer[offset:offset + n]`` (Python ``bytes``; module doc)."""
        n = len(vr_array)
        fn = _BINARY_BY_ADDRESS(_address(raw))
        inst, vrs = _address(self._instance), ctypes.addressof(vr_array)
        sizes = (ctypes.c_size_t * n)()
        pointers = (ctypes.c_void_p * n)()
        at_sizes, at_pointers = ctypes.addressof(sizes), ctypes.addressof(pointers)
        call: BoundCall
        if direction == "Get":
            def get() -> int:
                status: int = fn(inst, vrs, n, at_sizes, at_pointers, n)
                if status <= Status.WARNING:
                    buffer[offset:offset + n] = _copy_binaries(sizes, pointers)
                return status
            call = get
        else:
            def put() -> int:
                values = [_slot_bytes(buffer, offset + i) for i in range(n)]
                _point_at(values, sizes, pointers)  # `values` keeps the bytes alive for the call
                status: int = fn(inst, vrs, n, at_sizes, at_pointers, n)
                return status
            call = put
        return PythonCall(call, f"component {self.name!r}: FMI 3.0 Binary values are exchanged in Python "
                          "(the C loop has no Binary copy)", (vr_array, sizes, pointers))

    def bind_get(self, var_type: VariableType, value_references: Sequence[int], buffer: Any) -> BoundCall:
        return self._bind("Get", var_type, value_references, buffer)

    def bind_set(self, var_type: VariableType, value_references: Sequence[int], buffer: Any) -> BoundCall:
        return self._bind("Set", var_type, value_references, buffer)

    # -- stepping and termination (module doc) ----------------------------------------------------------------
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
            status: int = step(inst, t, h, no_set_prior, event, terminate, early, last)  # c_bool takes the int
            if status <= 1 and (out.terminate_simulation or out.early_return):
                if out.early_return and not out.terminate_simulation:
                    messages.append("fmi3DoStep returned earlyReturn = true although the master instantiated the "
                                    "FMU with earlyReturnAllowed = false")
                return int(Status.DISCARD)
            return status

        return NativeCall(do_step, Fmi3DoStepAddress(_address(raw), _address(instance), ctypes.addressof(out)),
                          (out, refs))
