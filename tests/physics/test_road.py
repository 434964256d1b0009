"""Road physics: sine road (Eq. 15), ISO 8608 spectra, harmonic and filtered-white-noise generators, Welch PSD.

Sources of the expected numbers: the paper (Eq. 15; Sec. 4: class E at 60 km/h, n00 = 0.011 cycles/m), ISO 8608
(Gd(n0) = 16e-6 * 4^i m^3 for class i = A..H, n0 = 0.1 cycles/m, w = 2), and closed-form integrals of the spectra:
harmonic band RMS sqrt(Gd(n0) n0^2 (1/n1 - 1/n2)) = 60.9 mm and filtered-noise sigma
sqrt(pi n0^2 Gd(n0) / (2 n00)) = 76.5 mm for class E.
"""

from __future__ import annotations

import functools
import math
import pickle

import numpy as np
import pytest
from scipy import integrate

from cargo_cosim.physics import portable_random
from cargo_cosim.physics.errors import ParameterError
from cargo_cosim.physics.road import (
    ISO8608_GD_N0_M3,
    N0_CYCLES_PER_M,
    PAPER_SPEED_M_PER_S,
    FilteredWhiteNoiseRoad,
    FilteredWhiteNoiseState,
    HarmonicRoad,
    HarmonicSpacing,
    InitialElevation,
    Iso8608Spectrum,
    SineRoad,
    estimate_psd_m3,
    road_class_gd_n0_m3,
)

BAND = (0.011, 2.83)  # default band of the harmonic road and the PSD comparisons (cycles/m)
V = PAPER_SPEED_M_PER_S  # 60 km/h, the paper's random-road run
CLASS_SEEDS = {"A": 11, "E": 0, "H": 7}  # a different seed per class, so that the three cases are not one rescaled


# --- shared records (cached: several tests look at the same profile) ---------------------------------------------
HARMONIC_DX_M = 0.1  # Nyquist 5 cycles/m > 2.83
HARMONIC_SAMPLES = 150_000  # 15 km: 165 periods of the longest wavelength (91 m)
HARMONIC_NPERSEG = 2**14  # 1638 m segments: resolution 6.1e-4 cycles/m << 0.011


@functools.lru_cache(maxsize=None)
def harmonic_record(road_class: str, seed: int) -> tuple[HarmonicRoad, np.ndarray]:
    road = HarmonicRoad(Iso8608Spectrum.from_class(road_class), seed=seed)
    return road, road.elevation_m(np.arange(HARMONIC_SAMPLES) * HARMONIC_DX_M)


NOISE_DURATION_S = 720.0  # 12 km at 60 km/h on the default 1 ms grid (dx = 16.7 mm, Nyquist 30 cycles/m)
NOISE_NPERSEG = 2**17  # 2185 m segments: resolution 4.6e-4 cycles/m, 24 bins below 2 n00


@functools.lru_cache(maxsize=None)
def noise_record(road_class: str, seed: int) -> tuple[FilteredWhiteNoiseRoad, np.ndarray]:
    road = FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class(road_class), V, seed=seed)
    return road, road.sample_profile(NOISE_DURATION_S)[1]


def band_mask(n: np.ndarray) -> np.ndarray:
    return (n >= BAND[0]) & (n <= BAND[1])


# --- ISO 8608 classes and spectrum ---------------------------------------------------------------------------------
@pytest.mark.parametrize("index,letter", list(enumerate("ABCDEFGH")), ids=list("ABCDEFGH"))
def test_iso8608_class_geometric_means(index, letter):
    # ISO 8608: geometric mean Gd(n0) of class A is 16e-6 m^3, each class 4x the previous (H = 262144e-6 m^3).
    expected = 16e-6 * 4**index
    assert ISO8608_GD_N0_M3[letter] == pytest.approx(expected, rel=1e-15)
    assert road_class_gd_n0_m3(letter) == road_class_gd_n0_m3(letter.lower()) == road_class_gd_n0_m3(index + 1)
    assert road_class_gd_n0_m3(letter) == pytest.approx(expected, rel=1e-15)


