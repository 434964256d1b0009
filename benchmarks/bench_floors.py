"""The two floors that our master is measured against, on the very FMUs of the system.

* **floor 1**: the doStep calls alone, ``fmi2DoStep(c, t_k, h, fmi2True)`` for each FMU in a bare loop; no value
  moves, so this is the cost of the models plus the FMI call overhead, nothing else.
* **floor 2**: the exact FMI call sequence that our master issues per step (same doStep/getReal/setReal calls,
  same value references, same order), captured from a traced run of :func:`cargo_cosim.master.simulate` and
  replayed through the raw ctypes function pointers with preallocated arrays, plus the element copies that move
  each consumed output into its input buffer and the status checks; i.e. the minimal hand-written master for
  exactly our calls. Its loop is generated as straight-line Python (no dispatch, no per-call tuples) so nothing
  but those calls, copies and checks runs per step. The copies are plain (``dst = factor * src + offset``): the
  master's input extrapolation (its arithmetic, not its calls) is master overhead by this definition. Without
  extrapolation the floor's end state must equal our master's bit for bit: the benchmark checks it (``final``),
  which proves the replay is the master's call sequence.

Both floors instantiate and initialize the FMUs the way the master does (start values, setupExperiment,
enterInitializationMode, connected values propagated until they settle, exitInitializationMode, outputs read and
inputs set once at t_start); only the loop is timed.
"""

from __future__ import annotations

import ctypes
import time
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

from bench_common import Case, Measurement, load
from cargo_cosim.master import Algorithm, SimulationSettings, simulate
from cargo_cosim.master.fmu2 import Fmu2Component
from cargo_cosim.master.fmu_cache import unpacked_fmu
from cargo_cosim.ssp.flat import VariableType

_GET = {VariableType.REAL: "fmi2GetReal", VariableType.INTEGER: "fmi2GetInteger",
        VariableType.BOOLEAN: "fmi2GetBoolean"}
_SET = {VariableType.REAL: "fmi2SetReal", VariableType.INTEGER: "fmi2SetInteger",
        VariableType.BOOLEAN: "fmi2SetBoolean"}
_CTYPE = {VariableType.REAL: ctypes.c_double, VariableType.INTEGER: ctypes.c_int, VariableType.BOOLEAN: ctypes.c_int}

Call = Tuple[str, str, VariableType, Tuple[int, ...]]  # (component, "get"|"set"|"step", type, value references)


class _TracedFmu(Fmu2Component):
    """An Fmu2Component whose bound calls append (component, kind, type, vrs) to a shared trace when called."""

    def __init__(self, name: str, fmu_path: Path, memo: Dict, trace: List[Call]) -> None:
        super().__init__(name, fmu_path, memo)
        self._trace_log = trace

    def _traced(self, entry: Call, call):
        log = self._trace_log

        def traced(*args):
            log.append(entry)
            return call(*args)

        return traced

    def bind_get(self, var_type, value_references, buffer):
        t = VariableType.INTEGER if var_type is VariableType.ENUMERATION else var_type
        return self._traced((self.name, "get", t, tuple(value_references)),
                            super().bind_get(var_type, value_references, buffer))

    def bind_set(self, var_type, value_references, buffer):
        t = VariableType.INTEGER if var_type is VariableType.ENUMERATION else var_type
        return self._traced((self.name, "set", t, tuple(value_references)),
                            super().bind_set(var_type, value_references, buffer))

    def bind_do_step(self):
        return self._traced((self.name, "step", VariableType.REAL, ()), super().bind_do_step())


def _traced_run(system, case: Case, algorithm: Algorithm, n_steps: int, **settings_kw) -> List[Call]:
    trace: List[Call] = []
    memo: Dict = {}
    comps = [_TracedFmu(fc.name, fc.fmu_path, memo, trace) for fc in system.components]
    settings = SimulationSettings(stop_time_s=n_steps * case.step_size_s, step_size_s=case.step_size_s,
                                  algorithm=algorithm, **settings_kw)
    result = simulate(system, settings, components=comps)
    if result.error:
        raise RuntimeError(f"traced run failed: {result.error}")
    return trace


