/* The native DrivingManoeuvre FMU's model (FMI-version independent, see ../common/cosim.h): the parameters from
 * the generated variable table (from models/DrivingManoeuvre/DrivingManoeuvre.py), the checks the declared ranges cannot express
 * (cargo_cosim.physics.manoeuvre.ManoeuvreParams, with the pythonfmu FMU's messages), and the closed-form
 * profiles of manoeuvre.c evaluated at the absolute time. */
#include "cosim.h"

#include <stdio.h>

#include "manoeuvre.h"

static dm_params params(const cv_instance *inst) {
    const double *r = inst->d.v.r;
    dm_params p = {inst->d.v.i[I_manoeuvre], r[R_initial_speed], r[R_manoeuvre_start], r[R_deceleration],
                   r[R_lateral_acceleration], r[R_ramp_time], r[R_lane_offset], r[R_hold_time]};
    return p;
}

void model_defaults(cv_model *m) { m->t_s = 0.0; }

static const char *const KIND_NAMES[] = {"CONSTANT_SPEED", "BRAKING", "CORNERING", "LANE_CHANGE",
                                         "DOUBLE_LANE_CHANGE"};

int model_setup(cv_instance *inst) {
    const dm_params p = params(inst);
    char allowed[160], text[40];
    const int lateral = p.kind == DM_CORNERING || p.kind == DM_LANE_CHANGE || p.kind == DM_DOUBLE_LANE_CHANGE;
    if (lateral && p.lateral_acceleration_m_per_s2 == 0.0) {
        snprintf(allowed, sizeof allowed, "nonzero for %s (its sign is the direction, + left)", KIND_NAMES[p.kind]);
        cv_parameter_error(inst, "lateral_acceleration", 0.0, "m/s^2", allowed);
        return -1;
    }
    if (p.kind == DM_LANE_CHANGE || p.kind == DM_DOUBLE_LANE_CHANGE) {
        if (p.lane_offset_m == 0.0 || (p.lane_offset_m > 0.0) != (p.lateral_acceleration_m_per_s2 > 0.0)) {
            snprintf(allowed, sizeof allowed, "nonzero, with the sign of the lateral acceleration %s m/s^2 (the "
                     "first swerve's direction)", cv_repr(p.lateral_acceleration_m_per_s2, text, sizeof text));
            cv_parameter_error(inst, "lane_offset", p.lane_offset_m, "m", allowed);
            return -1;
        }
    }
    if (inst->d.start_time < 0.0) {
        cv_parameter_error(inst, "startTime", inst->d.start_time, "s", ">= 0 (the manoeuvre's time starts at t = 0)");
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
    const dm_params p = params(inst);
    const dm_sample s = dm_sample_at(&p, inst->d.m.t_s);
    double *r = inst->d.v.r;
    r[R_a_longitudinal] = s.a_longitudinal_m_per_s2;
    r[R_a_lateral] = s.a_lateral_m_per_s2;
    r[R_speed] = s.speed_m_per_s;
    r[R_distance] = s.distance_m;
    r[R_lateral_offset] = s.lateral_offset_m;
}

void model_free(cv_instance *inst) { (void)inst; /* nothing allocated */ }
