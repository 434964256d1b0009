/* The native VehicleSuspension FMU's model (FMI-version independent, see ../common/cosim.h): parameters and inputs
 * from the generated variable table (model_variables.h, from the pythonfmu FMU models/VehicleSuspension/VehicleSuspension.py), the
 * exact zero-order-hold step of quarter_vehicle.c, the outputs. The same algorithm as the pythonfmu FMU:
 * x(t+h) = Ad x(t) + Bd u with (Ad, Bd) from the matrix exponential once per step size, and
 * a_platform = the platform equation at the current state with the current inputs (direct feedthrough). */
#include "cosim.h"

#include <math.h>
#include <string.h>

static void parameters(const cv_instance *inst, double p[VS_N_PARAMS]) {
    const double *r = inst->d.v.r;
    p[VS_M_TIRE] = r[R_m_tire];
    p[VS_K_TIRE] = r[R_k_tire];
    p[VS_C_TIRE] = r[R_c_tire];
    p[VS_M_PLATFORM] = r[R_m_platform];
    p[VS_K_SUSPENSION] = r[R_k_suspension];
    p[VS_C_SUSPENSION] = r[R_c_suspension];
    p[VS_K_GROUND] = r[R_k_ground];
    p[VS_C_GROUND] = r[R_c_ground];
}

static void inputs(const cv_instance *inst, double u[VS_NU]) {
    u[0] = inst->d.v.r[R_z_road];
    u[1] = inst->d.v.r[R_dz_road];
    u[2] = inst->d.v.r[R_F_cargo];
}

void model_defaults(cv_model *m) { memset(m, 0, sizeof *m); }

int model_setup(cv_instance *inst) {
    model_defaults(&inst->d.m); /* static equilibrium (perturbation variables); matrices of these parameters */
    return 0;
}

/* (Ad, Bd) for step h, from the cache or computed (the parameters are fixed after initialization). */
static const vs_cache_entry *discrete_matrices(cv_instance *inst, double h) {
    cv_model *m = &inst->d.m;
    for (int i = 0; i < m->n_cache; ++i)
        if (m->cache[i].h == h) return &m->cache[i];
    double p[VS_N_PARAMS];
    parameters(inst, p);
    vs_cache_entry *entry = &m->cache[m->next_cache];
    if (vs_discretize(p, h, entry->Ad, entry->Bd) != 0) return NULL;
    entry->h = h;
    m->next_cache = (m->next_cache + 1) % VS_CACHE_SIZE;
    if (m->n_cache < VS_CACHE_SIZE) m->n_cache++;
    return entry;
}

int model_step(cv_instance *inst, double t, double h) {
    char text[40];
    const vs_cache_entry *e = discrete_matrices(inst, h);
    if (e == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: doStep at t = %s s failed: the matrix exponential failed",
               inst->name, cv_repr(t, text, sizeof text));
        return -1;
    }
    double u[VS_NU], x_next[VS_NX];
    inputs(inst, u);
    vs_step(e->Ad, e->Bd, inst->d.m.x, u, x_next);
    for (int i = 0; i < VS_NX; ++i) {
        if (!isfinite(x_next[i])) {
            cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: doStep at t = %s s failed: the vehicle state diverged",
                   inst->name, cv_repr(t, text, sizeof text));
            return -1;
        }
    }
    memcpy(inst->d.m.x, x_next, sizeof x_next);
    return 0;
}

void model_outputs(cv_instance *inst) {
    double p[VS_N_PARAMS], u[VS_NU];
    const double *x = inst->d.m.x;
    double *r = inst->d.v.r;
    parameters(inst, p);
    inputs(inst, u);
    r[R_z_tire] = x[0];
    r[R_z_platform] = x[2];
    r[R_v_platform] = x[3];
    r[R_a_platform] = vs_a_platform(p, x, u);
}

void model_free(cv_instance *inst) { (void)inst; /* nothing allocated */ }
