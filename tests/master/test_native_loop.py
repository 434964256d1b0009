"""The native (C) stepping loop against the Python interpreter: the same program, bit-identical results.

The two backends of :mod:`cargo_cosim.master.loops` run one program; these tests hold them to the same rows (every
value, ``np.array_equal``) on the cargo system for both algorithms, every extrapolation and two output
intervals, on the mini FMUs with Integer/Boolean and value-mapped connections, and to the same failure (message,
rows kept). Also: which backend ``auto`` picks and when it must fall back.
"""

from __future__ import annotations

import itertools
import subprocess
import sys

import numpy as np
import pytest

from cargo_cosim.errors import OptionError
from cargo_cosim.master import Algorithm, Extrapolation, LoopBackend, SimulationSettings, native, simulate
from cargo_cosim.master.component import Status
from cargo_cosim.ssp import load_system

from support import SCRIPTS
from support.mini_systems import gain_system


@pytest.fixture(autouse=True)
def _native_available():
    """The C compiler that builds the FMUs' shim builds the loop's extension too (at `pip install`): an
    extension missing is a failure, not a skip (CI must run the native loop)."""
    assert native.available() == ""

CASES = list(itertools.product(Algorithm, (Extrapolation.NONE, Extrapolation.LINEAR, Extrapolation.QUADRATIC),
                               (None, 0.01)))


@pytest.fixture(scope="module")
def class_e(cargo_ssp):
    return load_system(cargo_ssp, parameter_set="class-E-60kmh")


def _simulate(system, settings, **kwargs):
    """simulate(), and the stepping loop it ran (``on_loop``)."""
    loops = []
    result = simulate(system, settings, on_loop=loops.append, **kwargs)
    return result, loops[0]


def _both(system, **settings):
    runs = {b: _simulate(system, SimulationSettings(loop=b, **settings))
            for b in (LoopBackend.PYTHON, LoopBackend.NATIVE)}
    assert runs[LoopBackend.PYTHON][1].backend is LoopBackend.PYTHON
    assert runs[LoopBackend.NATIVE][1].backend is LoopBackend.NATIVE
    return runs[LoopBackend.PYTHON][0], runs[LoopBackend.NATIVE][0]


@pytest.mark.parametrize("algorithm, extrapolation, interval", CASES,
                         ids=[f"{a.value}-{e.value}-{'every-step' if i is None else '10ms'}" for a, e, i in CASES])
def test_cargo_system_rows_are_bit_identical(class_e, algorithm, extrapolation, interval):
    py, c = _both(class_e, stop_time_s=1.0, step_size_s=1e-3, algorithm=algorithm, extrapolation=extrapolation,
                  output_interval_s=interval)
    assert py.error is None and c.error is None
    assert py.names == c.names and len(py.time_s) == (1001 if interval is None else 101)
    assert np.array_equal(py.time_s, c.time_s)
    assert np.array_equal(py.values, c.values, equal_nan=True)


def test_start_extrapolation_and_a_short_last_step_are_bit_identical(class_e):
    # 0.1005 s at 1 ms: the last step is 0.5 ms (h_last); START on the cargo's z_platform, LINEAR elsewhere
    py, c = _both(class_e, stop_time_s=0.1005, step_size_s=1e-3,
                  extrapolation_per_input=(("cargo.z_platform", Extrapolation.START),))
    assert py.error is None and c.error is None and py.time_s[-1] == c.time_s[-1] == 0.1005
    assert np.array_equal(py.values, c.values, equal_nan=True)


@pytest.mark.parametrize("algorithm", list(Algorithm))
def test_integer_boolean_and_mapped_connections(mini_fmus, algorithm):
    py, c = _both(gain_system(mini_fmus, gain=3.0, factor=1000.0, offset=1.0), algorithm=algorithm,
                  extrapolation=Extrapolation.NONE)
    assert np.array_equal(py.values, c.values, equal_nan=True)
    assert c.column("g2.n_out")[-1] == 8  # g1.n_out = 1, mapped to 7, plus one


def test_failure_midway_is_reported_alike_and_keeps_the_rows(mini_fmus):
    py, c = _both(gain_system(mini_fmus, fail_at=0.5), extrapolation=Extrapolation.NONE)
    assert py.failure is not None and c.failure == py.failure and c.error == py.error
    assert c.failure.component == "g1" and c.failure.call == "fmi2DoStep" and c.failure.time_s == 0.5
    assert c.failure.status > Status.WARNING
    assert np.array_equal(py.time_s, c.time_s) and len(c.time_s) == 6
    assert np.array_equal(py.values, c.values, equal_nan=True)


