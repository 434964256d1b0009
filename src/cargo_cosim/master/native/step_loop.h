/*
 * cargo-cosim native stepping loop: the one definition of its data layout (operations, extrapolation states,
 * row stores, the failure record, status and operation codes).
 *
 * Three users, no copies of this layout elsewhere:
 *   step_loop.c         the interpreter (plain C, no Python API; also the CSV row interleaver);
 *   step_loop_module.c  the CPython extension cargo_cosim.master.native._step_loop (built by `pip install`, setup.py)
 *                       that fills these structs from Python values and exports the codes as module constants;
 *   native/__init__.py  (cargo_cosim.master.native) encodes a program (cargo_cosim.master.program) through it.
 */
#ifndef CARGO_COSIM_STEP_LOOP_H
#define CARGO_COSIM_STEP_LOOP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* fmi2Status (FMI 2.0.4 section 2.1.3) and fmi3Status (same values up to fatal): a status above CC_WARNING
   fails the run (cargo_cosim.master.component.Status) */
typedef enum {
    CC_OK = 0,
    CC_WARNING = 1,
    CC_DISCARD = 2,
    CC_ERROR = 3,
    CC_FATAL = 4,
    CC_PENDING = 5
} cc_status;

/* fmi2GetReal(instance, vr, nvr, values) and the Integer/Boolean variants (FMI 2.0.4 section 2.1.7) */
typedef int (*GetSetFn)(void *, const unsigned int *, size_t, void *);
/* fmi2DoStep(instance, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint) */
typedef int (*DoStepFn)(void *, double, double, int);
/* fmi3GetFloat64(instance, vr, nvr, values, nValues) and the like (fmi3FunctionTypes.h); fmi3Boolean is C bool */
typedef int (*GetSet3Fn)(void *, const unsigned int *, size_t, void *, size_t);
typedef int (*DoStep3Fn)(void *, double, double, bool, bool *, bool *, bool *, double *);

/* fmi3DoStep's outputs; the FMI 3.0 component (cargo_cosim.master.fmu3.StepOutputs) passes one of these, and
   the extension exports its field offsets (STEP3_OUT_OFFSETS) so that a test holds the two to one layout */
typedef struct {
    bool event_handling_needed;
    bool terminate_simulation;
    bool early_return;
    double last_successful_time;
} Step3Out;

typedef enum {
    OP_STEP = 1,         /* fn(inst, t, hk, fmi2True) */
    OP_GETSET = 2,       /* fn(inst, vr, n, buffer); flags 1: the failure time is t + hk, else t */
    OP_COPY_REAL = 3,    /* *dst = *src [* factor] [+ offset]  (flags: 1 multiply, 2 add) */
    OP_COPY_INT = 4,     /* *dst = *src */
    OP_EXTRAP_RUN = 5,   /* ExtrapolatedCopy.run of state `jump` */
    OP_EXTRAP_END = 6,   /* ExtrapolatedCopy.run_end */
    OP_EXTRAP_EXACT = 7, /* ExtrapolatedCopy.run_exact */
    OP_IF_RECORD = 8,    /* if not at an output point: continue at op index `jump` */
    OP_JUMP = 9,         /* continue at op index `jump` (the end of an if-record block with an else part) */
    OP_COPY_MAPPED = 10, /* *dst = mapping.get(*src, *src): `vr` holds n (key, value) int pairs */
    OP_STEP3 = 11,       /* fmi3DoStep(inst, t, hk, true, &out...) into *(Step3Out *)dst; terminateSimulation or
                            earlyReturn with status ok/warning: reported as discard (cargo_cosim.master.fmu3) */
    OP_GETSET3 = 12      /* fn(inst, vr, n, buffer, n); flags: see OP_FLAG_* */
} cc_opcode;

enum {
    OP_FLAG_AT_END = 1,   /* OP_GETSET, OP_GETSET3: a failure is at t + hk (the call follows the doStep) */
    OP_FLAG_MULTIPLY = 1, /* OP_COPY_REAL */
    OP_FLAG_ADD = 2,      /* OP_COPY_REAL */
    OP_FLAG_BOOL_GET = 2, /* OP_GETSET3: get into the bool scratch buffer `src`, then convert into the int buffer */
    OP_FLAG_BOOL_SET = 4  /* OP_GETSET3: convert the int buffer into the bool scratch buffer `src`, then set */
};

typedef struct {
    int32_t code;  /* cc_opcode */
    int32_t flags; /* OP_FLAG_* */
    int64_t n;     /* value count (OP_GETSET, OP_GETSET3), pair count (OP_COPY_MAPPED) */
    int64_t jump;  /* OP_IF_RECORD, OP_JUMP: an op index; OP_EXTRAP_*: the index of its Extrap state */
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
    double *block;    /* first element of the result block (rows x n_cols, C order, float64) */
    const void *view; /* the recorded values: float64 or int */
    int64_t n_cols;
    int64_t is_int;
} Store;

typedef struct {
    int64_t op;     /* index of the failing operation, -1 if none */
    int64_t status; /* what the call returned (cc_status, or an illegal value passed on as it came) */
    double time_s;
    int64_t k;      /* macro steps done (the grid index reached) */
} Failure;

/*
 * Rows row_begin .. row_end-1 of the grid (row r ends on macro step min(r * stride, n)), from macro step *k_io
 * (updated), each stored at row - row_base of the row buffers. Returns 0, or 1 after a failing call (details in
 * *fail; the rows before it are stored and *rows_done is the next row to compute).
 */
int cc_run_rows(const Op *ops, int64_t n_ops, Extrap *extraps, const Store *stores, int64_t n_stores,
                double t0, double h, int64_t n, double h_last, int64_t stride, int64_t row_begin,
                int64_t row_end, int64_t row_base, int64_t *k_io, int64_t *rows_done, Failure *fail);

/*
 * CSV rows from column texts (cargo_cosim.master.csv_sink): column j's text holds n_rows cells separated by ','.
 * Writes row by row "cell,cell,...,cell\n" into out, which must hold exactly sum(lens) + n_cols bytes. Returns
 * the bytes written, or -1 when a column has fewer cells than n_rows.
 */
int64_t cc_csv_interleave(const char *const *cols, const int64_t *lens, int64_t *cursor, int64_t n_cols,
                          int64_t n_rows, char *out);

#endif