def test_iso8608_end_classes_and_spectrum_shape():
    assert ISO8608_GD_N0_M3["A"] == pytest.approx(16e-6, rel=1e-15)
    assert ISO8608_GD_N0_M3["H"] == pytest.approx(262144e-6, rel=1e-15)
    spectrum = Iso8608Spectrum.from_class("E")
    assert spectrum.n0_cycles_per_m == N0_CYCLES_PER_M == 0.1
    assert spectrum.waviness == 2.0
    assert spectrum.psd_m3(0.1) == pytest.approx(4096e-6, rel=1e-15)
    # w = 2: doubling n divides Gd by 4
    np.testing.assert_allclose(spectrum.psd_m3(np.array([0.05, 0.2, 1.0])), 4096e-6 * np.array([4, 0.25, 0.01]))


@pytest.mark.parametrize("waviness", [1.0, 1.5, 2.0, 2.5])
def test_band_variance_is_the_integral_of_the_psd(waviness):
    spectrum = Iso8608Spectrum(gd_n0_m3=256e-6, waviness=waviness)
    numeric, _ = integrate.quad(spectrum.psd_m3, *BAND, limit=200, epsrel=1e-12)
    assert spectrum.band_variance_m2(*BAND) == pytest.approx(numeric, rel=1e-9)


def test_class_e_band_rms_is_60_9_mm():
    # sqrt(4096e-6 * 0.1^2 * (1/0.011 - 1/2.83)) = 60.90 mm (issue 2)
    assert Iso8608Spectrum.from_class("E").rms_m(*BAND) == pytest.approx(60.9e-3, abs=0.05e-3)


# --- sine road (Eq. 15) ------------------------------------------------------------------------------------------
def test_sine_road_is_eq_15():
    road = SineRoad(amplitude_m=0.5e-3, wavelength_m=50.0, speed_m_per_s=V)
    omega = 2 * math.pi * V / 50.0
    t = np.linspace(0.0, 10.0, 1001)
    np.testing.assert_allclose(road.z_m(t), 0.5e-3 * np.sin(omega * t), rtol=0, atol=1e-18)
    np.testing.assert_allclose(road.dz_m_per_s(t), 0.5e-3 * omega * np.cos(omega * t), rtol=0, atol=1e-18)
    assert road.frequency_hz == pytest.approx(V / 50.0, rel=1e-15)
    assert road.z_m(50.0 / (4 * V)) == pytest.approx(0.5e-3, rel=1e-12)  # crest a quarter wavelength in
    assert isinstance(road.z_m(0.3), float)


def test_sine_road_paper_case_from_frequency():
    # The paper's sine excitation: 0.5 mm at 0.33 Hz (Sec. 4, Fig. 12); lambda = v / f.
    road = SineRoad.from_frequency(0.5e-3, 0.33, V)
    assert road.frequency_hz == pytest.approx(0.33, rel=1e-14)
    assert road.wavelength_m == pytest.approx(V / 0.33, rel=1e-14)
    # velocity is the derivative of displacement (central difference, error O(h^2 omega^3 B0))
    t, h = np.linspace(0.0, 6.0, 301), 1e-5
    np.testing.assert_allclose(road.dz_m_per_s(t), (road.z_m(t + h) - road.z_m(t - h)) / (2 * h), atol=1e-12)


