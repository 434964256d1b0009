/* Road profiles under the tire: the C twin of cargo_cosim.physics.road (SineRoad), road_harmonic (HarmonicRoad,
 * log-spaced bins, exact bin variances, raised-cosine fade-in) and road_noise (FilteredWhiteNoiseRoad, the exact
 * Ornstein-Uhlenbeck update on a 1 ms grid, linear in between), with the portable generator of
 * portable_random.c: the same tables and grid values, in the same order of operations. */
#ifndef RP_ROAD_H
#define RP_ROAD_H

#include <stdint.h>

#define RP_N0_CYCLES_PER_M 0.1 /* ISO 8608 reference spatial frequency */
#define RP_WAVINESS 2.0        /* ISO 8608 waviness w */
#define RP_DT_INTERNAL_S 1e-3  /* the noise road's grid step */

/* Gd(n0) of ISO 8608 class 1..8 (A..H): 16e-6 * 4^(class - 1) m^3 */
double rp_class_gd_n0_m3(int road_class);

/* Harmonic road: n_k, A_k, phi_k, omega_k = 2 pi n_k of N harmonics (arrays of length N, caller's memory). */
void rp_harmonic_tables(double gd_n0_m3, double n_min, double n_max, int harmonics, uint32_t seed, double *n_k,
                        double *amplitude_k, double *phase_k, double *omega_k);
/* (z m, dz/dx) at distance x (m), with the fade-in of length fade_in_m (0 = none). */
void rp_harmonic_evaluate(int harmonics, const double *amplitude_k, const double *phase_k, const double *omega_k,
                          double fade_in_m, double x_m, double *z_m, double *slope);

/* Filtered white noise on its grid: the state of the current segment [t_j, t_(j+1)]. */
typedef struct {
    int64_t j;
    double z_m, z_next_m, last_time_s;
    double alpha, beta_m; /* z_(j+1) = beta xi_j + alpha z_j */
    uint64_t key;
} rp_noise;

void rp_noise_init(rp_noise *road, double gd_n0_m3, double speed_m_per_s, double n00_cycles_per_m, uint32_t seed);
/* (z m, dz m/s) at t_s >= 0 (not before the previous query: returns -1 then, else 0). */
int rp_noise_value_at(rp_noise *road, double t_s, double *z_m, double *dz_m_per_s);

#endif
