/* 6-DOF cargo physics; see cargo6dof.h (and cargo_cosim.physics.cargo6dof_* for the derivations).
 *
 * Every sum is formed as numpy (with its OpenBLAS) forms it for these shapes, so that the two implementations
 * agree to round-off (measured on random operands, bit for bit):
 *   matrix @ matrix (gemm)          fused multiply-adds over the inner index in order: MM3 / fma chains below
 *   matrix @ vector (gemv, R w)     fma(a2, b2, fma(a0, b0, a1 b1)): MV3
 *   matrix.T @ vector, 1-D dot      plain products summed in order
 *   einsum("ij,ij->i") of 3         (p0 + p2) + p1: EIN3
 *   sum over axis 0                 rows added in order; np.sum of a 1-D array: pairwise (c6_sum)
 * The fused multiply-adds are c6_fma (below), not libm's fma: MinGW-w64's fma rounds twice (through the x87
 * long double), so win64 would differ from linux64 in the last bit now and then; c6_fma is correctly rounded on
 * every platform. The compiler contracts nothing else (ISO C mode: -ffp-contract=off). */
#include "cargo6dof.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Correctly rounded a b + c from plain double operations (Boldo & Melquiond, "Emulation of FMA and correctly
 * rounded sums: proved algorithms using rounding to odd", IEEE Trans. Computers 57 (2008), Algorithm 5): Dekker's
 * exact product a b = ph + pl (Veltkamp split), Knuth's TwoSum c + ph = sh + sl, v = sl + pl rounded to odd,
 * result sh + v rounded to nearest. Exact for the magnitudes here (no overflow above ~1e300, no underflow);
 * equal to glibc's fma bit for bit (tests/fmus/test_native_fmus.py checks 10^6 random and cancelling cases). */
static double c6_fma(double a, double b, double c) {
    const double split = 134217729.0; /* 2^27 + 1 */
    double t = split * a;
    const double ah = t - (t - a), al = a - ah;
    t = split * b;
    const double bh = t - (t - b), bl = b - bh;
    const double ph = a * b;
    const double pl = ((ah * bh - ph) + ah * bl + al * bh) + al * bl;
    const double sh = c + ph, sb = sh - c;
    const double sl = (c - (sh - sb)) + (ph - sb);
    double v = sl + pl;
    const double vb = v - sl, ve = (sl - (v - vb)) + (pl - vb); /* sl + pl = v + ve exactly */
    if (ve != 0.0 && v != 0.0) {
        uint64_t bits;
        memcpy(&bits, &v, sizeof bits);
        if ((bits & 1u) == 0u) bits = (ve > 0.0) == (v > 0.0) ? bits + 1u : bits - 1u; /* the odd neighbour */
        memcpy(&v, &bits, sizeof v);
    }
    return sh + v;
}

/* inner product of 3 as a gemm row (fma chain from 0) */
#define MM3(a0, a1, a2, b0, b1, b2) c6_fma((a2), (b2), c6_fma((a1), (b1), (a0) * (b0)))
/* matrix @ vector (gemv) row */
#define MV3(a0, a1, a2, b0, b1, b2) c6_fma((a2), (b2), c6_fma((a0), (b0), (a1) * (b1)))
/* einsum of 3 products */
#define EIN3(a0, a1, a2, b0, b1, b2) (((a0) * (b0) + (a2) * (b2)) + (a1) * (b1))

/* ---- kinematics (cargo6dof_body) ------------------------------------------------------------------------ */

void c6_rotation(const double q[4], double r[9]) {
    const double norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double w = q[0] / norm, x = q[1] / norm, y = q[2] / norm, z = q[3] / norm;
    r[0] = 1.0 - 2.0 * (y * y + z * z);
    r[1] = 2.0 * (x * y - w * z);
    r[2] = 2.0 * (x * z + w * y);
    r[3] = 2.0 * (x * y + w * z);
    r[4] = 1.0 - 2.0 * (x * x + z * z);
    r[5] = 2.0 * (y * z - w * x);
    r[6] = 2.0 * (x * z - w * y);
    r[7] = 2.0 * (y * z + w * x);
    r[8] = 1.0 - 2.0 * (x * x + y * y);
}

void c6_quat_mul(const double a[4], const double b[4], double out[4]) {
    const double aw = a[0], ax = a[1], ay = a[2], az = a[3], bw = b[0], bx = b[1], by = b[2], bz = b[3];
    out[0] = aw * bw - ax * bx - ay * by - az * bz;
    out[1] = aw * bx + ax * bw + ay * bz - az * by;
    out[2] = aw * by - ax * bz + ay * bw + az * bx;
    out[3] = aw * bz + ax * by - ay * bx + az * bw;
}