# --- harmonic road -------------------------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("road_class", list(CLASS_SEEDS))
def test_harmonic_psd_matches_iso8608(road_class):
    road, z = harmonic_record(road_class, CLASS_SEEDS[road_class])
    n, gd = estimate_psd_m3(z, HARMONIC_DX_M, nperseg=HARMONIC_NPERSEG)
    band = band_mask(n)
    target = road.spectrum.psd_m3(n[band])
    # Issue 2: mean over the band of estimated / target within 10 %. The harmonics are lines, so this mean is in
    # effect a power balance (sum of A_k^2/2 against the integral of Gd over the Welch bins).
    assert np.mean(gd[band] / target) == pytest.approx(1.0, rel=0.10)
    # Stricter on the shape: the power in each octave of the band within 10 % of the integral of Gd(n) there.
    dn = n[1] - n[0]
    edges = BAND[0] * 2.0 ** np.arange(9)  # 0.011 .. 2.816 cycles/m
    for low, high in zip(edges[:-1], edges[1:]):
        in_octave = (n >= low) & (n < high)
        ratio = gd[in_octave].sum() * dn / road.spectrum.band_variance_m2(low, high)
        assert ratio == pytest.approx(1.0, rel=0.10), f"octave {low:.3f}..{high:.3f} cycles/m"


def test_harmonic_rms_class_e():
    road, z = harmonic_record("E", CLASS_SEEDS["E"])
    expected = math.sqrt(4096e-6 * 0.1**2 * (1 / BAND[0] - 1 / BAND[1]))  # 60.9 mm (issue 2)
    assert road.rms_m == pytest.approx(expected, rel=1e-12)  # amplitudes from the exact bin integrals
    # the realised RMS over 15 km (165 longest wavelengths) within 2 % of the ensemble value
    assert float(np.sqrt(np.mean(z**2))) == pytest.approx(expected, rel=0.02)


@pytest.mark.parametrize("spacing", list(HarmonicSpacing), ids=lambda s: s.name)
def test_harmonic_discretisation_of_the_band(spacing):
    spectrum = Iso8608Spectrum.from_class("C")
    road = HarmonicRoad(spectrum, harmonics=50, spacing=spacing)
    n, amplitude = road.frequencies_cycles_per_m, road.amplitudes_m
    assert n.shape == amplitude.shape == road.phases_rad.shape == (50,)
    assert BAND[0] < n[0] and n[-1] < BAND[1] and np.all(np.diff(n) > 0)
    assert np.all((road.phases_rad >= 0) & (road.phases_rad < 2 * np.pi))
    # sum A_k^2 / 2 = band variance exactly (amplitudes from the exact bin integrals)
    assert road.variance_m2 == pytest.approx(spectrum.band_variance_m2(*BAND), rel=1e-12)
    log = spacing is HarmonicSpacing.LOG
    edges = np.geomspace(*BAND, 51) if log else np.linspace(*BAND, 51)
    low, high = edges[:-1], edges[1:]
    # For w = 2 the bin integral is Gd(n0) n0^2 dn / (e_k e_(k+1)), so against the textbook sqrt(2 Gd(n_k) dn_k):
    # LOG centre n_k = sqrt(e_k e_(k+1)) makes them equal; the LINEAR midpoint is off by (1 + dn^2 / (4 e_k e_(k+1))).
    midpoint_rule = np.sqrt(2 * spectrum.psd_m3(n) * (high - low))
    correction = 1.0 if log else np.sqrt(1 + (high - low) ** 2 / (4 * low * high))
    np.testing.assert_allclose(amplitude, midpoint_rule * correction, rtol=1e-12)


def test_harmonic_same_seed_same_road_other_seed_other_road():
    spectrum = Iso8608Spectrum.from_class("E")
    x = np.linspace(0.0, 2000.0, 4001)
    z = HarmonicRoad(spectrum, seed=42).elevation_m(x)
    assert np.array_equal(z, HarmonicRoad(spectrum, seed=42).elevation_m(x))
    other = HarmonicRoad(spectrum, seed=43).elevation_m(x)
    assert np.max(np.abs(z - other)) > 0.05  # different phases: differences of the order of the RMS (61 mm)
    assert abs(np.corrcoef(z, other)[0, 1]) < 0.5


