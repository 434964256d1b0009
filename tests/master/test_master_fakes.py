"""The master's semantics pinned with in-memory fake components (no FMUs): DESIGN.md "Master semantics"."""

from __future__ import annotations

import numpy as np
import pytest

from cargo_cosim.errors import OptionError, SspConnectionError
from cargo_cosim.master import Algorithm, Extrapolation, SimulationSettings, simulate
from cargo_cosim.master.component import Status
from cargo_cosim.ssp.flat import FlatConnection, VariableRef, VariableType

from support.fake_components import FakeComponent, clock, flat_system, follower

JAC, GS = Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL


def run(components, connections=(), **settings):
    kw = {k: settings.pop(k) for k in ("start", "stop", "step", "start_values") if k in settings}
    system = flat_system(components, connections, **kw)
    # These tests pin the plain coupling (inputs held at their source's value); extrapolation is tested explicitly.
    settings.setdefault("extrapolation", Extrapolation.NONE)
    return simulate(system, SimulationSettings(**settings), components=components)


def test_default_extrapolation_is_linear():
    # The default couples to second order (settings.py: the held input's h/2 lag costs more than it saves here).
    assert SimulationSettings().extrapolation is Extrapolation.LINEAR


# -- Jacobi delay and Gauss-Seidel order --------------------------------------------------------------------------
def test_jacobi_consumer_sees_producer_one_step_late():
    # Jacobi: the follower steps over [t_k, t_k+1] with u = clock.y(t_k) = t_k, so follower.y(t_k+1) = t_k.
    a, b = clock("a"), follower("b")
    r = run([a, b], [("a.y", "b.u")], algorithm=JAC)
    assert r.error is None
    np.testing.assert_allclose(r.column("a.y"), r.time_s, rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.column("b.y")[1:], r.time_s[:-1], rtol=0, atol=1e-15)
    assert r.column("b.y")[0] == 0.0


def test_gauss_seidel_consumer_sees_producer_of_same_step():
    # Gauss-Seidel: the producer steps first, so u over [t_k, t_k+1] is clock.y(t_k+1) = t_k+1.
    a, b = clock("a"), follower("b")
    r = run([b, a], [("a.y", "b.u")], algorithm=GS)  # declared consumer first: the order must still be a, b
    assert r.step_order == ("a", "b")
    np.testing.assert_allclose(r.column("b.y"), r.time_s, rtol=0, atol=1e-15)


def test_gauss_seidel_call_sequence_per_step():
    log: list = []
    a, b = clock("a", log), follower("b", log)
    run([b, a], [("a.y", "b.u")], algorithm=GS, stop=0.2, step=0.1, record=())
    stepping = [(c, call) for c, call, _ in log[_first_step(log):] if call in ("step", "get", "set")]
    # per step: a doStep, a get y; b set u, b doStep. b.y is neither read nor recorded: never fetched.
    assert stepping == [("a", "step"), ("a", "get"), ("b", "set"), ("b", "step")] * 2


def test_jacobi_call_sequence_per_step():
    log: list = []
    a, b = clock("a", log), follower("b", log)
    run([b, a], [("a.y", "b.u")], algorithm=JAC, stop=0.2, step=0.1, record=())
    stepping = [(c, call) for c, call, _ in log[_first_step(log):] if call in ("step", "get", "set")]
    # per step: every doStep (system order), then every get, then every set
    assert stepping == [("b", "step"), ("a", "step"), ("a", "get"), ("b", "set")] * 2


def test_gauss_seidel_breaks_the_loop_at_the_member_with_fewest_delayed_inputs():
    # vehicle <-> cargo: cargo reads two vehicle outputs, the vehicle one cargo output -> vehicle first (one
    # delayed connection), whatever the declaration order.
    vehicle = FakeComponent("vehicle", inputs=["F"], outputs=["z", "v"])
    cargo = FakeComponent("cargo", inputs=["z", "v"], outputs=["F"])
    conns = [("vehicle.z", "cargo.z"), ("vehicle.v", "cargo.v"), ("cargo.F", "vehicle.F")]
    r = run([cargo, vehicle], conns, algorithm=GS, stop=0.1, step=0.1)
    assert r.step_order == ("vehicle", "cargo")


