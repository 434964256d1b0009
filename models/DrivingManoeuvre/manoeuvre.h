/* Driving manoeuvres as closed-form acceleration profiles of time: the C twin of
 * cargo_cosim.physics.manoeuvre (the same formulas in the same order of operations; its docstring derives them).
 * X forward, Y left; tau = t - start_time; before start_time every manoeuvre drives straight at initial_speed.
 *   0 constant speed, 1 braking to standstill (linear build-up over ramp_time), 2 steady cornering (ramp),
 *   3 lane change (one sine period of a_y, T = sqrt(2 pi |Y| / |A|)), 4 double lane change (out, hold, back). */
#ifndef DM_MANOEUVRE_H
#define DM_MANOEUVRE_H

enum { DM_CONSTANT_SPEED = 0, DM_BRAKING, DM_CORNERING, DM_LANE_CHANGE, DM_DOUBLE_LANE_CHANGE };

typedef struct {
    int kind;
    double initial_speed_m_per_s, start_time_s, deceleration_m_per_s2, lateral_acceleration_m_per_s2;
    double ramp_time_s, lane_offset_m, hold_time_s;
} dm_params;

typedef struct {
    double a_longitudinal_m_per_s2, a_lateral_m_per_s2, speed_m_per_s, distance_m, lateral_offset_m;
} dm_sample;

/* Time from the start of braking to standstill: v0 / D + t_r / 2 if v0 >= D t_r / 2, else sqrt(2 v0 t_r / D). */
double dm_braking_stop_time_s(const dm_params *p);
/* Duration of one lane change, T = sqrt(2 pi |Y| / |A|). */
double dm_lane_change_duration_s(const dm_params *p);
/* The manoeuvre at time t_s >= 0. */
dm_sample dm_sample_at(const dm_params *p, double t_s);

#endif
