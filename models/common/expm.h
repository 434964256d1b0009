/* Matrix exponential of a small dense matrix (scaling and squaring with the [13/13] Pade approximant).
 *
 * Shared by the native cargo-cosim FMUs with exact linear steps (VehicleSuspension, CargoSecuring's equivalent
 * stiffness). No dependency beyond libc/libm.
 */
#ifndef VS_EXPM_H
#define VS_EXPM_H

#define VS_EXPM_MAX_N 8

/* E = expm(M) for the n x n matrix M (row-major, 1 <= n <= VS_EXPM_MAX_N).
 *
 * Algorithm 2.3 of N. J. Higham, "The scaling and squaring method for the matrix exponential revisited",
 * SIAM J. Matrix Anal. Appl. 26(4), 2005, restricted to the degree-13 approximant (always used: for small norms
 * it is at least as accurate as the lower degrees, only a few flops dearer, and this runs once per step size):
 * M is first balanced by an exact power-of-two diagonal similarity D^-1 M D (Parlett-Reinsch, as LAPACK dgebal
 * without permutations), which for the badly scaled quarter-vehicle matrix lowers the norm and so the number of
 * squarings (measured: 1e-13 -> 2e-16 relative error at h = 10 ms); then
 * s = max(0, ceil(log2(||M||_1 / theta_13))), theta_13 = 5.371920351148152; r13(M / 2^s) by
 * (-U + V) X = (U + V) with Gaussian elimination and partial pivoting; then X squared s times.
 * The backward error of r13 for ||M/2^s||_1 <= theta_13 is below the unit roundoff (Higham 2005, Table 2.3).
 *
 * Returns 0 on success, -1 for a bad n or a non-finite entry, -2 for a singular denominator (cannot happen for
 * finite M with ||M/2^s||_1 <= theta_13, kept as a defensive check). E may not alias M. */
int vs_expm(int n, const double *M, double *E);

#endif
