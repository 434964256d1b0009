/*
 * cargo-cosim native stepping loop: runs the master's per-step program (cargo_cosim.master.program) in C.
 *
 * The program is the same list of operations that the Python interpreter (cargo_cosim.master.loops) runs: FMI
 * calls through the FMUs' own function pointers (fmi2DoStep, fmi2GetReal/fmi2SetReal and the like, with bound
 * instance, value references, count and buffer), element copies between the read and write buffers, the
 * master's input extrapolation, "only at output points" blocks, and the row stores into the result blocks. Doing
 * it in C takes the ctypes call per FMI call and the Python dispatch per operation out of every step; what
 * remains is the FMUs' own cost. The data layout is step_loop.h's.
 *
 * Arithmetic is that of the Python interpreter operation for operation (compiled with -ffp-contract=off: no
 * fused multiply-add; setup.py), so both produce bit-identical results (tested).
 *
 * No Python API here: the caller (step_loop_module.c, which keeps the GIL held, so a Python-implemented FMU's
 * PyGILState_Ensure in each FMI function costs a counter update, not a lock handoff) owns every buffer for the
 * duration of the call.
 */
#include <string.h>

#include "step_loop.h"

static void push(Extrap *e, double u) {
    if (e->n_hist == 3) {
        e->hist[0] = e->hist[1];
        e->hist[1] = e->hist[2];
        e->hist[2] = u;
    } else {
        e->hist[e->n_hist++] = u;
    }
}

static void extrap_run(Extrap *e) {
    double u = *e->src, est;
    const double *h = e->hist;
    int n = e->n_hist;
    if (e->start) {
        est = (e->forward && n) ? h[n - 1] : u;
    } else if (e->forward) {
        if (!n) est = u;
        else if (e->quadratic && n >= 2) est = (3.0 * u + 6.0 * h[n - 1] - h[n - 2]) * 0.125;
        else est = 0.5 * (u + h[n - 1]);
    } else {
        if (!n) est = u;
        else if (e->quadratic && n >= 2) est = (15.0 * u - 10.0 * h[n - 1] + 3.0 * h[n - 2]) * 0.125;
        else est = u + 0.5 * (u - h[n - 1]);
    }
    push(e, u);
    *e->dst = est * e->factor + e->offset;
}

static void extrap_end(Extrap *e) {
    const double *h = e->hist;
    int n = e->n_hist;
    double est;
    if (e->forward || n < 2) est = h[n - 1];
    else if (e->quadratic && n >= 3) est = 3.0 * h[n - 1] - 3.0 * h[n - 2] + h[n - 3];
    else est = 2.0 * h[n - 1] - h[n - 2];
    *e->dst = est * e->factor + e->offset;
}