void c6_quat_from_rotvec(const double phi[3], double out[4]) {
    const double angle = sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]);
    if (angle < 1e-12) {
        out[0] = 1.0;
        out[1] = 0.5 * phi[0];
        out[2] = 0.5 * phi[1];
        out[3] = 0.5 * phi[2];
        return;
    }
    const double s = sin(0.5 * angle) / angle;
    out[0] = cos(0.5 * angle);
    out[1] = s * phi[0];
    out[2] = s * phi[1];
    out[3] = s * phi[2];
}

static void normalized(double q[4]) {
    const double norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int k = 0; k < 4; ++k) q[k] = q[k] / norm;
}

/* q (x) exp(omega h / 2), renormalised (integrate_quaternion). */
static void integrate_quaternion(double q[4], const double omega[3], double h) {
    const double phi[3] = {omega[0] * h, omega[1] * h, omega[2] * h};
    double e[4], out[4];
    c6_quat_from_rotvec(phi, e);
    c6_quat_mul(q, e, out);
    normalized(out);
    memcpy(q, out, sizeof out);
}

double c6_fma_exported(double a, double b, double c) { return c6_fma(a, b, c); }

double c6_mm3(double a0, double a1, double a2, double b0, double b1, double b2) { return MM3(a0, a1, a2, b0, b1, b2); }

double c6_mv3(double a0, double a1, double a2, double b0, double b1, double b2) { return MV3(a0, a1, a2, b0, b1, b2); }

/* numpy's pairwise summation of a contiguous array (np.sum): sequential below 8 values, 8 running sums in
 * blocks up to 128, halves above. */
double c6_sum(const double *a, int n) {
    if (n < 8) {
        double s = n > 0 ? a[0] : 0.0;
        for (int i = 1; i < n; ++i) s += a[i];
        return n > 0 ? s : 0.0;
    }
    if (n <= 128) {
        double r[8];
        int i;
        for (int k = 0; k < 8; ++k) r[k] = a[k];
        for (i = 8; i < n - n % 8; i += 8)
            for (int k = 0; k < 8; ++k) r[k] += a[i + k];
        double s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; ++i) s += a[i];
        return s;
    }
    int half = n / 2;
    half -= half % 8;
    return c6_sum(a, half) + c6_sum(a + half, n - half);
}

/* ---- constants (cargo6dof_forces.force_model) ------------------------------------------------------------ */

void c6_model_init(c6_model *fm, double m, double length, double width, double height, double gap_x, double gap_y,
                   double E, double A, double eps0, double c_rope, double g, double k_contact, double zeta_contact,
                   int n_x, int n_y, double mu, double k_stick, double zeta_stick, double lift_threshold,
                   double max_substep, double strength_N, int platform_vertical) {
    memset(fm, 0, sizeof *fm);
    fm->m_kg = m;
    fm->g = g;
    const double k = m / 12.0; /* box_inertia_kg_m2 */
    fm->inertia[0] = k * (width * width + height * height);
    fm->inertia[1] = k * (length * length + height * height);
    fm->inertia[2] = k * (length * length + width * width);
    fm->com_z = -0.5 * height;
    fm->height = height;
    const double hl = 0.5 * length, hd = 0.5 * width;
    const double px = 0.5 * length + gap_x, py = 0.5 * width + gap_y;
    const double b[C6_N_ROPES][2] = {{hl, hd}, {0.0, hd}, {-hl, hd}, {-hl, -hd}, {0.0, -hd}, {hl, -hd}};
    const double B[C6_N_ROPES][2] = {{px, py}, {0.0, py}, {-px, py}, {-px, -py}, {0.0, -py}, {px, -py}};
    const double EA = E * A;
    fm->t0_N = EA * eps0;
    fm->c_rope = c_rope;
    for (int i = 0; i < C6_N_ROPES; ++i) {
        fm->rope_points[i][0] = b[i][0] - 0.0;
        fm->rope_points[i][1] = b[i][1] - 0.0;
        fm->rope_points[i][2] = 0.0 - fm->com_z;
        fm->rope_anchors[i][0] = B[i][0];
        fm->rope_anchors[i][1] = B[i][1];
        fm->rope_anchors[i][2] = 0.0;
        /* nominal_rest_lengths_m: b_i R^T + (0, 0, h) - B_i with R = I */
        const double vx = (b[i][0] + 0.0) - B[i][0], vy = (b[i][1] + 0.0) - B[i][1], vz = (0.0 + height) - 0.0;
        fm->rest[i] = sqrt(vx * vx + vy * vy + vz * vz);
        fm->k_axial[i] = EA / fm->rest[i];
    }
    /* bottom_face_points_m: np.linspace(-l/2, l/2, n_x) x np.linspace(-d/2, d/2, n_y), index ix n_y + iy */
    fm->n_points = n_x * n_y;
    const double x0 = -0.5 * length, x1 = 0.5 * length, y0 = -0.5 * width, y1 = 0.5 * width;
    const double step_x = (x1 - x0) / (double)(n_x - 1), step_y = (y1 - y0) / (double)(n_y - 1);
    for (int ix = 0; ix < n_x; ++ix)
        for (int iy = 0; iy < n_y; ++iy) {
            double *p = fm->points[ix * n_y + iy];
            p[0] = ix == n_x - 1 ? x1 : (double)ix * step_x + x0;
            p[1] = iy == n_y - 1 ? y1 : (double)iy * step_y + y0;
            p[2] = -0.5 * height;
        }
    fm->corner_index[0] = (n_x - 1) * n_y + n_y - 1;
    fm->corner_index[1] = n_y - 1;
    fm->corner_index[2] = 0;
    fm->corner_index[3] = (n_x - 1) * n_y;
    const double hh = 0.5 * height;
    const double corners[4][3] = {{hl, hd, -hh}, {-hl, hd, -hh}, {-hl, -hd, -hh}, {hl, -hd, -hh}};
    memcpy(fm->corners, corners, sizeof corners);
    const double n = (double)fm->n_points;
    fm->k_contact_total = k_contact;
    fm->k_point = k_contact / n;
    fm->c_point = 2.0 * zeta_contact * sqrt(k_contact * m) / n;
    fm->mu = mu;
    fm->k_stick = k_stick / n;
    fm->c_stick = 2.0 * zeta_stick * sqrt(k_stick * m) / n;
    fm->lift_threshold = lift_threshold;
    fm->max_substep = max_substep;
    fm->strength_N = strength_N;
    fm->platform_vertical = platform_vertical;
}

