/* Vertical cargo dynamics; see cargo_vertical.h (and cargo_cosim.physics.cargo_vertical for the derivations). */
#include "cargo_vertical.h"

#include <math.h>

void cs_ropes_init(cs_ropes *ropes, double length, double width, double height, double gap_x, double gap_y,
                   double E, double A, double eps0) {
    /* securing_geometry: b_i on the upper face, B_i on the deck (numbering of Eq. 3); l_i = b_i + (0, 0, h) - B_i */
    const double hl = 0.5 * length, hd = 0.5 * width;
    const double px = 0.5 * length + gap_x, py = 0.5 * width + gap_y;
    const double b[CS_N_ROPES][2] = {{hl, hd}, {0.0, hd}, {-hl, hd}, {-hl, -hd}, {0.0, -hd}, {hl, -hd}};
    const double B[CS_N_ROPES][2] = {{px, py}, {0.0, py}, {-px, py}, {-px, -py}, {0.0, -py}, {px, -py}};
    const double EA = E * A;
    ropes->t0_N = EA * eps0;
    double nominal = 0.0, k_zz = 0.0;
    ropes->n_distinct = 0;
    for (int i = 0; i < CS_N_ROPES; ++i) {
        const double vx = (b[i][0] + 0.0) - B[i][0], vy = (b[i][1] + 0.0) - B[i][1], vz = (0.0 + height) - 0.0;
        const double rest = sqrt(vx * vx + vy * vy + vz * vz);
        ropes->hsq[i] = vx * vx + vy * vy;
        ropes->lz0[i] = vz;
        ropes->rest[i] = rest;
        ropes->k_axial[i] = EA / rest;
        nominal += ropes->t0_N * vz / rest;
        const double u = vz / rest, sin2 = u * u;
        const double tension = ropes->t0_N > 0.0 ? ropes->t0_N : 0.0; /* T0 + EA/L0 (L0 - L0), clamped */
        k_zz += (tension > 0.0 ? EA / rest : 0.0) * sin2 + tension / rest * (1.0 - sin2);
        if (i == 0) ropes->gamma_1_rad = asin(u < -1.0 ? -1.0 : u > 1.0 ? 1.0 : u);
        int found = 0;
        for (int d = 0; d < ropes->n_distinct; ++d) {
            const int j = ropes->distinct[d];
            if (ropes->hsq[j] == ropes->hsq[i] && ropes->lz0[j] == ropes->lz0[i] && ropes->rest[j] == rest &&
                ropes->k_axial[j] == ropes->k_axial[i]) {
                ropes->count[d] += 1;
                found = 1;
                break;
            }
        }
        if (!found) {
            ropes->distinct[ropes->n_distinct] = i;
            ropes->count[ropes->n_distinct] = 1;
            ropes->n_distinct += 1;
        }
    }
    ropes->nominal_vertical_force_N = nominal;
    ropes->k_vertical_N_per_m = k_zz;
}

double cs_ropes_force_N(const cs_ropes *ropes, double c3, double z_rel, double v_rel, int *bad) {
    double vertical = 0.0;
    for (int d = 0; d < ropes->n_distinct; ++d) {
        const int i = ropes->distinct[d];
        const double lz = ropes->lz0[i] + z_rel;
        const double length = sqrt(ropes->hsq[i] + lz * lz);
        if (length <= CS_MIN_ROPE_LENGTH_M) {
            *bad = i;
            return NAN;
        }
        const double u = lz / length;
        const double tension = ropes->t0_N + ropes->k_axial[i] * (length - ropes->rest[i]) + 0.0 * u * v_rel;
        if (tension > 0.0) vertical += ropes->count[d] * tension * u;
    }
    return -(vertical - ropes->nominal_vertical_force_N) - c3 * v_rel;
}

int cs_ropes_state(const cs_ropes *ropes, double z_rel, double v_rel, double lengths[CS_N_ROPES],
                   double tensions[CS_N_ROPES]) {
    for (int i = 0; i < CS_N_ROPES; ++i) {
        const double lz = ropes->lz0[i] + z_rel;
        const double length = sqrt(ropes->hsq[i] + lz * lz);
        if (length <= CS_MIN_ROPE_LENGTH_M) return i;
        const double u = lz / length;
        const double tension = ropes->t0_N + ropes->k_axial[i] * (length - ropes->rest[i]) + 0.0 * u * v_rel;
        lengths[i] = length;
        tensions[i] = tension > 0.0 ? tension : 0.0;
    }
    return -1;
}

int cs_ropes_advance(const cs_ropes *ropes, double m, double c3, double *z_io, double *v_io, double zp, double vp,
                     double dt, int extrapolate) {
    const double steps = ceil(dt / CS_MAX_SUBSTEP_S * (1.0 - 1e-12));
    const int n = steps < 1.0 ? 1 : (int)steps;
    const double h = dt / n, inv_m = 1.0 / m, slope = extrapolate ? vp : 0.0;
    double z = *z_io, v = *v_io;
    int bad = -1;
#define ACCEL(zc, vc, tau) (cs_ropes_force_N(ropes, c3, (zc) - (zp + slope * (tau)), (vc) - vp, &bad) * inv_m)
    for (int j = 0; j < n; ++j) {
        const double tau = j * h;
        const double a1 = ACCEL(z, v, tau);
        const double z2 = z + 0.5 * h * v, v2 = v + 0.5 * h * a1;
        const double a2 = ACCEL(z2, v2, tau + 0.5 * h);
        const double z3 = z + 0.5 * h * v2, v3 = v + 0.5 * h * a2;
        const double a3 = ACCEL(z3, v3, tau + 0.5 * h);
        const double z4 = z + h * v3, v4 = v + h * a3;
        const double a4 = ACCEL(z4, v4, tau + h);
        const double z_next = z + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        const double v_next = v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        z = z_next;
        v = v_next;
        if (bad >= 0) return bad;
    }
#undef ACCEL
    *z_io = z;
    *v_io = v;
    return -1;
}

double cs_en12195_required_tension_N(double m, double gamma, double mu, double f_mu, double c_x, double c_z,
                                     double g) {
    const double mu_eff = mu * f_mu;
    const double denominator = cos(gamma) + mu_eff * sin(gamma);
    const double t = m * g * (c_x - mu_eff * c_z) / denominator;
    return t > 0.0 ? t : 0.0;
}
