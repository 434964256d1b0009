"""Tests of the EN 12195-1 required tension in the paper's Eq. 12 form."""

from __future__ import annotations

import math

import pytest

from cargo_cosim.physics.en12195 import EN12195_F_MU_DIRECT_LASHING, en12195_required_tension_N
from cargo_cosim.physics.errors import ParameterError

GAMMA_1 = math.radians(40.5)  # Eq. 8 / Eq. 12


def test_paper_value_with_mu_f_mu_0_3():
    # Eq. 12: 3000 g (0.8 - 0.3) / (cos 40.5 + 0.3 sin 40.5) ~ 15.39 kN (g = 9.8); within the printed rounding.
    assert en12195_required_tension_N(3000.0, GAMMA_1) == pytest.approx(15.39e3, rel=5e-4)


def test_standard_f_mu_0_75():
    # EN 12195-1:2010 direct lashing f_mu = 0.75, mu = 0.3:
    # 3000 g (0.8 - 0.225) / (cos 40.5 + 0.225 sin 40.5) ~ 18.65 kN.
    assert EN12195_F_MU_DIRECT_LASHING == 0.75
    value = en12195_required_tension_N(3000.0, GAMMA_1, mu=0.3, f_mu=EN12195_F_MU_DIRECT_LASHING)
    assert value == pytest.approx(18.65e3, rel=5e-4)


def test_closed_form_and_friction_only_case():
    # horizontal rope, no friction: F = m g c_x
    assert en12195_required_tension_N(1000.0, 0.0, mu=0.0, c_x=0.5, g=10.0) == pytest.approx(5000.0, rel=1e-12)
    # friction alone holds the cargo (c_x <= mu f_mu c_z): no tension required
    assert en12195_required_tension_N(1000.0, GAMMA_1, mu=0.9) == 0.0


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(m_cargo_kg=0.0), "m_cargo_kg"),
        (dict(m_cargo_kg=-3000.0), "m_cargo_kg"),
        (dict(gamma_rad=-0.1), "gamma_rad"),
        (dict(gamma_rad=2.0), "gamma_rad"),
        (dict(mu=-0.3), "mu"),
        (dict(f_mu=0.0), "f_mu"),
        (dict(c_x=-0.8), "c_x"),
        (dict(g=0.0), "g"),
        (dict(gamma_rad=math.pi / 2, mu=0.0), "gamma_rad"),
    ],
    ids=["zero mass", "negative mass", "negative angle", "angle over 90 deg", "negative mu", "zero f_mu",
         "negative c_x", "zero g", "vertical rope without friction"],
)
def test_bad_input_is_rejected(kwargs, name):
    args = dict(m_cargo_kg=3000.0, gamma_rad=GAMMA_1)
    args.update(kwargs)
    with pytest.raises(ParameterError, match=name):
        en12195_required_tension_N(**args)
