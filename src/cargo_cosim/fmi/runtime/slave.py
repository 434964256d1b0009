"""``CargoSlave``: the pythonfmu base class of every cargo-cosim FMU.

Why subclasses and not a post-build rewrite of modelDescription.xml: the unit, range, description and
dependencies of a variable are written once, where the model registers it, and the modelDescription is produced
by ``to_xml`` from the very variable list the running FMU serves; a post-build rewrite would need a second table
keyed by variable name (and value reference) that nothing keeps in step with the class. The only post-build
step (``cargo_cosim.fmi.build``) concerns the archive (binaries, reproducible zip), never the description.

A model class subclasses :class:`CargoSlave`, sets its parameters as attributes (the attribute is the only
place a start value is written), registers them with the helpers below, and implements

- ``setup()``: validate the parameters (raise ``ParameterError``), build the physics objects, set the outputs
  at the start time; called from ``exit_initialization_mode`` after the generic min/max check;
- ``step(t_s, dt_s)``: advance from ``t_s`` to ``t_s + dt_s`` and set the outputs (inputs are already checked
  to be finite);
- ``model_state()`` / ``restore_model_state(state)``: the internal state that the registered variables do not
  hold (integrator state, RNG state, grid position), for fmi2Get/SetFMUstate.

Errors never leave the Python side as exceptions: the error is logged with status fmi2Error (naming variable,
value and allowed range) and ``do_step`` returns False; the FMU's binary (``cargo_cosim/fmi/binary``) turns "an
fmi2Error was logged during this call" into the fmi2Error return code that the FMI standard asks for, for
initialization and doStep alike. The binary calls only the methods declared in
:class:`~.binary_interface.Fmi2Model`, which this class implements.

The win64 binary is still pythonfmu 0.7's own export library (no Windows build of ours yet): it constructs the
class directly (``cls(instance_name=..., resources=..., logger=..., visible=...)``), reads pythonfmu's log queue
and turns any exception into fmi2Fatal, and the model logs with fmi2Error there too (pythonfmu returns fmi2OK
or fmi2Discard for it). The workarounds for that library's leaks (``_release_find_class_leak``, ``ReprOnce``)
apply only to objects it created.
"""

from __future__ import annotations

import importlib
import math
import sys
from typing import Any, List, Optional, Sequence

from pythonfmu import Fmi2Slave
from pythonfmu._version import __version__ as PYTHONFMU_VERSION
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability

from ...physics.errors import ParameterError
from . import state as _state
from .access import ValueAccess
from .binary_interface import LogMessage
from .description import complete_model_description
from .variables import BooleanVariable, IntegerVariable, RealVariable

_ROOT_PACKAGE = __name__.split(".")[0]  # "cargo_cosim", or the FMU's unique bundle package


def _root_attribute(name: str, default: str) -> str:
    return str(getattr(importlib.import_module(_ROOT_PACKAGE), name, default))


def _release_find_class_leak(cls: type) -> None:
    """Undo the per-instance leak of pythonfmu 0.7's binary (``findClass`` in its PySlaveInstance.cpp).

    To find the model class, every fmi2Instantiate executes the FMU's model module (``slavemodule.txt``) once
    more, with the module's globals and a fresh locals dict, scans the classes of that namespace and takes the
    class from the module itself. Three bugs there: the ``PySequence_List(T.__mro__)`` made for every class T
    of the namespace is never released, nor the ``repr`` strings (and their UTF-8 bytes) of the classes in
    those MROs; and it calls ``Py_DECREF`` on the module's dict, which ``PyModule_GetDict`` only lent it. With
    the class defined in the model module (as pythonfmu's own builder packs it), each execution made a new copy
    of the class that the leaked list kept alive with its functions: ~24 KiB per instance, 2,000
    instantiate/free cycles of RoadProfile grew RSS by 47 MB (those copies' functions also kept the dict's count
    up, by accident).

    Fixed on our side (the FMU's packing and this runtime, not pythonfmu's binary): the model module is one
    import of the class from the bundle's ``model`` module (:mod:`cargo_cosim.fmi.build`), so the execution
    creates no class and its namespace holds the model class alone; the module takes the dict reference that
    findClass will drop, in the same execution; and here, when pythonfmu creates the instance right after
    findClass, the leaked MRO list of the model class -- a list equal to its MRO that nothing else holds -- is
    emptied. What stays is the reprs' strings (~1 KiB per instance), which nothing can reach.
    """
    import gc  # noqa: PLC0415 - once per instance, not at FMU load

    mro = list(cls.__mro__)
    # the list was made a moment ago: it is among the youngest objects (a full scan, gc.get_referrers, would
    # cost ~40 ms per instance in a process with scipy loaded)
    for generation in range(3):
        for holder in gc.get_objects(generation):
            # held by nothing but the leak: the objects list, the loop variable and getrefcount's argument
            if type(holder) is list and holder == mro and sys.getrefcount(holder) <= 4:
                holder.clear()
                return


