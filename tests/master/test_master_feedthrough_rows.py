"""A recorded row holds every value as at its time, outputs with direct feedthrough included.

DESIGN.md "Master semantics": "Results: a row at t_start and at every output point up to and including t_stop,
values as at that time." An output that depends on an input (FMI 2.0.4 ModelStructure, ``<Outputs>``
dependencies) is only "as at t_k" once the inputs of t_k are set: the coupling read right after doStep still
sees the inputs of the step just done (libcosim and FMPy record that stale value). These tests pin that the row
at t_k is consistent with the inputs that hold at t_k -- the connected sources' values at t_k after the
connection's ``factor * source + offset`` -- exactly (no extrapolation estimate), in Jacobi and Gauss-Seidel,
at every output interval, and that the extra reads neither cost more than one get (plus one set where the
regular set holds estimates) per output point nor change the coupling itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from cargo_cosim.master import Algorithm, Extrapolation, FeedthroughRows, SimulationSettings, simulate

from support.fake_components import FakeComponent, clock, flat_system

JAC, GS = Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL
FACTOR, OFFSET = 1000.0, 5.0  # the connection's transformation (e.g. m -> mm plus an offset)


def gain(name: str = "ft", log=None) -> FakeComponent:
    """Direct feedthrough ``y = 2 u`` (ModelStructure: y depends on u), recomputed on every read."""

    def feedthrough(v, t):
        v["y"] = 2.0 * v["u"]

    return FakeComponent(name, inputs=["u"], outputs=["y"], feedthrough=feedthrough, depends={"y": ("u",)}, log=log)


def run(components, connections, **settings):
    kw = {k: settings.pop(k) for k in ("start", "stop", "step") if k in settings}
    return simulate(flat_system(components, connections, **kw), SimulationSettings(**settings), components=components)


@pytest.mark.parametrize("algorithm", [JAC, GS])
@pytest.mark.parametrize("extrapolation", [Extrapolation.NONE, Extrapolation.LINEAR, Extrapolation.QUADRATIC])
@pytest.mark.parametrize("output_interval", [None, 0.3])
def test_feedthrough_output_at_t_k_uses_the_source_at_t_k(algorithm, extrapolation, output_interval):
    # source: the ramp y(t_k) = t_k; ft.u(t_k) = 1000 t_k + 5, so ft.y(t_k) must be 2 (1000 t_k + 5) at every row.
    # Before the fix, Jacobi recorded 2 (1000 t_(k-1) + 5) (the input of the step just done), and with
    # extrapolation the midpoint estimate 2 (1000 (t_k + h/2) + 5).
    src, ft = clock("src"), gain()
    r = run([src, ft], [("src.y", "ft.u", FACTOR, OFFSET)], algorithm=algorithm, extrapolation=extrapolation,
            output_interval_s=output_interval, stop=1.2, step=0.1, record=("src.y", "ft.u", "ft.y"))
    assert r.error is None
    expected_t = np.round(np.arange(0.0, 1.2 + 1e-9, output_interval or 0.1), 12)
    np.testing.assert_allclose(r.time_s, expected_t, rtol=0, atol=1e-12)
    # 1e-14 relative: t_k + h (the source's time) and t_start + k h (the row's time) may differ by an ulp
    np.testing.assert_allclose(r.column("src.y"), r.time_s, rtol=0, atol=1e-14)
    np.testing.assert_allclose(r.column("ft.u"), FACTOR * r.column("src.y") + OFFSET, rtol=1e-15)
    np.testing.assert_allclose(r.column("ft.y"), 2.0 * (FACTOR * r.column("src.y") + OFFSET), rtol=1e-15)


@pytest.mark.parametrize("extrapolation", [Extrapolation.NONE, Extrapolation.LINEAR])
def test_gauss_seidel_delayed_feedthrough_input_is_set_before_the_row_is_read(extrapolation):
    # A loop ft <-> src declared ft first: Gauss-Seidel steps ft before src, so ft's input is the delayed one
    # (src's t_k value only exists after src has stepped). The row at t_k must still show ft.y = 2 src.y(t_k).
    ft = gain()
    src = FakeComponent("src", inputs=["w"], outputs=["y"], step=lambda v, t, h: v.__setitem__("y", t + h),
                        depends={"y": ()})
    r = run([ft, src], [("src.y", "ft.u"), ("ft.y", "src.w")], algorithm=GS, extrapolation=extrapolation,
            stop=1.0, step=0.1, record=("src.y", "ft.y"))
    assert r.error is None and r.step_order == ("ft", "src")
    np.testing.assert_allclose(r.column("src.y"), r.time_s, rtol=0, atol=1e-14)
    np.testing.assert_allclose(r.column("ft.y"), 2.0 * r.column("src.y"), rtol=1e-15)


def _stepping(log):
    first = next(i for i, e in enumerate(log) if e[1] == "step")
    return [(c, call) for c, call, _ in log[first:] if call in ("step", "get", "set")]


@pytest.mark.parametrize("algorithm, extrapolation, late_gets, late_sets", [
    (JAC, Extrapolation.NONE, 2, 0),  # the regular set already holds the t_k values: one get per output point
    (JAC, Extrapolation.LINEAR, 2, 2),  # the regular set holds midpoint estimates: one exact set + get per point
    (GS, Extrapolation.NONE, 0, 0),  # producer first: ft's regular read after its doStep is already as at t_k
])
def test_extra_calls_only_at_output_points_and_only_for_feedthrough(algorithm, extrapolation, late_gets, late_sets):
    # 4 steps, rows at t = 0.2 and 0.4. ft.y is recorded only (nobody reads it for coupling); the follower's y
    # is a state (depends on nothing), so it is read with its regular get and never late.
    log: list = []
    src, ft = clock("src", log), gain("ft", log)
    fol = FakeComponent("fol", inputs=["u"], outputs=["y"], step=lambda v, t, h: v.__setitem__("y", v["u"]),
                        depends={"y": ()}, log=log)
    r = run([src, ft, fol], [("src.y", "ft.u"), ("src.y", "fol.u")], algorithm=algorithm,
            extrapolation=extrapolation, stop=0.4, step=0.1, output_interval_s=0.2, record=("ft.y", "fol.y"))
    assert r.error is None
    calls = _stepping(log)
    assert calls.count(("ft", "get")) == (late_gets if algorithm is JAC else 2)
    assert calls.count(("ft", "set")) == 4 + late_sets
    assert calls.count(("fol", "get")) == 2 and calls.count(("fol", "set")) == 4
    assert calls.count(("src", "get")) == 4
    if algorithm is JAC:  # the late get follows ft's set of the output point (and precedes the next doStep)
        ft_calls = [call for c, call in calls if c == "ft"]
        per_step = ["step", "set"]
        late = ["set", "get", "set"] if late_sets else ["set", "get"]
        assert ft_calls == per_step + ["step"] + late + per_step + ["step"] + late


@pytest.mark.parametrize("algorithm", [JAC, GS])
@pytest.mark.parametrize("extrapolation", [Extrapolation.NONE, Extrapolation.LINEAR])
def test_late_reads_do_not_change_the_coupling(algorithm, extrapolation):
    # A feedback loop through the feedthrough: x' = 1 - y, y = 2 u, u = x (explicit Euler in the fake). The
    # coupling must not depend on where the rows are: rows every 3rd step equal every row's values there.
    def make():
        osc = FakeComponent("osc", inputs=["w"], outputs=["x"], depends={"x": ()},
                            step=lambda v, t, h: v.__setitem__("x", v["x"] + h * (1.0 - v["w"])))
        return [osc, gain()]

    conns = [("osc.x", "ft.u"), ("ft.y", "osc.w")]
    common = dict(algorithm=algorithm, extrapolation=extrapolation, stop=1.2, step=0.05, record=("osc.x", "ft.y"))
    every = run(make(), conns, **common)
    sparse = run(make(), conns, output_interval_s=0.15, **common)
    assert every.error is None and sparse.error is None
    np.testing.assert_array_equal(sparse.values, every.values[::3])
    assert np.ptp(every.column("osc.x")) > 0.1  # the loop moves
    np.testing.assert_allclose(every.column("ft.y"), 2.0 * every.column("osc.x"), rtol=1e-15)


# -- the real system ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("parameter_set", ["paper-sine", "ropes-class-E-60kmh"])
@pytest.mark.parametrize("algorithm, extrapolation", [
    (JAC, Extrapolation.NONE), (GS, Extrapolation.NONE), (JAC, Extrapolation.LINEAR), (GS, Extrapolation.QUADRATIC),
])
def test_cargo_force_in_a_row_is_the_securing_reaction_of_that_row(cargo_ssp, parameter_set, algorithm, extrapolation):
    # cargo.F_platform = -F_securing(z_cargo - z_platform, v_cargo - v_platform) (physics/cargo_vertical.py, the
    # reaction on the platform, + up) with the platform values the vehicle has at the same t_k. The FMU evaluates
    # the same function of the same doubles, so 1e-12 relative (to the run's largest force) is rounding only.
    from cargo_cosim.physics.cargo_vertical import securing_force_on_cargo_N
    from cargo_cosim.ssp import load_system
    from cargo_cosim.verification.common import cargo_setup

    system = load_system(cargo_ssp, parameter_set=parameter_set)
    names = ("cargo.F_platform", "cargo.z_cargo", "cargo.v_cargo", "vehicle.z_platform", "vehicle.v_platform")
    r = simulate(system, SimulationSettings(stop_time_s=0.3, algorithm=algorithm, extrapolation=extrapolation,
                                            record=names))
    assert r.error is None
    params = cargo_setup(system).params
    f, zc, vc, zp, vp = (r.column(n) for n in names)
    expected = np.array([-securing_force_on_cargo_N(params, a - b, c - d) for a, b, c, d in zip(zc, zp, vc, vp)])
    scale = float(np.max(np.abs(expected)))
    assert scale > 0.0
    np.testing.assert_allclose(f, expected, rtol=1e-12, atol=1e-12 * scale)


# -- FeedthroughRows.STALE: the libcosim/FMPy convention, one get per FMU per output point -------------------------
@pytest.mark.parametrize("extrapolation", [Extrapolation.NONE, Extrapolation.LINEAR])
def test_stale_rows_read_each_component_once_per_output_point(extrapolation):
    # The Jacobi case above with late reads (2 late gets, and 2 late sets with LINEAR) now has no late get: ft.y is
    # taken from the coupling read, i.e. computed with the input of the step just done, 2 (1000 t_(k-1) + 5). With
    # LINEAR the end-of-step correction (the t_k estimate set before the read, at output points) stays.
    log: list = []
    src, ft = clock("src", log), gain("ft", log)
    fol = FakeComponent("fol", inputs=["u"], outputs=["y"], step=lambda v, t, h: v.__setitem__("y", v["u"]),
                        depends={"y": ()}, log=log)
    r = run([src, ft, fol], [("src.y", "ft.u", FACTOR, OFFSET), ("src.y", "fol.u")], algorithm=JAC,
            extrapolation=extrapolation, stop=0.4, step=0.1, output_interval_s=0.2, record=("src.y", "ft.y", "fol.y"),
            feedthrough_rows=FeedthroughRows.STALE)
    assert r.error is None
    calls = _stepping(log)
    assert calls.count(("ft", "get")) == 2  # one get per output point
    assert calls.count(("ft", "set")) == 4 + (2 if extrapolation is Extrapolation.LINEAR else 0)
    if extrapolation is Extrapolation.NONE:  # the input of the step just done: the source one step back
        np.testing.assert_allclose(r.column("ft.y")[1:], 2.0 * (FACTOR * (r.column("src.y")[1:] - 0.1) + OFFSET),
                                   rtol=1e-12)


def test_stale_rows_on_the_cargo_system_are_our_rows_rebuilt_stale(cargo_ssp):
    # Jacobi without extrapolation (as the cross-tool checks): the stale rows equal our exact rows rebuilt as
    # libcosim records them (verification.feedthrough.stale_feedthrough), all other columns unchanged.
    from cargo_cosim.ssp import load_system
    from cargo_cosim.verification.feedthrough import stale_feedthrough

    system = load_system(cargo_ssp, parameter_set="ropes-class-E-60kmh")
    common = dict(stop_time_s=0.5, step_size_s=1e-3, algorithm=JAC, extrapolation=Extrapolation.NONE,
                  snapshot=("cargo.strength",))
    exact = simulate(system, SimulationSettings(**common))
    stale = simulate(system, SimulationSettings(feedthrough_rows=FeedthroughRows.STALE, **common))
    assert exact.error is None and stale.error is None and exact.names == stale.names
    rebuilt = stale_feedthrough(system, exact)
    strength = exact.snapshot["cargo.strength"]
    tensions = np.column_stack([rebuilt[f"cargo.tension_{i}"] for i in range(1, 7)])
    rebuilt["cargo.slack"] = (tensions.min(axis=1) <= 0.0).astype(float)  # the flags follow the stale tensions
    rebuilt["cargo.overload"] = (rebuilt["cargo.tension_max"] > strength).astype(float)
    for name in exact.names:
        if name in rebuilt:
            np.testing.assert_allclose(stale.column(name), rebuilt[name], rtol=1e-9, atol=1e-9, err_msg=name)
        else:
            np.testing.assert_array_equal(stale.column(name), exact.column(name), err_msg=name)
    assert np.max(np.abs(stale.column("cargo.F_platform") - exact.column("cargo.F_platform"))) > 1.0  # it differs
