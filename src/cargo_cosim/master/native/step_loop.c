/*
 * cargo-cosim native stepping loop: runs the master's per-step program (cargo_cosim.master.loops) in C.
 *
 * The program is the same list of operations that the Python backend writes out as straight-line Python: FMI
 * calls through the FMUs' own function pointers (fmi2DoStep, fmi2GetReal/fmi2SetReal and the like, with bound instance, value
 * references, count and buffer), element copies between the read and write buffers, the master's input
 * extrapolation, "only at output points" blocks, and the row stores into the result blocks. Doing it in C takes
 * the ctypes call (~1 us per FMI call) and the Python loop (~9 us per step on the cargo system) out of every step;
 * what remains is the FMUs' own cost.
 *
 * Arithmetic is that of the Python backend operation for operation (compiled with -ffp-contract=off: no fused
 * multiply-add), so both backends produce bit-identical results (tested).
 *
 * No Python API here: the caller (ctypes.PyDLL: the GIL stays held, so a Python-implemented FMU's
 * PyGILState_Ensure in each FMI function costs a counter update, not a lock handoff) owns every buffer for the
 * duration of the call.
 */
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

typedef int (*GetSetFn)(void *, const unsigned int *, size_t, void *);
typedef int (*DoStepFn)(void *, double, double, int);
/* FMI 3.0 (fmi3FunctionTypes.h): fmi3GetFloat64(instance, vr, nvr, values, nValues); fmi3Boolean is C bool */
typedef int (*GetSet3Fn)(void *, const unsigned int *, size_t, void *, size_t);
typedef int (*DoStep3Fn)(void *, double, double, bool, bool *, bool *, bool *, double *);

/* fmi3DoStep's outputs (cargo_cosim.master.fmu3.StepOutputs, same layout) */
typedef struct {
    bool event_handling_needed;
    bool terminate_simulation;
    bool early_return;
    double last_successful_time;
} Step3Out;

enum {
    OP_STEP = 1,        /* fn(inst, t, hk, fmi2True) */
    OP_GETSET = 2,      /* fn(inst, vr, n, buffer); when_end: the failure time is t + hk, else t */
    OP_COPY_REAL = 3,   /* *dst = *src [* factor] [+ offset]  (flags: 1 multiply, 2 add) */
    OP_COPY_INT = 4,    /* *dst = *src */
    OP_EXTRAP_RUN = 5,  /* ExtrapolatedCopy.run */
    OP_EXTRAP_END = 6,  /* ExtrapolatedCopy.run_end */
    OP_EXTRAP_EXACT = 7,/* ExtrapolatedCopy.run_exact */
    OP_IF_RECORD = 8,   /* if not at an output point: continue at op index `jump` */
    OP_JUMP = 9,        /* continue at op index `jump` (the end of an if-record block with an else part) */
    OP_COPY_MAPPED = 10,/* *dst = mapping.get(*src, *src): `vr` holds n (key, value) int pairs */
    OP_STEP3 = 11,      /* fmi3DoStep(inst, t, hk, true, &out...) into *(Step3Out *)dst; terminateSimulation or
                           earlyReturn with status ok/warning: reported as discard (cargo_cosim.master.fmu3) */
    OP_GETSET3 = 12     /* fn(inst, vr, n, buffer, n); flags 1: at end; flags 2: get through the bool scratch
                           buffer `src` into the int buffer; flags 4: set from the int buffer through `src` */
};

typedef struct {
    int32_t code;
    int32_t flags;
    int64_t n;     /* value count (OP_GETSET) */
    int64_t jump;  /* OP_IF_RECORD: index of the first op after the block; OP_EXTRAP_*: index of its state */
    void *fn;
    void *inst;
    void *vr;
    void *dst;     /* OP_GETSET: the buffer */
    void *src;
    double factor;
    double offset;
} Op;

/* ExtrapolatedCopy of cargo_cosim.master.exchange: history newest last, at most 3 samples */
typedef struct {
    double *dst;
    const double *src;
    double factor, offset;
    int32_t forward, quadratic, start, n_hist;
    double hist[3];
} Extrap;

typedef struct {
    double *block;      /* first element of the result block (rows x n_cols, C order, float64) */
    const void *view;   /* the recorded values: float64 or int */
    int64_t n_cols;
    int64_t is_int;
} Store;

typedef struct {
    int64_t op;         /* index of the failing operation, -1 if none */
    int64_t status;
    double time_s;
    int64_t k;          /* macro steps done (the grid index reached) */
} Failure;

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

/*
 * Rows row_begin .. row_end-1 of the grid (row r ends on macro step min(r * stride, n)), from macro step *k_io
 * (updated), each stored at row - row_base of the row buffers. Returns 0, or 1 after a failing call (details in
 * *fail; the rows before it are stored and *rows_done is the next row to compute).
 */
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
                    if (st > 1) goto failed_start;
                    break;
                case OP_STEP3: {
                    Step3Out *o = (Step3Out *)op->dst;
                    st = ((DoStep3Fn)op->fn)(op->inst, t, hk, true, &o->event_handling_needed,
                                             &o->terminate_simulation, &o->early_return, &o->last_successful_time);
                    if (st <= 1 && (o->terminate_simulation || o->early_return)) st = 2;
                    if (st > 1) goto failed_start;
                    break;
                }
                case OP_GETSET3: {
                    int64_t e;
                    if (op->flags & 4) {
                        for (e = 0; e < op->n; e++) ((bool *)op->src)[e] = ((const int *)op->dst)[e] != 0;
                    }
                    st = ((GetSet3Fn)op->fn)(op->inst, (const unsigned int *)op->vr, (size_t)op->n,
                                             (op->flags & 6) ? op->src : op->dst, (size_t)op->n);
                    if (st <= 1 && (op->flags & 2)) {
                        for (e = 0; e < op->n; e++) ((int *)op->dst)[e] = ((const bool *)op->src)[e] ? 1 : 0;
                    }
                    if (st > 1) {
                        if (op->flags & 1) goto failed_end;
                        goto failed_start;
                    }
                    break;
                }
                case OP_GETSET:
                    st = ((GetSetFn)op->fn)(op->inst, (const unsigned int *)op->vr, (size_t)op->n, op->dst);
                    if (st > 1) {
                        if (op->flags) goto failed_end;
                        goto failed_start;
                    }
                    break;
                case OP_COPY_REAL: {
                    double v = *(const double *)op->src;
                    if (op->flags & 1) v = v * op->factor;
                    if (op->flags & 2) v = v + op->offset;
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
