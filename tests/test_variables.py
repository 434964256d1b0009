"""The shared variable model (``cargo_cosim.variables``): the one typed value conversion and the variable's rules."""

from __future__ import annotations

import pytest

from cargo_cosim.master.component import VariableInfo
from cargo_cosim.ssp.fmuinfo import FmuVariable
from cargo_cosim.variables import Causality, Initial, ScalarValue, Variability, Variable, VariableType, coerce

R, INT, B, S, E = (VariableType.REAL, VariableType.INTEGER, VariableType.BOOLEAN, VariableType.STRING,
                   VariableType.ENUMERATION)
ITEMS = {"low": 1, "high": 5}


@pytest.mark.parametrize("value, vtype, expected", [
    (2, R, 2.0), (2.5, R, 2.5), ("1e-3", R, 1e-3), (" 7 ", R, 7.0),
    (3, INT, 3), (3.0, INT, 3), ("-4", INT, -4),
    (True, B, True), (0, B, False), ("TRUE", B, True), ("0", B, False), ("yes", B, True), ("off", B, False),
    ("text", S, "text"),
    ("high", E, 5), (1, E, 1), ("5", E, 5),
], ids=lambda v: repr(v))
def test_coerce_converts(value: ScalarValue, vtype: VariableType, expected: ScalarValue) -> None:
    got = coerce(value, vtype, ITEMS)
    assert got == expected and type(got) is type(expected)


@pytest.mark.parametrize("value, vtype, reason", [
    (True, R, "Boolean value"), ("abc", R, "could not convert"),
    (2.5, INT, "not an integer"), (float("inf"), INT, "not an integer"), (False, INT, "Boolean value"),
    ("3.0", INT, "invalid"),
    (2, B, "not a Boolean"), ("maybe", B, "not a Boolean"),
    (1.0, S, "not a String"),
    ("medium", E, "invalid"), (2, E, "not an item"),
], ids=lambda v: repr(v))
def test_coerce_refuses_with_a_reason(value: ScalarValue, vtype: VariableType, reason: str) -> None:
    with pytest.raises(ValueError, match=reason):
        coerce(value, vtype, ITEMS)


def test_one_variable_type_for_ssp_and_master() -> None:
    assert FmuVariable is Variable and VariableInfo is Variable
    output = Variable("y", 3, R, Causality.OUTPUT, Variability.CONTINUOUS, unit="m", min=0.0, max=2.0)
    assert not output.settable_before_init and not output.is_static
    assert output.out_of_range(-1.0) == "below the FMU's minimum (allowed [0, 2])"
    assert output.out_of_range(3) == "above the FMU's maximum (allowed [0, 2])"
    assert output.out_of_range(1.0) is None and output.out_of_range(True) is None
    local = Variable("x", 4, R, Causality.LOCAL, Variability.CONTINUOUS, initial=Initial.EXACT)
    assert local.settable_before_init  # initial exact (FMI 2.0 section 2.2.7)
    constant = Variable("c", 5, INT, Causality.PARAMETER, Variability.CONSTANT)
    assert not constant.settable_before_init and constant.is_static