int c6_state_size(const c6_model *fm) { return C6_N_STATE + 3 * fm->n_points; }

void c6_body_load(const c6_model *fm, const double u[C6_N_INPUT], double a_vertical, double load[3]) {
    const double pitch = u[C6_PITCH], roll = u[C6_ROLL], g = fm->g;
    const double g_p[3] = {-g * -sin(pitch), -g * (cos(pitch) * sin(roll)), -g * (cos(pitch) * cos(roll))};
    const double a_p[3] = {u[C6_A_X], u[C6_A_Y], a_vertical};
    for (int k = 0; k < 3; ++k) load[k] = fm->m_kg * (g_p[k] - a_p[k]);
}

/* ---- friction per point (cargo6dof_contact.return_map_point, friction_point) ----------------------------- */

static double return_map_point(const c6_model *fm, double normal, double px, double py, double *ax, double *ay,
                               double *slip) {
    const double dx = px - *ax, dy = py - *ay;
    const double dist = sqrt(dx * dx + dy * dy);
    const double reach = normal * (fm->mu / fm->k_stick);
    *slip = 0.0;
    if (!(normal > 0.0)) {
        *ax = px;
        *ay = py;
        return C6_OPEN;
    }
    if (dist > reach) {
        const double keep = reach / dist;
        *ax = px - dx * keep;
        *ay = py - dy * keep;
        *slip = dist - reach;
        return C6_SLIP;
    }
    return C6_STICK;
}

/* f (2), e1 (2), w1, w2; returns at_cone. */
static int friction_point(const c6_model *fm, double normal, double dx, double dy, double vx, double vy, double f[2],
                          double e1[2], double *w1, double *w2) {
    const double fx = dx * -fm->k_stick - vx * fm->c_stick;
    const double fy = dy * -fm->k_stick - vy * fm->c_stick;
    const double size = sqrt(fx * fx + fy * fy);
    const double cap = normal * fm->mu;
    const double c = normal > 0.0 ? -fm->c_stick : 0.0;
    if (size > cap) {
        const double ratio = cap / size;
        f[0] = fx * ratio;
        f[1] = fy * ratio;
        e1[0] = fx / size;
        e1[1] = fy / size;
        *w1 = 0.0;
        *w2 = c * ratio;
        return 1;
    }
    f[0] = fx;
    f[1] = fy;
    e1[0] = 1.0;
    e1[1] = 0.0;
    *w1 = c;
    *w2 = c;
    return 0;
}

/* ---- one evaluation (cargo6dof_forces.evaluate) ------------------------------------------------------------ */

