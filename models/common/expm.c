/* Matrix exponential by scaling and squaring with the [13/13] Pade approximant; see expm.h. */
#include "expm.h"

#include <math.h>
#include <string.h>

#define NMAX VS_EXPM_MAX_N

/* Coefficients b_0..b_13 of the [13/13] Pade approximant of exp (Higham 2005, eq. 2.3). */
static const double PADE13[14] = {
    64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
    129060195264000.0,   10559470521600.0,    670442572800.0,     33522128640.0,
    1323241920.0,        40840800.0,          960960.0,           16380.0,
    182.0,               1.0,
};
static const double THETA13 = 5.371920351148152;

static void matmul(int n, const double *X, const double *Y, double *Z) {
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            double sum = 0.0;
            for (int k = 0; k < n; ++k) sum += X[i * n + k] * Y[k * n + j];
            Z[i * n + j] = sum;
        }
    }
}

static double norm1(int n, const double *X) {
    double best = 0.0;
    for (int j = 0; j < n; ++j) {
        double col = 0.0;
        for (int i = 0; i < n; ++i) col += fabs(X[i * n + j]);
        if (col > best) best = col;
    }
    return best;
}

/* Solve P X = Q for X (n x n right-hand sides) by Gaussian elimination with partial pivoting; P and Q are
 * overwritten (Q becomes X). Returns 0, or -2 if a pivot is exactly zero. */
static int solve(int n, double *P, double *Q) {
    for (int col = 0; col < n; ++col) {
        int piv = col;
        for (int r = col + 1; r < n; ++r)
            if (fabs(P[r * n + col]) > fabs(P[piv * n + col])) piv = r;
        if (P[piv * n + col] == 0.0) return -2;
        if (piv != col) {
            for (int k = 0; k < n; ++k) {
                double t = P[col * n + k]; P[col * n + k] = P[piv * n + k]; P[piv * n + k] = t;
                t = Q[col * n + k]; Q[col * n + k] = Q[piv * n + k]; Q[piv * n + k] = t;
            }
        }
        for (int r = col + 1; r < n; ++r) {
            double f = P[r * n + col] / P[col * n + col];
            if (f == 0.0) continue;
            for (int k = col; k < n; ++k) P[r * n + k] -= f * P[col * n + k];
            for (int k = 0; k < n; ++k) Q[r * n + k] -= f * Q[col * n + k];
        }
    }
    for (int col = n - 1; col >= 0; --col) {
        for (int k = 0; k < n; ++k) {
            double sum = Q[col * n + k];
            for (int j = col + 1; j < n; ++j) sum -= P[col * n + j] * Q[j * n + k];
            Q[col * n + k] = sum / P[col * n + col];
        }
    }
    return 0;
}

/* Diagonal balancing (Parlett and Reinsch 1969, as in LAPACK dgebal without permutations): find powers of two
 * d_i such that row and column i of D^-1 M D have similar 1-norms (off the diagonal). Since
 * expm(D^-1 M D) = D^-1 expm(M) D and powers of two scale without rounding, this changes nothing but the norm
 * seen by the scaling step: for the quarter vehicle, whose velocity rows are ~omega^2 h and displacement rows ~h,
 * it cuts ||M||_1 by about omega and with it the number of squarings, the main source of rounding error.
 * Rows or columns with no off-diagonal entries (the held inputs' zero rows) are left alone. */
static void balance(int n, double *A, double *d) {
    for (int i = 0; i < n; ++i) d[i] = 1.0;
    for (int sweep = 0; sweep < 100; ++sweep) {
        int changed = 0;
        for (int i = 0; i < n; ++i) {
            double c = 0.0, r = 0.0;
            for (int j = 0; j < n; ++j) {
                if (j == i) continue;
                c += fabs(A[j * n + i]);
                r += fabs(A[i * n + j]);
            }
            if (c == 0.0 || r == 0.0) continue;
            double f = 1.0;
            const double sum = c + r;
            while (c < r / 2.0) { c *= 2.0; r /= 2.0; f *= 2.0; }
            while (c >= r * 2.0) { c /= 2.0; r *= 2.0; f /= 2.0; }
            if ((c + r) < 0.95 * sum) {
                changed = 1;
                d[i] *= f;
                for (int j = 0; j < n; ++j) {
                    A[i * n + j] /= f; /* row i of D^-1 A */
                    A[j * n + i] *= f; /* column i of A D */
                }
            }
        }
        if (!changed) break;
    }
}

int vs_expm(int n, const double *M, double *E) {
    if (n < 1 || n > NMAX) return -1;
    const int nn = n * n;
    for (int i = 0; i < nn; ++i)
        if (!isfinite(M[i])) return -1;

    double A[NMAX * NMAX], A2[NMAX * NMAX], A4[NMAX * NMAX], A6[NMAX * NMAX];
    double T[NMAX * NMAX], W[NMAX * NMAX], U[NMAX * NMAX], V[NMAX * NMAX];

    double d[NMAX];
    memcpy(A, M, sizeof(double) * (size_t)nn);
    balance(n, A, d);
    const double norm = norm1(n, A);
    int s = 0;
    if (norm > THETA13) s = (int)ceil(log2(norm / THETA13));
    const double scale = ldexp(1.0, -s); /* exact power of two: no rounding in the scaling */
    for (int i = 0; i < nn; ++i) A[i] *= scale;

    matmul(n, A, A, A2);
    matmul(n, A2, A2, A4);
    matmul(n, A2, A4, A6);

    const double *b = PADE13;
    /* U = A [A6 (b13 A6 + b11 A4 + b9 A2) + b7 A6 + b5 A4 + b3 A2 + b1 I] */
    for (int i = 0; i < nn; ++i) T[i] = b[13] * A6[i] + b[11] * A4[i] + b[9] * A2[i];
    matmul(n, A6, T, W);
    for (int i = 0; i < nn; ++i) W[i] += b[7] * A6[i] + b[5] * A4[i] + b[3] * A2[i];
    for (int i = 0; i < n; ++i) W[i * n + i] += b[1];
    matmul(n, A, W, U);
    /* V = A6 (b12 A6 + b10 A4 + b8 A2) + b6 A6 + b4 A4 + b2 A2 + b0 I */
    for (int i = 0; i < nn; ++i) T[i] = b[12] * A6[i] + b[10] * A4[i] + b[8] * A2[i];
    matmul(n, A6, T, V);
    for (int i = 0; i < nn; ++i) V[i] += b[6] * A6[i] + b[4] * A4[i] + b[2] * A2[i];
    for (int i = 0; i < n; ++i) V[i * n + i] += b[0];

    /* (V - U) X = (V + U) */
    for (int i = 0; i < nn; ++i) {
        T[i] = V[i] - U[i];
        W[i] = V[i] + U[i];
    }
    int rc = solve(n, T, W);
    if (rc != 0) return rc;

    for (int k = 0; k < s; ++k) {
        matmul(n, W, W, T);
        memcpy(W, T, sizeof(double) * (size_t)nn);
    }
    /* undo the balancing: expm(M) = D expm(D^-1 M D) D^-1 */
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) E[i * n + j] = W[i * n + j] * d[i] / d[j];
    return 0;
}
