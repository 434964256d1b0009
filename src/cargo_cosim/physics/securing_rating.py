"""What the securing is rated against: the rope strength (Eq. 11) and the EN 12195-1 required tension (Eq. 12).

    S_p = S g / (k_p k_r)                                                         (Eq. 11; 5000 kg -> 24.5 kN)
    F_T = m g (c_x - mu f_mu c_z) / (cos gamma + mu f_mu sin gamma)               (Eq. 12, EN 12195-1 direct lashing)

:class:`SecuringRating` holds their inputs with the paper's values as defaults (S = 5000 kg, k_p = 2, k_r = 1,
mu = 0.3, f_mu = 1, c_x = 0.8, c_z = 1, g = 9.8 m/s^2) and evaluates them with :func:`ropes.strength_N` and
:func:`en12195.en12195_required_tension_N`, the same functions with the same arguments, so the numbers do not
depend on which of the two a caller uses. Both cargo FMUs expose these inputs as parameters (field metadata,
:mod:`.declared`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .declared import fmu
from .en12195 import en12195_required_tension_N
from .errors import require_non_negative, require_positive
from .ropes import G_PAPER_M_PER_S2, strength_N


@dataclass(frozen=True)
class SecuringRating:
    """Inputs of Eq. 11 and 12. nominal_load_kg: S; k_p, k_r: safety factors; friction_coefficient: mu;
    f_mu: EN 12195-1 friction conversion factor (1 in the paper, 0.75 in the standard); c_x, c_z: EN 12195-1
    acceleration coefficients; g_m_per_s2: g of Eq. 11 and 12 (the paper's 9.8)."""

    nominal_load_kg: float = field(default=5000.0, metadata=fmu(
        "nominal_load", "kg", "Nominal load S of the rope for the strength (Eq. 11).", min=1e-3, max=1e7))
    k_p: float = field(default=2.0, metadata=fmu(
        "k_p", "1", "Safety factor k_p of the strength (Eq. 11).", min=1e-3, max=1e3))
    k_r: float = field(default=1.0, metadata=fmu(
        "k_r", "1", "Safety factor k_r of the strength (Eq. 11).", min=1e-3, max=1e3))
    friction_coefficient: float = field(default=0.3, metadata=fmu(
        "mu", "1", "Friction coefficient between cargo and platform (Eq. 12).", min=0.0, max=10.0))
    f_mu: float = field(default=1.0, metadata=fmu(
        "f_mu", "1", "EN 12195-1 friction conversion factor (1 in the paper, 0.75 in the standard).", min=1e-3,
        max=10.0))
    c_x: float = field(default=0.8, metadata=fmu(
        "c_x", "1", "EN 12195-1 horizontal acceleration coefficient (Eq. 12).", min=0.0, max=10.0))
    c_z: float = field(default=1.0, metadata=fmu(
        "c_z", "1", "EN 12195-1 vertical acceleration coefficient (Eq. 12).", min=0.0, max=10.0))
    g_m_per_s2: float = field(default=G_PAPER_M_PER_S2, metadata=fmu(
        "g", "m/s2", "Gravitational acceleration used by Eq. 11 and 12.", min=1e-3, max=100.0))

    def __post_init__(self) -> None:
        require_positive("nominal_load_kg", self.nominal_load_kg, "kg")
        require_positive("k_p", self.k_p)
        require_positive("k_r", self.k_r)
        require_non_negative("friction_coefficient", self.friction_coefficient)
        require_positive("f_mu", self.f_mu)
        require_non_negative("c_x", self.c_x)
        require_non_negative("c_z", self.c_z)
        require_positive("g_m_per_s2", self.g_m_per_s2, "m/s^2")

    @property
    def strength_N(self) -> float:
        """Rope strength S_p (Eq. 11), N."""
        return strength_N(self.nominal_load_kg, self.k_p, self.k_r, self.g_m_per_s2)

    def required_tension_N(self, m_cargo_kg: float, gamma_rad: float) -> float:
        """EN 12195-1 required tension of a rope at the angle ``gamma_rad`` to the platform (Eq. 12), N."""
        return en12195_required_tension_N(m_cargo_kg, gamma_rad, self.friction_coefficient, self.f_mu, self.c_x,
                                          self.c_z, self.g_m_per_s2)


__all__ = ["SecuringRating"]