/* D += sum_k w_k g_k g_k^T with g = (row[:3], row[3:] R) (_damping_matrix). */
static void add_damping(double d[36], const double r[9], const double (*rows)[6], const double *weights, int n) {
    double acc[36] = {0.0};
    for (int k = 0; k < n; ++k) {
        double g[6];
        g[0] = rows[k][0];
        g[1] = rows[k][1];
        g[2] = rows[k][2];
        for (int b = 0; b < 3; ++b)
            g[3 + b] = MM3(rows[k][3], rows[k][4], rows[k][5], r[0 * 3 + b], r[1 * 3 + b], r[2 * 3 + b]);
        for (int a = 0; a < 6; ++a)
            for (int b = 0; b < 6; ++b) acc[a * 6 + b] = c6_fma(g[a], g[b] * weights[k], acc[a * 6 + b]);
    }
    for (int i = 0; i < 36; ++i) d[i] += acc[i];
}

void c6_evaluate(const c6_model *fm, const double pos[3], const double quat[4], const double vel[3],
                 const double omega[3], const double load[3], int ropes, int contact, const double *anchors_in,
                 int map_anchors, c6_eval *ev) {
    double *r = ev->r;
    c6_rotation(quat, r);
    double wr[3]; /* R omega */
    for (int i = 0; i < 3; ++i) wr[i] = MV3(r[i * 3 + 0], r[i * 3 + 1], r[i * 3 + 2], omega[0], omega[1], omega[2]);
    const double ox[9] = {0.0, -wr[2], wr[1], wr[2], 0.0, -wr[0], -wr[1], wr[0], 0.0}; /* [R omega]x */
    const int n_r = C6_N_ROPES, n_c = fm->n_points;
    /* arms = points R^T: arm_i = sum_j s_j R_ij */
    for (int k = 0; k < n_r + n_c; ++k) {
        const double *s = k < n_r ? fm->rope_points[k] : fm->points[k - n_r];
        for (int i = 0; i < 3; ++i) ev->arms[k][i] = MM3(s[0], s[1], s[2], r[i * 3 + 0], r[i * 3 + 1], r[i * 3 + 2]);
    }
    memset(ev->d, 0, sizeof ev->d);
    ev->degenerate = -1;
    ev->slip_mean = 0.0;
    double u[C6_N_ROPES][3];
    int shortest = 0;
    for (int i = 0; i < n_r; ++i) {
        double v[3];
        for (int c = 0; c < 3; ++c) v[c] = pos[c] + ev->arms[i][c] - fm->rope_anchors[i][c];
        ev->lengths[i] = sqrt(EIN3(v[0], v[1], v[2], v[0], v[1], v[2]));
        if (ev->lengths[i] < ev->lengths[shortest]) shortest = i;
        for (int c = 0; c < 3; ++c) u[i][c] = v[c];
    }
    if (ev->lengths[shortest] <= C6_MIN_ROPE_LENGTH_M) {
        ev->degenerate = shortest;
        ev->degenerate_length = ev->lengths[shortest];
        return;
    }
    for (int i = 0; i < n_r; ++i)
        for (int c = 0; c < 3; ++c) u[i][c] = u[i][c] / ev->lengths[i];
    const int damped = ropes && fm->c_rope > 0.0;
    for (int i = 0; i < n_r; ++i) {
        double t = 0.0;
        if (ropes) {
            t = fm->t0_N + fm->k_axial[i] * (ev->lengths[i] - fm->rest[i]);
            if (damped) {
                double va[3];
                for (int c = 0; c < 3; ++c)
                    va[c] = vel[c] + MM3(ev->arms[i][0], ev->arms[i][1], ev->arms[i][2], ox[c * 3 + 0], ox[c * 3 + 1],
                                         ox[c * 3 + 2]);
                t += fm->c_rope * EIN3(u[i][0], u[i][1], u[i][2], va[0], va[1], va[2]);
            }
            t = t > 0.0 ? t : 0.0; /* np.maximum */
        }
        ev->tensions[i] = t;
        for (int c = 0; c < 3; ++c) ev->rope_forces[i][c] = ropes ? u[i][c] * -t : 0.0;
    }
    if (damped) {
        for (int i = 0; i < n_r; ++i) {
            const double *a = ev->arms[i];
            ev->rows[i][0] = u[i][0];
            ev->rows[i][1] = u[i][1];
            ev->rows[i][2] = u[i][2];
            ev->rows[i][3] = a[1] * u[i][2] - a[2] * u[i][1];
            ev->rows[i][4] = a[2] * u[i][0] - a[0] * u[i][2];
            ev->rows[i][5] = a[0] * u[i][1] - a[1] * u[i][0];
            ev->weights[i] = -fm->c_rope * (ev->tensions[i] > 0.0 ? 1.0 : 0.0);
        }
        add_damping(ev->d, r, (const double(*)[6])ev->rows, ev->weights, n_r);
    }
    int n_loaded = 0;
    double slip_sum = 0.0;
    for (int j = 0; j < n_c; ++j) {
        const double *a = ev->arms[n_r + j];
        ev->heights[j] = pos[2] + a[2];
        ev->p_t[j][0] = pos[0] + a[0];
        ev->p_t[j][1] = pos[1] + a[1];
        ev->anchors[j][0] = anchors_in == NULL ? ev->p_t[j][0] : anchors_in[2 * j];
        ev->anchors[j][1] = anchors_in == NULL ? ev->p_t[j][1] : anchors_in[2 * j + 1];
        ev->normal[j] = 0.0;
        ev->states[j] = 0.0;
        ev->forces[j][0] = ev->forces[j][1] = ev->forces[j][2] = 0.0;
    }
    if (contact) {
        for (int j = 0; j < n_c; ++j) {
            const double *a = ev->arms[n_r + j];
            double vp[3];
            for (int c = 0; c < 3; ++c)
                vp[c] = vel[c] + MM3(a[0], a[1], a[2], ox[c * 3 + 0], ox[c * 3 + 1], ox[c * 3 + 2]);
            const double z = ev->heights[j];
            const double normal = fm->k_point * -z - fm->c_point * vp[2];
            const int loaded = z < 0.0 && normal > 0.0;
            const double nj = loaded ? normal : 0.0;
            ev->normal[j] = nj;
            ev->states[j] = nj > 0.0 ? C6_STICK : C6_OPEN;
            if (map_anchors) {
                double slip;
                ev->states[j] = return_map_point(fm, nj, ev->p_t[j][0], ev->p_t[j][1], &ev->anchors[j][0],
                                                 &ev->anchors[j][1], &slip);
                if (nj > 0.0) {
                    slip_sum += slip;
                    n_loaded += 1;
                }
            }
            double f[2], e1[2], w1, w2;
            friction_point(fm, nj, ev->p_t[j][0] - ev->anchors[j][0], ev->p_t[j][1] - ev->anchors[j][1], vp[0], vp[1],
                           f, e1, &w1, &w2);
            ev->forces[j][0] = f[0];
            ev->forces[j][1] = f[1];
            ev->forces[j][2] = nj;
            /* rows (t, a x t) along e1, e2 = (-e1_y, e1_x) and along z */
            const double ax = a[0], ay = a[1], az = a[2];
            double *r0 = ev->rows[3 * j], *r1 = ev->rows[3 * j + 1], *r2 = ev->rows[3 * j + 2];
            r0[0] = e1[0]; r0[1] = e1[1]; r0[2] = 0.0;
            r0[3] = -az * e1[1]; r0[4] = az * e1[0]; r0[5] = ax * e1[1] - ay * e1[0];
            r1[0] = -e1[1]; r1[1] = e1[0]; r1[2] = 0.0;
            r1[3] = -az * e1[0]; r1[4] = -az * e1[1]; r1[5] = ax * e1[0] + ay * e1[1];
            r2[0] = 0.0; r2[1] = 0.0; r2[2] = 1.0; r2[3] = ay; r2[4] = -ax; r2[5] = 0.0;
            ev->weights[3 * j] = w1;
            ev->weights[3 * j + 1] = w2;
            ev->weights[3 * j + 2] = loaded ? -fm->c_point : 0.0;
        }
        if (map_anchors) ev->slip_mean = n_loaded ? slip_sum / n_loaded : 0.0;
        add_damping(ev->d, r, (const double(*)[6])ev->rows, ev->weights, 3 * n_c);
    }
    /* Q: forces summed over the rows in order, moments from P = A^T F */
    double fsum[3] = {0.0, 0.0, 0.0}, pm[9] = {0.0};
    for (int k = 0; k < n_r + n_c; ++k) {
        const double *f = k < n_r ? ev->rope_forces[k] : ev->forces[k - n_r];
        for (int c = 0; c < 3; ++c) fsum[c] += f[c];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) pm[a * 3 + b] = c6_fma(ev->arms[k][a], f[b], pm[a * 3 + b]);
    }
    const double m[3] = {pm[5] - pm[7], pm[6] - pm[2], pm[1] - pm[3]};
    const double *w = omega;
    const double iw[3] = {fm->inertia[0] * w[0], fm->inertia[1] * w[1], fm->inertia[2] * w[2]};
    const double gyro[3] = {w[1] * iw[2] - w[2] * iw[1], w[2] * iw[0] - w[0] * iw[2], w[0] * iw[1] - w[1] * iw[0]};
    for (int c = 0; c < 3; ++c) ev->q[c] = load[c] + fsum[c];
    for (int c = 0; c < 3; ++c) /* R^T m (plain products in order), minus the gyroscopic term */
        ev->q[3 + c] = (r[0 * 3 + c] * m[0] + r[1 * 3 + c] * m[1] + r[2 * 3 + c] * m[2]) - gyro[c];
}