def master_step_calls(system, case: Case, algorithm: Algorithm, **settings_kw) -> List[Call]:
    """The FMI calls of one output period of our master: ``stride = output interval / h`` macro steps (1 when
    every step is a record step, the benchmark's default); ``settings_kw`` go to SimulationSettings, e.g.
    ``extrapolation``, ``record`` or ``output_interval_s``.

    Two traced runs of 3 and 5 periods: the difference is two periods' worth of calls, P per period; the loop's
    last P calls are one period (nothing is called after the loop). The last two periods must agree call for call.
    """
    stride = stride_of(case, settings_kw.get("output_interval_s"))
    short = _traced_run(system, case, algorithm, 3 * stride, **settings_kw)
    long = _traced_run(system, case, algorithm, 5 * stride, **settings_kw)
    per_period = (len(long) - len(short)) // 2
    if per_period <= 0 or len(long) - len(short) != 2 * per_period:
        raise RuntimeError(f"cannot find the per-period calls ({len(short)} vs {len(long)} calls)")
    last, before = long[-per_period:], long[-2 * per_period:-per_period]
    if last != before:
        raise RuntimeError("the master's calls differ between two output periods; floor 2 assumes a periodic loop")
    if sum(1 for c in last if c[1] == "step") != stride * len(system.components):
        raise RuntimeError(f"one output period should hold {stride} doStep calls per component")
    return last


def stride_of(case: Case, output_interval_s=None) -> int:
    """Macro steps per output row."""
    if output_interval_s is None:
        return 1
    stride = int(round(output_interval_s / case.step_size_s))
    if stride < 1 or case.n_steps % stride:
        raise ValueError(f"output interval {output_interval_s} s: not a divisor of the run in steps of "
                         f"{case.step_size_s}")
    return stride


