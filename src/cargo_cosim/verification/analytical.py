"""Check 1, analytical: run_ssp under the sine road against the 3-DOF frequency response.

Reference: under ``z_road = B0 sin(w t)`` (Eq. 15) the steady state of Eq. 13 is ``z_j = |Z_j| B0 sin(w t +
arg Z_j)`` with ``Z = (-w^2 M + i w C + K)^-1 [k1 + i w c1, 0, 0]^T`` (Eq. 16-22;
:func:`cargo_cosim.physics.reference.frequency_response`), for the consistent (RECIPROCAL) coupling of
``SystemStructure.ssd`` and the paper's literal Eq. 13 (LITERAL) of the ``literal-eq13`` variant.

Measurement: the run starts from rest, so the record is steady state plus the free response. Instead of waiting
for the least-damped mode (the cargo on k3/c3, tau = 5 s) to die out, the fit removes it: over the window it
fits, by linear least squares,

    y(t) = a sin(w t) + b cos(w t) + offset + sum_m e^(-s_m t) (p_m sin(w_m t) + q_m cos(w_m t))

with the system's own damped modes ``-s_m +- i w_m`` (eigenvalues of the first-order form of M, C, K) as known
basis functions; amplitude = hypot(a, b), phase = atan2(b, a). The response frequency is the ``w`` that
minimises the residual of the same model (bounded scalar search around the excitation).

Tolerances. The co-simulation holds every coupled value over a step (zero-order hold), which delays a
sine by h/2 per held connection: the phase of the vehicle (one connection from the road) shifts by w h / 2, the
cargo (two) by w h; Jacobi lags, Gauss-Seidel (consumers see t_(k+1) values) leads. Measured at h = 1 ms,
0.33 Hz: 1.04e-3 rad and 2.07e-3 rad exactly for the literal variant (no feedback), up to 2.7e-3 rad for the
cargo with the consistent coupling (1.3 w h; the F_cargo feedback adds its own delay). Tolerance: 2 w h
(4.1e-3 rad at 1 ms). The same hold changes the amplitude only at second order in w h and through the feedback: measured
<= 5e-5 relative at 1 ms; tolerance 5e-4. Frequency: 1e-4 relative (a linear time-invariant system answers at
the excitation frequency exactly; measured < 1e-6).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import minimize_scalar

from ..master import Algorithm, SimulationResult
from ..physics.reference import Coupling, ThreeDofParams, frequency_response, matrices
from .common import ALGORITHM_LABEL, component_values, load, run_ours, three_dof_params
from .rows import CheckRow, abs_row, rel_row

CHECK = "analytical"
AMPLITUDE_REL_TOL = 5e-4
PHASE_TOL_FACTOR = 2.0  # x w h, see the module docstring
FREQUENCY_REL_TOL = 1e-4
FIT_PERIODS = 10
VARIANTS = {None: Coupling.RECIPROCAL, "literal-eq13": Coupling.LITERAL}
SIGNALS = (("vehicle.z_tire", 0, "z_tire"), ("vehicle.z_platform", 1, "z_platform"), ("cargo.z_cargo", 2, "z_cargo"))


def damped_modes(params: ThreeDofParams, coupling: Coupling) -> List[Tuple[float, float]]:
    """``(s, w_d)`` (1/s, rad/s) of every mode: eigenvalues ``-s +- i w_d`` of ``[[0, I], [-M^-1 K, -M^-1 C]]``;
    an overdamped (real) eigenvalue appears as ``(s, 0)``."""
    M, C, K = matrices(params, coupling)
    minv = np.linalg.inv(M)
    a = np.block([[np.zeros((3, 3)), np.eye(3)], [-minv @ K, -minv @ C]])
    modes = []
    for lam in np.linalg.eigvals(a):
        if lam.imag < -1e-12:
            continue
        modes.append((float(-lam.real), float(abs(lam.imag)) if lam.imag > 1e-12 else 0.0))
    return modes


def _design(t: np.ndarray, omega: float, modes: Sequence[Tuple[float, float]], t_ref: float) -> np.ndarray:
    columns = [np.sin(omega * t), np.cos(omega * t), np.ones_like(t)]
    for s, wd in modes:
        decay = np.exp(-s * (t - t_ref))
        # A mode decayed below 1e-14 of its start over the window adds nothing but ill-conditioning.
        if decay[0] < 1e-14 * max(decay[-1], 1e-300) or np.max(decay) < 1e-14:
            continue
        if wd > 0.0:
            columns += [decay * np.sin(wd * t), decay * np.cos(wd * t)]
        else:
            columns.append(decay)
    return np.column_stack(columns)


@dataclass(frozen=True)
class SteadyFit:
    amplitude: float
    phase_rad: float
    rms_residual: float


def fit_steady_state(t_s: np.ndarray, y: np.ndarray, freq_hz: float, modes: Sequence[Tuple[float, float]],
                     n_periods: int = FIT_PERIODS) -> SteadyFit:
    """Least-squares steady-state sine (plus the known free modes) over the last ``n_periods`` whole periods."""
    t, yy = np.asarray(t_s, float), np.asarray(y, float)
    window = t >= t[-1] - n_periods / freq_hz - 1e-9
    if np.count_nonzero(window) < 20:
        raise ValueError(f"record of {t[-1] - t[0]:g} s holds fewer samples than needed for {n_periods} periods")
    tw, yw = t[window], yy[window]
    design = _design(tw, 2.0 * np.pi * freq_hz, modes, tw[0])
    coef, *_ = np.linalg.lstsq(design, yw, rcond=None)
    residual = yw - design @ coef
    return SteadyFit(float(np.hypot(coef[0], coef[1])), float(np.arctan2(coef[1], coef[0])),
                     float(np.sqrt(np.mean(residual**2))))


def estimate_frequency_hz(t_s: np.ndarray, y: np.ndarray, guess_hz: float, modes: Sequence[Tuple[float, float]],
                          n_periods: int = FIT_PERIODS) -> float:
    """Frequency (Hz) of the steady-state sine that best fits the record (within +-2 % of ``guess_hz``)."""
    t, yy = np.asarray(t_s, float), np.asarray(y, float)
    window = t >= t[-1] - n_periods / guess_hz - 1e-9
    tw, yw = t[window], yy[window]

    def residual(f: float) -> float:
        design = _design(tw, 2.0 * np.pi * f, modes, tw[0])
        coef, *_ = np.linalg.lstsq(design, yw, rcond=None)
        return float(np.sum((yw - design @ coef) ** 2))

    best = minimize_scalar(residual, bounds=(0.98 * guess_hz, 1.02 * guess_hz), method="bounded",
                           options={"xatol": 1e-9 * guess_hz})
    return float(best.x)


def wrap_rad(angle: float) -> float:
    return float((angle + np.pi) % (2.0 * np.pi) - np.pi)


@dataclass(frozen=True)
class AnalyticalOutcome:
    rows: List[CheckRow]
    result: SimulationResult
    variant: Optional[str]
    freq_hz: float
    amplitude_m: float


def sine_road_frequency_hz(system) -> Tuple[float, float]:
    """(f, B0) of the system's sine road: f = speed / wavelength (Eq. 15), B0 = amplitude; error if not a sine."""
    road = component_values(system, "road")
    if int(road.get("profile", 0)) != 0:
        raise ValueError(f"road.profile = {road.get('profile')}: the analytical check needs the sine road (0)")
    return float(road["speed"]) / float(road["wavelength"]), float(road["amplitude"])