def _initially(variable, initial_depends_on: Optional[Sequence[str]]):
    """``variable`` with its InitialUnknowns dependencies (None = not declared, which FMI 2.0 reads as "depends on
    every known": inputs and exact parameters; an importer then sees algebraic loops that do not exist)."""
    variable.initial_depends_on = None if initial_depends_on is None else tuple(initial_depends_on)
    return variable


class CargoSlave(ValueAccess, Fmi2Slave):
    """Base of the cargo-cosim FMUs: described variables, complete modelDescription, full state, no exceptions."""

    author = "cargo-cosim"
    license = "BSD-2-Clause"
    # FMI capability flags written into <CoSimulation> (pythonfmu defaults otherwise)
    model_options = {"canGetAndSetFMUstate": True, "canSerializeFMUstate": True}

    def __init__(self, **kwargs: Any) -> None:
        # fmi2_binary: built by our FMU binary (fmi2_instantiate), not by pythonfmu's (win64) or by a test
        owned = bool(kwargs.pop("fmi2_binary", False))
        super().__init__(**kwargs)
        # what the model logs, for our binary (binary_interface.py); None: pythonfmu's log queue is used
        self._fmi2_messages: Optional[List[LogMessage]] = [] if owned else None
        if not owned:
            # pythonfmu's binary inserts the resources folder at sys.path[0] on every instantiation (ours only
            # for its import); once imported, everything resolves through the bundle's package __path__, so take
            # the entries out again: the host's sys.path does not grow with each instance or keep extracted folders
            resources = kwargs.get("resources")
            while resources and resources in sys.path:
                sys.path.remove(resources)
            _release_find_class_leak(type(self))
        self.version = _root_attribute("__version__", "0")
        self._finite_inputs: List[str] = []
        self._ready = False
        self._failure: Optional[str] = None
        self._stale_groups: dict = {}
        self._output_groups: dict = {}  # lazy output name -> its group (see _output_getter)
        self._initialized = False  # fmi2ExitInitializationMode has been called
        self._input_names: set = set()
        self._init_access()
        self.start_time_s = 0.0

    # ---------------------------------------------------------------- the FMU binary's interface (binary_interface.py)
    @classmethod
    def fmi2_instantiate(cls, instance_name: str, resources: str, visible: bool) -> "CargoSlave":
        return cls(instance_name=instance_name, resources=resources, visible=visible, fmi2_binary=True)

    def fmi2_messages(self) -> List[LogMessage]:
        if self._fmi2_messages is None:
            self._fmi2_messages = []
        return self._fmi2_messages

    def log(self, msg: str, status: Fmi2Status = Fmi2Status.ok, category: Optional[str] = None,
            debug: Optional[bool] = None) -> None:
        """Log ``msg`` (category by default from the status, as pythonfmu does) for the FMU's binary."""
        messages = self._fmi2_messages
        if messages is None:
            super().log(msg, status, category, debug)
            return
        if category is None:
            category = f"logStatus{status.name.capitalize()}"
            if category not in self.log_categories:
                category = "logAll"
        messages.append((int(status.value), category, msg))

    def fmi2_get_state(self) -> object:
        return self._get_fmu_state()

    def fmi2_set_state(self, state: object) -> None:
        self._set_fmu_state(state)

    def fmi2_state_to_bytes(self, state: object) -> bytes:
        if not isinstance(state, _state.Snapshot):
            self.log(f"{self.instance_name}: fmi2SerializeFMUstate got a state that is not a {self.modelName} state "
                     f"({type(state).__name__})", Fmi2Status.error)
            return b""
        return self._fmu_state_to_bytes(state)

    def fmi2_state_from_bytes(self, data: bytes) -> object:
        return self._fmu_state_from_bytes(data)

    # ---------------------------------------------------------------- variable registration helpers
    def real_parameter(self, name: str, unit: str, description: str, *, min: Optional[float] = None,
                       max: Optional[float] = None, nominal: Optional[float] = None, tunable: bool = False) -> None:
        """Register attribute ``name`` as a Real parameter (``fixed`` unless ``tunable``)."""
        variability = Fmi2Variability.tunable if tunable else Fmi2Variability.fixed
        self.register_variable(RealVariable(name, unit=unit, description=description, min=min, max=max,
                                            nominal=nominal, causality=Fmi2Causality.parameter,
                                            variability=variability))

    def integer_parameter(self, name: str, description: str, *, min: int, max: int, tunable: bool = False) -> None:
        """Register attribute ``name`` as an Integer parameter with the allowed range ``[min, max]``."""
        variability = Fmi2Variability.tunable if tunable else Fmi2Variability.fixed
        self.register_variable(IntegerVariable(name, description=description, min=min, max=max,
                                               causality=Fmi2Causality.parameter, variability=variability))

    def real_input(self, name: str, unit: str, description: str, *, nominal: Optional[float] = None) -> None:
        """Register attribute ``name`` as a continuous Real input; ``do_step`` refuses non-finite values."""
        self._input_names.add(name)
        self.register_variable(RealVariable(name, unit=unit, description=description, nominal=nominal,
                                            causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                            setter=self._input_setter(name)))
        self._finite_inputs.append(name)

    def real_output(self, name: str, unit: str, description: str, *, depends_on: Optional[Sequence[str]] = None,
                    initial_depends_on: Optional[Sequence[str]] = None, nominal: Optional[float] = None,
                    min: Optional[float] = None, group: str = "") -> None:
        """Register attribute ``name`` as a continuous Real output (``depends_on``: direct input dependencies;
        ``initial_depends_on``: the knowns -- inputs and parameters -- its value at the start time depends on,
        ModelStructure/InitialUnknowns; ``group``: outputs computed together by ``update_outputs(group)``, only
        when one of them is read)."""
        self.register_variable(_initially(RealVariable(
            name, unit=unit, description=description, nominal=nominal, min=min, depends_on=depends_on,
            causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
            getter=self._output_getter(name, group)), initial_depends_on))

    def boolean_output(self, name: str, description: str, *, depends_on: Optional[Sequence[str]] = None,
                       initial_depends_on: Optional[Sequence[str]] = None, group: str = "") -> None:
        """Register attribute ``name`` as a discrete Boolean output (the rest as in :meth:`real_output`)."""
        self.register_variable(_initially(BooleanVariable(
            name, description=description, depends_on=depends_on, causality=Fmi2Causality.output,
            variability=Fmi2Variability.discrete, getter=self._output_getter(name, group)), initial_depends_on))

    def real_calculated_parameter(self, name: str, unit: str, description: str, *,
                                  initial_depends_on: Optional[Sequence[str]] = None) -> None:
        """Register attribute ``name`` as a calculated parameter (computed by ``setup`` from the parameters
        ``initial_depends_on``)."""
        self.register_variable(_initially(RealVariable(
            name, unit=unit, description=description, causality=Fmi2Causality.calculatedParameter,
            variability=Fmi2Variability.fixed, initial=Fmi2Initial.calculated), initial_depends_on))

    def _input_setter(self, name: str):
        def set_input(value) -> None:
            setattr(self, name, value)
            self._invalidate_outputs()
        return set_input

    def _invalidate_outputs(self) -> None:
        stale = self._stale_groups
        for group in stale:
            stale[group] = True

    def _output_getter(self, name: str, group: str):
        """Outputs are computed on first read after a step or an input change (``update_outputs(group)``), so
        an output with direct feedthrough (``depends_on`` inputs) reflects the inputs just set, is computed
        once per change, and a group nobody reads is never computed."""
        stale = self._stale_groups
        stale[group] = True
        self._output_groups[name] = group

        def get_output():
            if stale[group] and self._ready:
                stale[group] = False
                try:
                    self.update_outputs(group)
                except Exception as exc:  # noqa: BLE001 - see exit_initialization_mode
                    self.log(f"{self.instance_name}: computing the outputs failed: {type(exc).__name__}: {exc}",
                             Fmi2Status.error)
            return getattr(self, name)
        return get_output

    # ---------------------------------------------------------------- hooks for the model classes
    def setup(self) -> None:  # pragma: no cover - every model overrides it
        """Validate parameters, build the physics objects, set the initial outputs."""

    def step(self, t_s: float, dt_s: float) -> None:  # pragma: no cover - every model overrides it
        """Advance the internal state from ``t_s`` by ``dt_s`` (outputs follow in ``update_outputs``)."""
        raise NotImplementedError

    def update_outputs(self, group: str = "") -> None:
        """Set the output attributes of ``group`` from the internal state and the current inputs (lazily)."""

    # physics parameter name -> FMU variable name, so a physics ParameterError names the FMU variable
    physics_names: dict = {}

    def model_state(self) -> Any:
        """Internal state not held by registered variables (deep-copied by the caller)."""
        return None

    def restore_model_state(self, state: Any) -> None:
        """Inverse of :meth:`model_state` (receives a private copy)."""

    # ---------------------------------------------------------------- FMI entry points (called by pythonfmu)
    def setup_experiment(self, start_time: float = 0.0, stop_time: Optional[float] = None,
                         tolerance: Optional[float] = None) -> None:
        self.start_time_s = float(start_time)

    def exit_initialization_mode(self) -> None:
        self._ready = False
        self._initialized = True
        try:
            self._check_declared_ranges()
            self.setup()
        except ParameterError as exc:
            name = self.physics_names.get(exc.name, exc.name)
            text = str(ParameterError(name, exc.value, exc.allowed, exc.unit)) if name != exc.name else str(exc)
            self._fail(f"initialization failed: {text}")
            return
        except Exception as exc:  # noqa: BLE001 - must not reach pythonfmu (exception = fmi2Fatal + freed instance)
            self._fail(f"initialization failed: {type(exc).__name__}: {exc}")
            return
        self._failure = None
        self._ready = True
        self._invalidate_outputs()

    def do_step(self, current_time: float, step_size: float) -> bool:
        if not self._ready:
            reason = self._failure or "the FMU was not initialized (fmi2ExitInitializationMode not called)"
            self.log(f"{self.instance_name}: doStep at t = {current_time!r} s refused: {reason}", Fmi2Status.error)
            return False
        for name in self._finite_inputs:
            value = getattr(self, name)
            if not math.isfinite(value):
                self.log(f"{self.instance_name}: input {name} = {value!r} at t = {current_time!r} s is not allowed: "
                         f"must be finite", Fmi2Status.error)
                return False
        if not (step_size > 0.0 and math.isfinite(step_size)):
            self.log(f"{self.instance_name}: communication step size = {step_size!r} s is not allowed: "
                     f"must be > 0 and finite", Fmi2Status.error)
            return False
        try:
            self.step(current_time, step_size)
            self._invalidate_outputs()
        except Exception as exc:  # noqa: BLE001 - see exit_initialization_mode
            self.log(f"{self.instance_name}: doStep at t = {current_time!r} s failed: {type(exc).__name__}: {exc}",
                     Fmi2Status.error)
            return False
        return True

    def _fail(self, message: str) -> None:
        self._failure = message
        self.log(f"{self.instance_name}: {message}", Fmi2Status.error)

    def _check_declared_ranges(self) -> None:
        """Every parameter and input must be finite and inside its declared [min, max]."""
        for variable in self.vars.values():
            if variable.causality not in (Fmi2Causality.parameter, Fmi2Causality.input):
                continue
            value = variable.getter()
            if isinstance(variable, RealVariable) and not math.isfinite(value):
                raise ParameterError(variable.name, value, "finite", variable.unit or "")
            low, high = getattr(variable, "min", None), getattr(variable, "max", None)
            unit = getattr(variable, "unit", None) or ""
            if low is not None and high is not None and not low <= value <= high:
                raise ParameterError(variable.name, value, f"in [{low!r}, {high!r}]", unit)
            if low is not None and high is None and not value >= low:
                raise ParameterError(variable.name, value, f">= {low!r}", unit)
            if high is not None and low is None and not value <= high:
                raise ParameterError(variable.name, value, f"<= {high!r}", unit)

    # ---------------------------------------------------------------- model description
    def to_xml(self, model_options=None):
        options = dict(self.model_options)
        options.update(model_options or {})
        root = super().to_xml(options)
        return complete_model_description(
            root, self.vars, _root_attribute("SOURCE_DIGEST", "unbundled"),
            f"cargo-cosim {self.version} (PythonFMU {PYTHONFMU_VERSION})")

    # ---------------------------------------------------------------- FMU state (see state.py)
    def _get_fmu_state(self) -> _state.Snapshot:
        values = {v.name: v.getter() for v in self.vars.values()}
        flags = {"ready": self._ready, "failure": self._failure}
        return _state.take(self.modelName, values, self.model_state(), flags)

    def _set_fmu_state(self, snapshot: object) -> None:
        if not isinstance(snapshot, _state.Snapshot) or snapshot.model != self.modelName:
            why = snapshot.flags.get("error", "") if isinstance(snapshot, _state.Snapshot) else ""
            self.log(f"{self.instance_name}: fmi2SetFMUstate got a state that is not a {self.modelName} state"
                     f"{': ' + why if why else ''}", Fmi2Status.error)
            return
        for variable in self.vars.values():
            if variable.setter is not None and variable.name in snapshot.variables:
                variable.setter(snapshot.variables[variable.name])
        self._ready = snapshot.flags["ready"]
        self._failure = snapshot.flags["failure"]
        self.restore_model_state(_state.restore_copy(snapshot))
        self._invalidate_outputs()

    @staticmethod
    def _fmu_state_to_bytes(snapshot: _state.Snapshot) -> bytes:
        return _state.to_bytes(snapshot)

    @staticmethod
    def _fmu_state_from_bytes(data: bytes) -> _state.Snapshot:
        # never raise (an exception would be fmi2Fatal): a bad byte string becomes a snapshot that
        # fmi2SetFMUstate refuses with fmi2Error and the reason
        try:
            return _state.from_bytes(data, _ROOT_PACKAGE)
        except ValueError as exc:
            return _state.Snapshot("", {}, None, {"error": str(exc)})
