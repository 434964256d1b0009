/* The portable random numbers; see portable_random.h and cargo_cosim/physics/portable_random.py. */
#include "portable_random.h"

#include <math.h>

#define PR_PI 3.141592653589793 /* the double nearest to pi: Python's math.pi */

uint64_t pr_mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

uint64_t pr_stream_key(uint32_t seed, uint32_t stream) { return pr_mix64((uint64_t)seed + ((uint64_t)stream << 32)); }

uint64_t pr_bits(uint64_t key, uint64_t i) { return pr_mix64(key + (i + 1) * UINT64_C(0x9E3779B97F4A7C15)); }

double pr_uniform(uint64_t key, uint64_t i) { return (double)(pr_bits(key, i) >> 11) * 0x1p-53; }

double pr_normal(uint64_t key, uint64_t j) {
    const double u1 = pr_uniform(key, 2 * j), u2 = pr_uniform(key, 2 * j + 1);
    return sqrt(-2.0 * log(1.0 - u1)) * cos(2.0 * PR_PI * u2);
}