def analytical_check(ssp_path: Path, *, variant: Optional[str] = None, algorithm: Algorithm = Algorithm.JACOBI,
                     step_size_s: Optional[float] = None, stop_time_s: Optional[float] = 40.0,
                     tool: str = "run_ssp") -> AnalyticalOutcome:
    """Rows for amplitude, phase of z_tire, z_platform, z_cargo and the response frequency of z_cargo."""
    system = load(ssp_path, variant=variant, parameter_set="paper-sine")
    coupling = VARIANTS[variant]
    params = three_dof_params(system)
    f_hz, b0_m = sine_road_frequency_hz(system)
    result = run_ours(system, algorithm=algorithm, step_size_s=step_size_s, stop_time_s=stop_time_s)
    response = frequency_response(params, f_hz, coupling)
    modes = damped_modes(params, coupling)
    t = result.time_s
    label = f"{tool} {ALGORITHM_LABEL[algorithm]} h={result.step_size_s * 1e3:g} ms"
    name = "literal Eq. 13" if coupling is Coupling.LITERAL else "consistent coupling"
    h = result.step_size_s
    phase_tol = PHASE_TOL_FACTOR * 2.0 * np.pi * f_hz * h
    rows: List[CheckRow] = []
    for column, j, short in SIGNALS:
        fit = fit_steady_state(t, result.column(column), f_hz, modes)
        ref_amp = float(abs(response[j])) * b0_m
        ref_phase = float(np.angle(response[j]))
        rows.append(rel_row(CHECK, label, f"{name}: amplitude {short}", fit.amplitude, ref_amp, AMPLITUDE_REL_TOL,
                            "m", "|Z_j| B0 from Eq. 16; coupling hold, measured <= 5e-5 at 1 ms"))
        err = abs(wrap_rad(fit.phase_rad - ref_phase))
        row = abs_row(CHECK, label, f"{name}: phase {short}", fit.phase_rad, ref_phase, phase_tol, "rad",
                      "arg Z_j from Eq. 16 (wrapped); tolerance 2 w h: the hold delays h/2 per connection")
        rows.append(CheckRow(**{**row.as_dict(), "error": err, "passed": err <= phase_tol}))
    f_est = estimate_frequency_hz(t, result.column("cargo.z_cargo"), f_hz, modes)
    rows.append(rel_row(CHECK, label, f"{name}: response frequency z_cargo", f_est, f_hz, FREQUENCY_REL_TOL, "Hz",
                        "LTI system answers at the excitation frequency v/lambda (Eq. 15); paper: 0.332 Hz"))
    return AnalyticalOutcome(rows=rows, result=result, variant=variant, freq_hz=f_hz, amplitude_m=b0_m)