/* the interpreter: step_loop.h */
int cc_run_rows(const Op *ops, int64_t n_ops, Extrap *extraps, const Store *stores, int64_t n_stores,
                double t0, double h, int64_t n, double h_last, int64_t stride, int64_t row_begin,
                int64_t row_end, int64_t row_base, int64_t *k_io, int64_t *rows_done, Failure *fail) {
    int64_t k = *k_io, row, i;
    fail->op = -1;
    for (row = row_begin; row < row_end; row++) {
        int64_t k_end = row * stride < n ? row * stride : n;
        while (k < k_end) {
            double t = t0 + (double)k * h;
            double hk = (k != n - 1) ? h : h_last;
            int record;
            k += 1;
            record = (k == k_end);
            for (i = 0; i < n_ops; i++) {
                const Op *op = &ops[i];
                int st;
                switch (op->code) {
                case OP_STEP:
                    st = ((DoStepFn)op->fn)(op->inst, t, hk, 1);
                    if (st > CC_WARNING) goto failed_start;
                    break;
                case OP_STEP3: {
                    Step3Out *o = (Step3Out *)op->dst;
                    st = ((DoStep3Fn)op->fn)(op->inst, t, hk, true, &o->event_handling_needed,
                                             &o->terminate_simulation, &o->early_return, &o->last_successful_time);
                    if (st <= CC_WARNING && (o->terminate_simulation || o->early_return)) st = CC_DISCARD;
                    if (st > CC_WARNING) goto failed_start;
                    break;
                }
                case OP_GETSET3: {
                    int64_t e;
                    if (op->flags & OP_FLAG_BOOL_SET) {
                        for (e = 0; e < op->n; e++) ((bool *)op->src)[e] = ((const int *)op->dst)[e] != 0;
                    }
                    void *values = (op->flags & (OP_FLAG_BOOL_GET | OP_FLAG_BOOL_SET)) ? op->src : op->dst;
                    st = ((GetSet3Fn)op->fn)(op->inst, (const unsigned int *)op->vr, (size_t)op->n, values,
                                             (size_t)op->n);
                    if (st <= CC_WARNING && (op->flags & OP_FLAG_BOOL_GET)) {
                        for (e = 0; e < op->n; e++) ((int *)op->dst)[e] = ((const bool *)op->src)[e] ? 1 : 0;
                    }
                    if (st > CC_WARNING) {
                        if (op->flags & OP_FLAG_AT_END) goto failed_end;
                        goto failed_start;
                    }
                    break;
                }
                case OP_GETSET:
                    st = ((GetSetFn)op->fn)(op->inst, (const unsigned int *)op->vr, (size_t)op->n, op->dst);
                    if (st > CC_WARNING) {
                        if (op->flags & OP_FLAG_AT_END) goto failed_end;
                        goto failed_start;
                    }
                    break;
                case OP_COPY_REAL: {
                    double v = *(const double *)op->src;
                    if (op->flags & OP_FLAG_MULTIPLY) v = v * op->factor;
                    if (op->flags & OP_FLAG_ADD) v = v + op->offset;
                    *(double *)op->dst = v;
                    break;
                }
                case OP_COPY_INT:
                    *(int *)op->dst = *(const int *)op->src;
                    break;
                case OP_COPY_MAPPED: {
                    const int *pairs = (const int *)op->vr;
                    int v = *(const int *)op->src;
                    int64_t p;
                    for (p = 0; p < op->n; p++) {
                        if (pairs[2 * p] == v) {
                            v = pairs[2 * p + 1];
                            break;
                        }
                    }
                    *(int *)op->dst = v;
                    break;
                }
                case OP_EXTRAP_RUN:
                    extrap_run(&extraps[op->jump]);
                    break;
                case OP_EXTRAP_END:
                    extrap_end(&extraps[op->jump]);
                    break;
                case OP_EXTRAP_EXACT: {
                    Extrap *e = &extraps[op->jump];
                    *e->dst = *e->src * e->factor + e->offset;
                    break;
                }
                case OP_IF_RECORD:
                    if (!record) i = op->jump - 1;
                    break;
                case OP_JUMP:
                    i = op->jump - 1;
                    break;
                default:
                    fail->op = i;
                    fail->status = -1;
                    fail->time_s = t;
                    fail->k = k;
                    *k_io = k;
                    return 1;
                }
                continue;
            failed_start:
                fail->op = i; fail->status = st; fail->time_s = t; fail->k = k;
                *k_io = k;
                return 1;
            failed_end:
                fail->op = i; fail->status = st; fail->time_s = t + hk; fail->k = k;
                *k_io = k;
                return 1;
            }
        }
        for (i = 0; i < n_stores; i++) {
            const Store *s = &stores[i];
            double *dst = s->block + (row - row_base) * s->n_cols;
            int64_t j;
            if (s->is_int) {
                const int *src = (const int *)s->view;
                for (j = 0; j < s->n_cols; j++) dst[j] = (double)src[j];
            } else {
                memcpy(dst, s->view, (size_t)s->n_cols * sizeof(double));
            }
        }
        *rows_done = row + 1;
    }
    *k_io = k;
    return 0;
}

/*
 * CSV rows from column texts (cargo_cosim.master.csv_sink): column j's text holds n_rows cells separated by ','
 * (a number's shortest round-trip digits never contain a comma). Writes row by row "cell,cell,...,cell\n" into
 * out, which must hold exactly sum(lens) + n_cols bytes (every cell plus one separator, the column's n_rows - 1
 * commas reused). Returns the bytes written, or -1 when a column has fewer cells than n_rows.
 */
int64_t cc_csv_interleave(const char *const *cols, const int64_t *lens, int64_t *cursor, int64_t n_cols,
                          int64_t n_rows, char *out) {
    int64_t r, j, o = 0;
    for (j = 0; j < n_cols; j++) cursor[j] = 0;
    for (r = 0; r < n_rows; r++) {
        for (j = 0; j < n_cols; j++) {
            const char *col = cols[j];
            int64_t p = cursor[j], end = lens[j];
            if (p > end || (p == end && r < n_rows)) return -1;
            while (p < end && col[p] != ',') out[o++] = col[p++];
            cursor[j] = p + 1;
            out[o++] = (j == n_cols - 1) ? '\n' : ',';
        }
    }
    return o;
}
