/* The native CargoSecuring6DOF FMU's model (FMI-version independent, see ../common/cosim.h): parameters from the
 * generated variable table (from models/CargoSecuring6DOF/CargoSecuring6DOF.py), the calculated parameters (Eq. 10-12, the ropes'
 * vertical stiffness, the onsets of sliding and tipping), the step and the outputs, as the pythonfmu FMU computes
 * them (cargo_cosim.physics.cargo6dof_model.Cargo6Dof: setup, step, outputs). */
#include "cosim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cargo6dof.h"

void model_defaults(cv_model *m) { memset(m, 0, sizeof *m); }

void model_free(cv_instance *inst) {
    if (inst->derived != NULL) inst->dealloc(inst, inst->derived);
    inst->derived = NULL;
}

/* The work area of one evaluation (no state: allocated once per instance). */
static c6_eval *work(cv_instance *inst) {
    if (inst->derived == NULL) inst->derived = inst->alloc(inst, sizeof(c6_eval));
    return (c6_eval *)inst->derived;
}

static void inputs(const cv_instance *inst, double u[C6_N_INPUT]) {
    const double *r = inst->d.v.r;
    u[C6_Z_P] = r[R_z_platform];
    u[C6_V_P] = r[R_v_platform];
    u[C6_A_P] = r[R_a_platform];
    u[C6_A_X] = r[R_a_longitudinal];
    u[C6_A_Y] = r[R_a_lateral];
    u[C6_PITCH] = r[R_pitch_platform];
    u[C6_ROLL] = r[R_roll_platform];
}

static void degenerate(const cv_instance *inst, const char *when, const c6_eval *ev) {
    char a[40];
    cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: %s failed: DegenerateRopeError: rope %d has no length (%s m)",
           inst->name, when, ev->degenerate + 1, cv_repr(ev->degenerate_length, a, sizeof a));
}

int model_setup(cv_instance *inst) {
    const double *r = inst->d.v.r;
    const int *iv = inst->d.v.i;
    cv_model *m = &inst->d.m;
    double *out = inst->d.v.r;
    model_defaults(m);
    c6_eval *ev = work(inst);
    if (ev == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: initialization failed: out of memory", inst->name);
        return -1;
    }
    const double strength = r[R_nominal_load] * r[R_g] / (r[R_k_p] * r[R_k_r]); /* Eq. 11 */
    c6_model_init(&m->fm, r[R_m_cargo], r[R_cargo_length], r[R_cargo_width], r[R_cargo_height], r[R_gap_x],
                  r[R_gap_y], r[R_E_rope], r[R_A_rope], r[R_pretension_strain], r[R_c_rope], r[R_g],
                  r[R_contact_stiffness], r[R_contact_damping], iv[I_contact_points_x], iv[I_contact_points_y],
                  r[R_mu], r[R_stick_stiffness], r[R_stick_damping], r[R_lift_threshold], r[R_max_substep], strength,
                  iv[I_platform_vertical]);
    if (c6_equilibrium(&m->fm, ev, m->equilibrium) != 0) {
        degenerate(inst, "initialization", ev);
        return -1;
    }
    const double gamma = c6_gamma_1(&m->fm), mu_eff = r[R_mu] * r[R_f_mu];
    const double denominator = cos(gamma) + mu_eff * sin(gamma);
    if (denominator <= 1e-12) { /* en12195: only a vertical rope with mu = 0 */
        cv_parameter_error(inst, "gamma_1 (from the geometry)", gamma, "",
                           "< pi/2 when mu = 0 (a vertical rope gives no horizontal force)");
        return -1;
    }
    const int n_state = c6_state_size(&m->fm);
    memcpy(m->x, m->equilibrium, (size_t)n_state * sizeof(double));
    out[R_pretension] = m->fm.t0_N; /* Eq. 10 */
    out[R_strength] = strength;
    const double t = r[R_m_cargo] * r[R_g] * (r[R_c_x] - mu_eff * r[R_c_z]) / denominator; /* Eq. 12 */
    out[R_required_tension] = t > 0.0 ? t : 0.0;
    out[R_k_ropes_vertical] = c6_vertical_stiffness(&m->fm, r[R_E_rope], r[R_A_rope]);
    out[R_a_sliding_longitudinal] = c6_sliding_onset(&m->fm, ev, m->x, -1.0, 0.0);
    out[R_a_sliding_lateral] = c6_sliding_onset(&m->fm, ev, m->x, 0.0, 1.0);
    out[R_a_tipping_lateral] = c6_tipping_onset(&m->fm, ev, m->x);
    return 0;
}

int model_step(cv_instance *inst, double t, double h) {
    cv_model *m = &inst->d.m;
    c6_eval *ev = work(inst);
    double u[C6_N_INPUT], x[C6_MAX_STATE];
    char a[40];
    if (ev == NULL) return -1;
    inputs(inst, u);
    const int n_state = c6_state_size(&m->fm);
    memcpy(x, m->x, (size_t)n_state * sizeof(double));
    const int status = c6_step(&m->fm, ev, x, u, h);
    if (status == -1) {
        char when[80];
        snprintf(when, sizeof when, "doStep at t = %s s", cv_repr(t, a, sizeof a));
        degenerate(inst, when, ev);
        return -1;
    }
    int finite = status == 0;
    for (int k = 0; k < n_state && finite; ++k) finite = isfinite(x[k]);
    if (!finite) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: doStep at t = %s s failed: FloatingPointError: the cargo "
               "state diverged", inst->name, cv_repr(t, a, sizeof a));
        return -1;
    }
    memcpy(m->x, x, (size_t)n_state * sizeof(double));
    return 0;
}

