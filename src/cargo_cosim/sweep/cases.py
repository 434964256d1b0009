"""The cases of a safe-speed sweep: speed x ISO 8608 road class x road realization (seed).

A case is a value object with a stable identifier, so an interrupted sweep can resume by skipping the identifiers
already written, and so results are the same whichever worker ran which case (the seed is part of the case, never
drawn from a worker's state).
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from typing import List, Sequence, Tuple

from ..errors import OptionError

ROAD_CLASSES = "ABCDEFGH"
SEED_MAX = 2 ** 31 - 1  # fmi2Integer
KMH_PER_M_PER_S = 3.6


@dataclass(frozen=True)
class Case:
    """One simulation of the sweep: road speed [km/h], ISO 8608 class letter, road seed."""

    speed_kmh: float
    road_class: str
    seed: int

    @property
    def case_id(self) -> str:
        """``v<speed>_<class>_s<seed>``, the speed in its shortest exact text (``v60``, ``v60.0000001``): two
        cases never share an identifier unless they are the same case."""
        short = f"{self.speed_kmh:g}"
        speed = short if float(short) == self.speed_kmh else repr(float(self.speed_kmh))
        return f"v{speed}_{self.road_class}_s{self.seed}"

    @property
    def speed_m_per_s(self) -> float:
        return self.speed_kmh / KMH_PER_M_PER_S

    @property
    def road_class_index(self) -> int:
        """1..8 for A..H, the RoadProfile FMU's ``road_class`` parameter."""
        return ROAD_CLASSES.index(self.road_class) + 1

    def overrides(self, road_component: str = "road") -> Tuple[str, ...]:
        """``--set`` strings that put this case into the system's RoadProfile component."""
        return (
            f"{road_component}.speed={self.speed_m_per_s!r}",
            f"{road_component}.road_class={self.road_class_index}",
            f"{road_component}.seed={self.seed}",
        )


def parse_speeds_kmh(text: str) -> List[float]:
    """``"40,60,80"`` or ``"start:stop:step"`` (stop included when on the grid) -> speeds in km/h, all > 0."""
    text = text.strip()
    try:
        if ":" in text:
            parts = [float(p) for p in text.split(":")]
            if len(parts) != 3:
                raise ValueError
            start, stop, step = parts
            if step <= 0 or stop < start:
                raise OptionError(f"--speeds {text!r}: need start <= stop and step > 0")
            count = int(round((stop - start) / step)) + 1
            speeds = [start + k * step for k in range(count) if start + k * step <= stop + 1e-9 * step]
        else:
            speeds = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise OptionError(f"--speeds {text!r}: expected a list like 40,60,80 or start:stop:step in km/h") from None
    if not speeds or any(not (0.0 < s < float("inf")) for s in speeds):
        raise OptionError(f"--speeds {text!r}: every speed must be a finite number > 0 km/h")
    return speeds


def parse_road_classes(text: str) -> List[str]:
    """``"A-H"``, ``"C,E"`` or ``"B-D,G"`` -> ordered unique class letters."""
    letters: List[str] = []
    for token in (t.strip().upper() for t in text.split(",")):
        match = re.fullmatch(r"([A-H])(?:-([A-H]))?", token)
        if not match:
            raise OptionError(f"--classes {text!r}: {token!r} is not an ISO 8608 class A..H or a range like A-H")
        first, last = match.group(1), match.group(2) or match.group(1)
        i, j = ROAD_CLASSES.index(first), ROAD_CLASSES.index(last)
        if j < i:
            raise OptionError(f"--classes {text!r}: range {token!r} runs backwards")
        letters.extend(c for c in ROAD_CLASSES[i : j + 1] if c not in letters)
    return letters


def make_cases(speeds_kmh: Sequence[float], road_classes: Sequence[str], seeds: int, base_seed: int = 1) -> List[Case]:
    """All combinations, ordered speed-major; seeds are ``base_seed .. base_seed + seeds - 1``."""
    if seeds < 1:
        raise OptionError(f"--seeds {seeds}: need at least 1 road realization per case")
    if base_seed < 0 or base_seed + seeds - 1 > SEED_MAX:
        raise OptionError(f"--base-seed {base_seed} with --seeds {seeds}: the seeds must lie in 0..{SEED_MAX} "
                          f"(the RoadProfile FMU's Integer seed)")
    cases = [
        Case(float(v), c, base_seed + k)
        for v, c, k in itertools.product(speeds_kmh, road_classes, range(seeds))
    ]
    seen: dict = {}
    for case in cases:
        if case.case_id in seen:
            raise OptionError(f"--speeds: {seen[case.case_id].speed_kmh!r} and {case.speed_kmh!r} km/h give the same "
                              f"case {case.case_id} (listed twice?)")
        seen[case.case_id] = case
    return cases
