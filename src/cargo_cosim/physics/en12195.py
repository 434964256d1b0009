"""Required lashing tension after EN 12195-1, in the form of the paper's Eq. 12.

    F = m g (c_x - mu f_mu c_z) / (cos gamma + mu f_mu sin gamma)                                        [N]

m: cargo mass (kg), g (the paper uses 9.8 m/s^2), gamma: rope angle to the platform, mu: friction coefficient,
f_mu: friction conversion factor, c_x: acceleration coefficient along the securing direction, c_z: vertical
acceleration coefficient.

Paper (Eq. 12): m = 3000 kg, gamma = gamma_1 = 40.5 deg, ``mu f_mu = 0.3`` (it writes 0.8 - 0.3, i.e. mu = 0.3 with
f_mu = 1: the factor is omitted), c_x = 0.8, c_z = 1.0 -> 15.39 kN. EN 12195-1:2010 uses f_mu = 0.75 for direct
lashing; with mu = 0.3: ``mu f_mu = 0.225`` -> 18.65 kN. Both are obtained by choosing ``f_mu``.

Naming: the paper calls c_x the "vertical dynamic coefficient" and c_z the "horizontal" one. In EN 12195-1 it is the
other way round: c_x (0.8 forward on the road) is the HORIZONTAL (longitudinal) acceleration coefficient and c_z
(1.0) the VERTICAL one; the values 0.8 and 1.0 in Eq. 12 only make sense with the standard's meaning, which we use.
The formula is for one lashing with no horizontal lashing angle (the standard's direct-lashing expression divides
by the number of lashings and has cos(alpha) cos(beta) in the denominator); it is kept in the paper's form.
"""

from __future__ import annotations

import math

from .errors import ParameterError, require_in_range, require_non_negative, require_positive
from .ropes import G_PAPER_M_PER_S2

EN12195_F_MU_DIRECT_LASHING = 0.75  # EN 12195-1:2010 friction conversion factor for direct lashing


def en12195_required_tension_N(
    m_cargo_kg: float,
    gamma_rad: float,
    mu: float = 0.3,
    f_mu: float = 1.0,
    c_x: float = 0.8,
    c_z: float = 1.0,
    g: float = G_PAPER_M_PER_S2,
) -> float:
    """Required rope tension ``m g (c_x - mu f_mu c_z) / (cos gamma + mu f_mu sin gamma)`` (Eq. 12), N.

    Returns 0.0 when friction alone holds the cargo (``c_x <= mu f_mu c_z``). Defaults are the paper's (f_mu = 1);
    pass ``f_mu=EN12195_F_MU_DIRECT_LASHING`` for the standard's 0.75.
    """
    m = require_positive("m_cargo_kg", m_cargo_kg, "kg")
    gamma = require_in_range("gamma_rad", gamma_rad, 0.0, math.pi / 2.0, "rad")
    mu = require_non_negative("mu", mu)
    f_mu = require_positive("f_mu", f_mu)
    c_x = require_non_negative("c_x", c_x)
    c_z = require_non_negative("c_z", c_z)
    g = require_positive("g", g, "m/s^2")
    mu_eff = mu * f_mu
    denominator = math.cos(gamma) + mu_eff * math.sin(gamma)
    if denominator <= 1e-12:  # only gamma = pi/2 with mu = 0 (cos(pi/2) is 6e-17 in floats)
        raise ParameterError("gamma_rad", gamma_rad, "< pi/2 when mu = 0 (a vertical rope gives no horizontal force)")
    return max(0.0, m * g * (c_x - mu_eff * c_z) / denominator)


__all__ = ["EN12195_F_MU_DIRECT_LASHING", "en12195_required_tension_N"]