def test_jacobi_and_gauss_seidel_differ_only_by_the_delay_on_a_chain():
    # chain a -> b -> c of followers fed by a clock: Jacobi delays by one step per link, GS by none.
    comps = lambda: [clock("a"), follower("b"), follower("c")]  # noqa: E731
    conns = [("a.y", "b.u"), ("b.y", "c.u")]
    rj = run(comps(), conns, algorithm=JAC)
    rg = run(comps(), conns, algorithm=GS)
    np.testing.assert_allclose(rj.column("c.y")[2:], rj.time_s[:-2], atol=1e-15)
    np.testing.assert_allclose(rg.column("c.y"), rg.time_s, atol=1e-15)


# -- time grid and output interval ---------------------------------------------------------------------------------
def test_grid_eleven_rows_last_exactly_stop():
    r = run([clock()], stop=1.0, step=0.1)
    assert len(r.time_s) == 11
    assert r.time_s[-1] == 1.0
    np.testing.assert_array_equal(r.time_s[:-1], [k * 0.1 for k in range(10)])


def test_grid_does_not_drift_over_1e5_steps():
    log: list = []
    c = clock("c", log)
    r = run([c], stop=1e4, step=0.1, record=(), output_interval_s=1000.0)
    starts = [d[0] for name, call, d in log if call == "step"]
    assert len(starts) == 100_000
    # t_k = t_start + k h, computed (accumulating 0.1 1e5 times would be off by ~1e-9)
    assert starts == [k * 0.1 for k in range(100_000)]
    assert r.time_s[-1] == 1e4 and len(r.time_s) == 11


def test_grid_last_step_shortened_to_hit_stop():
    log: list = []
    r = run([clock("c", log)], stop=1.05, step=0.1)
    steps = [d for _, call, d in log if call == "step"]
    assert len(steps) == 11 and steps[-1][0] == pytest.approx(1.0) and steps[-1][1] == pytest.approx(0.05)
    assert r.time_s[-1] == 1.05 and r.column("c.y")[-1] == pytest.approx(1.05)


def test_output_interval_subsamples_with_values_at_row_time():
    r = run([clock()], stop=1.0, step=0.1, output_interval_s=0.3)
    np.testing.assert_allclose(r.time_s, [0.0, 0.3, 0.6, 0.9, 1.0], atol=1e-15)
    np.testing.assert_allclose(r.column("clock.y"), r.time_s, atol=1e-15)


@pytest.mark.parametrize("interval", [0.25, 0.05, -0.1])
def test_output_interval_must_be_whole_multiple_of_step(interval):
    with pytest.raises(OptionError, match="output interval"):
        run([clock()], stop=1.0, step=0.1, output_interval_s=interval)


@pytest.mark.parametrize("kw, match", [({"stop": 0.0}, "stop time"), ({"step": 0.0}, "step size"),
                                       ({"step": float("nan")}, "step size")])
def test_bad_grid_settings(kw, match):
    with pytest.raises(OptionError, match=match):
        run([clock()], **kw)


# -- failure midway ------------------------------------------------------------------------------------------------
def test_failure_midway_keeps_rows_and_cleans_up():
    log: list = []
    a = clock("a", log)
    b = FakeComponent("b", inputs=["u"], outputs=["y"], log=log, fail_do_step_at=0.5, fail_status=3)
    r = run([a, b], [("a.y", "b.u")], algorithm=GS)
    assert r.error is not None
    assert "'b'" in r.error and "fmi2DoStep" in r.error and "t = 0.5" in r.error and "error" in r.error
    f = r.failure  # the same, as fields (RunFailure)
    assert (f.component, f.call, f.status, f.time_s) == ("b", "fmi2DoStep", Status.ERROR, 0.5)
    assert f.status > Status.WARNING and f.message == "" and f.fmu_log == () and str(f) == r.error
    # rows up to the last completed step (t = 0.5) are kept, with their values
    np.testing.assert_allclose(r.time_s, [k * 0.1 for k in range(6)], atol=1e-15)
    np.testing.assert_allclose(r.column("a.y"), r.time_s, atol=1e-15)
    calls = [(c, call) for c, call, _ in log if call in ("terminate", "free", "unload")]
    # the failed FMU is freed but not terminated (FMI 2.0 error state); the other one is terminated and freed
    assert ("b", "terminate") not in calls and ("b", "free") in calls
    assert ("a", "terminate") in calls and ("a", "free") in calls
    assert all(call != "unload" for _, call in calls[: calls.index(("a", "free"))])


