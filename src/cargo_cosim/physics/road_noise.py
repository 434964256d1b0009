"""The paper's filtered-white-noise road: a seeded Ornstein-Uhlenbeck process on its own time grid.

Model (time domain, vehicle at constant speed v):

    dz/dt = -a z + 2 pi n0 sqrt(Gd(n0) v) w(t),   a = 2 pi n00 v   (1/s),

with w(t) white noise of unit one-sided PSD and the lower cut-off n00 = 0.011 cycles/m. Its stationary spatial PSD
is ``Gd(n) = Gd(n0) n0^2 / (n^2 + n00^2)`` (m^3): the ISO 8608 ``Gd(n0) (n/n0)^-2`` above ~ 10 n00, flattened
below n00 so that the variance stays finite, ``sigma^2 = pi n0^2 Gd(n0) / (2 n00)`` (class E: sigma = 76.5 mm).

Discretisation: the exact update of the process over one internal step dt (no Euler error, any dt),

    z_(j+1) = e^(-a dt) z_j + sigma sqrt(1 - e^(-2 a dt)) xi_j,   xi_j ~ N(0, 1) iid,

on the grid ``t_j = j dt_internal_s`` that is fixed by the road, not by the caller, with ``xi_j = normal(key, j + 1)``
of the portable generator (:mod:`.portable_random`, stream 2 of the seed; ``normal(key, 0)`` is the stationary
start): the grid values depend only on the seed, never on how often or at which times the road is queried, and
the native C road computes the same numbers. Between grid points the road is linear: ``value_at(t)`` returns the
interpolated elevation and the slope of the current segment, so dz/dt is consistent with z.
"""

from __future__ import annotations

import enum
import math
import sys
from dataclasses import dataclass

import numpy as np

from . import portable_random
from .errors import ParameterError, require_positive
from .road_harmonic import require_seed
from .road_spectrum import Iso8608Spectrum

DEFAULT_N00_CYCLES_PER_M = 0.011
DEFAULT_DT_INTERNAL_S = 1e-3
_GRID_SNAP = 1e-9  # |t/dt - j| below this (in grid steps) counts as the grid point j itself
_MAX_CHUNK_STEPS = 1 << 18  # grid steps generated per array when the road jumps far ahead (2 MB of normals)
# normals computed ahead for the step-by-step path, as one block: a normal is a function of its index alone
# (counter-based), so the block is a cache and changes no value; it vectorizes the bit mixing
_NORMALS_BLOCK = 256


class InitialElevation(enum.Enum):
    """Start of the noise road: ZERO (z_0 = 0 m, the default: a vehicle at rest on z = 0 sees no step) or
    STATIONARY (z_0 ~ N(0, sigma^2), the stationary distribution: no start-up transient of length 1/a)."""

    ZERO = "zero"
    STATIONARY = "stationary"


@dataclass(frozen=True)
class FilteredWhiteNoiseState:
    """Everything that determines the continuation of a :class:`FilteredWhiteNoiseRoad` (picklable).

    ``grid_index`` j of the current segment [t_j, t_(j+1)], its end values ``z_m`` = z_j and ``z_next_m`` = z_(j+1)
    (m), ``last_time_s`` the latest time queried, and ``road_key`` the parameters of the road it belongs to
    (checked on :meth:`FilteredWhiteNoiseRoad.set_state`). The generator has no state of its own: the next
    normal is ``normal(key, grid_index + 2)``.
    """

    grid_index: int
    z_m: float
    z_next_m: float
    last_time_s: float
    road_key: tuple[object, ...]


