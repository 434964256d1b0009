/* The portable random numbers of the roads, defined exactly in cargo_cosim/physics/portable_random.py (its
 * docstring is the specification; tests/physics/test_portable_random.py holds this file to it bit for bit):
 * counter-based SplitMix64 bits, uniforms (bits >> 11) * 2^-53, Box-Muller normals. */
#ifndef PR_PORTABLE_RANDOM_H
#define PR_PORTABLE_RANDOM_H

#include <stdint.h>

#define PR_STREAM_HARMONIC_PHASES 1u
#define PR_STREAM_NOISE_NORMALS 2u

uint64_t pr_mix64(uint64_t z);
/* mix64(seed + stream * 2^32) */
uint64_t pr_stream_key(uint32_t seed, uint32_t stream);
/* mix64(key + (i + 1) * 0x9E3779B97F4A7C15) */
uint64_t pr_bits(uint64_t key, uint64_t i);
/* (bits >> 11) * 2^-53, in [0, 1) */
double pr_uniform(uint64_t key, uint64_t i);
/* sqrt(-2 ln(1 - u(2 j))) cos(2 pi u(2 j + 1)) */
double pr_normal(uint64_t key, uint64_t j);

#endif