/* ---- linear solve (np.linalg.solve = OpenBLAS dgesv: getf2 + getrs) --------------------------------------- */

/* Solve a x = b (6 x 6, row-major) in place into b; -1 if a is exactly singular (numpy's LinAlgError). The
 * operations of OpenBLAS's unblocked LU (left-looking, column by column: the U part by dot products, the rest
 * by a matrix-vector product, the pivot by the first largest magnitude, the multipliers scaled by the pivot's
 * reciprocal) and of its triangular solves (column axpys; the upper one divides by the diagonal), in their
 * order; a dot product of four terms sums (p0 + p2) + (p1 + p3), as its kernel does (measured bit for bit). */
static int solve6(double a[36], double b[6]) {
    int piv[6];
#define A(i, j) a[(i) * 6 + (j)]
    for (int j = 0; j < 6; ++j) {
        for (int i = 0; i < j; ++i)
            if (piv[i] != i) {
                const double t = A(i, j);
                A(i, j) = A(piv[i], j);
                A(piv[i], j) = t;
            }
        for (int i = 1; i < j; ++i) {
            double s;
            if (i == 4) {
                s = (A(i, 0) * A(0, j) + A(i, 2) * A(2, j)) + (A(i, 1) * A(1, j) + A(i, 3) * A(3, j));
            } else {
                s = 0.0;
                for (int k = 0; k < i; ++k) s = s + A(i, k) * A(k, j);
            }
            A(i, j) -= s;
        }
        for (int i = j; i < 6; ++i) {
            double s = 0.0;
            for (int k = 0; k < j; ++k) s = s + A(i, k) * A(k, j);
            A(i, j) = A(i, j) - s;
        }
        int p = j;
        for (int i = j + 1; i < 6; ++i)
            if (fabs(A(i, j)) > fabs(A(p, j))) p = i;
        piv[j] = p;
        if (A(p, j) == 0.0) return -1;
        if (p != j)
            for (int k = 0; k <= j; ++k) {
                const double t = A(j, k);
                A(j, k) = A(p, k);
                A(p, k) = t;
            }
        const double inv = 1.0 / A(j, j);
        for (int i = j + 1; i < 6; ++i) A(i, j) = A(i, j) * inv;
    }
    for (int i = 0; i < 6; ++i)
        if (piv[i] != i) {
            const double t = b[i];
            b[i] = b[piv[i]];
            b[piv[i]] = t;
        }
    for (int i = 0; i < 6; ++i)
        for (int k = i + 1; k < 6; ++k) b[k] = b[k] + (-b[i]) * A(k, i);
    for (int i = 5; i >= 0; --i) {
        b[i] = b[i] / A(i, i);
        for (int k = 0; k < i; ++k) b[k] = b[k] + (-b[i]) * A(k, i);
    }
#undef A
    return 0;
}

