"""Every number the paper states that our models compute: the paper's value, ours, the relative difference, why.

Each row has a stable ``quantity`` identifier (listed in README.md), a unit, the paper's value (None where the paper
states none but the row is ours to report), our value, ``rel_diff = (ours - paper) / paper``, a documented
``tolerance`` (relative; None where the paper's number is not reproducible and the row says why) and ``status``:
``reproduced`` (|rel_diff| <= tolerance), ``not reproducible`` (documented reason), or ``ours only``.

All numbers come from the physics layer, the same functions the FMUs bundle.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import List, Optional

import numpy as np

from ..physics.en12195 import EN12195_F_MU_DIRECT_LASHING, en12195_required_tension_N
from ..physics.reference import (
    Coupling,
    ThreeDofParams,
    frequency_response,
    natural_frequencies_hz,
    simulate_monolithic,
)
from ..physics.road import PAPER_SINE_AMPLITUDE_M, PAPER_SINE_FREQUENCY_HZ, PAPER_SPEED_M_PER_S, SineRoad
from ..physics.ropes import (
    RopeParams,
    polyester_modulus_Pa,
    strength_N,
    vertical_stiffness_N_per_m,
    vertical_stiffness_paper_angles_N_per_m,
)
from ..physics.securing_geometry import (
    default_geometry,
    paper_eq8_angles_rad,
    rope_angles_to_platform_rad,
    rope_lengths_m,
)

REPRODUCED = "reproduced"
NOT_REPRODUCIBLE = "not reproducible"
OURS_ONLY = "ours only"


@dataclass(frozen=True)
class PaperRow:
    quantity: str
    unit: str
    paper: Optional[float]
    ours: float
    tolerance: Optional[float]
    note: str = ""

    @property
    def rel_diff(self) -> Optional[float]:
        if self.paper is None or self.paper == 0.0:
            return None
        return (self.ours - self.paper) / self.paper

    @property
    def status(self) -> str:
        if self.paper is None:
            return OURS_ONLY
        if self.tolerance is None:
            return NOT_REPRODUCIBLE
        return REPRODUCED if abs(self.rel_diff) <= self.tolerance else "DIFFERS"

    def as_dict(self) -> dict:
        d = asdict(self)
        d["rel_diff"] = self.rel_diff
        d["status"] = self.status
        return d


def _printed_tolerance(value: float, last_digit: float) -> float:
    """Relative half-width of the paper's printed rounding (e.g. 40.5 printed to 0.1 -> 0.05 / 40.5)."""
    return 0.5 * last_digit / abs(value)


def cargo_response_frequency_hz(params: ThreeDofParams, periods: int = 30, measured_periods: int = 10) -> float:
    """Frequency of the cargo's response to the paper's sine road, from the monolithic time-domain solution.

    Upward zero crossings of ``z3 - mean(z3)`` over the last ``measured_periods`` periods (linear interpolation
    between 1 ms samples): ``f = (crossings - 1) / (t_last - t_first)``.
    """
    road = SineRoad.from_frequency(PAPER_SINE_AMPLITUDE_M, PAPER_SINE_FREQUENCY_HZ, PAPER_SPEED_M_PER_S)
    t = np.arange(0.0, periods / road.frequency_hz, 1e-3)
    result = simulate_monolithic(params.vehicle_params(), params.cargo_params(), road.z_m, road.dz_m_per_s, t)
    keep = t >= t[-1] - measured_periods / road.frequency_hz
    tk, z = t[keep], result.z_cargo_m[keep] - np.mean(result.z_cargo_m[keep])
    up = np.nonzero((z[:-1] < 0.0) & (z[1:] >= 0.0))[0]
    crossings = tk[up] - z[up] * (tk[up + 1] - tk[up]) / (z[up + 1] - z[up])
    return float((len(crossings) - 1) / (crossings[-1] - crossings[0]))


