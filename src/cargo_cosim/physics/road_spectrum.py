"""ISO 8608 road roughness spectra and a Welch estimate of a sampled profile's spectrum.

All spectra here are **one-sided spatial displacement PSDs** ``Gd(n)`` in m^3 (m^2 per cycle/m), with the spatial
frequency ``n`` in cycles/m, so that the variance of the elevation is ``integral_0^inf Gd(n) dn`` (m^2).

ISO 8608:2016 fits measured roads with ``Gd(n) = Gd(n0) (n / n0)^(-w)``, reference spatial frequency
``n0 = 0.1 cycles/m``, waviness ``w = 2``; classes A..H are given by the geometric mean of ``Gd(n0)`` over each class:
A = 16e-6 m^3, and each class is 4 times the previous one (H = 262144e-6 m^3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError, require_positive

N0_CYCLES_PER_M = 0.1
"""ISO 8608 reference spatial frequency n0 (cycles/m)."""

ISO8608_WAVINESS = 2.0
"""ISO 8608 waviness exponent w of ``Gd(n) = Gd(n0) (n/n0)^-w``."""

ISO8608_GD_N0_M3: dict[str, float] = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}
"""Geometric-mean Gd(n0) of ISO 8608 classes A..H (m^3): A 16e-6, B 64e-6, ..., H 262144e-6."""


def road_class_gd_n0_m3(road_class: str | int) -> float:
    """Geometric-mean ``Gd(n0)`` in m^3 of ISO 8608 class ``road_class``.

    ``road_class`` is a letter ``"A"``..``"H"`` (case-insensitive) or its number 1..8 (A = 1). Anything else raises
    :class:`ParameterError`.
    """
    if isinstance(road_class, str):
        key = road_class.strip().upper()
        if key in ISO8608_GD_N0_M3:
            return ISO8608_GD_N0_M3[key]
    elif isinstance(road_class, (int, np.integer)) and not isinstance(road_class, bool):
        if 1 <= int(road_class) <= 8:
            return ISO8608_GD_N0_M3["ABCDEFGH"[int(road_class) - 1]]
    raise ParameterError("road_class", road_class, "one of 'A'..'H' or 1..8 (ISO 8608)")


@dataclass(frozen=True)
class Iso8608Spectrum:
    """Displacement PSD ``Gd(n) = gd_n0_m3 * (n / n0_cycles_per_m)^(-waviness)`` (m^3, one-sided, spatial).

    Attributes:
        gd_n0_m3: ``Gd(n0)`` in m^3 (class E: 4096e-6), > 0.
        n0_cycles_per_m: reference spatial frequency n0 (cycles/m), > 0; ISO 8608: 0.1.
        waviness: exponent w (-), > 0; ISO 8608: 2.
    """

    gd_n0_m3: float
    n0_cycles_per_m: float = N0_CYCLES_PER_M
    waviness: float = ISO8608_WAVINESS

    def __post_init__(self) -> None:
        object.__setattr__(self, "gd_n0_m3", require_positive("gd_n0_m3", self.gd_n0_m3, "m^3"))
        object.__setattr__(
            self, "n0_cycles_per_m", require_positive("n0_cycles_per_m", self.n0_cycles_per_m, "cycles/m")
        )
        object.__setattr__(self, "waviness", require_positive("waviness", self.waviness))

    @classmethod
    def from_class(cls, road_class: str | int) -> Iso8608Spectrum:
        """The ISO 8608 spectrum of class ``road_class`` ("A".."H" or 1..8), n0 = 0.1 cycles/m, w = 2."""
        return cls(gd_n0_m3=road_class_gd_n0_m3(road_class))

    def psd_m3(self, n_cycles_per_m: float | np.ndarray) -> float | np.ndarray:
        """``Gd(n)`` in m^3 at spatial frequency ``n`` (cycles/m, every value > 0)."""
        n = np.asarray(n_cycles_per_m, dtype=float)
        if n.size and not np.all(n > 0.0):
            raise ParameterError("n_cycles_per_m", float(np.min(n)), "> 0 (every value)", "cycles/m")
        gd = self.gd_n0_m3 * (n / self.n0_cycles_per_m) ** (-self.waviness)
        return float(gd) if gd.ndim == 0 else gd

    def band_variance_m2(self, n_low_cycles_per_m: float, n_high_cycles_per_m: float) -> float:
        """Elevation variance in the band, ``integral_{n1}^{n2} Gd(n) dn`` (m^2), in closed form.

        ``Gd(n0) n0^w (n1^(1-w) - n2^(1-w)) / (w - 1)`` for w != 1 (w = 2: ``Gd(n0) n0^2 (1/n1 - 1/n2)``), and
        ``Gd(n0) n0 ln(n2/n1)`` for w = 1.
        """
        n1 = require_positive("n_low_cycles_per_m", n_low_cycles_per_m, "cycles/m")
        n2 = require_positive("n_high_cycles_per_m", n_high_cycles_per_m, "cycles/m")
        if n2 < n1:
            raise ParameterError("n_high_cycles_per_m", n2, f">= n_low_cycles_per_m = {n1}", "cycles/m")
        return float(self.bin_variances_m2(np.array([n1, n2]))[0])

    def bin_variances_m2(self, edges_cycles_per_m: np.ndarray) -> np.ndarray:
        """Variance ``integral Gd dn`` (m^2) of each band ``[edges[k], edges[k+1]]``; edges > 0, non-decreasing."""
        e = np.asarray(edges_cycles_per_m, dtype=float)
        w, n0, gd = self.waviness, self.n0_cycles_per_m, self.gd_n0_m3
        if abs(w - 1.0) < 1e-12:
            return gd * n0 * np.diff(np.log(e))
        # Gd(n0) n0^w n^(1-w) / (1-w) is the antiderivative; written with (n/n0) to stay well scaled.
        antiderivative = gd * n0 * (e / n0) ** (1.0 - w) / (1.0 - w)
        return np.diff(antiderivative)

    def rms_m(self, n_low_cycles_per_m: float, n_high_cycles_per_m: float) -> float:
        """Elevation RMS (m) in the band: ``sqrt(band_variance_m2)``; class E, 0.011..2.83 cycles/m: 60.9 mm."""
        return math.sqrt(self.band_variance_m2(n_low_cycles_per_m, n_high_cycles_per_m))


def default_nperseg(samples: int) -> int:
    """Welch segment length used when none is given: the largest power of two <= samples / 8, at least 256
    (or all samples if fewer). Eight segments with 50 % overlap give ~15 averages (about +-0.5 dB per bin)."""
    if samples <= 256:
        return samples
    return max(256, 1 << int(math.floor(math.log2(samples / 8.0))))


def estimate_psd_m3(
    z_m: np.ndarray, dx_m: float, nperseg: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Welch estimate of the one-sided spatial displacement PSD of a profile sampled every ``dx_m`` metres.

    ``scipy.signal.welch`` with a Hann window, 50 % overlap, the mean of each segment removed, ``fs = 1/dx``
    (samples per metre) and density scaling, so that ``sum(gd) * dn`` equals the profile's variance (Parseval).

    Args:
        z_m: elevations (m), 1-D, finite, at least 2 samples.
        dx_m: spacing of the samples (m), > 0 (a time record sampled every dt at speed v: dx = v dt).
        nperseg: samples per Welch segment, 2..len(z_m); default :func:`default_nperseg`. The frequency resolution
            is ``1 / (nperseg dx)`` cycles/m: to resolve n = 0.011 cycles/m it must be well below 0.011.

    Returns:
        ``(n_cycles_per_m, gd_m3)``: spatial frequencies 0 .. 1/(2 dx) (cycles/m) and ``Gd(n)`` (m^3).
    """
    from scipy import signal  # noqa: PLC0415 - imported here: ~2 s, and only the PSD estimate needs it

    z = np.asarray(z_m, dtype=float)
    if z.ndim != 1 or z.size < 2:
        raise ParameterError("z_m", f"array of shape {z.shape}", "a 1-D array of at least 2 samples")
    if not np.all(np.isfinite(z)):
        raise ParameterError("z_m", "array with non-finite values", "finite values only", "m")
    dx = require_positive("dx_m", dx_m, "m")
    if nperseg is None:
        nperseg = default_nperseg(z.size)
    if isinstance(nperseg, bool) or not isinstance(nperseg, (int, np.integer)) or not 2 <= nperseg <= z.size:
        raise ParameterError("nperseg", nperseg, f"an integer in [2, {z.size}] (the number of samples)")
    n, gd = signal.welch(
        z, fs=1.0 / dx, window="hann", nperseg=int(nperseg), detrend="constant", return_onesided=True,
        scaling="density",
    )
    return n, gd