def test_harmonic_same_x_same_z_at_1_ms_and_10_ms():
    road = HarmonicRoad(Iso8608Spectrum.from_class("E"), seed=3)
    # A co-simulation samples at t_k = k h; at the common times 10 ms apart the distances x = v t agree to 1 ulp.
    x_1ms = V * (np.arange(20_001) * 1e-3)
    x_10ms = V * (np.arange(2_001) * 1e-2)
    z_1ms, dz_1ms = road.evaluate(x_1ms)
    z_10ms, dz_10ms = road.evaluate(x_10ms)
    # |dz/dx| < 1 and x differ by < 1e-13 m, so the elevations agree to < 1e-13 m
    np.testing.assert_allclose(z_1ms[::10], z_10ms, rtol=0, atol=1e-13)
    np.testing.assert_allclose(dz_1ms[::10], dz_10ms, rtol=0, atol=1e-12)
    # equal x: bit-identical, whether evaluated one at a time, in a batch, or inside another batch
    same_x = x_1ms[::10] == x_10ms
    assert same_x.sum() > 1000
    assert np.array_equal(z_1ms[::10][same_x], z_10ms[same_x])
    one_by_one = np.array([road.elevation_m(float(x)) for x in x_10ms[:300]])
    assert np.array_equal(one_by_one, z_10ms[:300])
    assert np.array_equal(road.elevation_m(x_10ms[7:301]), z_10ms[7:301])
    assert np.array_equal(road.slope(x_10ms.reshape(-1, 3)[:5]), dz_10ms[:15].reshape(5, 3))


def test_harmonic_slope_is_the_derivative_of_the_elevation():
    road = HarmonicRoad(Iso8608Spectrum.from_class("E"), seed=5)
    x, h = np.linspace(0.0, 300.0, 1201), 1e-4
    numeric = (road.elevation_m(x + h) - road.elevation_m(x - h)) / (2 * h)
    # central-difference error h^2/6 max|z'''| <= h^2/6 sum A_k (2 pi n_k)^3 ~ 3e-9
    np.testing.assert_allclose(road.slope(x), numeric, rtol=0, atol=1e-7)


def test_harmonic_fade_in_starts_at_rest_and_leaves_the_rest_untouched():
    spectrum = Iso8608Spectrum.from_class("E")
    plain, faded = HarmonicRoad(spectrum, seed=1), HarmonicRoad(spectrum, seed=1, fade_in_m=20.0)
    assert faded.evaluate(0.0) == (0.0, 0.0)
    assert faded.evaluate(-5.0) == (0.0, 0.0)
    x = np.linspace(20.0, 500.0, 97)
    assert np.array_equal(faded.elevation_m(x), plain.elevation_m(x))
    xs, h = np.linspace(0.5, 30.0, 300), 1e-5
    numeric = (faded.elevation_m(xs + h) - faded.elevation_m(xs - h)) / (2 * h)
    np.testing.assert_allclose(faded.slope(xs), numeric, rtol=0, atol=1e-6)


# --- filtered white noise --------------------------------------------------------------------------------------------
def test_noise_sigma_class_e_is_76_5_mm():
    road = FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("E"), V)
    # sigma^2 = pi n0^2 Gd(n0) / (2 n00) (issue 2; the integral of Gd(n0) n0^2 / (n^2 + n00^2) over 0..inf)
    assert road.sigma_m == pytest.approx(76.5e-3, abs=0.05e-3)
    variance, _ = integrate.quad(road.psd_m3, 0.0, np.inf, epsrel=1e-10)
    assert road.sigma_m**2 == pytest.approx(variance, rel=1e-8)
    assert road.a_per_s == pytest.approx(2 * math.pi * 0.011 * V, rel=1e-15)