def paper_rows() -> List[PaperRow]:
    """All rows, in the order of the paper."""
    geometry = default_geometry()
    rope = RopeParams()
    lengths_mm = rope_lengths_m(geometry, geometry.nominal_transform) * 1e3
    angles_deg = np.degrees(rope_angles_to_platform_rad(geometry, geometry.nominal_transform))
    _, gamma2_formula, gamma3_formula = (math.degrees(a) for a in paper_eq8_angles_rad(geometry))
    rows: List[PaperRow] = []

    table1 = [916.254, 826.480, 916.254, 916.254, 826.480, 916.254]
    for i, (paper_mm, ours_mm) in enumerate(zip(table1, lengths_mm), start=1):
        rows.append(PaperRow(f"rope_length_{i}", "mm", paper_mm, float(ours_mm), 0.001 / paper_mm,
                             "Table 1; default geometry h = 595 mm, d1 = 395.5404 mm, d2 = 573.6237 mm"))

    rows.append(PaperRow("gamma_1", "deg", 40.5, float(angles_deg[5]), _printed_tolerance(40.5, 0.1),
                         "Eq. 8 arcsin(h / l6); fixes h to 594.45..595.67 mm, we take 595 mm"))
    rows.append(PaperRow("gamma_2", "deg", 41.7, float(angles_deg[1]), None,
                         f"rope 2's angle to the platform arcsin(h/l2) in the Table 1 geometry; the paper's formula "
                         f"arcsin(d2/l2) gives {gamma2_formula:.2f} deg (the angle to the vertical); 41.7 needs "
                         "d2 = 549.8 mm, which contradicts Table 1 + gamma_1"))
    rows.append(PaperRow("gamma_3", "deg", 54.9, float(gamma3_formula), None,
                         "Eq. 8 arccos(d1 / (l1 cos gamma_1)) on the Table 1 geometry; 54.9 needs d1 = 400.6 mm, "
                         "Table 1 fixes d1 = 395.54 mm"))

    E_MPa = polyester_modulus_Pa() / 1e6
    rows.append(PaperRow("E_rope", "MPa", 14876.4, E_MPa, 1e-9, "Eq. 9: 110 cN/dtex x 98 x 1.38"))
    rows.append(PaperRow("pretension_elongation", "mm", 13.74, rope.pretension_strain * table1[0],
                         _printed_tolerance(13.74, 0.01), "Eq. 10: 1.5 % of l1 = 916.254 mm"))
    rows.append(PaperRow("pretension", "kN", 22.34, rope.pretension_N / 1e3, 0.002,
                         "Eq. 10 E A eps with E = 14876.4 MPa: 22.31 kN; the paper's 22.34 kN used E rounded to "
                         "14.9 GPa (22.35 kN); 0.2 % covers that rounding"))
    rows.append(PaperRow("strength_Sp", "kN", 24.5, strength_N() / 1e3, 1e-9, "Eq. 11: 5000 kg x 9.8 / (2 x 1)"))
    gamma1_paper = math.radians(40.5)
    rows.append(PaperRow("required_tension_EN12195", "kN", 15.39,
                         en12195_required_tension_N(3000.0, gamma1_paper) / 1e3, _printed_tolerance(15.39, 0.01),
                         "Eq. 12 with the paper's mu f_mu = 0.3 (f_mu omitted), c_x 0.8, c_z 1, g 9.8, gamma 40.5 deg"))
    rows.append(PaperRow("required_tension_EN12195_standard", "kN", None,
                         en12195_required_tension_N(3000.0, gamma1_paper, f_mu=EN12195_F_MU_DIRECT_LASHING) / 1e3,
                         None, "EN 12195-1 with its f_mu = 0.75 for direct lashing (mu = 0.3): what the paper omits"))
    rows.append(PaperRow("k_ropes_vertical", "N/m", 8e4, vertical_stiffness_N_per_m(geometry, rope), None,
                         "sum of EA/L sin^2 gamma + T/L cos^2 gamma over the six ropes vs the paper's equivalent "
                         f"k3 (Table 3); the paper's own angles and E = 14.9 GPa give "
                         f"{vertical_stiffness_paper_angles_N_per_m():.4g} N/m: k3 is ~54x too soft for its ropes"))

    table3 = ThreeDofParams.paper_table3()
    for coupling, name in ((Coupling.RECIPROCAL, "cargo_amplitude_sine"),
                           (Coupling.LITERAL, "cargo_amplitude_sine_literal")):
        z3 = abs(frequency_response(table3, PAPER_SINE_FREQUENCY_HZ, coupling)[2]) * PAPER_SINE_AMPLITUDE_M * 1e3
        rows.append(PaperRow(name, "mm", 0.0545, float(z3), None,
                             f"steady state under 0.5 mm at 0.33 Hz, {coupling.name.lower()} coupling; 0.0545 mm is "
                             "not reproducible from the stated data: below every resonance the cargo moves at least "
                             "as much as the road (0.5 mm)"))
    rows.append(PaperRow("cargo_frequency_sine", "Hz", 0.332, cargo_response_frequency_hz(table3), 0.01,
                         "zero crossings of the monolithic z3(t) over the last 10 of 30 periods; a linear system's "
                         "steady state oscillates at the excitation frequency 0.33 Hz, the paper's 0.332 Hz was read "
                         "off an ode45 curve (0.6 %: within 1 %)"))
    for coupling, suffix in ((Coupling.RECIPROCAL, ""), (Coupling.LITERAL, "_literal")):
        for k, f in enumerate(natural_frequencies_hz(table3, coupling), start=1):
            rows.append(PaperRow(f"natural_frequency_{k}{suffix}", "Hz", None, float(f), None,
                                 f"undamped, Table 3, {coupling.name.lower()} coupling; the paper states only the "
                                 "typical ranges 1-2 Hz (body) and 10-15 Hz (wheel)"))
    return rows


def rows_as_json(rows: List[PaperRow]) -> dict:
    return {"rows": [r.as_dict() for r in rows]}


def _fmt(value: Optional[float]) -> str:
    if value is None:
        return "-"
    return f"{value:.6g}"


def rows_as_markdown(rows: List[PaperRow]) -> str:
    lines = ["| quantity | unit | paper | ours | rel. diff | status | note |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        rel = "-" if r.rel_diff is None else f"{100 * r.rel_diff:+.3g} %"
        lines.append(f"| `{r.quantity}` | {r.unit} | {_fmt(r.paper)} | {_fmt(r.ours)} | {rel} | {r.status} "
                     f"| {r.note} |")
    return "\n".join(lines) + "\n"


def rows_as_text(rows: List[PaperRow]) -> str:
    header = f"{'quantity':36s} {'unit':5s} {'paper':>11s} {'ours':>11s} {'rel.diff':>9s}  status / note"
    out = [header, "-" * len(header)]
    for r in rows:
        rel = "" if r.rel_diff is None else f"{100 * r.rel_diff:+.3f}%"
        out.append(f"{r.quantity:36s} {r.unit:5s} {_fmt(r.paper):>11s} {_fmt(r.ours):>11s} {rel:>9s}  "
                   f"{r.status}: {r.note}")
    return "\n".join(out) + "\n"
