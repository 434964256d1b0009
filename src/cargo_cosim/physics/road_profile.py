"""The road under the tire as one parameter set: which generator (sine, ISO 8608 harmonics or filtered noise) and
its parameters, with the paper's sine road as the default (Eq. 15: B0 = 0.5 mm at 0.33 Hz and 60 km/h).

:func:`make_road` builds the generator of :class:`RoadProfileParams`: ``SineRoad(B0, lambda, v)``, or from the
spectrum ``Gd(n0)`` (``gd_n0_m3``, or the geometric mean of ``road_class`` when it is 0) ``HarmonicRoad`` over
``[n_min, n_max]`` with ``harmonics`` random phases and a raised-cosine fade-in, or ``FilteredWhiteNoiseRoad``
with the cut-off n00 = ``n_min``. The RoadProfile FMU exposes every field (field metadata, :mod:`.declared`).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from .declared import fmu
from .road import (
    PAPER_SINE_AMPLITUDE_M,
    PAPER_SINE_FREQUENCY_HZ,
    PAPER_SPEED_M_PER_S,
    SineRoad,
)
from .road_harmonic import (
    DEFAULT_HARMONICS,
    DEFAULT_N_MAX_CYCLES_PER_M,
    DEFAULT_N_MIN_CYCLES_PER_M,
    HarmonicRoad,
)
from .road_noise import FilteredWhiteNoiseRoad
from .road_spectrum import Iso8608Spectrum


class RoadGenerator(enum.IntEnum):
    """The road generator (the FMU parameter ``profile``)."""

    SINE = 0  # Eq. 15
    HARMONIC = 1  # ISO 8608 harmonic superposition, a function of distance
    NOISE = 2  # ISO 8608 filtered white noise, on its own time grid


Road = SineRoad | HarmonicRoad | FilteredWhiteNoiseRoad


@dataclass(frozen=True)
class RoadProfileParams:
    """Generator and parameters of the road (SI; n in cycles/m). The generators validate their own fields."""

    profile: RoadGenerator = field(default=RoadGenerator.SINE, metadata=fmu(
        "profile", None, "Road generator: 0 sine (Eq. 15), 1 ISO 8608 harmonic superposition, 2 ISO 8608 filtered "
        "white noise."))
    amplitude_m: float = field(default=PAPER_SINE_AMPLITUDE_M, metadata=fmu(
        "amplitude", "m", "Amplitude B0 of the sine road (profile 0).", min=0.0, max=1.0))
    wavelength_m: float = field(default=PAPER_SPEED_M_PER_S / PAPER_SINE_FREQUENCY_HZ, metadata=fmu(
        "wavelength", "m", "Wavelength of the sine road (profile 0); the default gives 0.33 Hz at the default "
        "speed.", min=1e-3, max=1e5))
    speed_m_per_s: float = field(default=PAPER_SPEED_M_PER_S, metadata=fmu(
        "speed", "m/s", "Vehicle speed over the road (default 60 km/h).", min=1e-3, max=100.0, nominal=10.0))
    road_class: int = field(default=5, metadata=fmu(
        "road_class", None, "ISO 8608 road class 1..8 = A..H (profiles 1 and 2).", min=1, max=8))
    gd_n0_m3: float = field(default=0.0, metadata=fmu(
        "roughness", "m3", "Displacement PSD Gd(n0) at n0 = 0.1 cycles/m; 0 selects the geometric mean of "
        "road_class.", min=0.0, max=1.0, nominal=1e-3))
    seed: int = field(default=0, metadata=fmu(
        "seed", None, "Seed of the random phases (profile 1) or of the white noise (profile 2).", min=0,
        max=2**31 - 1))
    n_min_cycles_per_m: float = field(default=DEFAULT_N_MIN_CYCLES_PER_M, metadata=fmu(
        "n_min", "1/m", "Lowest spatial frequency of the harmonic band (profile 1); also the cut-off n00 of the "
        "filtered noise (profile 2).", min=1e-4, max=100.0))
    n_max_cycles_per_m: float = field(default=DEFAULT_N_MAX_CYCLES_PER_M, metadata=fmu(
        "n_max", "1/m", "Highest spatial frequency of the harmonic band (profile 1).", min=1e-4, max=100.0))
    harmonics: int = field(default=DEFAULT_HARMONICS, metadata=fmu(
        "harmonics", None, "Number of harmonics of the superposition (profile 1).", min=1, max=100000))
    fade_in_m: float = field(default=20.0, metadata=fmu(
        "fade_in", "m", "Length of the raised-cosine fade-in of the harmonic road (profile 1) from x = 0, so that a "
        "vehicle at rest on z = 0 does not start with a step; 0 = none.", min=0.0, max=1e5, nominal=10.0))


def make_road(params: RoadProfileParams) -> Road:
    """The generator that ``params.profile`` selects, built from its parameters (see the module docstring)."""
    if params.profile == RoadGenerator.SINE:
        return SineRoad(amplitude_m=params.amplitude_m, wavelength_m=params.wavelength_m,
                        speed_m_per_s=params.speed_m_per_s)
    spectrum = (Iso8608Spectrum(gd_n0_m3=params.gd_n0_m3) if params.gd_n0_m3 > 0.0
                else Iso8608Spectrum.from_class(int(params.road_class)))
    if params.profile == RoadGenerator.HARMONIC:
        return HarmonicRoad(spectrum, n_min_cycles_per_m=params.n_min_cycles_per_m,
                            n_max_cycles_per_m=params.n_max_cycles_per_m, harmonics=int(params.harmonics),
                            seed=int(params.seed), fade_in_m=params.fade_in_m)
    return FilteredWhiteNoiseRoad(spectrum, speed_m_per_s=params.speed_m_per_s,
                                  n00_cycles_per_m=params.n_min_cycles_per_m, seed=int(params.seed))


__all__ = ["Road", "RoadGenerator", "RoadProfileParams", "make_road"]