@pytest.mark.slow
@pytest.mark.parametrize("road_class", list(CLASS_SEEDS))
def test_noise_psd_matches_its_target(road_class):
    road, z = noise_record(road_class, CLASS_SEEDS[road_class])
    n, gd = estimate_psd_m3(z, road.dx_internal_m, nperseg=NOISE_NPERSEG)
    band = band_mask(n)
    # Target: the PSD of the filter itself, Gd(n0) n0^2 / (n^2 + n00^2). It equals the ISO 8608 Gd(n0) (n/n0)^-2
    # only for n >> n00; at the band edge n = n00 it is half of it, by design of the lower cut-off. Comparing with
    # ISO there would test the paper's choice of n00, not the generator. Aliasing of the 1 ms grid (Nyquist
    # 30 cycles/m) adds < 0.5 % at 2.83 cycles/m.
    assert np.mean(gd[band] / road.psd_m3(n[band])) == pytest.approx(1.0, rel=0.10)
    # the same mean against plain ISO 8608 is also within 10 %, because linearly spaced bins are mostly at n >> n00
    assert np.mean(gd[band] / road.spectrum.psd_m3(n[band])) == pytest.approx(1.0, rel=0.10)


@pytest.mark.slow
def test_noise_rms_is_its_stationary_sigma():
    # 100 km = 6900 correlation lengths 1/(2 pi n00) = 14.5 m: the sample RMS has a relative spread ~ 0.9 %.
    # The exact update keeps the stationary variance for any dt, so a 10 ms grid is enough for the RMS.
    road = FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("E"), V, seed=2, dt_internal_s=1e-2)
    _, z = road.sample_profile(100e3 / V)
    assert float(np.sqrt(np.mean(z**2))) == pytest.approx(76.5e-3, rel=0.05)
    assert float(np.sqrt(np.mean(z**2))) == pytest.approx(road.sigma_m, rel=0.05)


def test_noise_grid_values_are_the_exact_update_of_the_seeded_normals():
    spectrum = Iso8608Spectrum.from_class("D")
    road = FilteredWhiteNoiseRoad(spectrum, 10.0, seed=9, dt_internal_s=2e-3)
    _, z = road.sample_profile(1.0)
    a = 2 * math.pi * 0.011 * 10.0
    sigma = math.sqrt(math.pi * 0.1**2 * 1024e-6 / (2 * 0.011))
    # one normal per grid step: xi_j = normal(key, j + 1) of the portable generator, stream 2 of the seed
    xi = portable_random.normals(portable_random.stream_key(9, portable_random.STREAM_NOISE_NORMALS), 1, z.size - 1)
    # z+ = e^{-a dt} z + sigma sqrt(1 - e^{-2 a dt}) xi (issue 2), z_0 = 0
    assert z[0] == 0.0
    np.testing.assert_allclose(
        z[1:], math.exp(-a * 2e-3) * z[:-1] + sigma * math.sqrt(1 - math.exp(-2 * a * 2e-3)) * xi, rtol=1e-12,
        atol=1e-15,
    )


def test_noise_same_seed_same_road_other_seed_other_road():
    spectrum = Iso8608Spectrum.from_class("E")
    z = FilteredWhiteNoiseRoad(spectrum, V, seed=5).sample_profile(30.0)[1]
    assert np.array_equal(z, FilteredWhiteNoiseRoad(spectrum, V, seed=5).sample_profile(30.0)[1])
    other = FilteredWhiteNoiseRoad(spectrum, V, seed=6).sample_profile(30.0)[1]
    assert np.max(np.abs(z - other)) > 0.05


def _query(road: FilteredWhiteNoiseRoad, times: np.ndarray) -> np.ndarray:
    return np.array([road.value_at(float(t)) for t in times])


