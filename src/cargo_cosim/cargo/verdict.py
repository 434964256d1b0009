"""The cargo-securing verdict: rope tensions against their strength and EN 12195-1, slack, overload, cargo motion.

A component is a cargo-securing component when it has the variables ``tension_1`` .. ``tension_6``,
``utilization``, ``slack``, ``overload`` and ``z_cargo`` (the CargoSecuring FMU's interface). Its verdict uses
the rope tensions, the slack/overload flags, ``z_cargo`` and the ``z_platform`` input from the recorded rows, and
the calculated parameters ``strength`` (S_p, paper Eq. 11) and ``required_tension`` (EN 12195-1, paper Eq. 12)
read after initialization.

A 6-DOF cargo (the CargoSecuring6DOF FMU, rigid cargo on the deck) also has the flags ``sliding``, ``tipping`` and
``lift_off``, the extents ``sliding_distance`` and ``lift_max`` and the calculated onsets ``a_sliding_longitudinal``,
``a_sliding_lateral``, ``a_tipping_lateral``; when they are recorded the verdict reports them and any sliding,
tipping or lift-off makes it NOT SECURE (EN 12195-1: the cargo must neither slide nor tip).

Computed on the fly by :class:`SecuringVerdictSink` on the accumulators of :mod:`cargo_cosim.report.streaming`
(episodes as in :mod:`cargo_cosim.report.summary`: sample and hold, resolved to the output interval; the first row
and rope where a running extremum is reached; non-finite values in the columns the verdict uses are counted, and
such a run is never SECURE); :func:`securing_verdict` is the sink fed with whole arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..master.sinks import Column, Outcome
from ..report.streaming import EpisodeCounter, Extremum
from ..report.summary import Episodes, episodes_text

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


class SecuringVerdictSink:
    """The cargo-securing verdict of ``component``, on the fly (:func:`securing_verdict`: the same on whole arrays)."""

    def __init__(self, component: str, platform: Optional[str] = None) -> None:
        self.component, self.platform = component, platform

    def open(self, columns: Sequence[Column]) -> None:
        index = {c.name: j for j, c in enumerate(columns)}
        c = self.component

        def at(name: str) -> Optional[int]:
            return index.get(f"{c}.{name}")

        self._tensions = [index[f"{c}.tension_{i}"] for i in range(1, N_ROPES + 1)]
        self._z_cargo = index[f"{c}.z_cargo"]
        self._platform = index.get(self.platform or f"{c}.z_platform")
        self._flags: Dict[str, int] = {"slack": index[f"{c}.slack"], "overload": index[f"{c}.overload"]}
        self._extents: Dict[str, int] = {}
        for names, found in ((SECURING_6DOF_FLAGS, self._flags), (SECURING_6DOF_EXTENTS, self._extents)):
            for name in names:  # (recorded ones only)
                j = at(name)
                if j is not None:
                    found[name] = j
        used = self._tensions + [self._z_cargo] + list(self._flags.values()) + list(self._extents.values())
        self._used = np.array(used + ([self._platform] if self._platform is not None else []), dtype=np.intp)
        self._max, self._min, self._rel = Extremum(1.0), Extremum(-1.0), Extremum(1.0)
        self._extent_max = {e: Extremum(1.0) for e in self._extents}
        self._episodes = {f: EpisodeCounter() for f in self._flags}
        self.non_finite = 0
        self.n_rows = 0
        self.end_time_s: Optional[float] = None

    def write(self, time_s: np.ndarray, values: np.ndarray, text: Optional[Dict[int, Sequence[str]]] = None,
              integers: Optional[Dict[int, np.ndarray]] = None) -> None:
        # (exact Int64/UInt64 values are not needed: the verdict reads Real columns only)
        if not len(time_s):
            return
        self.non_finite += int((~np.isfinite(values[:, self._used])).sum())
        tensions = values[:, self._tensions]
        self._max.update(time_s, tensions)
        self._min.update(time_s, tensions)
        if self._platform is not None:
            self._rel.update(time_s, np.abs(values[:, self._z_cargo] - values[:, self._platform]))
        for name, j in self._extents.items():
            self._extent_max[name].update(time_s, values[:, j])
        for name, j in self._flags.items():
            self._episodes[name].update(time_s, values[:, j])
        self.n_rows += len(time_s)
        self.end_time_s = float(time_s[-1])

    def flush(self) -> None:
        pass

    def close(self, outcome: Outcome) -> None:
        pass

    def verdict(self, snapshot: Dict[str, float], stop_time_s: Optional[float] = None) -> Optional[SecuringVerdict]:
        """The verdict (None without rows); ``stop_time_s``: the planned end (a shorter run is partial)."""
        high, low = self._max, self._min
        if not self.n_rows or high.value is None or high.time_s is None or low.value is None or low.time_s is None:
            return None  # (the extrema are found together: no rows, or no tension that is not NaN)
        c = self.component
        episodes = {name: counter.episodes() for name, counter in self._episodes.items()}
        return SecuringVerdict(
            component=c,
            max_tension_N=high.value, max_tension_rope=high.index + 1, max_tension_time_s=high.time_s,
            min_tension_N=low.value, min_tension_rope=low.index + 1, min_tension_time_s=low.time_s,
            strength_N=snapshot.get(f"{c}.strength"), required_tension_N=snapshot.get(f"{c}.required_tension"),
            slack=episodes["slack"], overload=episodes["overload"],
            max_relative_displacement_m=self._rel.value, max_relative_displacement_time_s=self._rel.time_s,
            sliding=episodes.get("sliding"), tipping=episodes.get("tipping"), lift_off=episodes.get("lift_off"),
            max_sliding_distance_m=self._extent_value("sliding_distance"), max_lift_m=self._extent_value("lift_max"),
            a_sliding_longitudinal_m_per_s2=snapshot.get(f"{c}.a_sliding_longitudinal"),
            a_sliding_lateral_m_per_s2=snapshot.get(f"{c}.a_sliding_lateral"),
            a_tipping_lateral_m_per_s2=snapshot.get(f"{c}.a_tipping_lateral"),
            non_finite_values=self.non_finite, end_time_s=self.end_time_s, stop_time_s=stop_time_s,
        )

    def _extent_value(self, name: str) -> Optional[float]:
        ext = self._extent_max.get(name)
        if ext is None:
            return None
        return ext.value if ext.value is not None else float("nan")


def securing_verdict(component: str, time_s: np.ndarray, columns: Mapping[str, np.ndarray],
                     snapshot: Mapping[str, float], platform: Optional[str] = None,
                     stop_time_s: Optional[float] = None) -> SecuringVerdict:
    """Compute the verdict from the recorded columns (``component.variable`` -> series) and the snapshot:
    :class:`SecuringVerdictSink` fed with the whole series.

    ``platform``: the column of the platform displacement (default ``component.z_platform``, the input; the
    producing output is better under Jacobi, where the input lags one step). ``stop_time_s``: the planned stop
    time (a run whose rows end earlier is reported as partial).
    """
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
        lines.append("  " + "; ".join([episodes_text("sliding", v.sliding)] + extra))
    if v.tipping is not None:
        extra = []
        if v.max_lift_m is not None:
            extra.append(f"largest corner lift {v.max_lift_m * 1e3:.4g} mm")
        if v.a_tipping_lateral_m_per_s2 is not None:
            extra.append(f"onset at {v.a_tipping_lateral_m_per_s2:.4g} m/s^2 lateral")
        lines.append("  " + "; ".join([episodes_text("tipping", v.tipping)] + extra))
    if v.lift_off is not None:
        lines.append("  " + episodes_text("lift-off", v.lift_off))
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
    lines.append("  " + episodes_text("slack", v.slack))
    lines.append("  " + episodes_text("overload", v.overload))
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
