"""Analytical references of the paper's 3-DOF vehicle-cargo model (Eq. 13-23) and the monolithic solution.

Frequency response (Eq. 16, solved as a complex linear system instead of the transcribed Cramer determinants of
Eq. 17-21, which contain typos such as ``-i w^2 m3`` in Eq. 18)::

    (-w^2 M + i w C + K) Z = [k1 + i w c1, 0, 0]^T Z0

so ``Z / Z0`` per 1 m of road, and in steady state under ``z_road = Z0 sin(w t)`` (Eq. 15)
``z_j(t) = |Z_j| Z0 sin(w t + arg Z_j)`` (Eq. 22 with A_j = |Z_j| Z0, phi_j = arg Z_j).

Natural frequencies: undamped, ``det(K - w^2 M) = 0``. RECIPROCAL: symmetric generalized eigenproblem. LITERAL:
eigenvalues of ``M^-1 K``; K is block lower-triangular (K[1, 2] = 0), so they are those of the tire-platform block
(with k3 to ground) and ``k3 / m3``, all real and positive.

This module also re-exports the model (:mod:`.reference_model`) and the monolithic solve
(:mod:`.reference_monolithic`), so ``from cargo_cosim.physics.reference import ...`` reaches all of it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.linalg

from .errors import MonolithicSolveError, ParameterError, require_positive
from .reference_model import Coupling, LinearCargoParams, ThreeDofParams, coupling_from, matrices
from .reference_monolithic import (
    CargoLike,
    ForceLaw,
    MonolithicResult,
    MonolithicSettings,
    linear_force_law,
    simulate_monolithic,
)

__all__ = [
    "CargoLike",
    "Coupling",
    "ForceLaw",
    "LinearCargoParams",
    "MonolithicResult",
    "MonolithicSettings",
    "MonolithicSolveError",
    "SineFit",
    "ThreeDofParams",
    "coupling_from",
    "fit_sine",
    "frequency_response",
    "linear_force_law",
    "matrices",
    "natural_frequencies_hz",
    "simulate_monolithic",
    "steady_state_amplitude_phase",
]


def frequency_response(
    params: ThreeDofParams, freq_hz: float | np.ndarray, coupling: Coupling | int | str = Coupling.RECIPROCAL
) -> np.ndarray:
    """Complex displacement response ``[Z1, Z2, Z3] / Z0`` (m per m of road) at ``freq_hz`` (Hz, >= 0).

    Solves ``(-w^2 M + i w C + K) Z = [k1 + i w c1, 0, 0]`` with ``w = 2 pi f`` (Eq. 16, with tire damping c1).

    Returns:
        shape (3,) for a scalar frequency, (n, 3) for an array of n frequencies.
    """
    M, C, K = matrices(params, coupling)
    f = np.asarray(freq_hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f < 0.0):
        raise ParameterError("freq_hz", freq_hz, ">= 0 and finite", "Hz")
    out = np.empty(f.shape + (3,), dtype=complex)
    for idx, fi in np.ndenumerate(f):
        w = 2.0 * np.pi * fi
        dynamic_stiffness = -(w**2) * M + 1j * w * C + K
        forcing = np.array([params.k1 + 1j * w * params.c1, 0.0, 0.0])
        out[idx] = np.linalg.solve(dynamic_stiffness, forcing)
    return out


def natural_frequencies_hz(
    params: ThreeDofParams, coupling: Coupling | int | str = Coupling.RECIPROCAL
) -> np.ndarray:
    """Undamped natural frequencies (Hz), ascending, shape (3,): ``sqrt(lambda) / (2 pi)``, ``K v = lambda M v``."""
    M, _, K = matrices(params, coupling)
    if coupling_from(coupling) is Coupling.RECIPROCAL:
        eigenvalues = scipy.linalg.eigh(K, M, eigvals_only=True)
    else:
        complex_eigenvalues = np.linalg.eigvals(np.linalg.solve(M, K))
        scale = float(np.max(np.abs(complex_eigenvalues)))
        if np.max(np.abs(complex_eigenvalues.imag)) > 1e-9 * scale:
            raise ArithmeticError(f"LITERAL coupling: M^-1 K has complex eigenvalues {complex_eigenvalues}")
        eigenvalues = complex_eigenvalues.real
    if np.any(eigenvalues <= 0.0):
        raise ArithmeticError(f"non-positive stiffness eigenvalues {eigenvalues} (1/s^2)")
    return np.sort(np.sqrt(eigenvalues)) / (2.0 * np.pi)


class SineFit(NamedTuple):
    """Least-squares fit ``y = amplitude sin(2 pi f t + phase_rad) + offset`` over whole periods."""

    amplitude: float
    phase_rad: float
    offset: float
    rms_residual: float
    n_periods: int


def fit_sine(t_s: np.ndarray, y: np.ndarray, freq_hz: float, n_periods: int | None = None) -> SineFit:
    """Fit a sine of known frequency to the last ``n_periods`` whole periods of ``(t_s, y)``.

    Args:
        t_s: sample times, s (increasing, ideally uniform).
        y: samples (same shape as ``t_s``).
        freq_hz: the known frequency, Hz (> 0).
        n_periods: whole periods to use, counted back from ``t_s[-1]``; default as many as the record holds.

    Returns:
        :class:`SineFit` (phase in the convention of Eq. 22, so it compares directly with ``arg Z``).
    """
    f = require_positive("freq_hz", freq_hz, "Hz")
    t = np.asarray(t_s, dtype=float)
    yy = np.asarray(y, dtype=float)
    if t.ndim != 1 or yy.shape != t.shape or t.size < 8:
        raise ParameterError("t_s, y", (t.shape, yy.shape), "1-D arrays of equal length >= 8")
    period = 1.0 / f
    available = int(np.floor((t[-1] - t[0]) / period + 1e-9))
    n = available if n_periods is None else int(n_periods)
    if not 1 <= n <= available:
        raise ParameterError("n_periods", n_periods, f"in [1, {available}] (whole periods in the record)")
    window = t >= t[-1] - n * period - 1e-9 * period
    tw, yw = t[window], yy[window]
    w = 2.0 * np.pi * f
    design = np.column_stack([np.sin(w * tw), np.cos(w * tw), np.ones_like(tw)])
    (a_sin, b_cos, offset), *_ = np.linalg.lstsq(design, yw, rcond=None)
    residual = yw - design @ np.array([a_sin, b_cos, offset])
    return SineFit(
        amplitude=float(np.hypot(a_sin, b_cos)),
        phase_rad=float(np.arctan2(b_cos, a_sin)),
        offset=float(offset),
        rms_residual=float(np.sqrt(np.mean(residual**2))),
        n_periods=n,
    )


def steady_state_amplitude_phase(
    t_s: np.ndarray, y: np.ndarray, freq_hz: float, n_periods: int | None = None
) -> tuple[float, float]:
    """``(amplitude, phase_rad)`` of ``y = A sin(2 pi f t + phase) + offset`` over the last whole periods."""
    fit = fit_sine(t_s, y, freq_hz, n_periods)
    return fit.amplitude, fit.phase_rad
