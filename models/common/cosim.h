/* The FMI-version independent core of every native cargo-cosim FMU (models/<Model>/), shared by the FMI 2.0
 * wrapper (fmi2.c) and the FMI 3.0 co-simulation wrapper (fmi3.c), as in the Modelica Reference FMUs.
 *
 * An FMU is compiled from: one wrapper (fmi2.c or fmi3.c) + cosim.c + the model's model.c (and its helpers).
 * The build generates two headers beside the sources (cargo_cosim.fmi.native):
 *   model_variables.h  the variable table (names, value references, types, causalities, units, start values,
 *                      ranges) generated from the pythonfmu FMU's own modelDescription, so the two
 *                      implementations cannot drift; it defines the slots R_<name>, I_<name>, B_<name>;
 *   fmu_token.h        #define CV_TOKEN "{...}": the GUID (FMI 2.0) / instantiationToken (FMI 3.0), from content.
 *
 * A model implements the four functions at the end of this header and defines `cv_model` (its internal state:
 * plain data, no pointers, so an FMU state is a byte copy) in its model.h.
 */
#ifndef CV_COSIM_H
#define CV_COSIM_H

#include <stddef.h>

#include "model_variables.h"
#include "model.h" /* the model's cv_model */

typedef enum { CV_REAL, CV_INTEGER, CV_BOOLEAN } cv_type;
typedef enum { CV_PARAMETER, CV_CALCULATED_PARAMETER, CV_INPUT, CV_OUTPUT } cv_causality;

/* One row of the generated table CV_VARIABLES (index = value reference). */
typedef struct {
    const char *name;
    cv_type type;
    cv_causality causality;
    int tunable;    /* parameters: 1 tunable, 0 fixed */
    const char *unit; /* "" if none */
    int slot;       /* index into cv_values.r / .i / .b for its type */
    double start;   /* start value (0 if the variable declares none) */
    int has_min, has_max;
    double min, max;
} cv_variable;

extern const cv_variable CV_VARIABLES[CV_N_VARIABLES];

/* Every variable's current value, by slot (+1: C has no zero-length arrays). */
typedef struct {
    double r[CV_N_REAL + 1];
    int i[CV_N_INTEGER + 1];
    int b[CV_N_BOOLEAN + 1];
} cv_values;

/* FMI states as one enum; the wrappers map their functions onto them. */
typedef enum { CV_INSTANTIATED, CV_INIT, CV_STEP, CV_TERMINATED, CV_ERROR } cv_mode;

/* Statuses: the same numbers as fmi2Status and fmi3Status (OK, Warning, Discard, Error, Fatal). */
typedef enum { CV_OK = 0, CV_WARNING = 1, CV_DISCARD = 2, CV_ERROR_STATUS = 3, CV_FATAL = 4 } cv_status;

enum { CV_LOG_ERROR = 1, CV_LOG_WARNING = 2, CV_LOG_CALLS = 4 };
extern const char *const CV_LOG_CATEGORIES[3];

/* Everything an FMU state saves: the complete instance data (a byte copy). */
typedef struct {
    cv_values v;
    cv_model m;
    double time;
    double start_time;
    cv_mode mode;
    int outputs_stale; /* outputs are computed on the first read after a step or an input change */
} cv_data;

struct cv_instance;
/* The wrapper's way to hand a formatted message to its host's logger. */
typedef void (*cv_emit_fn)(const struct cv_instance *inst, cv_status status, const char *category,
                           const char *message);

/* The wrapper's memory functions (FMI 2.0: the host's callbacks; FMI 3.0: malloc/free). */
typedef void *(*cv_alloc_fn)(const struct cv_instance *inst, size_t size);
typedef void (*cv_free_fn)(const struct cv_instance *inst, void *ptr);

typedef struct cv_instance {
    cv_data d;
    char *name;
    int logging_on;
    unsigned log_mask;
    cv_emit_fn emit;
    cv_alloc_fn alloc; /* zeroed memory, or NULL */
    cv_free_fn dealloc;
    void *host;     /* the wrapper's: FMI 2.0 callbacks or FMI 3.0 environment and logger */
    void *derived;  /* the model's: tables that are a function of the parameters (not part of an FMU state: the
                       model rebuilds them when the parameters they were made from differ), freed by model_free */
} cv_instance;

/* ---- shared helpers (cosim.c) ---------------------------------------------------------------------------- */

/* Log through the host's logger: errors always, other categories only when logging is on and enabled. */
void cv_log(const cv_instance *inst, cv_status status, int category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
/* Shortest text that reads back as v, written like Python's repr(float) ("30.0", "0.001", "1e-05", "nan"), so
 * that the native FMU's messages read exactly like the pythonfmu FMU's. */
const char *cv_repr(double v, char *buf, size_t size);
/* Start values of every variable, zeroed model state, mode instantiated. */
void cv_set_defaults(cv_data *d);
/* 1 if inst is non-NULL and in one of the modes of mode_mask (bits 1 << cv_mode), else 0 with an error logged. */
int cv_allowed(const cv_instance *inst, const char *func, unsigned mode_mask);
/* Name of a value reference, or NULL if there is no such variable. */
const char *cv_name(unsigned vr);
/* Check that vr exists and has `type` and may be set now (causality, variability, mode). 1 ok, else 0 + log. */
int cv_settable(const cv_instance *inst, const char *func, unsigned vr, cv_type type);
/* Check that vr exists and has `type`. 1 ok, else 0 + log. */
int cv_gettable(const cv_instance *inst, const char *func, unsigned vr, cv_type type);
/* Recompute the outputs if they are stale (after a step or an input change, once initialized). */
void cv_refresh_outputs(cv_instance *inst);
/* fmi*ExitInitializationMode: ranges of parameters and inputs (pythonfmu's messages), then model_setup. */
cv_status cv_exit_initialization(cv_instance *inst);
/* fmi*DoStep: finite inputs and step size (pythonfmu's messages), then model_step. */
cv_status cv_do_step(cv_instance *inst, double t, double h);
/* Log the failure "<instance>: initialization failed: <name> = <value> <unit> is not allowed: must be <what>"
 * (cargo_cosim.physics.errors.ParameterError's wording); returns CV_ERROR_STATUS. */
cv_status cv_parameter_error(const cv_instance *inst, const char *name, double value, const char *unit,
                             const char *allowed);

#define CV_M_INST (1u << CV_INSTANTIATED)
#define CV_M_INIT (1u << CV_INIT)
#define CV_M_STEP (1u << CV_STEP)
#define CV_M_TERM (1u << CV_TERMINATED)
#define CV_M_ERR (1u << CV_ERROR)
#define CV_M_ANY (CV_M_INST | CV_M_INIT | CV_M_STEP | CV_M_TERM | CV_M_ERR)

/* ---- implemented by each model (model.c) ------------------------------------------------------------------ */

/* Reset the internal state (the variables already hold their start values). */
void model_defaults(cv_model *m);
/* At fmi*ExitInitializationMode, after the declared ranges were checked: validate what the ranges cannot
 * (e.g. n_min < n_max; log with cv_parameter_error), compute calculated parameters, set the initial state.
 * 0 = ok, else the instance goes to the error state. */
int model_setup(cv_instance *inst);
/* Advance from t by h > 0 (inputs finite). 0 = ok, else the error was logged and the instance goes to error. */
int model_step(cv_instance *inst, double t, double h);
/* Set every output from the internal state and the current inputs. */
void model_outputs(cv_instance *inst);
/* Release inst->derived (at fmi*FreeInstance); nothing to do for a model that allocates nothing. */
void model_free(cv_instance *inst);

#endif