@pytest.mark.parametrize("step_s", [1e-3, 1e-2, 2.5e-3, 7e-4, 0.4], ids=["1ms", "10ms", "2.5ms", "0.7ms", "400ms"])
def test_noise_grid_values_do_not_depend_on_the_callers_step(step_s):
    spectrum = Iso8608Spectrum.from_class("E")
    t_grid, z_grid = FilteredWhiteNoiseRoad(spectrum, V, seed=4).sample_profile(4.01)  # beyond the last segment
    times = np.arange(int(round(4.0 / step_s)) + 1) * step_s  # the master's grid t_k = k h
    values = _query(FilteredWhiteNoiseRoad(spectrum, V, seed=4), times)
    index = np.rint(times / 1e-3).astype(int)
    on_grid = np.abs(times / 1e-3 - index) < 1e-9
    assert on_grid.sum() >= 10
    assert np.array_equal(values[on_grid, 0], z_grid[index[on_grid]])  # bit-identical on the internal grid
    # in between: linear interpolation of the grid values (up to |dz/dt| * ulp(t) ~ 1e-15 m), dz the slope of the
    # current segment [t_j, t_(j+1))
    np.testing.assert_allclose(values[:, 0], np.interp(times, t_grid, z_grid), rtol=0, atol=1e-13)
    segment = np.floor(times / 1e-3 + 1e-9).astype(int)
    np.testing.assert_allclose(values[:, 1], np.diff(z_grid)[segment] / 1e-3, rtol=1e-12, atol=1e-12)


@pytest.mark.slow
def test_noise_long_jump_and_late_grid_points():
    spectrum = Iso8608Spectrum.from_class("E")
    # a jump over 600 000 grid steps (generated in chunks) lands on the same values as sample_profile
    t_grid, z_grid = FilteredWhiteNoiseRoad(spectrum, V, seed=12).sample_profile(600.002)
    road = FilteredWhiteNoiseRoad(spectrum, V, seed=12)
    assert road.value_at(600.0) == (z_grid[600_000], (z_grid[600_001] - z_grid[600_000]) / 1e-3)
    # late in a long run, t = k h / dt is off a grid point by more than 1e-9 steps through rounding alone
    # (q ~ 1e8, ulp 1.5e-8): it must still count as the grid point (frac = 0)
    late = FilteredWhiteNoiseRoad(spectrum, V, dt_internal_s=1e-3)
    assert abs(100_002_470 * 0.7e-3 / 1e-3 - 70_001_729) > 1e-9  # 1.5e-8 steps off: beyond the fixed tolerance
    assert late._grid_position(100_002_470 * 0.7e-3) == (70_001_729, 0.0)  # noqa: SLF001 - white-box: the rounding
    j, frac = late._grid_position(100_002_471 * 0.7e-3)  # noqa: SLF001
    assert j == 70_001_729 and frac == pytest.approx(0.7, abs=1e-6)


def test_noise_state_round_trip_is_bit_exact():
    road = FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("E"), V, seed=8)
    _query(road, np.arange(0, 3001) * 1e-3)
    state = road.get_state()
    continuation = _query(road, 3.0 + np.arange(1, 2001) * 3.3e-3)  # drives the generator on after the snapshot
    restored = pickle.loads(pickle.dumps(state))  # FMU serialisation
    assert isinstance(restored, FilteredWhiteNoiseState) and restored == state  # snapshot untouched by stepping
    road.set_state(restored)
    assert np.array_equal(_query(road, 3.0 + np.arange(1, 2001) * 3.3e-3), continuation)
    fresh = FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("E"), V, seed=8)  # e.g. a re-instantiated FMU
    fresh.set_state(state)
    assert np.array_equal(_query(fresh, 3.0 + np.arange(1, 2001) * 3.3e-3), continuation)


