"""The portable generator of the roads (cargo_cosim.physics.portable_random) and its C twin
(models/RoadProfile/portable_random.c): the published test vector, the stream keys, and bit-for-bit agreement of
bits, uniforms and normals between the two implementations (same libm here: normals bit-identical too)."""

from __future__ import annotations

import ctypes
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from cargo_cosim.physics import portable_random as pr

C_SOURCE = Path(__file__).resolve().parents[2] / "models" / "RoadProfile" / "portable_random.c"


def test_bits_of_key_zero_are_splitmix64s_reference_outputs():
    # Vigna's splitmix64.c from state 0: 0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F
    assert tuple(pr.bits(0, i) for i in range(3)) == pr.TEST_VECTOR_KEY0
    assert pr.TEST_VECTOR_KEY0 == (0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F)
    assert [int(b) for b in pr.bits_array(0, 0, 3)] == list(pr.TEST_VECTOR_KEY0)


def test_vectorized_and_scalar_values_are_the_same_doubles():
    key = pr.stream_key(12345, pr.STREAM_NOISE_NORMALS)
    assert [int(b) for b in pr.bits_array(key, 1000, 50)] == [pr.bits(key, 1000 + i) for i in range(50)]
    assert pr.uniforms(key, 7, 40).tolist() == [pr.uniform(key, 7 + i) for i in range(40)]
    assert pr.normals(key, 3, 40).tolist() == [pr.normal(key, 3 + i) for i in range(40)]


def test_streams_and_seeds_give_distinct_keys_and_bad_seeds_are_refused():
    keys = {pr.stream_key(seed, stream) for seed in range(100) for stream in (1, 2)}
    assert len(keys) == 200
    for seed, stream in ((-1, 1), (1 << 32, 1), (0, -1)):
        with pytest.raises(ValueError, match="seed"):
            pr.stream_key(seed, stream)


def test_uniforms_and_normals_have_their_distributions():
    key = pr.stream_key(0, pr.STREAM_HARMONIC_PHASES)
    u = pr.uniforms(key, 0, 200_000)
    assert u.min() >= 0.0 and u.max() < 1.0
    # mean 1/2 and variance 1/12 within 5 standard errors (sigma/sqrt(n): 6.5e-4 and 3e-4)
    assert abs(u.mean() - 0.5) < 5 * math.sqrt(1 / 12 / u.size)
    assert abs(u.var() - 1 / 12) < 5 * math.sqrt(1 / 180 / u.size)
    z = pr.normals(pr.stream_key(0, pr.STREAM_NOISE_NORMALS), 0, 100_000)
    assert abs(z.mean()) < 5 / math.sqrt(z.size) and abs(z.var() - 1.0) < 5 * math.sqrt(2 / z.size)
    assert abs(np.mean(z**4) - 3.0) < 0.1  # kurtosis of a normal (standard error ~ 0.03)


@pytest.fixture(scope="module")
def c_library(tmp_path_factory) -> ctypes.CDLL:
    from cargo_cosim.fmi.native.build import find_compiler

    compiler = find_compiler("linux")
    if compiler is None:
        pytest.skip("no C compiler (cc/gcc or $CC)")
    target = tmp_path_factory.mktemp("portable_random") / "libpr.so"
    subprocess.run([compiler, "-shared", "-fPIC", "-O2", "-std=c99", str(C_SOURCE), "-o", str(target), "-lm"],
                   check=True)
    lib = ctypes.CDLL(str(target))
    lib.pr_stream_key.restype = ctypes.c_uint64
    lib.pr_stream_key.argtypes = [ctypes.c_uint32, ctypes.c_uint32]
    lib.pr_bits.restype = ctypes.c_uint64
    lib.pr_bits.argtypes = [ctypes.c_uint64, ctypes.c_uint64]
    for name in ("pr_uniform", "pr_normal"):
        getattr(lib, name).restype = ctypes.c_double
        getattr(lib, name).argtypes = [ctypes.c_uint64, ctypes.c_uint64]
    return lib


def test_c_implementation_gives_the_same_bits_uniforms_and_normals(c_library):
    assert tuple(c_library.pr_bits(0, i) for i in range(3)) == pr.TEST_VECTOR_KEY0
    for seed in (0, 1, 3, 77, 2**31 - 1, 2**32 - 1):
        for stream in (pr.STREAM_HARMONIC_PHASES, pr.STREAM_NOISE_NORMALS):
            key = pr.stream_key(seed, stream)
            assert c_library.pr_stream_key(seed, stream) == key
            for i in (0, 1, 2, 1000, 2**40 + 17):
                assert c_library.pr_bits(key, i) == pr.bits(key, i)
                assert c_library.pr_uniform(key, i) == pr.uniform(key, i)
            # the same libm here (glibc under CPython's math and under C): bit-identical normals
            assert [c_library.pr_normal(key, j) for j in range(500)] == pr.normals(key, 0, 500).tolist()
