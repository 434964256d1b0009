/* Driving manoeuvre profiles; see manoeuvre.h (and cargo_cosim.physics.manoeuvre for the derivations). */
#include "manoeuvre.h"

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

double dm_braking_stop_time_s(const dm_params *p) {
    const double v0 = p->initial_speed_m_per_s, d = p->deceleration_m_per_s2, tr = p->ramp_time_s;
    if (v0 >= 0.5 * d * tr) return v0 / d + 0.5 * tr;
    return sqrt(2.0 * v0 * tr / d);
}

double dm_lane_change_duration_s(const dm_params *p) {
    return sqrt(2.0 * M_PI * fabs(p->lane_offset_m) / fabs(p->lateral_acceleration_m_per_s2));
}

/* (a_x, v, distance since the start of braking) at tau >= 0 */
static void braking(const dm_params *p, double tau, double *a, double *v, double *s) {
    const double v0 = p->initial_speed_m_per_s, d = p->deceleration_m_per_s2, tr = p->ramp_time_s;
    const double t_stop = dm_braking_stop_time_s(p);
    const double t = tau < t_stop ? tau : t_stop;
    if (tr > 0.0 && t < tr) {
        *a = -d * t / tr;
        *v = v0 - d * t * t / (2.0 * tr);
        *s = v0 * t - d * pow(t, 3.0) / (6.0 * tr);
    } else {
        const double v_r = v0 - 0.5 * d * tr;
        const double s_r = v0 * tr - d * tr * tr / 6.0;
        const double u = t - tr;
        *a = -d;
        *v = v_r - d * u;
        *s = s_r + v_r * u - 0.5 * d * u * u;
    }
    if (tau >= t_stop) {
        *a = 0.0;
        *v = 0.0;
        return;
    }
    if (*v < 0.0) *v = 0.0;
}

/* (a_y, y) of one lane change at tau (clamped to [0, T]) */
static void lane_change(double a_peak, double duration, double tau, double *a_y, double *y) {
    if (tau <= 0.0) {
        *a_y = 0.0;
        *y = 0.0;
        return;
    }
    const double w = 2.0 * M_PI / duration;
    if (tau >= duration) {
        *a_y = 0.0;
        *y = a_peak * duration / w;
        return;
    }
    *a_y = a_peak * sin(w * tau);
    *y = a_peak / w * (tau - sin(w * tau) / w);
}

dm_sample dm_sample_at(const dm_params *p, double t_s) {
    const double t = t_s, v0 = p->initial_speed_m_per_s, t0 = p->start_time_s;
    const double tau = t - t0;
    dm_sample out = {0.0, 0.0, v0, v0 * t, 0.0};
    if (tau < 0.0 || p->kind == DM_CONSTANT_SPEED) return out;
    if (p->kind == DM_BRAKING) {
        double a, v, s;
        braking(p, tau, &a, &v, &s);
        out.a_longitudinal_m_per_s2 = a;
        out.speed_m_per_s = v;
        out.distance_m = v0 * t0 + s;
        return out;
    }
    if (p->kind == DM_CORNERING) {
        const double a_c = p->lateral_acceleration_m_per_s2, tr = p->ramp_time_s;
        out.a_lateral_m_per_s2 = (tr == 0.0 || tau >= tr) ? a_c : a_c * tau / tr;
        return out;
    }
    const double duration = dm_lane_change_duration_s(p);
    double a_y, y;
    lane_change(p->lateral_acceleration_m_per_s2, duration, tau, &a_y, &y);
    if (p->kind == DM_DOUBLE_LANE_CHANGE) {
        double a_back, y_back;
        lane_change(-p->lateral_acceleration_m_per_s2, duration, tau - duration - p->hold_time_s, &a_back, &y_back);
        a_y = a_y + a_back;
        y = y + y_back;
    }
    out.a_lateral_m_per_s2 = a_y;
    out.lateral_offset_m = y;
    return out;
}
