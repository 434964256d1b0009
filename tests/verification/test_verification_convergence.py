"""Check 3: error against the monolithic solution vs communication step; fitted order ~1 for both algorithms."""

from __future__ import annotations

import pytest

from cargo_cosim.verification.convergence import EXPECTED_ORDER, ORDER_TOL, STEPS_S, convergence_check, fitted_order


def test_fitted_order_of_exact_power_laws():
    assert fitted_order([1e-3, 2e-3, 4e-3], [3e-6, 6e-6, 1.2e-5]) == pytest.approx(1.0, abs=1e-12)
    assert fitted_order([1e-3, 2e-3, 4e-3], [1e-6, 4e-6, 1.6e-5]) == pytest.approx(2.0, abs=1e-12)
    with pytest.raises(ValueError):
        fitted_order([1e-3, 2e-3], [0.0, 1e-6])


def test_order_is_about_one_for_jacobi_and_gauss_seidel(system_ssp):
    # Zero-order-hold coupling is a first-order method (module docstring); 2 s of the sine case, from rest.
    outcome = convergence_check(system_ssp, parameter_set="paper-sine", stop_time_s=2.0, steps_s=STEPS_S)
    for label, order in outcome.orders.items():
        print(f"{label}: fitted order {order:.4f}; errors {outcome.errors[label]}")
    assert set(outcome.orders) == {"Jacobi", "Gauss-Seidel"}
    for label, order in outcome.orders.items():
        assert abs(order - EXPECTED_ORDER) <= ORDER_TOL, (label, order)
        errs = outcome.errors[label]
        assert all(a < b for a, b in zip(errs, errs[1:])), (label, errs)  # smaller step, smaller error
    assert all(r.passed for r in outcome.rows)
