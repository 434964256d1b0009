/* Vertical dynamics of the secured cargo (paper Eq. 13 row 3) with the two securing-stiffness models: the C twin
 * of cargo_cosim.physics.cargo_vertical (same formulas, same order of operations, same RK4 substeps; its
 * docstring derives them), with the nominal rope geometry of securing_geometry / ropes (Eq. 1-7, 10-12).
 *
 *   m3 z3'' = F(z_rel, v_rel),  z_rel = z_cargo - z_platform, v_rel = v_cargo - v_platform          [N]
 *   EQUIVALENT: F = -(k3 z_rel + c3 v_rel), exact step (matrix exponential of the system augmented with the
 *               platform state; z_p held, or z_p + v_p tau when the platform motion is EXTRAPOLATED)
 *   ROPES:      F = -(sum T_i u_iz - sum T0 u_iz0) - c3 v_rel, T_i = max(0, T0 + EA/L_i0 (L_i - L_i0)),
 *               classical RK4 on ceil(dt / 0.5 ms) equal substeps. */
#ifndef CS_CARGO_VERTICAL_H
#define CS_CARGO_VERTICAL_H

#define CS_N_ROPES 6
#define CS_MAX_SUBSTEP_S 5e-4   /* CargoVerticalParams.max_substep_s */
#define CS_MIN_ROPE_LENGTH_M 1e-9 /* securing_geometry.MIN_ROPE_LENGTH_M */

/* The nominal ropes reduced to what a vertical translation changes (cargo_vertical._VerticalRopes). */
typedef struct {
    double hsq[CS_N_ROPES];       /* l_ix^2 + l_iy^2 at the nominal pose, m^2 */
    double lz0[CS_N_ROPES];       /* l_iz at the nominal pose, m */
    double rest[CS_N_ROPES];      /* L_i0, m */
    double k_axial[CS_N_ROPES];   /* EA / L_i0, N/m */
    int n_distinct;               /* distinct rows (first appearance order) and their counts */
    int distinct[CS_N_ROPES];     /* index of the first rope of each distinct row */
    int count[CS_N_ROPES];
    double nominal_vertical_force_N; /* sum T0 u_iz0 */
    double t0_N;                  /* pretension E A eps0 */
    double gamma_1_rad;           /* rope 1's angle to the platform at the nominal pose */
    double k_vertical_N_per_m;    /* ropes.vertical_stiffness_N_per_m */
} cs_ropes;

/* Geometry (l, d, h, d1, d2 in m) and rope (E Pa, A m2, eps0) at the nominal pose. */
void cs_ropes_init(cs_ropes *ropes, double length, double width, double height, double gap_x, double gap_y,
                   double E, double A, double eps0);
/* The securing force on the cargo (N, + up) of the ROPES model; -1 in *bad if a rope degenerates (else -1 stays
 * untouched: *bad is the index of the degenerate rope). */
double cs_ropes_force_N(const cs_ropes *ropes, double c3, double z_rel, double v_rel, int *bad);
/* Lengths and tensions of the six ropes; returns the index of a degenerate rope, or -1. */
int cs_ropes_state(const cs_ropes *ropes, double z_rel, double v_rel, double lengths[CS_N_ROPES],
                   double tensions[CS_N_ROPES]);
/* One step of the ROPES model (RK4 substeps); returns -1, or the index of a rope that degenerated. */
int cs_ropes_advance(const cs_ropes *ropes, double m, double c3, double *z, double *v, double zp, double vp,
                     double dt, int extrapolate);
/* EN 12195-1 required tension m g (c_x - mu f_mu c_z) / (cos gamma + mu f_mu sin gamma), >= 0 (Eq. 12). */
double cs_en12195_required_tension_N(double m, double gamma, double mu, double f_mu, double c_x, double c_z,
                                     double g);

#endif