def test_noise_buffered_normals_are_the_generators_sequence():
    """The step-by-step path computes its normals in blocks; mixed with jumps (computed directly) and with a
    snapshot taken inside a block, every grid value and the snapshot are those of one normal per step."""
    spectrum = Iso8608Spectrum.from_class("E")
    _, z_grid = FilteredWhiteNoiseRoad(spectrum, V, seed=21).sample_profile(2.0)
    road = FilteredWhiteNoiseRoad(spectrum, V, seed=21)
    ticks = list(range(0, 301)) + list(range(700, 1001)) + [1500] + list(range(1501, 1700))
    values = [road.value_at(k * 1e-3)[0] for k in ticks]
    assert values == [float(z_grid[k]) for k in ticks]
    # the segment [t_1699, t_1700]: z_1700 used normal 1700, the next one is normal 1701 (counter-based: the index
    # is the generator's whole state)
    assert road.get_state().grid_index == 1699
    key = portable_random.stream_key(21, portable_random.STREAM_NOISE_NORMALS)
    beta_m, alpha = road._beta_m, road._alpha  # noqa: SLF001 - white-box: the discrete update's coefficients
    assert road.get_state().z_next_m == beta_m * portable_random.normal(key, 1700) + alpha * z_grid[1699]
    assert road.value_at(1.7)[0] == z_grid[1700] and road.value_at(1.701)[0] == z_grid[1701]


def test_noise_state_of_another_road_is_refused():
    state = FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("E"), V, seed=8).get_state()
    with pytest.raises(ParameterError, match="state"):
        FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("E"), V, seed=9).set_state(state)
    with pytest.raises(ParameterError, match="state"):
        FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("E"), V).set_state({"z": 0.0})


def test_noise_time_must_not_decrease_and_sample_profile_is_pure():
    road = FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("B"), V, seed=1)
    first = road.value_at(0.5)
    assert road.value_at(0.5) == first  # the same time again is fine
    state = road.get_state()
    road.sample_profile(2.0)
    assert road.get_state() == state
    with pytest.raises(ParameterError, match=r"t_s = 0\.4 s .*previous query time 0\.5"):
        road.value_at(0.4)
    road.reset()
    assert road.value_at(0.5) == first


def test_noise_stationary_start():
    road = FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("E"), V, seed=3, initial=InitialElevation.STATIONARY)
    z0 = road.value_at(0.0)[0]
    key = portable_random.stream_key(3, portable_random.STREAM_NOISE_NORMALS)
    assert z0 == pytest.approx(road.sigma_m * portable_random.normal(key, 0), rel=1e-15)
    assert FilteredWhiteNoiseRoad(Iso8608Spectrum.from_class("E"), V, seed=3).value_at(0.0)[0] == 0.0


# --- Welch estimator -------------------------------------------------------------------------------------------------
def test_welch_estimate_of_white_noise_is_two_sigma2_dx():
    # white noise of variance s^2 sampled every dx has the flat one-sided PSD 2 s^2 dx up to 1/(2 dx) (Parseval)
    s, dx = 0.02, 0.05
    z = s * np.random.default_rng(0).standard_normal(2**18)
    n, gd = estimate_psd_m3(z, dx, nperseg=4096)
    assert n[-1] == pytest.approx(1 / (2 * dx))
    assert np.mean(gd[1:-1]) == pytest.approx(2 * s**2 * dx, rel=0.01)
    assert np.sum(gd) * (n[1] - n[0]) == pytest.approx(np.var(z), rel=0.01)
    n_default, _ = estimate_psd_m3(z, dx)  # default: 2^15 samples per segment (8 segments)
    assert n_default[1] == pytest.approx(1 / (2**15 * dx))


