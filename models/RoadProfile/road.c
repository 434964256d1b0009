/* Road profiles; see road.h and the Python modules it names (their docstrings derive every formula). */
#include "road.h"

#include <float.h>
#include <math.h>

#include "portable_random.h"

#define RP_PI 3.141592653589793 /* math.pi */
#define GRID_SNAP 1e-9          /* road_noise._GRID_SNAP */

double rp_class_gd_n0_m3(int road_class) { return 16e-6 * pow(4.0, (double)(road_class - 1)); }

void rp_harmonic_tables(double gd_n0_m3, double n_min, double n_max, int harmonics, uint32_t seed, double *n_k,
                        double *amplitude_k, double *phase_k, double *omega_k) {
    /* road_harmonic.band_edges (LOG) and bin_variances_m2 (w = 2), element by element */
    const double ratio = n_max / n_min, w = RP_WAVINESS, n0 = RP_N0_CYCLES_PER_M;
    const uint64_t key = pr_stream_key(seed, PR_STREAM_HARMONIC_PHASES);
    double e_low = n_min;
    double f_low = gd_n0_m3 * n0 * pow(e_low / n0, 1.0 - w) / (1.0 - w);
    for (int k = 0; k < harmonics; ++k) {
        const double e_high = k + 1 == harmonics ? n_max : n_min * pow(ratio, (double)(k + 1) / harmonics);
        const double f_high = gd_n0_m3 * n0 * pow(e_high / n0, 1.0 - w) / (1.0 - w);
        n_k[k] = sqrt(e_low * e_high);
        amplitude_k[k] = sqrt(2.0 * (f_high - f_low));
        phase_k[k] = 2.0 * RP_PI * pr_uniform(key, (uint64_t)k);
        omega_k[k] = 2.0 * RP_PI * n_k[k];
        e_low = e_high;
        f_low = f_high;
    }
}

void rp_harmonic_evaluate(int harmonics, const double *amplitude_k, const double *phase_k, const double *omega_k,
                          double fade_in_m, double x_m, double *z_m, double *slope) {
    double z = 0.0, dz = 0.0;
    for (int k = 0; k < harmonics; ++k) {
        const double phase = x_m * omega_k[k] + phase_k[k];
        dz += sin(phase) * (-amplitude_k[k] * omega_k[k]);
        z += cos(phase) * amplitude_k[k];
    }
    if (fade_in_m > 0.0) { /* w(x) = (1 - cos(pi x / L)) / 2 on [0, L) */
        double s = x_m / fade_in_m;
        s = s < 0.0 ? 0.0 : s > 1.0 ? 1.0 : s;
        const int inside = x_m > 0.0 && x_m < fade_in_m;
        const double w = 0.5 * (1.0 - cos(RP_PI * s));
        const double dw = inside ? 0.5 * RP_PI / fade_in_m * sin(RP_PI * s) : 0.0;
        dz = w * dz + dw * z;
        z = w * z;
    }
    *z_m = z;
    *slope = dz;
}

void rp_noise_init(rp_noise *road, double gd_n0_m3, double speed_m_per_s, double n00_cycles_per_m, uint32_t seed) {
    const double n0 = RP_N0_CYCLES_PER_M;
    const double a = 2.0 * RP_PI * n00_cycles_per_m * speed_m_per_s;
    const double sigma = sqrt(RP_PI * pow(n0, 2.0) * gd_n0_m3 / (2.0 * n00_cycles_per_m));
    road->alpha = exp(-a * RP_DT_INTERNAL_S);
    road->beta_m = sigma * sqrt(-expm1(-2.0 * a * RP_DT_INTERNAL_S));
    road->key = pr_stream_key(seed, PR_STREAM_NOISE_NORMALS);
    road->j = 0;
    road->z_m = 0.0; /* InitialElevation.ZERO */
    road->z_next_m = road->beta_m * pr_normal(road->key, 1) + road->alpha * road->z_m;
    road->last_time_s = 0.0;
}

int rp_noise_value_at(rp_noise *road, double t_s, double *z_m, double *dz_m_per_s) {
    if (!(t_s >= 0.0) || t_s < road->last_time_s) return -1;
    /* road_noise._grid_position: t = (j + frac) dt, frac = 0 within 1e-9 steps plus rounding of a grid point */
    const double q = t_s / RP_DT_INTERNAL_S;
    double jf = nearbyint(q), frac = 0.0; /* round half to even, as Python's round() */
    if (!(fabs(q - jf) <= GRID_SNAP + 16.0 * DBL_EPSILON * q)) {
        jf = floor(q);
        frac = q - jf;
    }
    int64_t j = (int64_t)jf;
    if (j < road->j) {
        j = road->j;
        frac = 0.0;
    }
    while (road->j < j) { /* z_(j+1) = beta normal(key, j + 1) + alpha z_j, one grid step at a time */
        road->z_m = road->z_next_m;
        road->j += 1;
        road->z_next_m = road->beta_m * pr_normal(road->key, (uint64_t)road->j + 1) + road->alpha * road->z_next_m;
    }
    road->last_time_s = t_s;
    *dz_m_per_s = (road->z_next_m - road->z_m) / RP_DT_INTERNAL_S;
    *z_m = frac == 0.0 ? road->z_m : road->z_m + (road->z_next_m - road->z_m) * frac;
    return 0;
}