/* nu += (M - h/2 D)^-1 (h/2 Q) */
static int kick(const c6_model *fm, const c6_eval *ev, double nu[6], double h) {
    double a[36], b[6];
    const double mass[6] = {fm->m_kg, fm->m_kg, fm->m_kg, fm->inertia[0], fm->inertia[1], fm->inertia[2]};
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) a[i * 6 + j] = (i == j ? mass[i] : 0.0) - 0.5 * h * ev->d[i * 6 + j];
        b[i] = 0.5 * h * ev->q[i];
    }
    if (solve6(a, b) != 0) return -1;
    for (int i = 0; i < 6; ++i) nu[i] = nu[i] + b[i];
    return 0;
}

/* ---- step (Cargo6Dof.step) ------------------------------------------------------------------------------- */

int c6_step(const c6_model *fm, c6_eval *ev, double *x, const double u[C6_N_INPUT], double dt) {
    const double steps = ceil(dt / fm->max_substep * (1.0 - 1e-12));
    const int n = steps < 1.0 ? 1 : (int)steps;
    const double h = dt / n;
    const double a_vertical = fm->platform_vertical == 1 ? (u[C6_V_P] - x[14]) / dt : u[C6_A_P];
    double load[3], pos[3], quat[4], nu[6];
    c6_body_load(fm, u, a_vertical, load);
    memcpy(pos, x, sizeof pos);
    memcpy(quat, x + 3, sizeof quat);
    memcpy(nu, x + 7, sizeof nu);
    const int n_c = fm->n_points;
    double *anchors = x + C6_N_STATE, *states = x + C6_N_STATE + 2 * n_c;
    double slip_path = x[13];
    for (int k = 0; k < n; ++k) {
        c6_evaluate(fm, pos, quat, nu, nu + 3, load, 1, 1, anchors, 0, ev);
        if (ev->degenerate >= 0) return -1;
        if (kick(fm, ev, nu, h) != 0) return -2;
        for (int c = 0; c < 3; ++c) pos[c] = pos[c] + h * nu[c];
        integrate_quaternion(quat, nu + 3, h);
        c6_evaluate(fm, pos, quat, nu, nu + 3, load, 1, 1, anchors, 1, ev);
        if (ev->degenerate >= 0) return -1;
        for (int j = 0; j < n_c; ++j) {
            anchors[2 * j] = ev->anchors[j][0];
            anchors[2 * j + 1] = ev->anchors[j][1];
            states[j] = ev->states[j];
        }
        slip_path += ev->slip_mean;
        if (kick(fm, ev, nu, h) != 0) return -2;
    }
    memcpy(x, pos, sizeof pos);
    memcpy(x + 3, quat, sizeof quat);
    memcpy(x + 7, nu, sizeof nu);
    x[13] = slip_path;
    x[14] = u[C6_V_P];
    return 0;
}

