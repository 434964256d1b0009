/* The 6-DOF cargo on six tension-only ropes and the deck with stick-spring friction: the C twin of
 * cargo_cosim.physics.cargo6dof_{body,forces,contact,model,analysis} (same formulas, same state layout, same
 * substeps, same update order; their docstrings derive them, cargo6dof_contact's gives the numbered algorithm
 * this port follows). Platform frame X forward, Y left, Z up; state (cargo6dof_params):
 *   [0..2] centre of mass, [3..6] quaternion (w, x, y, z) cargo -> platform, [7..9] velocity (platform frame),
 *   [10..12] angular velocity (cargo frame), [13] slip path, [14] previous v_platform,
 *   [15 .. 15+2n) stick anchors (x, y per point), [15+2n .. 15+3n) contact states (0 open, 1 stick, 2 slip).
 * Each substep (Cargo6Dof.step): evaluation A (anchors as stored), implicit half kick (M - h/2 D) dnu = h/2 Q,
 * drift (exact rotation), evaluation B with the anchors' return map, implicit half kick. */
#ifndef C6_CARGO6DOF_H
#define C6_CARGO6DOF_H

#define C6_N_ROPES 6
#define C6_MAX_POINTS 2500 /* contact_points_x, contact_points_y <= 50 */
#define C6_N_STATE 15
#define C6_MAX_STATE (C6_N_STATE + 3 * C6_MAX_POINTS)
#define C6_MIN_ROPE_LENGTH_M 1e-9 /* securing_geometry.MIN_ROPE_LENGTH_M */
#define C6_OPEN 0.0
#define C6_STICK 1.0
#define C6_SLIP 2.0

/* Input vector (cargo6dof_params.INPUT_NAMES). */
enum { C6_Z_P, C6_V_P, C6_A_P, C6_A_X, C6_A_Y, C6_PITCH, C6_ROLL, C6_N_INPUT };

typedef struct {
    double m_kg, g, inertia[3], com_z; /* centre of mass at (0, 0, com_z) in O' */
    double height;
    double rope_points[C6_N_ROPES][3];  /* s_i from the centre of mass */
    double rope_anchors[C6_N_ROPES][3]; /* B_i */
    double rest[C6_N_ROPES], k_axial[C6_N_ROPES];
    double t0_N, c_rope;
    int n_points, corner_index[4];
    double corners[4][3];
    double k_contact_total, k_point, c_point, mu, k_stick, c_stick; /* ContactLaw */
    double lift_threshold, max_substep, strength_N;
    int platform_vertical;
    double points[C6_MAX_POINTS][3]; /* contact points s_j from the centre of mass */
} c6_model;

/* What one evaluation produces (cargo6dof_forces.Evaluation). */
typedef struct {
    double q[6], d[36], r[9];
    double lengths[C6_N_ROPES], tensions[C6_N_ROPES], rope_forces[C6_N_ROPES][3];
    double slip_mean;
    int degenerate; /* -1, or the index of a rope with no length (then nothing else is set) */
    double degenerate_length;
    double arms[C6_N_ROPES + C6_MAX_POINTS][3];
    double heights[C6_MAX_POINTS], normal[C6_MAX_POINTS], forces[C6_MAX_POINTS][3];
    double p_t[C6_MAX_POINTS][2], anchors[C6_MAX_POINTS][2], states[C6_MAX_POINTS];
    double rows[3 * C6_MAX_POINTS][6], weights[3 * C6_MAX_POINTS];
} c6_eval;

/* Geometry (m), rope (E Pa, A m2, eps0, damping N s/m), mass, g, contact and friction parameters. */
void c6_model_init(c6_model *fm, double m, double length, double width, double height, double gap_x, double gap_y,
                   double E, double A, double eps0, double c_rope, double g, double k_contact, double zeta_contact,
                   int n_x, int n_y, double mu, double k_stick, double zeta_stick, double lift_threshold,
                   double max_substep, double strength_N, int platform_vertical);
int c6_state_size(const c6_model *fm);
/* m (g_P - a_P) (cargo6dof_forces.body_load_N). */
void c6_body_load(const c6_model *fm, const double u[C6_N_INPUT], double a_vertical, double load[3]);
/* One evaluation (cargo6dof_forces.evaluate); anchors NULL: relaxed (at the points). */
void c6_evaluate(const c6_model *fm, const double pos[3], const double quat[4], const double vel[3],
                 const double omega[3], const double load[3], int ropes, int contact, const double *anchors,
                 int map_anchors, c6_eval *ev);
/* The static equilibrium with relaxed friction (Cargo6Dof.initial_state) into x; 0, or -1 on a degenerate rope. */
int c6_equilibrium(const c6_model *fm, c6_eval *ev, double *x);
/* One step of dt (Cargo6Dof.step) in place; 0, or -1 on a degenerate rope (ev->degenerate says which). */
int c6_step(const c6_model *fm, c6_eval *ev, double *x, const double u[C6_N_INPUT], double dt);
/* The onsets (cargo6dof_analysis): sliding along -direction (dx, dy), tipping to the left (lateral_sign +1). */
double c6_sliding_onset(const c6_model *fm, c6_eval *ev, const double *x, double dx, double dy);
double c6_tipping_onset(const c6_model *fm, c6_eval *ev, const double *x);
/* Rope 1's angle to the platform at the nominal pose and the ropes' vertical stiffness (ropes.py). */
double c6_gamma_1(const c6_model *fm);
double c6_vertical_stiffness(const c6_model *fm, double E, double A);

/* a b + c correctly rounded (c6_fma in cargo6dof.c; libm's fma is not on MinGW-w64). */
double c6_fma_exported(double a, double b, double c);

/* numpy's orders of a 3-term product sum (cargo6dof.c's header): gemm row, gemv row. */
double c6_mm3(double a0, double a1, double a2, double b0, double b1, double b2);
double c6_mv3(double a0, double a1, double a2, double b0, double b1, double b2);

/* np.sum of a contiguous array (pairwise summation, numpy's order). */
double c6_sum(const double *a, int n);

/* Kinematics (cargo6dof_body). */
void c6_rotation(const double q[4], double r[9]);
void c6_quat_mul(const double a[4], const double b[4], double out[4]);
void c6_quat_from_rotvec(const double phi[3], double out[4]);

#endif
