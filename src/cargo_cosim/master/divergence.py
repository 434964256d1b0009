"""Divergence: recorded values that no working run produces end the run, naming the variable, value and time.

A row is checked when it reaches the sinks (at output points, the whole block at once with numpy: nothing added
to the stepping loop). A value diverges when it is

- not finite (NaN or an infinity): the arithmetic has already broken down;
- above the ``max`` its modelDescription declares (FMI 2.0.4 section 2.2.7: the value is not allowed above it);
- larger in magnitude than ``factor x |nominal|`` for a variable that declares a nominal value
  (:attr:`~cargo_cosim.master.settings.SimulationSettings.divergence_factor`, default 1e6): nominal is the
  variable's order of magnitude (FMI 2.0.4 section 2.2.7, "nominal value ... used to scale"), and a value a
  million times beyond it is a blow-up, not a state of the model (an unstable step: the rope model at a 50 ms step
  grows by ~10x per step from a few seconds on, past 1e9 kN).

The declared ``min`` is not used: outputs such as a tension with ``min="0"`` reach -1e-17 by round-off in working
runs. The first diverging row ends the run (rows up to and including it are kept), the first diverging column of
that row is named.
"""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy as np

from .component import VariableInfo


class Bounds:
    """Per recorded column: the largest allowed value and the largest allowed magnitude (inf: none)."""

    def __init__(self, names: Sequence[str], infos: Sequence[Optional[VariableInfo]], units: Sequence[Optional[str]],
                 factor: Optional[float]) -> None:
        self.names, self.units = tuple(names), tuple(units)
        high = np.full(len(infos), np.inf)
        magnitude = np.full(len(infos), np.inf)
        # String columns hold NaN in the numeric block (their text travels beside it): not checked
        self.unchecked = np.array([info is not None and info.type.value == "String" for info in infos], dtype=bool)
        for j, info in enumerate(infos):
            if info is None:
                continue
            if info.max is not None:
                high[j] = info.max
            if factor is not None and info.nominal is not None and info.nominal != 0.0:
                magnitude[j] = factor * abs(info.nominal)
        self.high, self.magnitude = high, magnitude
        self.factor = factor

    def first_violation(self, values: np.ndarray) -> Optional[Tuple[int, int]]:
        """(row, column) of the first diverging value of a block, or None."""
        ok = np.isfinite(values) & (values <= self.high) & (np.abs(values) <= self.magnitude)
        if self.unchecked.any():
            ok |= self.unchecked
        if ok.all():
            return None
        flat = int(np.argmin(ok.ravel()))  # the first False in row order
        return divmod(flat, values.shape[1])

    def message(self, value: float, column: int, time_s: float) -> str:
        name, unit = self.names[column], self.units[column]
        shown = f"{value!r}" + (f" {unit}" if unit and unit != "1" else "")
        if not np.isfinite(value):
            why = "not a finite number"
        elif value > self.high[column]:
            why = f"above its declared max {float(self.high[column])!r}"
        else:
            nominal = self.magnitude[column] / self.factor
            why = f"beyond {self.factor:g} x its nominal {nominal:g}"
        return f"diverged: {name} = {shown} at t = {time_s!r} s ({why}); reduce the step size?"
