/* The native RoadProfile FMU's model (FMI-version independent, see ../common/cosim.h): parameters from the
 * generated variable table (from models/RoadProfile/RoadProfile.py), the checks the declared ranges cannot express (with the
 * pythonfmu FMU's messages), and the three generators of road.c evaluated at the absolute time:
 *   profile 0, sine (Eq. 15):           z(t) = B0 sin(2 pi v t / lambda)
 *   profile 1, ISO 8608 harmonics:      z(t) = sum_k A_k cos(2 pi n_k x + phi_k),  x = v t (faded in)
 *   profile 2, ISO 8608 filtered noise: the exact OU update on a 1 ms grid, linear in between
 * Gd(n0) = roughness or, if 0, the geometric mean of road_class. */
#include "cosim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "road.h"

#define RP_PI 3.141592653589793
enum { PROFILE_SINE = 0, PROFILE_HARMONIC = 1, PROFILE_NOISE = 2 };

/* The harmonic tables and the parameters they were made from (so a restored FMU state of other parameters
 * rebuilds them). */
typedef struct {
    double gd_n0_m3, n_min, n_max;
    int harmonics;
    uint32_t seed;
    double *n_k, *amplitude_k, *phase_k, *omega_k; /* inside this allocation */
} harmonic_tables;

static double gd_n0(const cv_instance *inst) {
    const double roughness = inst->d.v.r[R_roughness];
    return roughness > 0.0 ? roughness : rp_class_gd_n0_m3(inst->d.v.i[I_road_class]);
}

static const harmonic_tables *tables(cv_instance *inst) {
    const double gd = gd_n0(inst), n_min = inst->d.v.r[R_n_min], n_max = inst->d.v.r[R_n_max];
    const int n = inst->d.v.i[I_harmonics];
    const uint32_t seed = (uint32_t)inst->d.v.i[I_seed];
    harmonic_tables *t = (harmonic_tables *)inst->derived;
    if (t != NULL && t->gd_n0_m3 == gd && t->n_min == n_min && t->n_max == n_max && t->harmonics == n &&
        t->seed == seed)
        return t;
    model_free(inst);
    t = (harmonic_tables *)inst->alloc(inst, sizeof(harmonic_tables) + 4 * (size_t)n * sizeof(double));
    if (t == NULL) return NULL;
    t->gd_n0_m3 = gd;
    t->n_min = n_min;
    t->n_max = n_max;
    t->harmonics = n;
    t->seed = seed;
    t->n_k = (double *)(t + 1);
    t->amplitude_k = t->n_k + n;
    t->phase_k = t->amplitude_k + n;
    t->omega_k = t->phase_k + n;
    rp_harmonic_tables(gd, n_min, n_max, n, seed, t->n_k, t->amplitude_k, t->phase_k, t->omega_k);
    inst->derived = t;
    return t;
}

void model_defaults(cv_model *m) { memset(m, 0, sizeof *m); }

void model_free(cv_instance *inst) {
    if (inst->derived != NULL) inst->dealloc(inst, inst->derived);
    inst->derived = NULL;
}

int model_setup(cv_instance *inst) {
    const int profile = inst->d.v.i[I_profile];
    char allowed[96], text[40];
    model_defaults(&inst->d.m);
    if (profile == PROFILE_HARMONIC) {
        const double n_min = inst->d.v.r[R_n_min], n_max = inst->d.v.r[R_n_max];
        if (!(n_min < n_max)) {
            snprintf(allowed, sizeof allowed, "< n_max = %s (a band n_min < n_max)", cv_repr(n_max, text, sizeof text));
            cv_parameter_error(inst, "n_min", n_min, "1/m", allowed);
            return -1;
        }
        if (tables(inst) == NULL) {
            cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: initialization failed: out of memory for %d harmonics",
                   inst->name, inst->d.v.i[I_harmonics]);
            return -1;
        }
    } else if (profile == PROFILE_NOISE) {
        rp_noise_init(&inst->d.m.noise, gd_n0(inst), inst->d.v.r[R_speed], inst->d.v.r[R_n_min],
                      (uint32_t)inst->d.v.i[I_seed]);
    }
    if (inst->d.start_time < 0.0) {
        cv_parameter_error(inst, "startTime", inst->d.start_time, "s", ">= 0 (the road starts at t = 0)");
        return -1;
    }
    inst->d.m.t_s = inst->d.start_time;
    return 0;
}

int model_step(cv_instance *inst, double t, double h) {
    inst->d.m.t_s = t + h;
    return 0;
}

void model_outputs(cv_instance *inst) {
    double *r = inst->d.v.r;
    const double t = inst->d.m.t_s, speed = r[R_speed];
    const int profile = inst->d.v.i[I_profile];
    if (profile == PROFILE_SINE) {
        const double omega = 2.0 * RP_PI * (speed / r[R_wavelength]);
        const double phase = omega * t;
        r[R_z] = r[R_amplitude] * sin(phase);
        r[R_dz] = r[R_amplitude] * omega * cos(phase);
    } else if (profile == PROFILE_HARMONIC) {
        const harmonic_tables *tab = tables(inst);
        if (tab == NULL) {
            cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: computing the outputs failed: out of memory",
                   inst->name);
            r[R_z] = r[R_dz] = NAN;
        } else {
            double z, slope;
            rp_harmonic_evaluate(tab->harmonics, tab->amplitude_k, tab->phase_k, tab->omega_k, r[R_fade_in],
                                 speed * t, &z, &slope);
            r[R_z] = z;
            r[R_dz] = slope * speed;
        }
    } else {
        double z, dz;
        if (rp_noise_value_at(&inst->d.m.noise, t, &z, &dz) != 0) {
            char text[40];
            cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: computing the outputs failed: t_s = %s s is before the "
                   "previous query time", inst->name, cv_repr(t, text, sizeof text));
            z = dz = NAN;
        }
        r[R_z] = z;
        r[R_dz] = dz;
    }
    r[R_distance] = speed * t;
}
