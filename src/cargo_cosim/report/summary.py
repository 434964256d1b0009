"""The end-of-run summary: statistics of every recorded output and, for a cargo-securing component, the verdict.

A component is a cargo-securing component when it has the variables ``tension_1`` .. ``tension_6``,
``utilization``, ``slack``, ``overload`` and ``z_cargo`` (the CargoSecuring FMU's interface). Its verdict uses
the rope tensions, the slack/overload flags, ``z_cargo`` and the ``z_platform`` input from the recorded rows, and
the calculated parameters ``strength`` (S_p, paper Eq. 11) and ``required_tension`` (EN 12195-1, paper Eq. 12)
read after initialization.

A 6-DOF cargo (the CargoSecuring6DOF FMU, rigid cargo on the deck) also has the flags ``sliding``, ``tipping`` and
``lift_off``, the extents ``sliding_distance`` and ``lift_max`` and the calculated onsets ``a_sliding_longitudinal``,
``a_sliding_lateral``, ``a_tipping_lateral``; when they are recorded the verdict reports them and any sliding,
tipping or lift-off makes it NOT SECURE (EN 12195-1: the cargo must neither slide nor tip).

Episodes of a flag are runs of consecutive rows where it is true; with the recorded rows taken as sample-and-hold,
an episode starting at row i and ending at row j lasts ``t[j+1] - t[i]`` (``t[j] - t[i]`` at the end of the run),
so the durations are resolved to the output interval.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

N_ROPES = 6
SECURING_VARIABLES = tuple(f"tension_{i}" for i in range(1, N_ROPES + 1)) + (
    "utilization", "slack", "overload", "z_cargo")
#: outputs of a 6-DOF cargo that the verdict uses when they were recorded
SECURING_6DOF_FLAGS = ("sliding", "tipping", "lift_off")
SECURING_6DOF_EXTENTS = ("sliding_distance", "lift_max")
#: calculated parameters read after initialization (those a component does not have are skipped)
SECURING_PARAMETERS = ("strength", "required_tension", "a_sliding_longitudinal", "a_sliding_lateral",
                       "a_tipping_lateral")


def is_securing_component(variable_names: Iterable[str]) -> bool:
    names = set(variable_names)
    return all(v in names for v in SECURING_VARIABLES)


def securing_record(component: str, platform: Optional[str] = None) -> Tuple[str, ...]:
    """The ``component.variable`` names the verdict needs recorded; ``platform`` names the platform displacement
    (the output that feeds the component's ``z_platform`` input, or that input itself), None if there is none."""
    names = [f"{component}.{v}" for v in SECURING_VARIABLES]
    if platform is not None:
        names.append(platform)
    return tuple(names)


@dataclass(frozen=True)
class OutputStats:
    """min, max and RMS of one column; ``type`` its FMI type ("Real", "Integer", "Boolean", ...). For a Boolean
    the mean (the fraction of rows in which it is true) is what a reader wants, not the RMS: see ``on_fraction``."""

    name: str
    unit: Optional[str]
    min: float
    max: float
    rms: float
    type: str = "Real"

    @property
    def on_fraction(self) -> float:
        """Boolean: fraction of the rows with the value true (its values are 0 and 1, so mean = rms^2)."""
        return self.rms * self.rms


def output_statistics(time_s: np.ndarray, names: Sequence[str], values: np.ndarray,
                      units: Sequence[Optional[str]]) -> List[OutputStats]:
    """min, max and RMS (root mean square over the recorded rows, sqrt(mean(x^2))) of every column, over its
    finite values: :class:`cargo_cosim.report.streaming.StatisticsSink` fed with the whole array (so a streamed
    run reports the same numbers)."""
    from ..master.sinks import Column
    from .streaming import StatisticsSink

    sink = StatisticsSink()
    sink.open([Column(n, "Real", u) for n, u in zip(names, units)])
    sink.write(np.asarray(time_s, dtype=float), np.asarray(values, dtype=float).reshape(len(time_s), len(names)))
    return sink.statistics()


@dataclass(frozen=True)
class Episodes:
    count: int
    total_duration_s: float
    first_time_s: Optional[float]


def flag_episodes(time_s: np.ndarray, flag: np.ndarray) -> Episodes:
    """Runs of true rows, their total sample-and-hold duration and the time of the first one (module docstring)."""
    from .streaming import EpisodeCounter

    counter = EpisodeCounter()
    counter.update(np.asarray(time_s, dtype=float), np.asarray(flag, dtype=float))
    return counter.episodes()


@dataclass(frozen=True)
class SecuringVerdict:
    """The cargo-securing verdict of one run (tensions in N, displacement in m, times in s)."""

    component: str
    max_tension_N: float
    max_tension_rope: int
    max_tension_time_s: float
    min_tension_N: float
    min_tension_rope: int
    min_tension_time_s: float
    strength_N: Optional[float]
    required_tension_N: Optional[float]
    slack: Episodes
    overload: Episodes
    max_relative_displacement_m: Optional[float]
    max_relative_displacement_time_s: Optional[float]
    # 6-DOF cargo only (None when the component has no such output or it was not recorded)
    sliding: Optional[Episodes] = None
    tipping: Optional[Episodes] = None
    lift_off: Optional[Episodes] = None
    max_sliding_distance_m: Optional[float] = None
    max_lift_m: Optional[float] = None
    a_sliding_longitudinal_m_per_s2: Optional[float] = None
    a_sliding_lateral_m_per_s2: Optional[float] = None
    a_tipping_lateral_m_per_s2: Optional[float] = None
    #: NaN/inf values in the columns the verdict uses (a diverged run: never SECURE)
    non_finite_values: int = 0
    #: the last row's time and the planned stop time: a run that ended before its stop time is partial
    end_time_s: Optional[float] = None
    stop_time_s: Optional[float] = None

    @property
    def partial(self) -> bool:
        return (self.end_time_s is not None and self.stop_time_s is not None
                and self.end_time_s < self.stop_time_s)

    @property
    def max_to_strength(self) -> Optional[float]:
        return self.max_tension_N / self.strength_N if self.strength_N else None

    @property
    def max_to_required(self) -> Optional[float]:
        return self.max_tension_N / self.required_tension_N if self.required_tension_N else None

    @property
    def min_to_required(self) -> Optional[float]:
        return self.min_tension_N / self.required_tension_N if self.required_tension_N else None

    def problems(self) -> List[str]:
        """Why the securing is not adequate: overload (T > S_p), slack (T = 0), T below the EN 12195-1 tension;
        for a 6-DOF cargo also sliding, tipping and lift-off."""
        out = []
        if self.non_finite_values:
            out.append(f"{self.non_finite_values} non-finite values (the run diverged)")
        if self.overload.count or (self.strength_N and self.max_tension_N > self.strength_N):
            out.append("rope tension above the strength")
        if self.slack.count or self.min_tension_N <= 0.0:
            out.append("slack rope")
        if self.required_tension_N and self.min_tension_N < self.required_tension_N:
            out.append("rope tension below the EN 12195-1 required tension")
        if self.sliding is not None and self.sliding.count:
            out.append("cargo slides on the deck")
        if self.tipping is not None and self.tipping.count:
            out.append("cargo tips (a corner lifts while another bears load)")
        elif self.lift_off is not None and self.lift_off.count:
            out.append("cargo lifts off the deck")
        return out


def securing_verdict(component: str, time_s: np.ndarray, columns: Mapping[str, np.ndarray],
                     snapshot: Mapping[str, float], platform: Optional[str] = None,
                     stop_time_s: Optional[float] = None) -> SecuringVerdict:
    """Compute the verdict from the recorded columns (``component.variable`` -> series) and the snapshot:
    :class:`cargo_cosim.report.streaming.SecuringVerdictSink` fed with the whole series.

    ``platform``: the column of the platform displacement (default ``component.z_platform``, the input; the
    producing output is better under Jacobi, where the input lags one step). ``stop_time_s``: the planned stop
    time (a run whose rows end earlier is reported as partial).
    """
    from ..master.sinks import Column
    from .streaming import SecuringVerdictSink

    names = list(columns)
    sink = SecuringVerdictSink(component, platform)
    sink.open([Column(n) for n in names])
    time_s = np.asarray(time_s, dtype=float)
    values = np.column_stack([np.asarray(columns[n], dtype=float) for n in names]) if names else np.empty((0, 0))
    sink.write(time_s, values)
    verdict = sink.verdict(dict(snapshot), stop_time_s)
    if verdict is None:
        raise ValueError(f"securing_verdict({component!r}): no rows")
    return verdict


def _g(x: Optional[float], fmt: str = ".4g") -> str:
    return "n/a" if x is None else format(x, fmt)


def _stat_cells(s: OutputStats) -> Tuple[str, str, str]:
    """min, max and the third cell of a row: RMS for numbers, "on x % of rows" for a Boolean (its RMS would
    read as a magnitude), min/max of whole numbers without a decimal point."""
    if s.min != s.min:  # no finite value
        return "n/a", "n/a", "n/a"
    if s.type == "Boolean":
        return (str(bool(s.min)).lower(), str(bool(s.max)).lower(), f"on {100.0 * s.on_fraction:.3g} %")
    if s.type in ("Integer", "Enumeration"):
        return f"{s.min:.0f}", f"{s.max:.0f}", f"{s.rms:.5g}"
    return f"{s.min:.5g}", f"{s.max:.5g}", f"{s.rms:.5g}"


def format_statistics(stats: Sequence[OutputStats]) -> str:
    width = max([len(s.name) for s in stats] + [6])
    lines = [f"{'output':<{width}}  {'unit':<6} {'min':>12} {'max':>12} {'rms / on':>12}"]
    for s in stats:
        low, high, third = _stat_cells(s)
        lines.append(f"{s.name:<{width}}  {(s.unit or ''):<6} {low:>12} {high:>12} {third:>12}")
    return "\n".join(lines)


def _episodes_text(name: str, e: Episodes) -> str:
    if not e.count:
        return f"{name}: none"
    return f"{name}: {e.count} episode(s), {e.total_duration_s:.4g} s in total, first at t = {e.first_time_s:.6g} s"


def _motion_lines(v: SecuringVerdict) -> List[str]:
    """The 6-DOF cargo's sliding, tipping and lift-off lines (none for a 3-DOF cargo)."""
    lines = []
    if v.sliding is not None:
        extra = []
        if v.max_sliding_distance_m is not None:
            extra.append(f"largest sliding distance {v.max_sliding_distance_m * 1e3:.4g} mm")
        if v.a_sliding_longitudinal_m_per_s2 is not None:
            extra.append(f"onset at {v.a_sliding_longitudinal_m_per_s2:.4g} m/s^2 braking, "
                         f"{_g(v.a_sliding_lateral_m_per_s2)} m/s^2 lateral")
        lines.append("  " + "; ".join([_episodes_text("sliding", v.sliding)] + extra))
    if v.tipping is not None:
        extra = []
        if v.max_lift_m is not None:
            extra.append(f"largest corner lift {v.max_lift_m * 1e3:.4g} mm")
        if v.a_tipping_lateral_m_per_s2 is not None:
            extra.append(f"onset at {v.a_tipping_lateral_m_per_s2:.4g} m/s^2 lateral")
        lines.append("  " + "; ".join([_episodes_text("tipping", v.tipping)] + extra))
    if v.lift_off is not None:
        lines.append("  " + _episodes_text("lift-off", v.lift_off))
    return lines


def format_verdict(v: SecuringVerdict) -> str:
    lines = [f"cargo securing ({v.component}):"]
    lines.append(
        f"  largest rope tension {v.max_tension_N / 1e3:.4g} kN (rope {v.max_tension_rope}, t = "
        f"{v.max_tension_time_s:.6g} s): {_g(v.max_to_strength, '.3f')} of the strength S_p = "
        f"{_g(v.strength_N and v.strength_N / 1e3)} kN, {_g(v.max_to_required, '.3f')} of the EN 12195-1 required "
        f"tension {_g(v.required_tension_N and v.required_tension_N / 1e3)} kN"
    )
    lines.append(
        f"  lowest rope tension {v.min_tension_N / 1e3:.4g} kN (rope {v.min_tension_rope}, t = "
        f"{v.min_tension_time_s:.6g} s): {_g(v.min_to_required, '.3f')} of the required tension"
    )
    lines.append("  " + _episodes_text("slack", v.slack))
    lines.append("  " + _episodes_text("overload", v.overload))
    if v.max_relative_displacement_m is not None:
        lines.append(
            f"  largest cargo-platform displacement {v.max_relative_displacement_m * 1e3:.4g} mm "
            f"(t = {v.max_relative_displacement_time_s:.6g} s)"
        )
    lines += _motion_lines(v)
    problems = v.problems()
    six_dof = ", no sliding, no tipping, no lift-off" if v.sliding is not None else ""
    if problems:
        lines.append("  verdict: NOT SECURE: " + "; ".join(problems))
    elif v.partial:
        lines.append(f"  verdict: none (partial: {v.end_time_s:.6g} of {v.stop_time_s:.6g} s simulated; no overload, "
                     f"no slack, tension >= required so far)")
    else:
        lines.append(f"  verdict: SECURE (no overload, no slack, tension >= required{six_dof})")
    if problems and v.partial:
        lines.append(f"  (partial: {v.end_time_s:.6g} of {v.stop_time_s:.6g} s simulated)")
    return "\n".join(lines)