/* ---- static equilibrium (Cargo6Dof._solve_equilibrium, relaxed_friction) ---------------------------------- */

static const double ZERO3[3] = {0.0, 0.0, 0.0};

/* residual (6): Q with the moment in platform components, at rest, relaxed friction */
static int static_residual(const c6_model *fm, c6_eval *ev, const double *x, const double load[3], double out[6]) {
    c6_evaluate(fm, x, x + 3, ZERO3, ZERO3, load, 1, 1, NULL, 0, ev);
    if (ev->degenerate >= 0) return -1;
    const double *r = ev->r, *q = ev->q;
    for (int c = 0; c < 3; ++c) out[c] = q[c];
    for (int i = 0; i < 3; ++i) out[3 + i] = MV3(r[i * 3 + 0], r[i * 3 + 1], r[i * 3 + 2], q[3], q[4], q[5]);
    return 0;
}

/* x with the centre of mass moved by delta[:3] and rotated by delta[3:] (platform frame, on the left) */
static void perturbed(const double *x, const double delta[6], double *out) {
    memcpy(out, x, C6_N_STATE * sizeof(double));
    for (int c = 0; c < 3; ++c) out[c] = x[c] + delta[c];
    double e[4], q[4];
    c6_quat_from_rotvec(delta + 3, e);
    c6_quat_mul(e, x + 3, q);
    normalized(q);
    memcpy(out + 3, q, sizeof q);
}

static int relaxed_friction(const c6_model *fm, c6_eval *ev, double *x) {
    c6_evaluate(fm, x, x + 3, x + 7, x + 10, ZERO3, 1, 1, NULL, 0, ev);
    if (ev->degenerate >= 0) return -1;
    const int n_c = fm->n_points;
    for (int j = 0; j < n_c; ++j) {
        x[C6_N_STATE + 2 * j] = ev->p_t[j][0];
        x[C6_N_STATE + 2 * j + 1] = ev->p_t[j][1];
        x[C6_N_STATE + 2 * n_c + j] = ev->normal[j] > 0.0 ? C6_STICK : 0.0;
    }
    return 0;
}

int c6_equilibrium(const c6_model *fm, c6_eval *ev, double *x_out) {
    double x[C6_N_STATE] = {0.0}, best[C6_N_STATE], load[3];
    const double u0[C6_N_INPUT] = {0.0};
    x[0] = 0.0 + 0.0;
    x[1] = 0.0 + 0.0;
    x[2] = fm->height + fm->com_z;
    x[3] = 1.0;
    c6_body_load(fm, u0, 0.0, load);
    c6_evaluate(fm, x, x + 3, ZERO3, ZERO3, ZERO3, 1, 1, NULL, 0, ev);
    if (ev->degenerate >= 0) return -1;
    const double rope_down = -ev->q[2];
    x[2] -= (rope_down - load[2]) / fm->k_contact_total;
    memcpy(best, x, sizeof x);
    int done = 0;
    for (int it = 0; it < 30 && !done; ++it) {
        double res[6], jac[36], delta[6], xp[C6_N_STATE];
        if (static_residual(fm, ev, x, load, res) != 0) return -1;
        double largest = 0.0;
        for (int i = 0; i < 6; ++i) largest = fabs(res[i]) > largest ? fabs(res[i]) : largest;
        if (largest < 1e-6) { /* _EQUILIBRIUM_TOL_N */
            memcpy(best, x, sizeof x);
            break;
        }
        for (int k = 0; k < 6; ++k) { /* forward differences, 1e-9 m / rad */
            double step[6] = {0.0}, rp[6];
            step[k] = 1e-9;
            perturbed(x, step, xp);
            if (static_residual(fm, ev, xp, load, rp) != 0) return -1;
            for (int i = 0; i < 6; ++i) jac[i * 6 + k] = (rp[i] - res[i]) / 1e-9;
        }
        for (int i = 0; i < 6; ++i) delta[i] = -res[i];
        if (solve6(jac, delta) != 0) {
            done = 1; /* LinAlgError: the best so far */
            break;
        }
        double dmax = 0.0;
        for (int i = 0; i < 6; ++i) dmax = fabs(delta[i]) > dmax ? fabs(delta[i]) : dmax;
        const double limit = 1e-3 / (dmax > 1e-300 ? dmax : 1e-300);
        const double scale = limit < 1.0 ? limit : 1.0;
        for (int i = 0; i < 6; ++i) delta[i] = scale * delta[i];
        perturbed(x, delta, xp);
        memcpy(x, xp, sizeof x);
        memcpy(best, x, sizeof x);
    }
    memset(x_out, 0, (size_t)c6_state_size(fm) * sizeof(double));
    memcpy(x_out, best, sizeof best);
    return relaxed_friction(fm, ev, x_out);
}

