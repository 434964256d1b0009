/* Quarter vehicle (tire + platform): the physics of the native VehicleSuspension FMU, apart from the FMI glue.
 *
 * Rows 1-2 of Eq. 13 of Zhang et al. (Machines 2023, 11, 745), with the securing's force on the platform as an
 * input (displacement-force coupling). SI units, displacements about the static equilibrium, positive up:
 *
 *   m1 z1'' = k1 (z_road - z1) + c1 (dz_road - z1') - k2 (z1 - z2) - c2 (z1' - z2')
 *   m2 z2'' = k2 (z1 - z2) + c2 (z1' - z2') - k_ground z2 - c_ground z2' + F_cargo
 *
 * State x = [z1 m, z1' m/s, z2 m, z2' m/s], input u = [z_road m, dz_road m/s, F_cargo N], x' = A x + B u.
 * Over a step h with u held: x(t+h) = Ad x(t) + Bd u, where [[Ad, Bd], [0, I]] = expm([[A, B], [0, 0]] h)
 * (Van Loan), exact for the zero-order-hold input. Same model as cargo_cosim.physics.suspension.QuarterVehicle.
 */
#ifndef VS_QUARTER_VEHICLE_H
#define VS_QUARTER_VEHICLE_H

#define VS_NX 4
#define VS_NU 3

/* Parameters in this order in the array p[] of the functions below (the FMU's value references 0..7). */
enum {
    VS_M_TIRE = 0,       /* m1, kg */
    VS_K_TIRE,           /* k1, N/m */
    VS_C_TIRE,           /* c1, N.s/m */
    VS_M_PLATFORM,       /* m2, kg */
    VS_K_SUSPENSION,     /* k2, N/m */
    VS_C_SUSPENSION,     /* c2, N.s/m */
    VS_K_GROUND,         /* platform-to-ground stiffness, N/m (0, or the paper's k3 for its literal Eq. 13) */
    VS_C_GROUND,         /* platform-to-ground damping, N.s/m */
    VS_N_PARAMS
};

/* Continuous matrices A (4x4) and B (4x3), row-major. */
void vs_continuous(const double p[VS_N_PARAMS], double A[VS_NX * VS_NX], double B[VS_NX * VS_NU]);

/* Exact zero-order-hold matrices Ad (4x4) and Bd (4x3) for the step h_s > 0. Returns 0, or non-zero if the
 * matrix exponential failed (non-finite data). */
int vs_discretize(const double p[VS_N_PARAMS], double h_s, double Ad[VS_NX * VS_NX], double Bd[VS_NX * VS_NU]);

/* x_next = Ad x + Bd u. x_next may not alias x. */
void vs_step(const double Ad[VS_NX * VS_NX], const double Bd[VS_NX * VS_NU], const double x[VS_NX],
             const double u[VS_NU], double x_next[VS_NX]);

/* Platform acceleration z2'' (m/s2) from the continuous equations at state x with input u. */
double vs_a_platform(const double p[VS_N_PARAMS], const double x[VS_NX], const double u[VS_NU]);

#endif
