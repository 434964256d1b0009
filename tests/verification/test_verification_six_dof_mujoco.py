"""Section 9 of `cargo-cosim verify` (issue 17): the 6-DOF cargo against the same cargo rebuilt in MuJoCo."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco", reason="MuJoCo is an optional extra (pip install 'cargo-cosim[mujoco]')")

from cargo_cosim.physics import cargo6dof_analysis as an
from cargo_cosim.physics.cargo6dof_model import Cargo6Dof
from cargo_cosim.physics.cargo6dof_params import Cargo6DofParams, make_inputs
from cargo_cosim.verification.mujoco_cargo import MujocoCargo, calibrate_contact, mjcf
from cargo_cosim.verification.six_dof_mujoco import compare, params_from_fmu


@pytest.fixture(scope="module")
def params() -> Cargo6DofParams:
    return Cargo6DofParams(g_m_per_s2=9.8)


def test_mujoco_cargo_is_built_from_the_parameter_table(params):
    """Mass, inertia, six tendons with EA / L0 and the tension-only dead band, mu, the calibrated contact."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(mjcf(params))
    cargo = Cargo6Dof(params)
    assert model.body_mass[1] == params.m_cargo_kg
    assert model.body_inertia[1] == pytest.approx(params.principal_inertia_kg_m2, rel=1e-12)
    assert model.ntendon == 6
    assert model.tendon_stiffness == pytest.approx(cargo.model.axial_stiffness_N_per_m, rel=1e-12)
    l0, rope = cargo.model.rest_lengths_m, params.rope
    assert model.tendon_lengthspring[:, 1] == pytest.approx(l0 * (1.0 - rope.pretension_N / rope.EA_N), rel=1e-12)
    assert model.geom_friction[1, 0] == params.friction_coefficient
    # MuJoCo's force per corner penetration at rest is the FMU's k_j (3.75e8 N/m) after the calibration
    scale = calibrate_contact(params)
    assert scale == pytest.approx(0.99 / 3000.0, rel=1e-6)  # (1 - d) A_ii, A_ii = 1 / m for a corner's normal


@pytest.mark.slow
def test_mujoco_alone_rests_and_slides_where_the_physics_does(params):
    """MuJoCo from the nominal pose finds the physics' static equilibrium (tensions 1e-4, normal force 1e-6 once the
    bounce has died: 0.3 s with raised contact damping, 0.2 s without) and a
    15 m/s^3 braking ramp makes every contact reach its cone within 0.5 % of the physics' a*."""
    cargo = Cargo6Dof(params)
    x = cargo.initial_state()
    out = cargo.outputs(x, make_inputs())
    mj = MujocoCargo(params)
    com = params.geometry.nominal_position_m + cargo.model.com_in_cargo_frame_m
    mj.reset(com, np.array([1.0, 0.0, 0.0, 0.0]))
    mj.set_load()
    mj.settle(0.3)
    mj.step(0.2)
    assert mj.tensions_N() == pytest.approx(out.rope_tensions_N, rel=1e-4)
    assert mj.contact_state().normal_N.sum() == pytest.approx(out.normal_force_total_N, rel=1e-6)
    assert not mj.contact_state().sliding
    a_star = an.sliding_onset_acceleration_m_per_s2(cargo, np.array([-1.0, 0.0, 0.0]))
    onset = None
    for k in range(900):
        mj.set_load(-15.0 * k * 1e-3)
        mj.step(1e-3)
        if mj.contact_state().sliding:
            onset = 15.0 * k * 1e-3
            break
    assert onset == pytest.approx(a_star, rel=0.005)


def test_params_from_fmu_are_the_fmus_own(system_ssp):
    """The parameter table that MuJoCo is built from gives the FMU's calculated onset (a_sliding_longitudinal)."""
    from fmpy import simulate_fmu

    from cargo_cosim.ssp import load_system

    cargo = load_system(system_ssp, variant="braking-0p8g-6dof").component("cargo")
    params = params_from_fmu(cargo.fmu_path, cargo.start_values)
    res = simulate_fmu(str(cargo.fmu_path), stop_time=1e-3, step_size=1e-3, start_values=dict(cargo.start_values),
                       output=["a_sliding_longitudinal", "tension_1"])
    a_star = an.sliding_onset_acceleration_m_per_s2(Cargo6Dof(params), np.array([-1.0, 0.0, 0.0]))
    assert res["a_sliding_longitudinal"][0] == pytest.approx(a_star, rel=1e-12)


def test_short_comparison_rest_fast_ramp_and_braking(system_ssp):
    """Short form of the section (``cargo-cosim verify`` runs all five cases): rest, the fast ramp and the 0.8 g
    braking (0.5 s hold), both engines, every row within the issue's tolerance."""
    outcome = compare(system_ssp, quick=True, only=("fast ramp", "braking 0.8 g"))
    assert set(outcome.runs) == {"rest", "fast ramp", "braking 0.8 g"}
    quantities = [r.quantity for r in outcome.rows]
    assert quantities[:7] == [f"rest: tension_{i}" for i in range(1, 7)] + ["rest: deck normal force"]
    assert "fast ramp: sliding onset (braking deceleration)" in quantities
    assert "fast ramp: sliding displacement after the onset" in quantities
    assert "braking 0.8 g: tension_1 change from rest" in quantities
    for row in outcome.rows:
        assert row.passed, row
    from cargo_cosim.report.readme import six_dof_mujoco_table

    table = six_dof_mujoco_table(outcome.rows, ["head"]).splitlines()
    assert table[0] == "head" and table[2].startswith("| quantity | CargoSecuring6DOF | MuJoCo")
    assert len(table) == 4 + len(outcome.rows) and all(line.endswith("| yes |") for line in table[4:])
    assert "11.912 m/s2 (a_sliding_longitudinal)" in "".join(table)  # the FMU-vs-a* rows name their reference