def test_failure_quotes_the_components_log():
    b = FakeComponent("b", outputs=["y"], fail_do_step_at=0.2, fail_status=3)
    b.messages.extend(["b: getting warm", "b: broke at the rope"])  # what an FMU's logger would have kept
    r = run([b])
    assert r.failure.message == "b: broke at the rope"
    assert r.failure.fmu_log == ("b: getting warm", "b: broke at the rope")
    assert r.error == "component 'b': fmi2DoStep at t = 0.2 s returned error (status 3): b: broke at the rope"


def test_discard_stops_like_error():
    b = FakeComponent("b", outputs=["y"], fail_do_step_at=0.0, fail_status=2)
    r = run([b])
    assert "discard" in r.error and len(r.time_s) == 1
    assert r.failure.status is Status.DISCARD and r.failure.time_s == 0.0


def test_fatal_is_neither_terminated_nor_freed():
    log: list = []
    b = FakeComponent("b", outputs=["y"], log=log, fail_do_step_at=0.2, fail_status=4)
    r = run([b])
    assert "fatal" in r.error and r.failure.status is Status.FATAL
    assert not [e for e in log if e[1] in ("terminate", "free", "unload")]


def test_instantiate_failure_frees_the_ones_already_instantiated():
    log: list = []
    a = clock("a", log)
    b = FakeComponent("b", outputs=["y"], log=log, fail_instantiate=True)
    r = run([a, b])
    assert "fmi2Instantiate" in r.error and len(r.time_s) == 0
    assert r.failure.call is None and r.failure.message == r.error  # a life-cycle failure: its text only
    assert ("a", "free", None) in log and ("b", "free", None) not in log


# -- initialization ------------------------------------------------------------------------------------------------
def test_initialization_propagates_through_a_chain_of_feedthroughs():
    # a.y = 2 p (parameter p = 3 by start value), b.y = u + 1, c.y = 10 u: settle to 6, 7, 70 before t_start.
    a = FakeComponent("a", parameters={"p": 0.0}, outputs=["y"],
                      feedthrough=lambda v, t: v.__setitem__("y", 2 * v["p"]))
    b = FakeComponent("b", inputs=["u"], outputs=["y"], feedthrough=lambda v, t: v.__setitem__("y", v["u"] + 1))
    c = FakeComponent("c", inputs=["u"], outputs=["y"], feedthrough=lambda v, t: v.__setitem__("y", 10 * v["u"]))
    r = run([c, b, a], [("a.y", "b.u"), ("b.y", "c.u")], start_values={"a": {"p": 3.0}}, stop=0.1, step=0.1)
    assert r.values[0].tolist() == [70.0, 7.0, 6.0]  # columns in system order: c.y, b.y, a.y


def test_initialization_settles_a_contracting_algebraic_loop():
    # a.y = 0.5 u + 1, b.y = u, a.u = b.y: fixed point y = 2 (contraction 0.5 per sweep)
    a = FakeComponent("a", inputs=["u"], outputs=["y"], feedthrough=lambda v, t: v.__setitem__("y", 0.5 * v["u"] + 1))
    b = FakeComponent("b", inputs=["u"], outputs=["y"], feedthrough=lambda v, t: v.__setitem__("y", v["u"]))
    r = run([a, b], [("a.y", "b.u"), ("b.y", "a.u")], stop=0.1, step=0.1)
    assert r.error is None
    assert r.column("a.y")[0] == pytest.approx(2.0, rel=1e-11)


