"""The portable random numbers of the roads: the same values from Python and from C (``models/RoadProfile``).

numpy's generators (PCG64 behind a SeedSequence, a ziggurat for normals) cannot be re-implemented in a few
lines of C, so the roads use this one instead, defined here exactly and implemented twice (this module and
``models/RoadProfile/portable_random.c``); ``tests/physics/test_portable_random.py`` holds both to the test vector
below and to each other.

**Bits: counter-based SplitMix64** (Steele, Lea, Flood, "Fast splittable pseudorandom number generators",
OOPSLA 2014; the constants of Vigna's reference ``splitmix64.c``). With all arithmetic modulo 2^64::

    mix64(z) = z3,  z1 = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9,  z2 = (z1 ^ (z1 >> 27)) * 0x94D049BB133111EB,
                    z3 = z2 ^ (z2 >> 31)
    bits(key, i) = mix64(key + (i + 1) * 0x9E3779B97F4A7C15)          i = 0, 1, 2, ...

i.e. the i-th output of SplitMix64 started from the state ``key``, computable for any i directly (no state to
carry: an FMU state, a long jump in time and a vectorized block all get the same numbers). Test vector: key 0
gives 0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F (the reference implementation's first outputs).

**Streams:** ``key(seed, stream) = mix64(seed + stream * 2^32)`` for seeds 0 <= seed < 2^32; mix64 is a
bijection, so distinct (seed, stream) pairs give distinct keys. Stream 1: the harmonic road's phases; stream 2:
the noise road's normals.

**Uniform** in [0, 1): ``u(key, i) = (bits(key, i) >> 11) * 2^-53`` (exact: 53 bits into a double).

**Normal** N(0, 1), Box-Muller (1958) on two uniforms, no rejection (so normal j is a function of j)::

    normal(key, j) = sqrt(-2 ln(1 - u(key, 2 j))) * cos(2 pi u(key, 2 j + 1))

with ``1 - u`` in (0, 1] (exact for a multiple of 2^-53) and pi the double nearest to it. sqrt is correctly
rounded by IEEE 754; ln and cos come from the platform's libm (Python's ``math`` uses the C library's): with the
same libm, Python and C give the same bits; across libms they may differ by an ulp (1e-16 relative), never by a
different draw.
"""

from __future__ import annotations

import math

import numpy as np

MASK64 = (1 << 64) - 1
GOLDEN_GAMMA = 0x9E3779B97F4A7C15
_M1 = 0xBF58476D1CE4E5B9
_M2 = 0x94D049BB133111EB
STREAM_HARMONIC_PHASES = 1
STREAM_NOISE_NORMALS = 2
TEST_VECTOR_KEY0 = (0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F)
"""bits(0, 0), bits(0, 1), bits(0, 2): SplitMix64 from state 0 (Vigna's splitmix64.c)."""
_TWO_PI = 2.0 * math.pi
_INV_2_53 = 2.0**-53


def mix64(z: int) -> int:
    """SplitMix64's output function (a bijection of 64-bit integers)."""
    z &= MASK64
    z = ((z ^ (z >> 30)) * _M1) & MASK64
    z = ((z ^ (z >> 27)) * _M2) & MASK64
    return z ^ (z >> 31)


def stream_key(seed: int, stream: int) -> int:
    """``mix64(seed + stream * 2^32)``: the key of one stream of one seed (0 <= seed < 2^32, stream >= 0)."""
    if not (0 <= int(seed) < 1 << 32) or int(stream) < 0:
        raise ValueError(f"seed {seed!r} must be in [0, 2^32) and stream {stream!r} >= 0")
    return mix64(int(seed) + (int(stream) << 32))


def bits(key: int, i: int) -> int:
    """The i-th 64-bit output of the stream ``key``."""
    return mix64(key + (i + 1) * GOLDEN_GAMMA)


def bits_array(key: int, start: int, count: int) -> np.ndarray:
    """``bits(key, start) .. bits(key, start + count - 1)`` as uint64 (numpy's uint64 arithmetic wraps mod 2^64)."""
    with np.errstate(over="ignore"):
        i = np.arange(start + 1, start + 1 + count, dtype=np.uint64)
        z = np.uint64(key & MASK64) + i * np.uint64(GOLDEN_GAMMA)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(_M1)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(_M2)
        return z ^ (z >> np.uint64(31))


def uniform(key: int, i: int) -> float:
    """``(bits(key, i) >> 11) * 2^-53`` in [0, 1)."""
    return (bits(key, i) >> 11) * _INV_2_53


def uniforms(key: int, start: int, count: int) -> np.ndarray:
    """``uniform(key, start) ..`` as float64 (the same values as :func:`uniform`)."""
    return (bits_array(key, start, count) >> np.uint64(11)).astype(np.float64) * _INV_2_53


def normal(key: int, j: int) -> float:
    """Box-Muller normal number j of the stream ``key`` (module docstring)."""
    u1, u2 = uniform(key, 2 * j), uniform(key, 2 * j + 1)
    return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(_TWO_PI * u2)


def normals(key: int, start: int, count: int) -> np.ndarray:
    """``normal(key, start) .. normal(key, start + count - 1)``: bits vectorized, then ln/sqrt/cos of ``math``
    per number, so the values are those of :func:`normal` (numpy's own ln/cos may differ from libm by an ulp)."""
    u = uniforms(key, 2 * start, 2 * count).tolist()
    log, sqrt, cos = math.log, math.sqrt, math.cos
    return np.array([sqrt(-2.0 * log(1.0 - u[2 * k])) * cos(_TWO_PI * u[2 * k + 1]) for k in range(count)])


__all__ = ["GOLDEN_GAMMA", "STREAM_HARMONIC_PHASES", "STREAM_NOISE_NORMALS", "TEST_VECTOR_KEY0", "bits",
           "bits_array", "mix64", "normal", "normals", "stream_key", "uniform", "uniforms"]
