"""Road profile as a superposition of harmonics with seeded random phases: a pure function of distance.

``z(x) = w(x) * sum_k A_k cos(2 pi n_k x + phi_k)``  (m), x the distance travelled (m), n_k in cycles/m,
phi_k = 2 pi u_k with u_k uniform in [0, 1) from the portable generator (:mod:`.portable_random`, stream 1 of
the seed: the same phases in Python and in the native C road), ``w(x)`` an optional fade-in (1 by default).

Discretisation of the band [n_min, n_max] into ``harmonics`` bins (edges e_0 < ... < e_N):

* ``LOG`` (default): geometrically spaced edges, ``n_k = sqrt(e_k e_(k+1))``. The ISO 8608 spectrum falls as
  n^-2, so the variance per unit log n falls as 1/n: log bins put the resolution where the variance is (each bin of
  the default band holds ~ 2.8 % of it with 200 harmonics, the lowest) instead of spending most harmonics at short
  wavelengths that carry almost nothing. The frequencies are incommensurate, so the profile never repeats.
  A linearly spaced set repeats every 1/dn metres (354 m for 1000 harmonics on the default band) and puts ~ 20 % of
  the variance into its first harmonic.
* ``LINEAR``: equal-width bins, ``n_k`` the bin centre; offered for comparison with textbook implementations.

Amplitude: ``A_k = sqrt(2 Gd(n_k) dn_k)`` to first order; we use the exact bin integral,
``A_k = sqrt(2 integral_{e_k}^{e_(k+1)} Gd(n) dn)``, so that the profile's variance ``sum A_k^2 / 2`` equals the
band variance of the spectrum exactly for any number of harmonics (class E, 0.011..2.83 cycles/m: RMS 60.9 mm).

Because z depends only on x, a co-simulation that samples the road at any step size (x = v t) sees the same road:
equal x gives bit-identical z, whatever else is evaluated in the same call.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import portable_random
from .errors import ParameterError, require_non_negative, require_positive
from .road_spectrum import Iso8608Spectrum

DEFAULT_N_MIN_CYCLES_PER_M = 0.011
DEFAULT_N_MAX_CYCLES_PER_M = 2.83
DEFAULT_HARMONICS = 200

_ROWS_PER_CHUNK = 2048  # x values evaluated per (rows x harmonics) block: bounds the temporary arrays to ~3 MB


class HarmonicSpacing(enum.Enum):
    """How the band is split into harmonics: geometric (LOG, default) or equal-width (LINEAR) bins."""

    LOG = "log"
    LINEAR = "linear"


def require_seed(seed: object) -> int:
    """Return ``seed`` if it is an int in [0, 2^32) (a :mod:`.portable_random` seed), else raise
    :class:`ParameterError`."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 1 << 32:
        raise ParameterError("seed", seed, "an integer in [0, 2^32)")
    return int(seed)


def band_edges(n_min: float, n_max: float, harmonics: int, spacing: HarmonicSpacing) -> list[float]:
    """Bin edges e_0 = n_min < ... < e_N = n_max: LOG ``e_k = n_min (n_max / n_min)^(k/N)``, LINEAR
    ``e_k = n_min + (n_max - n_min) (k/N)``; written out (not numpy's geomspace) so that C computes the same."""
    n = int(harmonics)
    if spacing is HarmonicSpacing.LOG:
        ratio = n_max / n_min
        inner = [n_min * math.pow(ratio, k / n) for k in range(1, n)]
    else:
        inner = [n_min + (n_max - n_min) * (k / n) for k in range(1, n)]
    return [n_min, *inner, n_max]


def bin_variances_m2(spectrum: Iso8608Spectrum, edges: list[float]) -> list[float]:
    """``integral Gd dn`` over each bin (m^2), as :meth:`Iso8608Spectrum.bin_variances_m2`, in scalar ``math``:
    antiderivative ``Gd(n0) n0 (n/n0)^(1-w) / (1-w)`` (``Gd(n0) n0 ln n`` for w = 1)."""
    w, n0, gd = spectrum.waviness, spectrum.n0_cycles_per_m, spectrum.gd_n0_m3
    if abs(w - 1.0) < 1e-12:
        logs = [math.log(e) for e in edges]
        return [gd * n0 * (logs[k + 1] - logs[k]) for k in range(len(edges) - 1)]
    f = [gd * n0 * math.pow(e / n0, 1.0 - w) / (1.0 - w) for e in edges]
    return [f[k + 1] - f[k] for k in range(len(edges) - 1)]


