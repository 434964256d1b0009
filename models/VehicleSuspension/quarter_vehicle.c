/* Quarter vehicle physics; see quarter_vehicle.h. */
#include "quarter_vehicle.h"

#include <math.h>

#include "expm.h"

void vs_continuous(const double p[VS_N_PARAMS], double A[VS_NX * VS_NX], double B[VS_NX * VS_NU]) {
    const double m1 = p[VS_M_TIRE], k1 = p[VS_K_TIRE], c1 = p[VS_C_TIRE];
    const double m2 = p[VS_M_PLATFORM], k2 = p[VS_K_SUSPENSION], c2 = p[VS_C_SUSPENSION];
    const double kg = p[VS_K_GROUND], cg = p[VS_C_GROUND];
    const double a[VS_NX * VS_NX] = {
        0.0,           1.0,            0.0,             0.0,
        -(k1 + k2) / m1, -(c1 + c2) / m1, k2 / m1,         c2 / m1,
        0.0,           0.0,            0.0,             1.0,
        k2 / m2,       c2 / m2,        -(k2 + kg) / m2, -(c2 + cg) / m2,
    };
    const double b[VS_NX * VS_NU] = {
        0.0,     0.0,     0.0,
        k1 / m1, c1 / m1, 0.0,
        0.0,     0.0,     0.0,
        0.0,     0.0,     1.0 / m2,
    };
    for (int i = 0; i < VS_NX * VS_NX; ++i) A[i] = a[i];
    for (int i = 0; i < VS_NX * VS_NU; ++i) B[i] = b[i];
}

int vs_discretize(const double p[VS_N_PARAMS], double h_s, double Ad[VS_NX * VS_NX], double Bd[VS_NX * VS_NU]) {
    enum { N = VS_NX + VS_NU };
    double A[VS_NX * VS_NX], B[VS_NX * VS_NU];
    double M[N * N] = {0.0}, E[N * N];
    if (!(h_s > 0.0) || !isfinite(h_s)) return -1;
    vs_continuous(p, A, B);
    for (int i = 0; i < VS_NX; ++i) {
        for (int j = 0; j < VS_NX; ++j) M[i * N + j] = A[i * VS_NX + j] * h_s;
        for (int j = 0; j < VS_NU; ++j) M[i * N + VS_NX + j] = B[i * VS_NU + j] * h_s;
    }
    const int rc = vs_expm(N, M, E);
    if (rc != 0) return rc;
    for (int i = 0; i < VS_NX; ++i) {
        for (int j = 0; j < VS_NX; ++j) Ad[i * VS_NX + j] = E[i * N + j];
        for (int j = 0; j < VS_NU; ++j) Bd[i * VS_NU + j] = E[i * N + VS_NX + j];
    }
    return 0;
}

void vs_step(const double Ad[VS_NX * VS_NX], const double Bd[VS_NX * VS_NU], const double x[VS_NX],
             const double u[VS_NU], double x_next[VS_NX]) {
    for (int i = 0; i < VS_NX; ++i) {
        double sum = 0.0;
        for (int j = 0; j < VS_NX; ++j) sum += Ad[i * VS_NX + j] * x[j];
        for (int j = 0; j < VS_NU; ++j) sum += Bd[i * VS_NU + j] * u[j];
        x_next[i] = sum;
    }
}

double vs_a_platform(const double p[VS_N_PARAMS], const double x[VS_NX], const double u[VS_NU]) {
    const double k2 = p[VS_K_SUSPENSION], c2 = p[VS_C_SUSPENSION];
    const double force = k2 * (x[0] - x[2]) + c2 * (x[1] - x[3]) - p[VS_K_GROUND] * x[2] - p[VS_C_GROUND] * x[3]
                         + u[2];
    return force / p[VS_M_PLATFORM];
}
