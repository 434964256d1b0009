/* The native CargoSecuring FMU's model (FMI-version independent, see ../common/cosim.h): parameters from the
 * generated variable table (from models/CargoSecuring/CargoSecuring.py), the calculated parameters (Eq. 10-12 and the ropes'
 * vertical stiffness), the step of either stiffness model and the outputs, as the pythonfmu FMU computes them
 * (cargo_cosim.physics.cargo_vertical). */
#include "cosim.h"

#include <math.h>
#include <string.h>

#include "cargo_vertical.h"
#include "expm.h"

enum { EQUIVALENT = 0, ROPES = 1 };
enum { HELD = 0, EXTRAPOLATED = 1 };

void model_defaults(cv_model *m) { memset(m, 0, sizeof *m); }

void model_free(cv_instance *inst) { (void)inst; /* nothing allocated */ }

int model_setup(cv_instance *inst) {
    const double *r = inst->d.v.r;
    cv_model *m = &inst->d.m;
    double *out = inst->d.v.r;
    model_defaults(m);
    cs_ropes_init(&m->ropes, r[R_cargo_length], r[R_cargo_width], r[R_cargo_height], r[R_gap_x], r[R_gap_y],
                  r[R_E_rope], r[R_A_rope], r[R_pretension_strain]);
    m->strength_N = r[R_nominal_load] * r[R_g] / (r[R_k_p] * r[R_k_r]); /* Eq. 11 */
    const double gamma = m->ropes.gamma_1_rad, mu_eff = r[R_mu] * r[R_f_mu];
    if (cos(gamma) + mu_eff * sin(gamma) <= 1e-12) { /* en12195: only a vertical rope with mu = 0 */
        cv_parameter_error(inst, "gamma_1 (from the geometry)", gamma, "",
                           "< pi/2 when mu = 0 (a vertical rope gives no horizontal force)");
        return -1;
    }
    out[R_pretension] = m->ropes.t0_N; /* Eq. 10 */
    out[R_strength] = m->strength_N;
    out[R_required_tension] = cs_en12195_required_tension_N(r[R_m_cargo], gamma, r[R_mu], r[R_f_mu], r[R_c_x],
                                                            r[R_c_z], r[R_g]); /* Eq. 12 */
    out[R_k_ropes_vertical] = m->ropes.k_vertical_N_per_m;
    return 0;
}

/* (Ad, Bd) of the exact equivalent-stiffness step: expm of [[0, 1, 0, 0], [-k/m, -c/m, k/m, c/m],
 * [0, 0, 0, e], [0, 0, 0, 0]] dt with e = 1 when the platform motion is extrapolated (cached per dt). */
static const double *discretization(cv_instance *inst, double dt) {
    cv_model *m = &inst->d.m;
    for (int i = 0; i < m->n_cache; ++i)
        if (m->cache[i].h == dt) return m->cache[i].coeff;
    if (m->n_cache >= CS_CACHE_SIZE) m->n_cache = 0; /* as the physics: start the cache afresh */
    const double *r = inst->d.v.r;
    const double mass = r[R_m_cargo], k = r[R_k_securing], c = r[R_c_securing];
    const double e = inst->d.v.i[I_platform_motion] == EXTRAPOLATED ? 1.0 : 0.0;
    const double aug[16] = {0.0, 1.0, 0.0, 0.0, -k / mass, -c / mass, k / mass, c / mass,
                            0.0, 0.0, 0.0, e, 0.0, 0.0, 0.0, 0.0};
    double scaled[16], phi[16];
    for (int i = 0; i < 16; ++i) scaled[i] = aug[i] * dt;
    if (vs_expm(4, scaled, phi) != 0) return NULL;
    cs_cache_entry *entry = &m->cache[m->n_cache++];
    entry->h = dt;
    const int order[8] = {0, 1, 4, 5, 2, 3, 6, 7};
    for (int i = 0; i < 8; ++i) entry->coeff[i] = phi[order[i]];
    return entry->coeff;
}