@dataclass(frozen=True)
class HarmonicRoad:
    """Random-phase harmonic road profile over a spatial band; a pure, vectorised function of distance.

    Attributes:
        spectrum: target displacement PSD (e.g. ``Iso8608Spectrum.from_class("E")``).
        n_min_cycles_per_m, n_max_cycles_per_m: band (cycles/m), 0 < n_min < n_max; default 0.011..2.83.
        harmonics: number of harmonics N >= 1 (default 200).
        seed: seed of the random phases, int in [0, 2^32).
        spacing: :class:`HarmonicSpacing` of the band (default LOG; see the module docstring for why).
        fade_in_m: length (m) >= 0 of a raised-cosine fade-in ``w(x) = (1 - cos(pi x / L)) / 2`` on [0, L)
            (w = 0 for x < 0, 1 for x >= L), so that a vehicle at rest on z = 0 starts without a step;
            0 (default) leaves the profile untouched.
    """

    spectrum: Iso8608Spectrum
    n_min_cycles_per_m: float = DEFAULT_N_MIN_CYCLES_PER_M
    n_max_cycles_per_m: float = DEFAULT_N_MAX_CYCLES_PER_M
    harmonics: int = DEFAULT_HARMONICS
    seed: int = 0
    spacing: HarmonicSpacing = HarmonicSpacing.LOG
    fade_in_m: float = 0.0
    _n_cycles_per_m: np.ndarray = field(init=False, repr=False, compare=False)
    _amplitude_m: np.ndarray = field(init=False, repr=False, compare=False)
    _phase_rad: np.ndarray = field(init=False, repr=False, compare=False)
    _omega_rad_per_m: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.spectrum, Iso8608Spectrum):
            raise ParameterError("spectrum", self.spectrum, "an Iso8608Spectrum")
        n1 = require_positive("n_min_cycles_per_m", self.n_min_cycles_per_m, "cycles/m")
        n2 = require_positive("n_max_cycles_per_m", self.n_max_cycles_per_m, "cycles/m")
        if not n1 < n2:
            raise ParameterError(
                "n_min_cycles_per_m", n1, f"< n_max_cycles_per_m = {n2} (a band n_min < n_max)", "cycles/m"
            )
        h = self.harmonics
        if isinstance(h, bool) or not isinstance(h, (int, np.integer)) or h < 1:
            raise ParameterError("harmonics", h, "an integer >= 1")
        if not isinstance(self.spacing, HarmonicSpacing):
            raise ParameterError("spacing", self.spacing, f"one of {[s.name for s in HarmonicSpacing]}")
        set_ = object.__setattr__
        set_(self, "n_min_cycles_per_m", n1)
        set_(self, "n_max_cycles_per_m", n2)
        set_(self, "harmonics", int(h))
        set_(self, "seed", require_seed(self.seed))
        set_(self, "fade_in_m", require_non_negative("fade_in_m", self.fade_in_m, "m"))

        # the tables in scalar libm arithmetic, element by element: the native C road computes the same doubles
        edges = band_edges(n1, n2, int(h), self.spacing)
        if self.spacing is HarmonicSpacing.LOG:
            centres = np.array([math.sqrt(edges[k] * edges[k + 1]) for k in range(int(h))])
        else:
            centres = np.array([0.5 * (edges[k] + edges[k + 1]) for k in range(int(h))])
        amplitudes = np.array([math.sqrt(2.0 * v) for v in bin_variances_m2(self.spectrum, edges)])
        key = portable_random.stream_key(self.seed, portable_random.STREAM_HARMONIC_PHASES)
        phases = 2.0 * np.pi * portable_random.uniforms(key, 0, int(h))
        for name, value in (
            ("_n_cycles_per_m", centres),
            ("_amplitude_m", amplitudes),
            ("_phase_rad", phases),
            ("_omega_rad_per_m", 2.0 * np.pi * centres),
        ):
            value.setflags(write=False)
            set_(self, name, value)

    # --- the harmonics -------------------------------------------------------------------------------------------
    @property
    def frequencies_cycles_per_m(self) -> np.ndarray:
        """Spatial frequencies n_k (cycles/m) of the harmonics, ascending (read-only)."""
        return self._n_cycles_per_m

    @property
    def amplitudes_m(self) -> np.ndarray:
        """Amplitudes A_k (m) of the harmonics (read-only)."""
        return self._amplitude_m

    @property
    def phases_rad(self) -> np.ndarray:
        """Phases phi_k (rad) in [0, 2 pi) of the harmonics (read-only)."""
        return self._phase_rad

    @property
    def variance_m2(self) -> float:
        """Ensemble variance of the (un-faded) profile, ``sum A_k^2 / 2`` (m^2) = the band variance of the spectrum."""
        return float(np.sum(self._amplitude_m**2) / 2.0)

    @property
    def rms_m(self) -> float:
        """Ensemble RMS of the profile, ``sqrt(variance_m2)`` (m)."""
        return math.sqrt(self.variance_m2)

    # --- evaluation ----------------------------------------------------------------------------------------------
    def elevation_m(self, x_m: float | np.ndarray) -> float | np.ndarray:
        """Elevation ``z(x)`` (m) at distance ``x_m`` (m, scalar or array; same shape returned)."""
        return self._evaluate(x_m, want_slope=False)[0]

    def slope(self, x_m: float | np.ndarray) -> float | np.ndarray:
        """Slope ``dz/dx`` (m/m) at ``x_m``: ``-sum_k A_k 2 pi n_k sin(2 pi n_k x + phi_k)`` (times the fade-in,
        plus ``w'(x) z``). At speed v the vertical road velocity is ``v * slope``."""
        return self.evaluate(x_m)[1]

    def evaluate(self, x_m: float | np.ndarray) -> tuple[float | np.ndarray, float | np.ndarray]:
        """``(z_m, dz_dx)`` at ``x_m`` in one pass (the phases are shared): what a road FMU needs per step."""
        z, dz = self._evaluate(x_m, want_slope=True)
        return z, dz

    def _evaluate(self, x_m: float | np.ndarray, want_slope: bool) -> tuple[Any, Any]:
        x = np.asarray(x_m, dtype=float)
        if not np.all(np.isfinite(x)):
            raise ParameterError("x_m", "a value that is not finite", "finite distances", "m")
        flat = x.reshape(-1)
        z = np.empty(flat.shape)
        dz = np.empty(flat.shape) if want_slope else z  # without want_slope an alias that is never written
        slope_amplitude = -self._amplitude_m * self._omega_rad_per_m
        for start in range(0, flat.size, _ROWS_PER_CHUNK):
            rows = flat[start : start + _ROWS_PER_CHUNK]
            stop = start + rows.size
            # Every x is one row of the same (rows x N) computation, reduced along the contiguous harmonic axis,
            # so its result does not depend on which other x share the call.
            phase = np.multiply.outer(rows, self._omega_rad_per_m)
            phase += self._phase_rad
            if want_slope:
                terms = np.sin(phase)
                terms *= slope_amplitude
                dz[start:stop] = np.sum(terms, axis=1)
            np.cos(phase, out=phase)
            phase *= self._amplitude_m
            z[start:stop] = np.sum(phase, axis=1)
        if self.fade_in_m > 0.0:
            w, dw = _raised_cosine_fade(flat, self.fade_in_m)
            if want_slope:
                dz = w * dz + dw * z
            z = w * z
        if x.ndim == 0:
            return float(z[0]), (float(dz[0]) if want_slope else None)
        return z.reshape(x.shape), (dz.reshape(x.shape) if want_slope else None)


def _raised_cosine_fade(x_m: np.ndarray, length_m: float) -> tuple[np.ndarray, np.ndarray]:
    """``w(x) = (1 - cos(pi x / L)) / 2`` on [0, L), 0 before, 1 after, and ``dw/dx`` (1/m); C1-continuous."""
    s = np.clip(x_m / length_m, 0.0, 1.0)
    inside = (x_m > 0.0) & (x_m < length_m)
    w = 0.5 * (1.0 - np.cos(np.pi * s))
    dw = np.where(inside, 0.5 * np.pi / length_m * np.sin(np.pi * s), 0.0)
    return w, dw