def test_auto_picks_native_and_falls_back_for_python_components(class_e, mini_fmus):
    _, loop = _simulate(class_e, SimulationSettings(stop_time_s=0.01, step_size_s=1e-3))
    assert loop.backend is LoopBackend.NATIVE
    from support.fake_components import clock, flat_system, follower  # components in Python: no raw FMI calls

    components = [clock(), follower()]
    system = flat_system(components, [("clock.y", "follower.u")])
    result, loop = _simulate(system, SimulationSettings(), components=components)
    assert result.error is None and loop.backend is LoopBackend.PYTHON
    components = [clock(), follower()]
    with pytest.raises(OptionError, match="--loop native is not possible for this system: .* not a raw FMI call"):
        simulate(system, SimulationSettings(loop=LoopBackend.NATIVE), components=components)


def test_switched_off_by_the_environment(cargo_ssp, tmp_path):
    env_off = {"CARGO_COSIM_NATIVE_LOOP": "0", "CARGO_COSIM_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, str(SCRIPTS / "simulate_briefly.py"), str(cargo_ssp)], capture_output=True,
                         text=True, timeout=300, env={**__import__("os").environ, **env_off})
    assert out.stdout.strip() == "switched off by CARGO_COSIM_NATIVE_LOOP=0 | python | None", out.stderr[-2000:]


def test_the_headers_codes_and_layout_agree_with_python():
    """step_loop.h is the one definition of the loop's data; what Python relies on is checked against it: the
    status codes (fmi2Status), the fmi3DoStep output struct that fmu3.StepOutputs passes, the sources built."""
    import ctypes

    from cargo_cosim.master.fmu3 import StepOutputs
    from cargo_cosim.master.native import _step_loop

    codes = (_step_loop.CC_OK, _step_loop.CC_WARNING, _step_loop.CC_DISCARD, _step_loop.CC_ERROR,
             _step_loop.CC_FATAL, _step_loop.CC_PENDING)
    assert codes == tuple(int(s) for s in Status)
    fields = (StepOutputs.event_handling_needed, StepOutputs.terminate_simulation, StepOutputs.early_return,
              StepOutputs.last_successful_time_s)
    assert _step_loop.STEP3_OUT_LAYOUT == tuple(f.offset for f in fields) + (ctypes.sizeof(StepOutputs),)
    assert _step_loop.SOURCES_DIGEST == native.sources_digest()


def test_the_program_refuses_jumps_and_states_out_of_range():
    from cargo_cosim.master.native import _step_loop

    program = _step_loop.Program(2, 1, 0)
    args = (None, None, None, None, None, 0.0, 0.0)
    program.set_op(0, _step_loop.OP_JUMP, 0, 0, 2, *args)  # the end of the program is a valid target
    with pytest.raises(ValueError, match="jump target 3 out of range"):
        program.set_op(1, _step_loop.OP_IF_RECORD, 0, 0, 3, *args)
    with pytest.raises(IndexError, match="extrapolation state index 1"):
        program.set_op(1, _step_loop.OP_EXTRAP_RUN, 0, 0, 1, *args)
    with pytest.raises(IndexError, match="operation index 2"):
        program.set_op(2, _step_loop.OP_COPY_INT, 0, 0, 0, *args)
    with pytest.raises(ValueError, match="unknown operation code 99"):
        program.set_op(0, 99, 0, 0, 0, *args)


def test_without_the_extension_auto_runs_python_and_says_why(mini_fmus, monkeypatch):
    """pip install on a machine without a C compiler installs the package without the extension (optional):
    auto then steps in Python and the result says why; native is refused with the reason."""
    reason = "the native stepping loop was not built when cargo-cosim was installed (as on a machine without cc)"
    monkeypatch.setattr(native, "_BUILT", None)
    monkeypatch.setattr(native, "_NOT_BUILT", reason)
    native._extension.cache_clear()  # noqa: SLF001 -- the module's one cache of the extension state
    try:
        assert native.available() == reason
        result, loop = _simulate(gain_system(mini_fmus), SimulationSettings(extrapolation=Extrapolation.NONE))
        assert result.failure is None and loop.backend is LoopBackend.PYTHON and result.loop_note == reason
        with pytest.raises(OptionError, match="not built when cargo-cosim was installed"):
            simulate(gain_system(mini_fmus), SimulationSettings(loop=LoopBackend.NATIVE))
    finally:
        native._extension.cache_clear()  # noqa: SLF001 -- (the real state again for the next test)