def test_initialization_reports_a_loop_that_does_not_settle():
    # a.y = u + 1, b.y = u: every sweep adds 1, no fixed point
    a = FakeComponent("a", inputs=["u"], outputs=["y"], feedthrough=lambda v, t: v.__setitem__("y", v["u"] + 1))
    b = FakeComponent("b", inputs=["u"], outputs=["y"], feedthrough=lambda v, t: v.__setitem__("y", v["u"]))
    r = run([a, b], [("a.y", "b.u"), ("b.y", "a.u")], init_max_iterations=20)
    assert r.error is not None and "did not settle after 20 sweeps" in r.error
    assert "a.y" in r.error and "b.y" in r.error
    assert len(r.time_s) == 0


# -- connections: factor/offset, mappings, static sources ------------------------------------------------------------
def test_factor_and_offset_are_applied():
    # target = factor * source + offset: 1000 * t + 5 (e.g. m -> mm plus an offset)
    a, b = clock("a"), follower("b")
    r = run([a, b], [("a.y", "b.u", 1000.0, 5.0)], algorithm=GS)
    np.testing.assert_allclose(r.column("b.y")[1:], 1000.0 * r.time_s[1:] + 5.0, rtol=1e-14)


def test_integer_and_boolean_mappings():
    def step(v, t, h):
        v["n"], v["b"] = v["n"] + 1, not v["b"]

    src = FakeComponent("src", outputs=["n", "b"], types={"n": VariableType.INTEGER, "b": VariableType.BOOLEAN},
                        step=step)
    dst = FakeComponent("dst", inputs=["n", "b"], types={"n": VariableType.INTEGER, "b": VariableType.BOOLEAN})
    conns = [
        FlatConnection(VariableRef("src", "n"), VariableRef("dst", "n"), type=VariableType.INTEGER, mapping={1: 10}),
        FlatConnection(VariableRef("src", "b"), VariableRef("dst", "b"), type=VariableType.BOOLEAN,
                       mapping={True: False, False: True}),
    ]
    r = run([src, dst], conns, algorithm=GS, stop=0.2, step=0.1, record=("dst.n", "dst.b", "src.n"))
    assert r.column("src.n").tolist() == [0, 1, 2]
    assert r.column("dst.n").tolist() == [0, 10, 2]  # 1 -> 10 by the mapping, 0 and 2 unmapped pass through
    assert r.column("dst.b").tolist() == [1, 0, 1]  # src.b = False, True, False inverted


def test_static_source_is_set_at_initialization_only():
    log: list = []
    a = FakeComponent("a", parameters={"p": 4.0}, log=log)
    b = follower("b", log)
    r = run([a, b], [("a.p", "b.u")], record=("b.y",))
    assert r.column("b.y")[1:].tolist() == [4.0] * 10
    stepping_sets = [e for e in log if e[0] == "b" and e[1] == "set"]
    # initialization sweeps (2: change, then no change) plus the one set after initialization; none per step
    assert len(stepping_sets) <= 3
    assert not [e for e in log if e[0] == "a" and e[1] == "get" and log.index(e) > _first_step(log)]


def _first_step(log):
    return next(i for i, e in enumerate(log) if e[1] == "step")


def test_nothing_is_read_that_nobody_reads_or_records():
    log: list = []
    a = FakeComponent("a", outputs=["y", "unused"], log=log, step=lambda v, t, h: v.__setitem__("y", t + h))
    b = follower("b", log)
    run([a, b], [("a.y", "b.u")], record=("b.y",), stop=0.3, step=0.1, output_interval_s=0.3)
    after = log[_first_step(log):]
    assert all(names == ("y",) for c, call, names in after if c == "a" and call == "get")
    # b.y is recorded: read once per output point only (t = 0.3), not every step
    assert len([1 for c, call, _ in after if c == "b" and call == "get"]) == 1


def test_connection_problems_reported_all_at_once():
    a, b = clock("a"), follower("b")
    conns = [("a.nope", "b.u"), ("a.y", "b.y"), ("x.y", "b.u"), ("a.y", "b.u"), ("b.y", "b.u")]
    with pytest.raises(SspConnectionError) as info:
        run([a, b], conns)
    text = str(info.value)
    assert "a.nope" in text and "causality is 'output'" in text and "no component 'x'" in text
    assert "two sources" in text


