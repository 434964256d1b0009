"""Road profiles under the tire: the paper's sine road (Eq. 15) and ISO 8608 random roads.

This module is the public face of the road physics; the pieces live in
``road_spectrum`` (ISO 8608 classes, :class:`Iso8608Spectrum`, the Welch estimate :func:`estimate_psd_m3`),
``road_harmonic`` (:class:`HarmonicRoad`, a pure function of distance) and
``road_noise`` (:class:`FilteredWhiteNoiseRoad`, the paper's filtered white noise on its own time grid).
All spectra are one-sided spatial displacement PSDs Gd(n) in m^3, n in cycles/m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import require_non_negative, require_positive
from .road_harmonic import (
    DEFAULT_HARMONICS,
    DEFAULT_N_MAX_CYCLES_PER_M,
    DEFAULT_N_MIN_CYCLES_PER_M,
    HarmonicRoad,
    HarmonicSpacing,
)
from .road_noise import (
    DEFAULT_DT_INTERNAL_S,
    DEFAULT_N00_CYCLES_PER_M,
    FilteredWhiteNoiseRoad,
    FilteredWhiteNoiseState,
    InitialElevation,
)
from .road_spectrum import (
    ISO8608_GD_N0_M3,
    ISO8608_WAVINESS,
    N0_CYCLES_PER_M,
    Iso8608Spectrum,
    default_nperseg,
    estimate_psd_m3,
    road_class_gd_n0_m3,
)

PAPER_SINE_AMPLITUDE_M = 0.5e-3
"""Amplitude B0 of the paper's sine road (Sec. 4, Fig. 12: 0.5 mm)."""

PAPER_SINE_FREQUENCY_HZ = 0.33
"""Frequency of the paper's sine road (Sec. 4, Fig. 12: 0.33 Hz)."""

PAPER_SPEED_M_PER_S = 60.0 / 3.6
"""Speed of the paper's random-road run (Sec. 4, Figs. 14-16: class E at 60 km/h)."""


@dataclass(frozen=True)
class SineRoad:
    """Sine road of Eq. 15: ``z(t) = B0 sin(2 pi v t / lambda)`` (m).

    Attributes:
        amplitude_m: B0 (m), >= 0 (the paper: 0.5 mm).
        wavelength_m: lambda (m), > 0.
        speed_m_per_s: v (m/s), > 0.
    """

    amplitude_m: float
    wavelength_m: float
    speed_m_per_s: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude_m", require_non_negative("amplitude_m", self.amplitude_m, "m"))
        object.__setattr__(self, "wavelength_m", require_positive("wavelength_m", self.wavelength_m, "m"))
        object.__setattr__(self, "speed_m_per_s", require_positive("speed_m_per_s", self.speed_m_per_s, "m/s"))

    @classmethod
    def from_frequency(cls, amplitude_m: float, frequency_hz: float, speed_m_per_s: float) -> SineRoad:
        """The sine road with temporal frequency ``f = v / lambda`` at speed v: ``lambda = v / f``."""
        f = require_positive("frequency_hz", frequency_hz, "Hz")
        v = require_positive("speed_m_per_s", speed_m_per_s, "m/s")
        return cls(amplitude_m=amplitude_m, wavelength_m=v / f, speed_m_per_s=v)

    @property
    def frequency_hz(self) -> float:
        """Excitation frequency ``v / lambda`` (Hz)."""
        return self.speed_m_per_s / self.wavelength_m

    @property
    def omega_rad_per_s(self) -> float:
        """Angular frequency ``omega = 2 pi v / lambda`` (rad/s) of Eq. 15."""
        return 2.0 * math.pi * self.frequency_hz

    def z_m(self, t_s: float | np.ndarray) -> float | np.ndarray:
        """Road elevation ``B0 sin(omega t)`` (m) at time ``t_s`` (s)."""
        z = self.amplitude_m * np.sin(self.omega_rad_per_s * np.asarray(t_s, dtype=float))
        return float(z) if z.ndim == 0 else z

    def dz_m_per_s(self, t_s: float | np.ndarray) -> float | np.ndarray:
        """Road vertical velocity ``B0 omega cos(omega t)`` (m/s) at time ``t_s`` (s)."""
        w = self.omega_rad_per_s
        dz = self.amplitude_m * w * np.cos(w * np.asarray(t_s, dtype=float))
        return float(dz) if dz.ndim == 0 else dz


__all__ = [
    "DEFAULT_DT_INTERNAL_S",
    "DEFAULT_HARMONICS",
    "DEFAULT_N00_CYCLES_PER_M",
    "DEFAULT_N_MAX_CYCLES_PER_M",
    "DEFAULT_N_MIN_CYCLES_PER_M",
    "FilteredWhiteNoiseRoad",
    "FilteredWhiteNoiseState",
    "HarmonicRoad",
    "HarmonicSpacing",
    "ISO8608_GD_N0_M3",
    "ISO8608_WAVINESS",
    "InitialElevation",
    "Iso8608Spectrum",
    "N0_CYCLES_PER_M",
    "PAPER_SINE_AMPLITUDE_M",
    "PAPER_SINE_FREQUENCY_HZ",
    "PAPER_SPEED_M_PER_S",
    "SineRoad",
    "default_nperseg",
    "estimate_psd_m3",
    "road_class_gd_n0_m3",
]
