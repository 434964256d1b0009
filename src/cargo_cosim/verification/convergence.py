"""Check 3, convergence: error against the monolithic solution vs communication step, Jacobi and Gauss-Seidel.

For each step h in 0.5, 1, 2, 5, 10 ms (no extrapolation) run_ssp runs the system and the error
``e(h) = max_k |z_cargo(t_k) - z_cargo_ref(t_k)|`` is taken against the monolithic solution (check 2's
reference, one solve on the 0.5 ms grid, which holds every coarser grid). The order of accuracy p is the slope
of the least-squares line through ``(log h, log e)``.

Expectation: holding the coupled values (and the road) constant over a step is a first-order method, so p ~ 1
for both algorithms; Gauss-Seidel only removes the delay of the forward connections, which changes the
constant, not the order. Tolerance on p: +-0.25 (a fit over a factor 20 of h; measured values are in the
rows).

Which system: the sine parameter set by default (a smooth excitation, where the order is the method's own, and
the monolithic reference is exact to rtol 1e-10); the class E set gives the same order and is used by
``cargo-cosim verify`` as a second case.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import numpy as np

from ..master import Algorithm
from ..physics.reference import Coupling, MonolithicSettings, simulate_monolithic
from . import progress
from .analytical import sine_road_frequency_hz
from .common import ALGORITHM_LABEL, cargo_setup, load, run_ours, vehicle_params
from .monolithic import monolithic_reference
from .rows import CheckRow, order_row

CHECK = "convergence"
STEPS_S: Tuple[float, ...] = (0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3)
EXPECTED_ORDER = 1.0
ORDER_TOL = 0.25


def fitted_order(steps_s: Sequence[float], errors: Sequence[float]) -> float:
    """Slope of the least-squares line through (log h, log e); ValueError on a non-positive error."""
    h, e = np.asarray(steps_s, float), np.asarray(errors, float)
    if np.any(e <= 0.0) or not np.all(np.isfinite(e)):
        raise ValueError(f"errors must be positive and finite to fit an order, got {e}")
    slope, _ = np.polyfit(np.log(h), np.log(e), 1)
    return float(slope)


@dataclass(frozen=True)
class ConvergenceOutcome:
    rows: List[CheckRow]
    steps_s: Tuple[float, ...]
    errors: Dict[str, List[float]] = field(default_factory=dict)
    orders: Dict[str, float] = field(default_factory=dict)
    case: str = ""


def _sine_reference(system, t_eval: np.ndarray):
    from ..physics.reference import LinearCargoParams
    from ..physics.road import SineRoad

    f_hz, b0 = sine_road_frequency_hz(system)
    setup = cargo_setup(system)
    road = SineRoad.from_frequency(b0, f_hz, 1.0)
    cargo = LinearCargoParams(setup.params.m_cargo_kg, setup.params.k_securing_N_per_m,
                              setup.params.c_securing_Ns_per_m)
    with progress.step("monolithic reference (LSODA)"):
        return simulate_monolithic(vehicle_params(system), cargo, road.z_m, road.dz_m_per_s, t_eval,
                                   Coupling.RECIPROCAL, settings=MonolithicSettings())


def convergence_check(ssp_path: Path, *, parameter_set: str = "paper-sine", stop_time_s: float = 5.0,
                      steps_s: Sequence[float] = STEPS_S,
                      algorithms: Sequence[Algorithm] = (Algorithm.JACOBI, Algorithm.GAUSS_SEIDEL),
                      quantity: str = "cargo.z_cargo", tool: str = "run_ssp") -> ConvergenceOutcome:
    """Errors per step and algorithm, the fitted orders, and one order row per algorithm."""
    system = load(ssp_path, parameter_set=parameter_set)
    finest = min(steps_s)
    n = int(round(stop_time_s / finest))
    t_ref = finest * np.arange(n + 1)
    sine = parameter_set == "paper-sine"
    reference = _sine_reference(system, t_ref) if sine else monolithic_reference(system, t_ref)
    ref_series = {"cargo.z_cargo": reference.z_cargo_m, "vehicle.z_platform": reference.z_platform_m,
                  "vehicle.z_tire": reference.z_tire_m}[quantity]
    errors: Dict[str, List[float]] = {}
    orders: Dict[str, float] = {}
    rows: List[CheckRow] = []
    for algorithm in algorithms:
        label = ALGORITHM_LABEL[algorithm]
        errs = []
        for h in steps_s:
            result = run_ours(system, algorithm=algorithm, step_size_s=h, stop_time_s=stop_time_s,
                              record=(quantity,))
            idx = np.rint(result.time_s / finest).astype(int)
            errs.append(float(np.max(np.abs(result.column(quantity) - ref_series[idx]))))
        errors[label] = errs
        orders[label] = fitted_order(steps_s, errs)
        steps_text = ", ".join(f"{h * 1e3:g} ms: {e:.3g} m" for h, e in zip(steps_s, errs))
        rows.append(order_row(CHECK, f"{tool} {label}", f"{parameter_set}: order of max|err {quantity}|",
                              orders[label], EXPECTED_ORDER, ORDER_TOL,
                              f"zero-order hold coupling is first order; errors {steps_text}"))
    return ConvergenceOutcome(rows=rows, steps_s=tuple(steps_s), errors=errors, orders=orders,
                              case=parameter_set)
