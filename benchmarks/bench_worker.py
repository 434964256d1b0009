"""One run of one runner in a fresh process: ``python benchmarks/bench_worker.py RUNNER '<case json>'``.

Prints one JSON line (a :class:`bench_common.Measurement`). A fresh process per run keeps the runners apart
(each loads its own copies of the FMUs; a crash of a native engine cannot take the benchmark down) and makes the
peak RSS of the process the runner's peak memory.

What is timed (``loop_s``) is the stepping alone, per runner:

* ``floor1``/``floor2``/``floor2-jacobi``: the generated loop (:mod:`bench_floors`); ``floor2-native``/
  ``floor2-native-jacobi``: the same calls and copies run from C by run_ssp's own interpreter.
* ``run_ssp-gs``/``run_ssp-jacobi``: :func:`cargo_cosim.master.simulate`'s own loop timer
  (``SimulationResult.loop_wall_time_s``: the stepping loop including recording at every step), with its default
  (native) loop; ``run_ssp-gs-python``: the same with the Python interpreter (``--loop python``).
  ``run_ssp-gs-out10ms`` / ``floor2-out10ms``: the same with an output interval of 10 ms, where between output
  points only the coupling values are read (what "no getReal of values nobody reads" is worth).
* ``fmpy``: ``fmpy.ssp.simulation.simulate_ssp`` through our adapter; the loop is the time between the last
  ``instantiate_fmu`` returning and the first ``free_fmu`` (both wrapped with a timer in this process only).
* ``libcosim``: our adapter; the loop is ``CosimExecution.simulate_until`` (wrapped with a timer here), which also
  runs libcosim's initialization (enter/exit initialization mode, a few calls).
* ``ecos``: libecosc through ``ecospy.EcosSimulation`` with its own CSV writer recording the same variables; the
  loop is the single ``sim.step(N)`` call (a native loop; our library adapter steps from Python, which would time
  Python, not ecos).
* ``monolithic-rk4``: the generated RK4 loop (:mod:`bench_monolithic`).
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

from bench_common import Case, Measurement, load, peak_rss_mib, real_outputs, start_values

OUTPUT_10MS = 0.01  # the "-out10ms" runners record every 10th step (coupling-only reads in between)


class _ClockShim:
    """Stands in for the ``time`` module inside the master's engine: every ``perf_counter()`` call is logged with
    the process CPU time at that instant, so the CPU time of the span that the engine reports as its loop
    (``loop_wall_time_s``) can be read off afterwards. Everything else is the real ``time`` module."""

    def __init__(self) -> None:
        self.log = []

    def perf_counter(self) -> float:
        p = time.perf_counter()
        self.log.append((p, time.process_time()))
        return p

    def __getattr__(self, name):
        return getattr(time, name)

    def cpu_of_span(self, wall_s: float) -> float:
        for i, (p0, c0) in enumerate(self.log):
            for p1, c1 in self.log[i + 1:]:
                if p1 - p0 == wall_s:
                    return c1 - c0
        return float("nan")


def run_ours(case: Case, algorithm_name: str, output_interval_s=None, loop: str = "auto") -> Measurement:
    import cargo_cosim.master.engine as engine
    from cargo_cosim.master import Algorithm, LoopBackend, SimulationSettings, simulate

    shim = _ClockShim()
    engine.time = shim  # this process only: read the CPU time of the engine's own loop span
    started = time.perf_counter()
    system = load(case)
    settings = SimulationSettings(stop_time_s=case.stop_time_s, step_size_s=case.step_size_s,
                                  algorithm=Algorithm(algorithm_name), output_interval_s=output_interval_s,
                                  loop=LoopBackend(loop))
    loops = []  # the engine hands over its compiled stepping loop: which backend ran
    result = simulate(system, settings, on_loop=loops.append)
    if result.error:
        raise RuntimeError(f"run_ssp failed: {result.error}")
    final = {name: float(v) for name, v in zip(result.names, result.values[-1])}
    return Measurement(runner="", n_steps=case.n_steps, loop_s=result.loop_wall_time_s,
                       total_s=time.perf_counter() - started, loop_cpu_s=shim.cpu_of_span(result.loop_wall_time_s),
                       final=final, note=f"extrapolation={settings.extrapolation.value}, loop={loops[0].backend.value}")


def _request(case: Case, system):
    from cargo_cosim.verification.hosts import HostRequest

    return HostRequest(ssp_path=Path(case.ssp_path), step_size_s=case.step_size_s, stop_time_s=case.stop_time_s,
                       variables=real_outputs(system), start_values=start_values(system))


def run_fmpy(case: Case) -> Measurement:
    import fmpy.ssp.simulation as fmpy_ssp

    from cargo_cosim.verification.hosts import run_fmpy_ssp

    marks = {"loop_start": None, "loop_end": None}
    instantiate, free = fmpy_ssp.instantiate_fmu, fmpy_ssp.free_fmu

    def timed_instantiate(*args, **kwargs):
        out = instantiate(*args, **kwargs)
        marks["loop_start"], marks["cpu_start"] = time.perf_counter(), time.process_time()
        return out

    def timed_free(*args, **kwargs):
        if marks["loop_end"] is None:
            marks["loop_end"], marks["cpu_end"] = time.perf_counter(), time.process_time()
        return free(*args, **kwargs)

    fmpy_ssp.instantiate_fmu, fmpy_ssp.free_fmu = timed_instantiate, timed_free
    started = time.perf_counter()
    system = load(case)
    run = run_fmpy_ssp(_request(case, system))
    final = {name: float(values[-1]) for name, values in run.series.items()}
    return Measurement(runner="", n_steps=case.n_steps, loop_s=marks["loop_end"] - marks["loop_start"],
                       total_s=time.perf_counter() - started, loop_cpu_s=marks["cpu_end"] - marks["cpu_start"],
                       final=final, note=run.version)


def run_libcosim(case: Case) -> Measurement:
    from libcosimpy.CosimExecution import CosimExecution

    from cargo_cosim.verification.hosts import run_libcosim as adapter

    spent, cpu = [], []
    original = CosimExecution.simulate_until

    def timed(self, target_time):
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            return original(self, target_time)
        finally:
            spent.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)

    CosimExecution.simulate_until = timed
    started = time.perf_counter()
    system = load(case)
    run = adapter(_request(case, system))
    final = {name: float(values[-1]) for name, values in run.series.items()}
    return Measurement(runner="", n_steps=case.n_steps, loop_s=sum(spent), total_s=time.perf_counter() - started,
                       loop_cpu_s=sum(cpu), final=final, note=run.version)


def run_ecos(case: Case) -> Measurement:
    from ecospy import EcosSimulation

    from cargo_cosim.verification.hosts.ecos_host import ecospy_version

    started = time.perf_counter()
    system = load(case)
    names = real_outputs(system)
    sim = EcosSimulation(step_size=case.step_size_s, ssp_path=str(Path(case.ssp_path).resolve()))
    try:
        for name, value in start_values(system).items():
            ident = name.replace(".", "::", 1)
            if isinstance(value, bool):
                sim.set_bool(ident, value)
            elif isinstance(value, int):
                sim.set_integer(ident, value)
            elif isinstance(value, float):
                sim.set_real(ident, value)
        with tempfile.TemporaryDirectory(prefix="cargo-cosim-bench-ecos-") as folder:
            sim.add_csv_writer(str(Path(folder) / "ecos.csv"), identifiers=[n.replace(".", "::", 1) for n in names])
            if not sim.init(0.0):
                raise RuntimeError("ecos: init failed")
            t0, c0 = time.perf_counter(), time.process_time()
            sim.step(case.n_steps)
            loop_s, loop_cpu_s = time.perf_counter() - t0, time.process_time() - c0
            final = {name: float(sim.get_real(name.replace(".", "::", 1))) for name in names}
            sim.terminate()
    finally:
        sim.free()
    return Measurement(runner="", n_steps=case.n_steps, loop_s=loop_s, total_s=time.perf_counter() - started,
                       loop_cpu_s=loop_cpu_s, final=final, note=f"ecospy {ecospy_version()}")


def run(runner: str, case: Case) -> Measurement:
    if runner in ("floor1", "floor2", "floor2-jacobi", "floor2-out10ms", "floor2-native", "floor2-native-jacobi"):
        from bench_floors import run_floor
        from cargo_cosim.master import Algorithm

        algorithm = Algorithm.JACOBI if runner.endswith("jacobi") else Algorithm.GAUSS_SEIDEL
        m = run_floor(case, 1 if runner == "floor1" else 2, algorithm,
                      output_interval_s=OUTPUT_10MS if runner.endswith("out10ms") else None,
                      native="native" in runner)
    elif runner == "run_ssp-gs":
        m = run_ours(case, "gauss-seidel")
    elif runner == "run_ssp-gs-python":
        m = run_ours(case, "gauss-seidel", loop="python")
    elif runner == "run_ssp-gs-out10ms":
        m = run_ours(case, "gauss-seidel", OUTPUT_10MS)
    elif runner == "run_ssp-jacobi":
        m = run_ours(case, "jacobi")
    elif runner == "fmpy":
        m = run_fmpy(case)
    elif runner == "libcosim":
        m = run_libcosim(case)
    elif runner == "ecos":
        m = run_ecos(case)
    elif runner == "monolithic-rk4":
        from bench_monolithic import run_rk4

        m = run_rk4(case)
    else:
        raise SystemExit(f"bench_worker: unknown runner {runner!r}")
    m.runner = runner
    m.peak_rss_mib = peak_rss_mib()
    return m


def main(argv) -> int:
    runner, case = argv[0], Case.from_json(argv[1])
    m = run(runner, case)
    sys.stdout.write("BENCH-RESULT " + json.dumps(asdict(m)) + "\n")
    sys.stdout.flush()
    import os

    os._exit(0)  # skip interpreter teardown: embedded pythonfmu interpreters and native engines dislike atexit


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