static void degenerate(const cv_instance *inst, double t, int rope, double z_rel) {
    char a[40], b[40];
    cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: doStep at t = %s s failed: DegenerateRopeError: rope %d has no "
           "length at z_rel = %s m", inst->name, cv_repr(t, a, sizeof a), rope + 1, cv_repr(z_rel, b, sizeof b));
}

int model_step(cv_instance *inst, double t, double h) {
    cv_model *m = &inst->d.m;
    const double zp = inst->d.v.r[R_z_platform], vp = inst->d.v.r[R_v_platform];
    double z = m->z, v = m->v;
    char a[40], b[40], c[40];
    if (inst->d.v.i[I_stiffness_model] == EQUIVALENT) {
        const double *p = discretization(inst, h);
        if (p == NULL) {
            cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: doStep at t = %s s failed: the matrix exponential failed",
                   inst->name, cv_repr(t, a, sizeof a));
            return -1;
        }
        z = p[0] * m->z + p[1] * m->v + p[4] * zp + p[5] * vp;
        v = p[2] * m->z + p[3] * m->v + p[6] * zp + p[7] * vp;
    } else {
        const int bad = cs_ropes_advance(&m->ropes, inst->d.v.r[R_m_cargo], inst->d.v.r[R_c_securing], &z, &v, zp, vp,
                                         h, inst->d.v.i[I_platform_motion] == EXTRAPOLATED);
        if (bad >= 0) {
            degenerate(inst, t, bad, m->z - zp);
            return -1;
        }
    }
    if (!isfinite(z + v)) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: doStep at t = %s s failed: FloatingPointError: the cargo "
               "state diverged to z_cargo = %s m, v_cargo = %s m/s", inst->name, cv_repr(t, a, sizeof a),
               cv_repr(z, b, sizeof b), cv_repr(v, c, sizeof c));
        return -1;
    }
    m->z = z;
    m->v = v;
    return 0;
}

void model_outputs(cv_instance *inst) {
    const cv_model *m = &inst->d.m;
    double *r = inst->d.v.r;
    const double z = m->z, v = m->v;
    const double z_rel = z - r[R_z_platform], v_rel = v - r[R_v_platform];
    r[R_z_cargo] = z;
    r[R_v_cargo] = v;
    int bad = -1;
    const double force = inst->d.v.i[I_stiffness_model] == EQUIVALENT
                             ? -(r[R_k_securing] * z_rel + r[R_c_securing] * v_rel)
                             : cs_ropes_force_N(&m->ropes, r[R_c_securing], z_rel, v_rel, &bad);
    r[R_F_platform] = -force; /* reaction on the platform, + up (Eq. 13 row 3) */
    r[R_kinetic_energy] = 0.5 * r[R_m_cargo] * v * v; /* Eq. 27, cargo term */
    double lengths[CS_N_ROPES], tensions[CS_N_ROPES];
    if (bad >= 0 || cs_ropes_state(&m->ropes, z_rel, v_rel, lengths, tensions) >= 0) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: computing the outputs failed: DegenerateRopeError: a rope "
               "has no length", inst->name);
        return;
    }
    static const int TENSION[CS_N_ROPES] = {R_tension_1, R_tension_2, R_tension_3, R_tension_4, R_tension_5,
                                            R_tension_6};
    static const int LENGTH[CS_N_ROPES] = {R_length_1, R_length_2, R_length_3, R_length_4, R_length_5, R_length_6};
    double t_max = tensions[0], t_min = tensions[0];
    for (int i = 0; i < CS_N_ROPES; ++i) {
        r[TENSION[i]] = tensions[i];
        r[LENGTH[i]] = lengths[i];
        if (tensions[i] > t_max) t_max = tensions[i];
        if (tensions[i] < t_min) t_min = tensions[i];
    }
    r[R_tension_max] = t_max;
    r[R_utilization] = t_max / m->strength_N;
    inst->d.v.b[B_slack] = t_min <= 0.0;
    inst->d.v.b[B_overload] = t_max > m->strength_N;
}