class FilteredWhiteNoiseRoad:
    """Filtered-white-noise road elevation at speed v; stateful, on its internal time grid (see module docstring).

    Args:
        spectrum: ISO 8608 spectrum (Gd(n0), n0); the process' PSD is ``Gd(n0) n0^2 / (n^2 + n00^2)``. Its
            waviness must be 2: the first-order filter rolls off as n^-2 by construction.
        speed_m_per_s: vehicle speed v (m/s), > 0 (the paper: 60 km/h = 16.67 m/s).
        n00_cycles_per_m: lower cut-off n00 (cycles/m), > 0; the paper: 0.011.
        seed: seed (int in [0, 2^32)) of the portable generator's stream 2 (:mod:`.portable_random`).
        dt_internal_s: internal grid step (s), > 0. The grid resolves spatial frequencies up to
            ``1 / (2 v dt)`` cycles/m (500 Hz, 30 cycles/m at 60 km/h for the default 1 ms).
        initial: :class:`InitialElevation` of z_0 (default ZERO).
    """

    def __init__(
        self,
        spectrum: Iso8608Spectrum,
        speed_m_per_s: float,
        n00_cycles_per_m: float = DEFAULT_N00_CYCLES_PER_M,
        seed: int = 0,
        dt_internal_s: float = DEFAULT_DT_INTERNAL_S,
        initial: InitialElevation = InitialElevation.ZERO,
    ) -> None:
        if not isinstance(spectrum, Iso8608Spectrum):
            raise ParameterError("spectrum", spectrum, "an Iso8608Spectrum")
        if spectrum.waviness != 2.0:
            raise ParameterError(
                "spectrum.waviness", spectrum.waviness, "2.0 (the first-order filter rolls off as n^-2)"
            )
        if not isinstance(initial, InitialElevation):
            raise ParameterError("initial", initial, f"one of {[i.name for i in InitialElevation]}")
        self.spectrum = spectrum
        self.speed_m_per_s = require_positive("speed_m_per_s", speed_m_per_s, "m/s")
        self.n00_cycles_per_m = require_positive("n00_cycles_per_m", n00_cycles_per_m, "cycles/m")
        self.seed = require_seed(seed)
        self.dt_internal_s = require_positive("dt_internal_s", dt_internal_s, "s")
        self.initial = initial
        self._key_noise = portable_random.stream_key(self.seed, portable_random.STREAM_NOISE_NORMALS)
        n0, gd = spectrum.n0_cycles_per_m, spectrum.gd_n0_m3
        self.a_per_s = 2.0 * math.pi * self.n00_cycles_per_m * self.speed_m_per_s
        self.sigma_m = math.sqrt(math.pi * n0**2 * gd / (2.0 * self.n00_cycles_per_m))
        self._alpha = math.exp(-self.a_per_s * self.dt_internal_s)
        # sqrt(1 - e^(-2 a dt)) via expm1 keeps its accuracy when a dt << 1
        self._beta_m = self.sigma_m * math.sqrt(-math.expm1(-2.0 * self.a_per_s * self.dt_internal_s))
        self.reset()

    # --- spectrum of the process ---------------------------------------------------------------------------------
    def psd_m3(self, n_cycles_per_m: float | np.ndarray) -> float | np.ndarray:
        """Stationary one-sided spatial PSD ``Gd(n0) n0^2 / (n^2 + n00^2)`` (m^3) of the continuous process."""
        n = np.asarray(n_cycles_per_m, dtype=float)
        g = self.spectrum.gd_n0_m3 * self.spectrum.n0_cycles_per_m**2 / (n**2 + self.n00_cycles_per_m**2)
        return float(g) if g.ndim == 0 else g

    @property
    def dx_internal_m(self) -> float:
        """Distance between internal grid points, ``v dt_internal`` (m)."""
        return self.speed_m_per_s * self.dt_internal_s

    # --- stepping ------------------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to t = 0 (the road is then replayed identically: its normals are functions of their index)."""
        self._drop_buffer()
        z0 = self.sigma_m * self._normal(0) if self.initial is InitialElevation.STATIONARY else 0.0
        self._j = 0
        self._z = z0
        self._z_next = self._beta_m * self._normal(1) + self._alpha * z0
        self._last_t = 0.0

    def value_at(self, t_s: float) -> tuple[float, float]:
        """``(z_m, dz_m_per_s)`` at time ``t_s`` (s), which must be >= 0 and >= the previous query.

        ``z`` is linear between grid points; ``dz`` is the slope ``(z_(j+1) - z_j) / dt`` of the segment
        [t_j, t_(j+1)) that contains t (a time within 1e-9 grid steps, plus rounding, of t_j counts as t_j).
        """
        t = float(t_s)
        if not (t >= 0.0 and math.isfinite(t)):
            raise ParameterError("t_s", t_s, ">= 0 and finite", "s")
        if t < self._last_t:
            previous = f">= the previous query time {self._last_t!r} (time must not decrease)"
            raise ParameterError("t_s", t_s, previous, "s")
        j, frac = self._grid_position(t)
        if j < self._j:  # a hair before t_j of the segment that an earlier query entered by snapping
            j, frac = self._j, 0.0
        if j > self._j:
            self._move_to(j)
        self._last_t = t
        slope = (self._z_next - self._z) / self.dt_internal_s
        z = self._z if frac == 0.0 else self._z + (self._z_next - self._z) * frac
        return z, slope

    def _grid_position(self, t_s: float) -> tuple[int, float]:
        """``(j, frac)`` with ``t = (j + frac) dt``, 0 <= frac < 1; frac = 0 exactly when t is a grid point up to
        the rounding of ``t = k h`` (1e-9 steps plus a few ulps of t/dt), so grid values are returned exactly."""
        q = t_s / self.dt_internal_s
        j = round(q)
        if abs(q - j) <= _GRID_SNAP + 16.0 * sys.float_info.epsilon * q:
            return j, 0.0
        j = math.floor(q)
        return j, q - j

    def _move_to(self, j: int) -> None:
        """Advance the current segment to [t_j, t_(j+1)]: z_(j+1) = alpha z_j + beta normal(key, j + 1)."""
        steps = j - self._j
        if steps == 1:
            self._z, self._z_next = self._z_next, self._beta_m * self._normal(j + 1) + self._alpha * self._z_next
            self._j = j
            return
        while steps > 0:  # in chunks, so that a long jump in time does not allocate one array per grid step
            chunk = min(steps, _MAX_CHUNK_STEPS)
            # z_(j0+2) .. z_(j0+1+chunk), j0 the current index: normals j0+2 .. j0+1+chunk
            values = self._advance(self._z_next, self._j + 2, chunk)
            self._z = float(values[-2]) if chunk >= 2 else self._z_next
            self._z_next = float(values[-1])
            self._j += chunk
            steps -= chunk

    _buffer: list[float]  # the normals from _buffer_start on (_drop_buffer empties it)
    _buffer_start: int

    def _normal(self, index: int) -> float:
        """``normal(key, index)``, from a block computed ahead (the co-simulation's every-step case)."""
        offset = index - self._buffer_start
        if not 0 <= offset < len(self._buffer):
            self._buffer_start = index
            self._buffer = portable_random.normals(self._key_noise, index, _NORMALS_BLOCK).tolist()
            offset = 0
        return self._buffer[offset]

    def _drop_buffer(self) -> None:
        self._buffer = []
        self._buffer_start = 0

    def _advance(self, z_start_m: float, first_normal: int, steps: int) -> np.ndarray:
        """The next ``steps`` grid values after ``z_start_m`` by the exact update, with the normals
        ``first_normal ..``. ``lfilter([beta], [1, -alpha])`` computes ``y_i = beta xi_i + alpha y_(i-1)`` element
        by element (direct form II transposed: ``y = b0 x + state``), the arithmetic of the step-by-step path,
        so the grid values do not depend on how the stepping is split up.
        """
        from scipy import signal  # noqa: PLC0415 - here, not at import: an FMU that steps every grid point never needs it

        xi = portable_random.normals(self._key_noise, first_normal, steps)
        y, _ = signal.lfilter([self._beta_m], [1.0, -self._alpha], xi, zi=[self._alpha * z_start_m])
        return y

    # --- FMU get/set state ---------------------------------------------------------------------------------------
    def _key(self) -> tuple[object, ...]:
        return (
            self.spectrum.gd_n0_m3, self.spectrum.n0_cycles_per_m, self.speed_m_per_s, self.n00_cycles_per_m,
            self.seed, self.dt_internal_s, self.initial.value,
        )

    def get_state(self) -> FilteredWhiteNoiseState:
        """A snapshot (independent of later stepping) from which :meth:`set_state` continues bit for bit."""
        return FilteredWhiteNoiseState(
            grid_index=self._j, z_m=self._z, z_next_m=float(self._z_next), last_time_s=self._last_t,
            road_key=self._key(),
        )

    def set_state(self, state: FilteredWhiteNoiseState) -> None:
        """Restore a snapshot taken by :meth:`get_state` of a road with the same parameters."""
        if not isinstance(state, FilteredWhiteNoiseState):
            raise ParameterError("state", type(state).__name__, "a FilteredWhiteNoiseState from get_state()")
        if state.road_key != self._key():
            raise ParameterError(
                "state.road_key", state.road_key, f"the parameters of this road {self._key()} (a state of another road)"
            )
        self._drop_buffer()
        self._j, self._z, self._z_next = state.grid_index, state.z_m, state.z_next_m
        self._last_t = state.last_time_s

    # --- whole record --------------------------------------------------------------------------------------------
    def sample_profile(self, duration_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Grid times ``t_j = j dt`` (s) for 0 <= t_j <= duration_s and the elevations z_j (m) there.

        Pure: replays the road from t = 0 with the seed (this object's state is untouched); the values are those
        that :meth:`value_at` returns at the grid points. The distance of sample j is ``x_j = v t_j``.
        """
        duration = float(duration_s)
        if not (duration >= 0.0 and math.isfinite(duration)):
            raise ParameterError("duration_s", duration_s, ">= 0 and finite", "s")
        last, _ = self._grid_position(duration)
        replay = FilteredWhiteNoiseRoad(
            self.spectrum, self.speed_m_per_s, self.n00_cycles_per_m, self.seed, self.dt_internal_s, self.initial
        )
        z = np.empty(last + 1)
        z[0] = replay._z
        if last >= 1:
            z[1] = replay._z_next
        if last >= 2:
            z[2:] = replay._advance(replay._z_next, 2, last - 1)
        return np.arange(last + 1) * self.dt_internal_s, z