def test_unknown_record_name():
    with pytest.raises(OptionError, match="'clock.nope'"):
        run([clock()], record=("clock.nope",))


# -- extrapolation ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("algorithm", [JAC, GS])
def test_linear_extrapolation_sets_the_step_midpoint_of_a_linear_signal(algorithm):
    # source y = t: the ideal constant input over [t_k, t_k+1] is t_k + h/2; linear extrapolation/interpolation
    # gives it exactly from the second step on (the first step has no history: u = t_0 for Jacobi).
    a, b = clock("a"), follower("b")
    r = run([a, b], [("a.y", "b.u")], algorithm=algorithm, extrapolation=Extrapolation.LINEAR)
    mid = r.time_s[:-1] + 0.05
    start = 2 if algorithm is JAC else 1
    np.testing.assert_allclose(r.column("b.y")[start:], mid[start - 1:], atol=1e-14)


@pytest.mark.parametrize("algorithm", [JAC, GS])
def test_quadratic_extrapolation_is_exact_for_a_parabola(algorithm):
    a = FakeComponent("a", outputs=["y"], step=lambda v, t, h: v.__setitem__("y", (t + h) ** 2))
    b = follower("b")
    r = run([a, b], [("a.y", "b.u")], algorithm=algorithm, extrapolation=Extrapolation.QUADRATIC)
    mid = (r.time_s[:-1] + 0.05) ** 2
    np.testing.assert_allclose(r.column("b.y")[4:], mid[3:], atol=1e-14)


def test_extrapolation_per_input_must_name_a_coupled_real_input():
    with pytest.raises(OptionError, match="extrapolation"):
        run([clock("a"), follower("b")], [("a.y", "b.u")], extrapolation_per_input=(("b.y", Extrapolation.LINEAR),))


@pytest.mark.parametrize("algorithm", [JAC, GS])
def test_feedthrough_output_is_read_with_the_end_of_step_input(algorithm):
    # b.y = u at read time (direct feedthrough). With extrapolation the step runs with the midpoint value, but
    # before b.y is read u is set to its t_k+1 estimate, exact for the linear source y = t: b.y(t_k+1) = t_k+1.
    a = clock("a")
    b = FakeComponent("b", inputs=["u"], outputs=["y", "held"], feedthrough=lambda v, t: v.__setitem__("y", v["u"]),
                      step=lambda v, t, h: v.__setitem__("held", v["u"]))
    r = run([a, b], [("a.y", "b.u")], algorithm=algorithm, extrapolation=Extrapolation.LINEAR)
    start = 2 if algorithm is JAC else 1
    np.testing.assert_allclose(r.column("b.y")[start:], r.time_s[start:], atol=1e-14)
    np.testing.assert_allclose(r.column("b.held")[start:], r.time_s[start - 1:-1] + 0.05, atol=1e-14)


def test_grid_with_nonzero_start_time():
    log: list = []
    r = run([clock("c", log)], start=2.0, stop=3.0, step=0.25)
    assert r.time_s.tolist() == [2.0, 2.25, 2.5, 2.75, 3.0]
    assert [d[0] for _, call, d in log if call == "step"] == [2.0, 2.25, 2.5, 2.75]  # t_k = t_start + k h


def test_csv_round_trips(tmp_path):
    r = run([clock()], stop=0.3, step=0.1)
    path = tmp_path / "r.csv"
    r.write_csv(path)
    lines = path.read_text().splitlines()
    assert lines[0] == '"time","clock.y"'
    parsed = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    np.testing.assert_array_equal(parsed[:, 0], r.time_s)  # repr: shortest text that parses back exactly
    np.testing.assert_array_equal(parsed[:, 1], r.column("clock.y"))


def test_start_extrapolation_gives_the_step_start_value_also_under_gauss_seidel():
    # START: u over [t_k, t_k+1] is the source at t_k (= t_k for the clock), although GS has t_k+1 available
    a, b = clock("a"), follower("b")
    r = run([a, b], [("a.y", "b.u")], algorithm=GS, extrapolation_per_input=(("b.u", Extrapolation.START),))
    np.testing.assert_allclose(r.column("b.y")[1:], r.time_s[:-1], atol=1e-15)