/* ---- onsets (cargo6dof_analysis) ------------------------------------------------------------------------- */

double c6_sliding_onset(const c6_model *fm, c6_eval *ev, const double *x, double dx, double dy) {
    const double norm = sqrt(dx * dx + dy * dy);
    dx = dx / norm;
    dy = dy / norm;
    /* wrench_about_origin(ropes only): evaluate at x's pose and velocity, omega 0, no load, no contact */
    c6_evaluate(fm, x, x + 3, x + 7, ZERO3, ZERO3, 1, 0, NULL, 0, ev);
    const double *f = ev->q;
    const double normal = fm->m_kg * fm->g - f[2];
    return (fm->mu * normal - (f[0] * dx + f[1] * dy)) / fm->m_kg;
}

double c6_tipping_onset(const c6_model *fm, c6_eval *ev, const double *x) {
    const double sign = 1.0;
    double weight[3];
    const double u0[C6_N_INPUT] = {0.0};
    c6_body_load(fm, u0, 0.0, weight);
    c6_evaluate(fm, x, x + 3, ZERO3, ZERO3, ZERO3, 1, 0, NULL, 0, ev);
    const double *r = ev->r;
    double edge[3] = {0.0, 0.0, 0.0};
    double best = 0.0;
    for (int k = 0; k < 4; ++k) {
        double c[3];
        for (int i = 0; i < 3; ++i)
            c[i] = x[i] + MM3(fm->corners[k][0], fm->corners[k][1], fm->corners[k][2], r[i * 3 + 0], r[i * 3 + 1],
                              r[i * 3 + 2]);
        if (k == 0 || sign * c[1] < best) {
            best = sign * c[1];
            memcpy(edge, c, sizeof c);
        }
    }
    edge[0] = 0.0;
    double moment = 0.0;
    for (int i = 0; i < C6_N_ROPES; ++i) {
        double a[3];
        for (int c = 0; c < 3; ++c) a[c] = x[c] + ev->arms[i][c] - edge[c];
        moment += a[1] * ev->rope_forces[i][2] - a[2] * ev->rope_forces[i][1];
    }
    const double p1 = x[1] - edge[1], p2 = x[2] - edge[2];
    moment += p1 * weight[2] - p2 * weight[1];
    return -sign * moment / (fm->m_kg * (x[2] - edge[2]));
}

/* ---- nominal ropes (ropes.py, en12195) -------------------------------------------------------------------- */

double c6_gamma_1(const c6_model *fm) {
    /* rope_angles_to_platform_rad at the nominal pose: asin(l_z / L) of rope 1 */
    const double vx = (fm->rope_points[0][0] + 0.0) - fm->rope_anchors[0][0];
    const double vy = (fm->rope_points[0][1] + 0.0) - fm->rope_anchors[0][1];
    const double vz = (0.0 + fm->height) - 0.0;
    const double u = vz / sqrt(vx * vx + vy * vy + vz * vz);
    return asin(u < -1.0 ? -1.0 : u > 1.0 ? 1.0 : u);
}

double c6_vertical_stiffness(const c6_model *fm, double E, double A) {
    const double EA = E * A;
    double k_zz = 0.0;
    for (int i = 0; i < C6_N_ROPES; ++i) {
        const double vx = (fm->rope_points[i][0] + 0.0) - fm->rope_anchors[i][0];
        const double vy = (fm->rope_points[i][1] + 0.0) - fm->rope_anchors[i][1];
        const double vz = (0.0 + fm->height) - 0.0;
        const double length = sqrt(vx * vx + vy * vy + vz * vz), u = vz / length, sin2 = u * u;
        double tension = fm->t0_N + fm->k_axial[i] * (length - fm->rest[i]);
        tension = tension > 0.0 ? tension : 0.0;
        k_zz += (tension > 0.0 ? EA / fm->rest[i] : 0.0) * sin2 + tension / length * (1.0 - sin2);
    }
    return k_zz;
}