def calls_summary(calls: Sequence[Call], stride: int = 1) -> Dict[str, float]:
    """Per macro step (``calls`` cover ``stride`` steps):
    ``{"fmi2DoStep": 3, "fmi2GetReal": 3, "fmi2SetReal": 2, "values got": 30, "values set": 5}``."""
    out: Dict[str, float] = {}
    for _, kind, t, vrs in calls:
        name = "fmi2DoStep" if kind == "step" else (_GET if kind == "get" else _SET)[t]
        out[name] = out.get(name, 0) + 1
        if kind != "step":
            key = "values got" if kind == "get" else "values set"
            out[key] = out.get(key, 0) + len(vrs)
    return {k: (v // stride if v % stride == 0 else round(v / stride, 2)) for k, v in out.items()}


class _Fmus:
    """The system's FMUs instantiated and initialized (FMPy FMU2Slave for the life cycle)."""

    def __init__(self, system, case: Case, order: Sequence[str]) -> None:
        from fmpy import read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.system = system
        self.slaves: Dict[str, object] = {}
        self.vars: Dict[str, Dict[str, object]] = {}
        self.order = list(order)
        for fc in system.components:
            folder = unpacked_fmu(Path(fc.fmu_path))
            md = read_model_description(str(folder))
            self.vars[fc.name] = {v.name: v for v in md.modelVariables}
            slave = FMU2Slave(guid=md.guid, unzipDirectory=str(folder),
                              modelIdentifier=md.coSimulation.modelIdentifier, instanceName=fc.name)
            slave.instantiate()
            self.slaves[fc.name] = slave
        for fc in system.components:
            self._set_starts(fc)
            self.slaves[fc.name].setupExperiment(startTime=0.0, stopTime=case.stop_time_s)
        for slave in self.slaves.values():
            slave.enterInitializationMode()
        self.connections = []  # (src comp, src vr, dst comp, dst vr, factor, offset), Real only
        for conn in system.connections:
            src = self.vars[conn.source.component][conn.source.variable]
            dst = self.vars[conn.target.component][conn.target.variable]
            if src.type != "Real" or dst.type != "Real":
                raise RuntimeError(f"floors support Real connections only: {conn.source} -> {conn.target}")
            self.connections.append((conn.source.component, src.valueReference, conn.target.component,
                                     dst.valueReference, float(conn.factor), float(conn.offset)))
        for _ in range(10):  # propagate as the master does (this system settles in two sweeps)
            self._exchange()
        for slave in self.slaves.values():
            slave.exitInitializationMode()
        self._exchange()

    def _set_starts(self, fc) -> None:
        slave = self.slaves[fc.name]
        for name, value in fc.start_values.items():
            v = self.vars[fc.name][name]
            if v.type == "Real":
                slave.setReal([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                slave.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                slave.setBoolean([v.valueReference], [bool(value)])
            else:
                slave.setString([v.valueReference], [str(value)])

    def _exchange(self) -> None:
        for name in self.order:
            for sc, svr, dc, dvr, f, o in self.connections:
                if dc == name:
                    value = self.slaves[sc].getReal([svr])[0]
                    self.slaves[dc].setReal([dvr], [value * f + o])

    def close(self) -> None:
        for slave in self.slaves.values():
            slave.terminate()
            slave.freeInstance()
        for slave in self.slaves.values():
            slave.freeLibrary()


def _latest_read(calls: Sequence[Call], i: int, comp: str, vr: int) -> Tuple[int, int]:
    """(index of the call, position in its value references) of the latest get of ``comp``'s ``vr`` before call
    ``i``, cyclically over the period: a delayed connection reads the previous step's get."""
    for back in range(1, len(calls) + 1):
        k = (i - back) % len(calls)
        c, kind, _, vrs = calls[k]
        if kind == "get" and c == comp and vr in vrs:
            return k, vrs.index(vr)
    raise RuntimeError(f"floor 2: no read of the period feeds {comp} vr {vr}")


def _generate_loop(calls: Sequence[Call], fmus: _Fmus, with_exchange: bool):
    """Straight-line Python for one output period of ``calls`` (``stride`` macro steps) in a
    ``for _ in range(n // stride)`` loop; returns (function, buffers). t_k = t0 + k h is computed at every step's
    first doStep (the master's grid); a set copies from the latest get of its source, cyclically (delayed
    connections read the previous step's get)."""
    ns: Dict[str, object] = {}
    lines = ["def loop(n, t0, h, h_last, stride):", "    k = 0", "    for _ in range(n // stride):"]
    buffers: Dict[str, Tuple[str, str, Tuple[int, ...], object]] = {}
    first_comp = next(c for c, kind, _, _ in calls if kind == "step")
    steps_seen = 0

    for i, (comp, kind, vtype, vrs) in enumerate(calls):
        slave = fmus.slaves[comp]
        inst = f"c{i}"
        ns[inst] = slave.component
        if kind == "step":
            ns[f"f{i}"] = slave._functions["fmi2DoStep"]  # noqa: SLF001 - FMPy's raw ctypes layer
            if comp == first_comp:  # the step's first doStep: a new grid point (Jacobi and GS alike)
                if steps_seen:
                    lines.append("        k += 1")
                lines += ["        t = t0 + k * h", "        hk = h if k != n - 1 else h_last"]
                steps_seen += 1
            lines.append(f"        st = f{i}({inst}, t, hk, 1)")
        else:
            ns[f"f{i}"] = slave._functions[(_GET if kind == "get" else _SET)[vtype]]  # noqa: SLF001
            ns[f"vr{i}"] = (ctypes.c_uint * len(vrs))(*vrs)
            ns[f"b{i}"] = buf = (_CTYPE[vtype] * len(vrs))()
            buffers[f"b{i}"] = (comp, kind, vrs, buf)
            if kind == "set" and with_exchange:
                for j, vr in enumerate(vrs):
                    src = next(((sc, svr, f, o) for sc, svr, dc, dvr, f, o in fmus.connections
                                if dc == comp and dvr == vr), None)
                    if src is None:
                        raise RuntimeError(f"floor 2: no connection feeds {comp} vr {vr}")
                    k, sj = _latest_read(calls, i, src[0], src[1])
                    expr = f"b{k}[{sj}]" + ("" if src[2] == 1.0 else f" * {src[2]!r}") + (
                        "" if src[3] == 0.0 else f" + {src[3]!r}")
                    lines.append(f"        b{i}[{j}] = {expr}")
            lines.append(f"        st = f{i}({inst}, vr{i}, {len(vrs)}, b{i})")
        lines.append(f"        if st > 1: raise RuntimeError('floor: call {i} ({comp} {kind}) status %d' % st)")
    lines.append("        k += 1")
    if with_exchange:  # the reads of the step before the first set: fill the read slots with the t_start values
        _prime(calls, fmus, ns)
    exec(compile("\n".join(lines), "<floor loop>", "exec"), ns)  # noqa: S102 - generated from the trace above
    return ns["loop"], buffers


def _prime(calls, fmus: _Fmus, ns) -> None:
    for i, (comp, kind, vtype, vrs) in enumerate(calls):
        if kind == "get":
            status = fmus.slaves[comp]._functions[_GET[vtype]](  # noqa: SLF001
                fmus.slaves[comp].component, ns[f"vr{i}"], len(vrs), ns[f"b{i}"])
            if status > 1:
                raise RuntimeError(f"floor: priming get of {comp} failed (status {status})")


def _generate_native(calls: Sequence[Call], fmus: _Fmus):
    """Floor 2 from C: the same calls and plain copies as :func:`_generate_loop` (one macro step per period,
    i.e. every step recorded), as a program of :mod:`cargo_cosim.master.program` run by run_ssp's own C
    interpreter (:mod:`cargo_cosim.master.native`) -- no ctypes call and no Python per step. Returns (loop,
    buffers) with ``loop(n, t0, h, h_last, stride)`` as the Python floor's."""
    from cargo_cosim.master import native, program as prog
    from cargo_cosim.master.component import Fmi2DoStepAddress, Fmi2GetSetAddress, NativeCall

    def address(pointer) -> int:
        return pointer if isinstance(pointer, int) else ctypes.cast(pointer, ctypes.c_void_p).value

    def bound(native_address):
        def call(*args):  # pragma: no cover - the C loop calls native_address, never this
            raise AssertionError("floor 2 native: a bound call ran in Python")
        return NativeCall(call, native_address)

    ns: Dict[str, object] = {}  # vr{i}, b{i} as _generate_loop names them (for _prime)
    buffers: Dict[str, Tuple[str, str, Tuple[int, ...], object]] = {}
    for i, (comp, kind, vtype, vrs) in enumerate(calls):
        if kind != "step":
            ns[f"vr{i}"] = (ctypes.c_uint * len(vrs))(*vrs)
            ns[f"b{i}"] = buf = (_CTYPE[vtype] * len(vrs))()
            buffers[f"b{i}"] = (comp, kind, vrs, buf)
    program: List = []
    for i, (comp, kind, vtype, vrs) in enumerate(calls):
        slave = fmus.slaves[comp]
        if kind == "step":
            fn = slave._functions["fmi2DoStep"]  # noqa: SLF001 - FMPy's raw ctypes layer
            step = bound(Fmi2DoStepAddress(address(fn), address(slave.component)))
            program.append(prog.Call(prog.CallKind.STEP, step, i, "fmi2DoStep", False))
            continue
        if kind == "set":
            for j, vr in enumerate(vrs):
                sc, svr, f, o = next((sc, svr, f, o) for sc, svr, dc, dvr, f, o in fmus.connections
                                     if dc == comp and dvr == vr)
                k, sj = _latest_read(calls, i, sc, svr)
                program.append(prog.CopyReal(ns[f"b{i}"], j, ns[f"b{k}"], sj, f, o))
        fn = slave._functions[(_GET if kind == "get" else _SET)[vtype]]  # noqa: SLF001
        program.append(prog.Call(prog.CallKind.IO, bound(Fmi2GetSetAddress(
            address(fn), address(slave.component), ctypes.addressof(ns[f"vr{i}"]), len(vrs),
            ctypes.addressof(ns[f"b{i}"]))), i, kind, True))
    inner = native.native_loop(program)
    _prime(calls, fmus, ns)

    def loop(n, t0, h, h_last, stride):
        # rows 1 .. n (row r ends on step r; nothing is stored: the program records nothing), from step 0
        inner.run(t0, h, n, h_last, 1, 1, n + 1, 0, [0, 1])

    loop.keepalive = (ns, inner)
    return loop, buffers


def run_floor(case: Case, which: int, algorithm: Algorithm = Algorithm.GAUSS_SEIDEL,
              output_interval_s=None, native: bool = False) -> Measurement:
    """Floor 1 (``which=1``) or floor 2 (``which=2``) of ``algorithm``'s call sequence, timed over the case
    (``output_interval_s``: the master's recording interval whose calls floor 2 replays; None = every step;
    ``native``: floor 2 from C, :func:`_generate_native`)."""
    started = time.perf_counter()
    system = load(case)
    stride = stride_of(case, output_interval_s)
    kw = {} if output_interval_s is None else {"output_interval_s": output_interval_s}
    calls = master_step_calls(system, case, algorithm, **kw)
    order = [comp for comp, kind, _, _ in calls if kind == "step"][: len(system.components)]
    if which == 1:
        calls = [c for c in calls if c[1] == "step"]
    fmus = _Fmus(system, case, order)
    try:
        if native:
            if which != 2 or stride != 1:
                raise ValueError("the native floor is floor 2 with every step recorded")
            loop, buffers = _generate_native(calls, fmus)
        else:
            loop, buffers = _generate_loop(calls, fmus, with_exchange=which == 2)
        n = case.n_steps
        t0, c0 = time.perf_counter(), time.process_time()
        loop(n, 0.0, case.step_size_s, case.stop_time_s - (n - 1) * case.step_size_s, stride)
        loop_s, loop_cpu_s = time.perf_counter() - t0, time.process_time() - c0
        final: Dict[str, float] = {}
        names = {(c, v.valueReference): f"{c}.{v.name}" for c, vs in fmus.vars.items() for v in vs.values()}
        for comp, kind, vrs, buf in buffers.values():  # in call order: a later read (e.g. a late record read of a
            if kind == "get":                           # feedthrough output) holds the newer value
                for vr, value in zip(vrs, buf):
                    final[names[(comp, vr)]] = float(value)
    finally:
        fmus.close()
    return Measurement(runner="", n_steps=case.n_steps, loop_s=loop_s, total_s=time.perf_counter() - started,
                       loop_cpu_s=loop_cpu_s, calls_per_step=calls_summary(calls, stride), final=final)