# --- bad input -------------------------------------------------------------------------------------------------------
E = Iso8608Spectrum.from_class("E")
BAD_INPUT = [
    ("road_class", "'J'", lambda: road_class_gd_n0_m3("J")),
    ("road_class", "9", lambda: Iso8608Spectrum.from_class(9)),
    ("road_class", "True", lambda: road_class_gd_n0_m3(True)),
    ("gd_n0_m3", "0.0", lambda: Iso8608Spectrum(gd_n0_m3=0.0)),
    ("gd_n0_m3", "-1e-06", lambda: Iso8608Spectrum(gd_n0_m3=-1e-6)),
    ("n0_cycles_per_m", "0.0", lambda: Iso8608Spectrum(gd_n0_m3=1e-6, n0_cycles_per_m=0.0)),
    ("waviness", "nan", lambda: Iso8608Spectrum(gd_n0_m3=1e-6, waviness=float("nan"))),
    ("n_cycles_per_m", "0.0", lambda: E.psd_m3(np.array([0.0, 0.1]))),
    ("amplitude_m", "-0.001", lambda: SineRoad(-1e-3, 10.0, 10.0)),
    ("wavelength_m", "0.0", lambda: SineRoad(1e-3, 0.0, 10.0)),
    ("speed_m_per_s", "-3.0", lambda: SineRoad(1e-3, 10.0, -3.0)),
    ("frequency_hz", "0.0", lambda: SineRoad.from_frequency(1e-3, 0.0, 10.0)),
    ("n_min_cycles_per_m", "2.83", lambda: HarmonicRoad(E, n_min_cycles_per_m=2.83)),
    ("n_min_cycles_per_m", "3.0", lambda: HarmonicRoad(E, n_min_cycles_per_m=3.0, n_max_cycles_per_m=1.0)),
    ("n_min_cycles_per_m", "0.0", lambda: HarmonicRoad(E, n_min_cycles_per_m=0.0)),
    ("n_max_cycles_per_m", "inf", lambda: HarmonicRoad(E, n_max_cycles_per_m=float("inf"))),
    ("harmonics", "0", lambda: HarmonicRoad(E, harmonics=0)),
    ("harmonics", "2.5", lambda: HarmonicRoad(E, harmonics=2.5)),
    ("seed", "-1", lambda: HarmonicRoad(E, seed=-1)),
    ("fade_in_m", "-1.0", lambda: HarmonicRoad(E, fade_in_m=-1.0)),
    ("spectrum", "0.004096", lambda: HarmonicRoad(4096e-6)),
    ("x_m", "not finite", lambda: HarmonicRoad(E).elevation_m(np.array([1.0, np.nan]))),
    ("speed_m_per_s", "0.0", lambda: FilteredWhiteNoiseRoad(E, 0.0)),
    ("speed_m_per_s", "-16.0", lambda: FilteredWhiteNoiseRoad(E, -16.0)),
    ("spectrum.waviness", "2.5", lambda: FilteredWhiteNoiseRoad(Iso8608Spectrum(1e-6, waviness=2.5), V)),
    ("n00_cycles_per_m", "0.0", lambda: FilteredWhiteNoiseRoad(E, V, n00_cycles_per_m=0.0)),
    ("dt_internal_s", "0.0", lambda: FilteredWhiteNoiseRoad(E, V, dt_internal_s=0.0)),
    ("seed", "1.5", lambda: FilteredWhiteNoiseRoad(E, V, seed=1.5)),
    ("initial", "'zero'", lambda: FilteredWhiteNoiseRoad(E, V, initial="zero")),
    ("t_s", "-1.0", lambda: FilteredWhiteNoiseRoad(E, V).value_at(-1.0)),
    ("duration_s", "-2.0", lambda: FilteredWhiteNoiseRoad(E, V).sample_profile(-2.0)),
    ("dx_m", "0.0", lambda: estimate_psd_m3(np.zeros(100), 0.0)),
    ("nperseg", "101", lambda: estimate_psd_m3(np.zeros(100), 0.1, nperseg=101)),
    ("z_m", "shape (1,)", lambda: estimate_psd_m3(np.zeros(1), 0.1)),
    ("z_m", "non-finite", lambda: estimate_psd_m3(np.array([0.0, np.inf, 1.0]), 0.1)),
]


@pytest.mark.parametrize("name,value,build", BAD_INPUT, ids=[f"{n}={v}" for n, v, _ in BAD_INPUT])
def test_bad_input_names_parameter_value_and_range(name, value, build):
    with pytest.raises(ParameterError) as info:
        build()
    message = str(info.value)
    assert isinstance(info.value, ValueError)
    assert info.value.name == name
    assert message.startswith(f"{name} = ") and value in message and "must be" in message
