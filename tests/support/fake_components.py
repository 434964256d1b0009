"""In-memory fake components for the master tests (no FMUs): they implement the master's Component protocol.

A fake holds its values by name. ``feedthrough(values, t)`` (optional) recomputes outputs from inputs whenever the
master reads (so algebraic loops can be built); ``step(values, t, h)`` advances the model over [t, t+h] with the
inputs held constant. ``depends`` gives an output's ModelStructure dependencies (names; absent = None,
"depends on everything"). Every call is appended to a shared ``log`` as (component, call, detail) so that tests can
assert the order of calls and that no call is made that the master should have saved.
"""

from __future__ import annotations

from typing import Callable, Dict, List, Mapping, Optional, Sequence

from cargo_cosim.errors import SimulationError
from cargo_cosim.master.component import Causality, Variability, VariableInfo
from cargo_cosim.ssp.flat import DefaultExperiment, FlatComponent, FlatConnection, FlatSystem, VariableRef, VariableType


class FakeComponent:
    def __init__(
        self,
        name: str,
        *,
        inputs: Sequence[str] = (),
        outputs: Sequence[str] = (),
        parameters: Optional[Mapping[str, float]] = None,
        types: Optional[Mapping[str, VariableType]] = None,
        step: Optional[Callable[[Dict[str, float], float, float], None]] = None,
        feedthrough: Optional[Callable[[Dict[str, float], float], None]] = None,
        log: Optional[List[tuple]] = None,
        fail_do_step_at: Optional[float] = None,
        fail_status: int = 3,
        fail_instantiate: bool = False,
        depends: Optional[Mapping[str, Sequence[str]]] = None,
    ) -> None:
        parameters, types, depends = parameters or {}, types or {}, depends or {}  # no shared mutable defaults
        self.name = name
        self.log = log if log is not None else []
        self.values: Dict[str, object] = {}
        variables = {}
        vr = 0
        for names, causality, variability in (
            (list(parameters), Causality.PARAMETER, Variability.FIXED),
            (inputs, Causality.INPUT, Variability.CONTINUOUS),
            (outputs, Causality.OUTPUT, Variability.CONTINUOUS),
        ):
            for var in names:
                vtype = types.get(var, VariableType.REAL)
                deps = tuple(depends[var]) if var in depends else None
                variables[var] = VariableInfo(var, vr, vtype, causality, variability, unit="m", depends_on=deps)
                self.values[var] = parameters.get(var, 0.0) if vtype is VariableType.REAL else 0
                vr += 1
        self.variables = variables
        self._by_vr = {info.value_reference: name for name, info in variables.items()}
        self._step, self._feedthrough = step, feedthrough
        self.fail_do_step_at, self.fail_status, self.fail_instantiate = fail_do_step_at, fail_status, fail_instantiate
        self.state = "created"
        self.t = None
        self.messages: List[str] = []  # (a fake logs nothing; the Component protocol's log)

    def last_message(self) -> Optional[str]:
        return self.messages[-1] if self.messages else None

    # life cycle
    def instantiate(self) -> None:
        self.log.append((self.name, "instantiate", None))
        if self.fail_instantiate:
            raise SimulationError(f"component {self.name!r}: fmi2Instantiate failed")
        self.state = "instantiated"

    def set_start_values(self, values) -> None:
        self.log.append((self.name, "start", dict(values)))
        self.values.update(values)

    def setup_experiment(self, start_time_s, stop_time_s) -> None:
        self.t = start_time_s

    def enter_initialization_mode(self) -> None:
        self.state = "init"

    def exit_initialization_mode(self) -> None:
        self.state = "step"

    def terminate(self) -> None:
        self.log.append((self.name, "terminate", None))
        self.state = "terminated"

    def free(self) -> None:
        self.log.append((self.name, "free", None))
        self.state = "freed"

    def unload(self) -> None:
        self.log.append((self.name, "unload", None))

    # bound calls
    def bind_get(self, var_type, value_references, buffer):
        names = [self._by_vr[vr] for vr in value_references]

        def get() -> int:
            if self._feedthrough is not None:
                self._feedthrough(self.values, self.t)
            for i, n in enumerate(names):
                buffer[i] = self.values[n]
            self.log.append((self.name, "get", tuple(names)))
            return 0

        return get

    def bind_set(self, var_type, value_references, buffer):
        names = [self._by_vr[vr] for vr in value_references]

        def put() -> int:
            for i, n in enumerate(names):
                self.values[n] = buffer[i]
            self.log.append((self.name, "set", tuple(names)))
            return 0

        return put

    def bind_do_step(self):
        def do_step(t: float, h: float, no_prior: int) -> int:
            self.log.append((self.name, "step", (t, h)))
            if self.fail_do_step_at is not None and t >= self.fail_do_step_at - 1e-12:
                return self.fail_status
            if self._step is not None:
                self._step(self.values, t, h)
            self.t = t + h
            return 0

        return do_step

    def __getitem__(self, name):
        return self.values[name]


def flat_system(components, connections=(), start=0.0, stop=1.0, step=0.1, start_values=None) -> FlatSystem:
    """A FlatSystem over fakes: ``connections`` as ("a.y", "b.u") or ("a.y", "b.u", factor, offset) tuples."""
    start_values = start_values or {}
    flat_components = tuple(
        FlatComponent(c.name, fmu_path=f"/nonexistent/{c.name}.fmu", start_values=start_values.get(c.name, {}))
        for c in components
    )
    conns = []
    for spec in connections:
        if isinstance(spec, FlatConnection):
            conns.append(spec)
            continue
        src, dst = spec[0], spec[1]
        factor, offset = (spec[2], spec[3]) if len(spec) > 2 else (1.0, 0.0)
        conns.append(FlatConnection(_ref(src), _ref(dst), factor=factor, offset=offset))
    return FlatSystem("fake", flat_components, tuple(conns), DefaultExperiment(start, stop, step))


def _ref(text: str) -> VariableRef:
    comp, var = text.split(".", 1)
    return VariableRef(comp, var)


def clock(name: str = "clock", log=None) -> FakeComponent:
    """Output ``y`` = the time at the end of the last step (y = t_start after init)."""

    def step(v, t, h):
        v["y"] = t + h

    return FakeComponent(name, outputs=["y"], step=step, log=log)


def follower(name: str = "follower", log=None) -> FakeComponent:
    """Output ``y`` = the input ``u`` it was stepped with (so y(t_k+1) shows what u was over [t_k, t_k+1])."""

    def step(v, t, h):
        v["y"] = v["u"]

    return FakeComponent(name, inputs=["u"], outputs=["y"], step=step, log=log)
