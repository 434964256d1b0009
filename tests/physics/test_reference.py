"""3-DOF reference of the paper (Eq. 13-23): matrices, frequency response, natural frequencies, monolithic solve.

Published numbers are from the issue (derived from the paper's Table 3 with Eq. 13/14, sine road of Eq. 15 with
B0 = 0.5 mm at 0.33 Hz, Sec. 3 of the paper) and from DESIGN.md ("Paper inconsistencies").
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.reference import (
    Coupling,
    LinearCargoParams,
    MonolithicResult,
    MonolithicSettings,
    ThreeDofParams,
    coupling_from,
    fit_sine,
    frequency_response,
    linear_force_law,
    matrices,
    natural_frequencies_hz,
    simulate_monolithic,
    steady_state_amplitude_phase,
)
from cargo_cosim.physics.suspension import QuarterVehicleParams

TABLE3 = ThreeDofParams.paper_table3()
B0_M = 0.5e-3  # road amplitude, paper Sec. 3 / Fig. 12
F_ROAD_HZ = 0.33  # road frequency, paper Sec. 3
BOTH = [Coupling.RECIPROCAL, Coupling.LITERAL]
BOTH_IDS = ["reciprocal", "literal"]


def _sine_road(amplitude_m: float, freq_hz: float):
    w = 2.0 * math.pi * freq_hz
    return (lambda t: amplitude_m * math.sin(w * t)), (lambda t: amplitude_m * w * math.cos(w * t))


# --- matrices ------------------------------------------------------------------------------------------------------


def test_table3_values() -> None:
    p = TABLE3
    assert (p.m1, p.k1, p.c1, p.m2, p.k2, p.c2, p.m3, p.k3, p.c3) == (
        30.0, 400e3, 0.0, 4000.0, 265e3, 4.2e3, 3000.0, 8e4, 1.2e3
    )


def test_literal_matrices_are_eq14_as_printed() -> None:
    M, C, K = matrices(TABLE3, Coupling.LITERAL)
    p = TABLE3
    # Eq. 14 verbatim (c1 = 0 there).
    np.testing.assert_array_equal(M, np.diag([p.m1, p.m2, p.m3]))
    np.testing.assert_array_equal(C, [[p.c2, -p.c2, 0], [-p.c2, p.c2 + p.c3, 0], [0, -p.c3, p.c3]])
    np.testing.assert_array_equal(K, [[p.k1 + p.k2, -p.k2, 0], [-p.k2, p.k2 + p.k3, 0], [0, -p.k3, p.k3]])
    assert not np.array_equal(K, K.T)


def test_reciprocal_matrices_are_symmetric_and_differ_only_in_row2_col3() -> None:
    p = ThreeDofParams(c1=150.0)
    M, C, K = matrices(p, Coupling.RECIPROCAL)
    _, C_lit, K_lit = matrices(p, Coupling.LITERAL)
    np.testing.assert_array_equal(K, K.T)
    np.testing.assert_array_equal(C, C.T)
    assert (K[1, 2], C[1, 2], C[0, 0]) == (-p.k3, -p.c3, p.c1 + p.c2)
    diff = np.argwhere((K != K_lit) | (C != C_lit))
    assert diff.tolist() == [[1, 2]]


def test_vehicle_params_for_each_coupling() -> None:
    # LITERAL row 2 (+k3 z2 + c3 dz2) is a platform-to-ground spring/damper of the quarter vehicle.
    rec = TABLE3.vehicle_params(Coupling.RECIPROCAL)
    lit = TABLE3.vehicle_params("literal")
    assert rec == QuarterVehicleParams()
    assert (lit.k_ground_N_per_m, lit.c_ground_Ns_per_m) == (TABLE3.k3, TABLE3.c3)
    assert TABLE3.cargo_params() == LinearCargoParams()


# --- frequency response ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("coupling", "z3_mm"),
    [(Coupling.RECIPROCAL, 0.7492), (Coupling.LITERAL, 0.4276)],
    ids=BOTH_IDS,
)
def test_cargo_steady_state_amplitude_published(coupling: Coupling, z3_mm: float) -> None:
    # Issue 2 / DESIGN.md: |z3| = 0.7492 mm (reciprocal), 0.4276 mm (literal) for 0.5 mm at 0.33 Hz, within 0.1 %.
    z3 = abs(frequency_response(TABLE3, F_ROAD_HZ, coupling)[2]) * B0_M
    assert z3 * 1e3 == pytest.approx(z3_mm, rel=1e-3)


@pytest.mark.parametrize("coupling", BOTH, ids=BOTH_IDS)
def test_frequency_response_matches_first_order_state_space(coupling: Coupling) -> None:
    # Independent route: first-order form x' = A x + B [z_road, dz_road] with A = [[0, I], [-M^-1 K, -M^-1 C]],
    # H(w) = (i w I - A)^-1 B [1, i w]^T; tire damping c1 switched on so the dz_road path is exercised.
    p = ThreeDofParams(c1=500.0)
    M, C, K = matrices(p, coupling)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ K, -Minv @ C]])
    B = np.zeros((6, 2))
    B[3, 0] = p.k1 / p.m1
    B[3, 1] = p.c1 / p.m1
    freqs = np.array([0.05, 0.33, 0.613, 1.3, 5.0, 23.7, 60.0])
    ours = frequency_response(p, freqs, coupling)
    for i, f in enumerate(freqs):
        w = 2 * np.pi * f
        x = np.linalg.solve(1j * w * np.eye(6) - A, B @ np.array([1.0, 1j * w]))
        np.testing.assert_allclose(ours[i], x[:3], rtol=1e-10)
        np.testing.assert_allclose(1j * w * ours[i], x[3:], rtol=1e-10)


def test_literal_frequency_response_equals_cramer_rule_of_eq18_21() -> None:
    # Eq. 17: Z3 = D3 / D with D from Eq. 18 and D3 from Eq. 21 (Z0 = 1), with Eq. 18's a33 typo "-i w^2 m3"
    # corrected to "-w^2 m3" (Eq. 14 has a plain mass term).
    p = TABLE3
    w = 2 * np.pi * F_ROAD_HZ
    a11 = -(w**2) * p.m1 + 1j * w * p.c2 + p.k1 + p.k2
    a12 = -1j * w * p.c2 - p.k2
    a22 = -(w**2) * p.m2 + 1j * w * (p.c2 + p.c3) + p.k2 + p.k3
    a32 = -1j * w * p.c3 - p.k3
    a33 = -(w**2) * p.m3 + 1j * w * p.c3 + p.k3
    D = np.linalg.det(np.array([[a11, a12, 0], [a12, a22, 0], [0, a32, a33]]))
    D3 = np.linalg.det(np.array([[a11, a12, p.k1], [a12, a22, 0], [0, a32, 0]]))
    assert frequency_response(p, F_ROAD_HZ, Coupling.LITERAL)[2] == pytest.approx(D3 / D, rel=1e-12)


def test_static_response_closed_form() -> None:
    # w -> 0. Reciprocal: only spring differences, everything follows the road (Z = 1). Literal: k3 ties the platform
    # to the ground, so z2 / z_r = k1 k2 / (k1 k2 + k1 k3 + k2 k3) (springs in series), z3 = z2,
    # z1 = (k1 + k2 z2) / (k1 + k2).
    p = TABLE3
    np.testing.assert_allclose(frequency_response(p, 0.0, Coupling.RECIPROCAL), [1, 1, 1], rtol=1e-13)
    z2 = p.k1 * p.k2 / (p.k1 * p.k2 + p.k1 * p.k3 + p.k2 * p.k3)
    z1 = (p.k1 + p.k2 * z2) / (p.k1 + p.k2)
    np.testing.assert_allclose(frequency_response(p, 0.0, Coupling.LITERAL), [z1, z2, z2], rtol=1e-13)


def test_frequency_response_shapes() -> None:
    assert frequency_response(TABLE3, 1.0).shape == (3,)
    assert frequency_response(TABLE3, np.linspace(0, 5, 7)).shape == (7, 3)
    assert frequency_response(TABLE3, np.ones((2, 4))).shape == (2, 4, 3)


# --- natural frequencies ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("coupling", "published_hz"),
    [(Coupling.RECIPROCAL, (0.613, 1.347, 23.71)), (Coupling.LITERAL, (0.822, 1.231, 23.71))],
    ids=BOTH_IDS,
)
def test_natural_frequencies_published(coupling: Coupling, published_hz: tuple[float, ...]) -> None:
    # Issue 2 / DESIGN.md, undamped natural frequencies of Table 3, within 0.1 %.
    np.testing.assert_allclose(natural_frequencies_hz(TABLE3, coupling), published_hz, rtol=1e-3)


@pytest.mark.parametrize("coupling", BOTH, ids=BOTH_IDS)
def test_natural_frequencies_are_roots_of_det_k_minus_w2m(coupling: Coupling) -> None:
    M, _, K = matrices(TABLE3, coupling)
    for f in natural_frequencies_hz(TABLE3, coupling):
        w2 = (2 * np.pi * f) ** 2
        # relative to the determinant's scale at that frequency: product of the diagonal magnitudes
        scale = np.prod(np.abs(np.diag(K)) + w2 * np.diag(M))
        assert abs(np.linalg.det(K - w2 * M)) < 1e-10 * scale


def test_literal_cargo_frequency_is_k3_over_m3() -> None:
    # Literal K is block lower-triangular: one eigenvalue is k3/m3 exactly (cargo on the securing, platform held).
    f_cargo = math.sqrt(TABLE3.k3 / TABLE3.m3) / (2 * math.pi)
    assert natural_frequencies_hz(TABLE3, Coupling.LITERAL)[0] == pytest.approx(f_cargo, rel=1e-12)


# --- sine fit helper -------------------------------------------------------------------------------------------------


def test_fit_sine_recovers_a_known_signal() -> None:
    # A sine with a decaying transient in the first periods: the fit over the last 4 whole periods ignores it.
    f = 0.7
    t = np.linspace(0.0, 20.0, 4001)
    y = 2.5e-3 * np.sin(2 * np.pi * f * t - 1.1) + 1e-4 + 1e-3 * np.exp(-t) * np.cos(9 * t)
    fit = fit_sine(t, y, f, n_periods=4)
    assert fit.amplitude == pytest.approx(2.5e-3, rel=1e-6)
    assert fit.phase_rad == pytest.approx(-1.1, abs=1e-6)
    assert fit.offset == pytest.approx(1e-4, rel=1e-4)
    assert fit.n_periods == 4 and fit.rms_residual < 1e-9
    amp, phase = steady_state_amplitude_phase(t, y, f, n_periods=4)
    assert (amp, phase) == (fit.amplitude, fit.phase_rad)


def test_fit_sine_rejects_bad_input() -> None:
    t = np.linspace(0.0, 3.0, 100)
    with pytest.raises(ParameterError, match="n_periods = 10 .* in \\[1, 3\\]"):
        fit_sine(t, np.sin(t), 1.0, n_periods=10)
    with pytest.raises(ParameterError, match="freq_hz = 0.0 Hz"):
        fit_sine(t, np.sin(t), 0.0)
    with pytest.raises(ParameterError, match="t_s, y"):
        fit_sine(t, np.sin(t)[:-1], 1.0)


# --- monolithic time-domain solution ---------------------------------------------------------------------------------

# Slowest decay of Table 3 (reciprocal, 0.613 Hz mode, damping ratio 0.023): time constant 11.3 s. 40 periods at
# 0.33 Hz (121 s) from rest leave exp(-(121 - 15) / 11.3) ~ 1e-4 of the start-up transient in the 5-period window.
N_PERIODS_TOTAL = 40
N_PERIODS_FIT = 5
SAMPLES_PER_PERIOD = 60


def _steady_state_grid(freq_hz: float) -> np.ndarray:
    period = 1.0 / freq_hz
    t_end = N_PERIODS_TOTAL * period
    window = np.linspace(t_end - N_PERIODS_FIT * period, t_end, N_PERIODS_FIT * SAMPLES_PER_PERIOD + 1)
    return np.concatenate([[0.0], window])


def _run_table3(coupling: Coupling, **kwargs) -> MonolithicResult:
    z, dz = _sine_road(B0_M, F_ROAD_HZ)
    return simulate_monolithic(
        TABLE3.vehicle_params(coupling), TABLE3.cargo_params(), z, dz, _steady_state_grid(F_ROAD_HZ), coupling,
        **kwargs,
    )


@pytest.mark.slow
@pytest.mark.parametrize("coupling", BOTH, ids=BOTH_IDS)
def test_monolithic_steady_state_equals_frequency_response(coupling: Coupling) -> None:
    # Issue 2: the time-domain steady-state amplitude equals the frequency response within 0.5 % (all three DOFs);
    # phase (Eq. 22 convention) within 2e-3 rad; the window is periodic (fit residual < 0.1 % of the amplitude).
    result = _run_table3(coupling)
    H = frequency_response(TABLE3, F_ROAD_HZ, coupling) * B0_M
    for j, z in enumerate((result.z_tire_m, result.z_platform_m, result.z_cargo_m)):
        fit = fit_sine(result.t_s, z, F_ROAD_HZ, n_periods=N_PERIODS_FIT)
        assert fit.amplitude == pytest.approx(abs(H[j]), rel=5e-3)
        assert fit.phase_rad == pytest.approx(np.angle(H[j]), abs=2e-3)
        assert fit.rms_residual < 1e-3 * fit.amplitude
    if coupling is Coupling.RECIPROCAL:
        np.testing.assert_allclose(result.force_on_platform_N, -result.force_on_cargo_N, rtol=0)
    else:
        assert not np.any(result.force_on_platform_N)


def test_monolithic_literal_platform_ignores_the_cargo() -> None:
    # LITERAL: the cargo does not load the platform, so the platform motion cannot depend on m3.
    z, dz = _sine_road(B0_M, 1.2)
    t = np.linspace(0.0, 3.0, 61)
    vehicle = TABLE3.vehicle_params(Coupling.LITERAL)
    light = simulate_monolithic(vehicle, LinearCargoParams(m_cargo_kg=300.0), z, dz, t, Coupling.LITERAL)
    heavy = simulate_monolithic(vehicle, LinearCargoParams(m_cargo_kg=30000.0), z, dz, t, Coupling.LITERAL)
    # equal up to the integrator's tolerance (the adaptive steps differ with m3), the cargo itself very different
    np.testing.assert_allclose(light.z_platform_m, heavy.z_platform_m, rtol=0, atol=1e-7 * B0_M)
    assert np.max(np.abs(light.z_cargo_m - heavy.z_cargo_m)) > 0.1 * B0_M


@pytest.mark.slow
def test_monolithic_uses_the_given_force_law() -> None:
    # A callable securing law replaces k3/c3: twice the stiffness must reproduce the frequency response of k3' = 2 k3.
    stiff = ThreeDofParams(k3=2 * TABLE3.k3)
    result = _run_table3(Coupling.RECIPROCAL, force_on_cargo=linear_force_law(2 * TABLE3.k3, TABLE3.c3),
                         rope_tensions=lambda z_rel, v_rel: [1e4 + z_rel, 2e4 - z_rel])
    expected = abs(frequency_response(stiff, F_ROAD_HZ)[2]) * B0_M
    amplitude, _ = steady_state_amplitude_phase(result.t_s, result.z_cargo_m, F_ROAD_HZ, n_periods=N_PERIODS_FIT)
    assert amplitude == pytest.approx(expected, rel=5e-3)
    assert result.rope_tensions_N.shape == (result.t_s.size, 2)
    np.testing.assert_allclose(result.rope_tensions_N[:, 0], 1e4 + result.z_rel_m, rtol=1e-15)


@pytest.mark.slow
def test_monolithic_nonlinear_rope_securing_matches_its_linearisation() -> None:
    # The securing engineer's tension-only rope law (CargoVerticalParams ROPES, taken by default). The cargo moves
    # < 0.1 mm against ~0.9 m ropes (geometric nonlinearity ~1e-4), so the steady state equals the frequency
    # response with k3 = -dF/dz_rel (central difference) and the same c3, within 0.5 %. Slowest mode of that
    # system: 0.757 Hz, damping ratio ~0.05 (platform + cargo on the suspension), time constant ~4 s << 121 s.
    from cargo_cosim.physics.cargo_vertical import CargoVerticalParams, StiffnessModel, securing_force_on_cargo_N

    cargo = CargoVerticalParams(stiffness_model=StiffnessModel.ROPES)
    h = 1e-6
    k_small_signal = -(securing_force_on_cargo_N(cargo, h, 0.0) - securing_force_on_cargo_N(cargo, -h, 0.0)) / (2 * h)
    z, dz = _sine_road(B0_M, F_ROAD_HZ)
    result = simulate_monolithic(QuarterVehicleParams(), cargo, z, dz, _steady_state_grid(F_ROAD_HZ))
    linear = ThreeDofParams(k3=k_small_signal, c3=cargo.c_securing_Ns_per_m)
    expected = frequency_response(linear, F_ROAD_HZ) * B0_M
    for j, zj in enumerate((result.z_tire_m, result.z_platform_m, result.z_cargo_m)):
        fit = fit_sine(result.t_s, zj, F_ROAD_HZ, n_periods=N_PERIODS_FIT)
        assert fit.amplitude == pytest.approx(abs(expected[j]), rel=5e-3)
        assert fit.rms_residual < 1e-3 * fit.amplitude
    rel = fit_sine(result.t_s, result.z_rel_m, F_ROAD_HZ, n_periods=N_PERIODS_FIT)
    assert rel.amplitude == pytest.approx(abs(expected[2] - expected[1]), rel=5e-3)


def test_monolithic_equivalent_cargo_vertical_params_equals_linear_cargo() -> None:
    from cargo_cosim.physics.cargo_vertical import CargoVerticalParams

    z, dz = _sine_road(B0_M, 1.0)
    t = np.linspace(0.0, 2.0, 41)
    a = simulate_monolithic(QuarterVehicleParams(), CargoVerticalParams(), z, dz, t)
    b = simulate_monolithic(QuarterVehicleParams(), LinearCargoParams(), z, dz, t)
    np.testing.assert_allclose(a.z_cargo_m, b.z_cargo_m, rtol=1e-12, atol=1e-18)


def test_monolithic_kinetic_energy_eq27() -> None:
    z, dz = _sine_road(B0_M, 1.0)
    r = simulate_monolithic(QuarterVehicleParams(), LinearCargoParams(), z, dz, np.linspace(0.0, 1.0, 11))
    e = r.kinetic_energy_J(30.0, 4000.0, 3000.0)
    expected = 0.5 * (30.0 * r.v_tire_m_per_s**2 + 4000.0 * r.v_platform_m_per_s**2 + 3000.0 * r.v_cargo_m_per_s**2)
    np.testing.assert_allclose(e, expected, rtol=1e-15)
    assert e[0] == 0.0 and e[-1] > 0.0


# --- bad input -------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["m1", "k1", "m2", "k2", "m3", "k3"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan])
def test_three_dof_rejects_non_positive(name: str, value: float) -> None:
    with pytest.raises(ParameterError, match=rf"{name} = .* must be > 0"):
        ThreeDofParams(**{name: value})


@pytest.mark.parametrize("name", ["c1", "c2", "c3"])
def test_three_dof_rejects_negative_damping(name: str) -> None:
    with pytest.raises(ParameterError, match=rf"{name} = -1.0 N s/m is not allowed: must be >= 0"):
        ThreeDofParams(**{name: -1.0})


def test_linear_cargo_rejects_bad_values() -> None:
    with pytest.raises(ParameterError, match="m_cargo_kg = -3.0 kg"):
        LinearCargoParams(m_cargo_kg=-3.0)
    with pytest.raises(ParameterError, match="c_securing_Ns_per_m = -1.0"):
        LinearCargoParams(c_securing_Ns_per_m=-1.0)


@pytest.mark.parametrize("value", ["bogus", 2, 1.0, None])
def test_unknown_coupling(value: object) -> None:
    with pytest.raises(ParameterError, match="coupling = .* one of RECIPROCAL \\(0\\), LITERAL \\(1\\)"):
        coupling_from(value)
    assert coupling_from("Literal") is Coupling.LITERAL and coupling_from(0) is Coupling.RECIPROCAL


def test_frequency_rejects_negative() -> None:
    with pytest.raises(ParameterError, match="freq_hz = -1.0 Hz"):
        frequency_response(TABLE3, -1.0)


def test_monolithic_rejects_bad_input() -> None:
    z, dz = _sine_road(B0_M, 1.0)
    v, c = QuarterVehicleParams(), LinearCargoParams()
    with pytest.raises(ParameterError, match="t_eval = .* strictly increasing"):
        simulate_monolithic(v, c, z, dz, [0.0, 1.0, 1.0])
    with pytest.raises(ParameterError, match="t_eval = .* at least 2"):
        simulate_monolithic(v, c, z, dz, [0.0])
    with pytest.raises(ParameterError, match="x0 = .* 6 finite numbers"):
        simulate_monolithic(v, c, z, dz, [0.0, 1.0], x0=np.zeros(4))
    with pytest.raises(ParameterError, match="vehicle = .* QuarterVehicleParams"):
        simulate_monolithic(TABLE3, c, z, dz, [0.0, 1.0])  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="force_on_cargo = .* callable"):
        simulate_monolithic(v, c, z, dz, [0.0, 1.0], force_on_cargo=8e4)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="method = 'Euler'"):
        MonolithicSettings(method="Euler")
