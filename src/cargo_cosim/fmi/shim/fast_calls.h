/*
 * cargo-cosim FMU shim, fast calls: fmi2Get/fmi2Set of Real, Integer and Boolean and fmi2DoStep straight into
 * the model's Python methods (fast_calls.c). The status shim (fmi2_status_shim.c) uses it when fast_attach succeeds and
 * forwards to pythonfmu's library otherwise.
 */
#ifndef CARGO_COSIM_FAST_CALLS_H
#define CARGO_COSIM_FAST_CALLS_H

#include <stddef.h>

enum { FAST_REAL = 0, FAST_INTEGER = 1, FAST_BOOLEAN = 2 };

typedef struct FastCalls FastCalls;

/* Forwards one message the model logged: fmi2Status, category, text. */
typedef void FastLog(void *env, int status, const char *category, const char *message);

/* The Python instance that pythonfmu created last in this FMU (taken from the bundle's registry, see
 * CargoSlave), bound for fast access; NULL when there is none or the Python C API is not reachable (then the
 * caller uses pythonfmu's calls). Call with the instantiation mutex held, right after the instance was created. */
FastCalls *fast_attach(const char *resource_location, FastLog *log, void *env);

/* Release the references (takes the GIL). NULL is allowed. */
void fast_detach(FastCalls *f);

/* fmi2Get/fmi2Set of `kind`: returns the call's own status (fmi2OK, or fmi2Error if Python raised); what the
 * model logged goes to the FastLog first. Values: double, int (fmi2Integer / fmi2Boolean). */
int fast_get(FastCalls *f, int kind, const unsigned int vr[], size_t nvr, void *values);
int fast_set(FastCalls *f, int kind, const unsigned int vr[], size_t nvr, const void *values);

/* fmi2DoStep: fmi2OK, fmi2Discard when the model's do_step returned False (it logged why), fmi2Error if
 * Python raised. */
int fast_do_step(FastCalls *f, double current_time, double step_size);

#endif