void model_outputs(cv_instance *inst) {
    cv_model *m = &inst->d.m;
    const c6_model *fm = &m->fm;
    c6_eval *ev = work(inst);
    double *o = inst->d.v.r;
    int *b = inst->d.v.b;
    if (ev == NULL) return;
    double u[C6_N_INPUT], load[3];
    inputs(inst, u);
    const double *x = m->x;
    const int n_c = fm->n_points;
    c6_body_load(fm, u, u[C6_A_P], load);
    c6_evaluate(fm, x, x + 3, x + 7, x + 10, load, 1, 1, x + C6_N_STATE, 0, ev);
    if (ev->degenerate >= 0) {
        degenerate(inst, "computing the outputs", ev);
        return;
    }
    const double *r = ev->r;
    /* O' = c - R c' with c' = (0, 0, com_z); displacement from (0, 0, h) */
    double origin[3], bottom[3];
    for (int i = 0; i < 3; ++i) {
        const double rc = c6_mv3(r[i * 3 + 0], r[i * 3 + 1], r[i * 3 + 2], 0.0, 0.0, fm->com_z); /* R c' */
        origin[i] = x[i] - rc;
        bottom[i] = x[i] + rc;
    }
    o[R_x] = origin[0] - 0.0;
    o[R_y] = origin[1] - 0.0;
    o[R_z] = origin[2] - fm->height;
    const double r20 = r[6] < -1.0 ? -1.0 : r[6] > 1.0 ? 1.0 : r[6];
    o[R_roll] = atan2(r[7], r[8]);
    o[R_pitch] = -asin(r20);
    o[R_yaw] = atan2(r[3], r[0]);
    o[R_z_cargo] = u[C6_Z_P] + (x[2] - m->equilibrium[2]);
    o[R_v_cargo] = u[C6_V_P] + x[9];
    static const int TENSION[C6_N_ROPES] = {R_tension_1, R_tension_2, R_tension_3, R_tension_4, R_tension_5,
                                            R_tension_6};
    static const int LENGTH[C6_N_ROPES] = {R_length_1, R_length_2, R_length_3, R_length_4, R_length_5, R_length_6};
    double t_max = ev->tensions[0];
    int slack = 0, overload = 0;
    for (int i = 0; i < C6_N_ROPES; ++i) {
        o[TENSION[i]] = ev->tensions[i];
        o[LENGTH[i]] = ev->lengths[i];
        if (ev->tensions[i] > t_max) t_max = ev->tensions[i];
        slack |= ev->tensions[i] <= 0.0;
        overload |= ev->tensions[i] > fm->strength_N;
    }
    o[R_tension_max] = t_max;
    o[R_utilization] = t_max / fm->strength_N;
    b[B_slack] = slack;
    b[B_overload] = overload;
    /* corners: heights, lifts, normal forces; flags (cargo6dof_contact, algorithm step 5) */
    static const int NORMAL[4] = {R_normal_force_1, R_normal_force_2, R_normal_force_3, R_normal_force_4};
    static const int LIFT[4] = {R_lift_1, R_lift_2, R_lift_3, R_lift_4};
    int lifted = 0, loaded = 0, slip = 0, stick = 0;
    double lift_max = 0.0;
    for (int k = 0; k < 4; ++k) {
        const double z = x[2] + c6_mm3(fm->corners[k][0], fm->corners[k][1], fm->corners[k][2], r[6], r[7], r[8]);
        const double lift = z > 0.0 ? z : 0.0; /* np.maximum(z, 0) */
        const double normal = ev->normal[fm->corner_index[k]];
        o[NORMAL[k]] = normal;
        o[LIFT[k]] = lift;
        if (k == 0 || lift > lift_max) lift_max = lift;
        lifted |= normal == 0.0 && z > fm->lift_threshold;
    }
    double normal_total = 0.0, fp[3] = {0.0, 0.0, 0.0}, fc[3] = {0.0, 0.0, 0.0};
    const double *states = x + C6_N_STATE + 2 * n_c;
    normal_total = c6_sum(ev->normal, n_c);
    for (int j = 0; j < n_c; ++j) {
        loaded |= ev->normal[j] > 0.0;
        slip |= states[j] == C6_SLIP;
        stick |= states[j] == C6_STICK;
        for (int c = 0; c < 3; ++c) fc[c] += ev->forces[j][c];
    }
    for (int i = 0; i < C6_N_ROPES; ++i)
        for (int c = 0; c < 3; ++c) fp[c] += ev->rope_forces[i][c];
    for (int c = 0; c < 3; ++c) fp[c] = -(fp[c] + fc[c]); /* reactions on the platform */
    o[R_normal_force_total] = normal_total;
    o[R_lift_max] = lift_max;
    o[R_sliding_distance] = hypot(bottom[0], bottom[1]);
    o[R_slip_path] = x[13];
    b[B_sliding] = slip && !stick;
    b[B_tipping] = lifted && loaded;
    b[B_lift_off] = lifted;
    o[R_F_platform] = fp[2] + fm->m_kg * fm->g;
    o[R_F_platform_x] = fp[0];
    o[R_F_platform_y] = fp[1];
    const double *v = x + 7, *w = x + 10;
    o[R_kinetic_energy_relative] = 0.5 * fm->m_kg * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) +
                                   0.5 * (w[0] * (fm->inertia[0] * w[0]) + w[1] * (fm->inertia[1] * w[1]) +
                                          w[2] * (fm->inertia[2] * w[2]));
    o[R_kinetic_energy] = 0.5 * o[R_m_cargo] * (o[R_v_cargo] * o[R_v_cargo]);
}
