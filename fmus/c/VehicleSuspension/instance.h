/* Instance data of the C VehicleSuspension FMU, shared by fmi2.c (life cycle, variables, step) and
 * fmi2_state.c (FMU state). Not part of the FMI interface: with -fvisibility=hidden nothing here is exported. */
#ifndef VS_INSTANCE_H
#define VS_INSTANCE_H

#include <stddef.h>

#include "fmi2Functions.h"
#include "model.h"

/* Value references (must match modelDescription.xml.in; tests/fmus/test_c_vehicle_fmu.py checks that they do) */
#define VR_FIRST_INPUT 8
#define VR_Z_TIRE 11
#define VR_Z_PLATFORM 12
#define VR_V_PLATFORM 13
#define VR_A_PLATFORM 14
#define N_VR 15
#define CACHE_SIZE 8

typedef enum { MODE_INSTANTIATED, MODE_INIT, MODE_STEP, MODE_TERMINATED, MODE_ERROR } vs_mode;

/* Everything fmi2GetFMUstate saves: the complete model state (the cache below is derived from p). */
typedef struct {
    double p[VS_N_PARAMS];
    double u[VS_NU];
    double x[VS_NX];
    double time;
    vs_mode mode;
} vs_data;

typedef struct {
    double h;
    double Ad[VS_NX * VS_NX];
    double Bd[VS_NX * VS_NU];
} vs_cache_entry;

enum { LOG_ERROR = 1, LOG_WARNING = 2, LOG_CALLS = 4 };
extern const char *const LOG_CATEGORIES[3];

typedef struct {
    vs_data d;
    vs_cache_entry cache[CACHE_SIZE];
    int n_cache, next_cache;
    fmi2CallbackFunctions cb;
    char *name;
    int logging_on;
    unsigned log_mask;
} vs_instance;

#define M_INST (1u << MODE_INSTANTIATED)
#define M_INIT (1u << MODE_INIT)
#define M_STEP (1u << MODE_STEP)
#define M_TERM (1u << MODE_TERMINATED)
#define M_ERR (1u << MODE_ERROR)
#define M_ANY (M_INST | M_INIT | M_STEP | M_TERM | M_ERR)

/* Log through the host's logger: errors always, other categories only when logging is on and enabled. */
void vs_log(const vs_instance *inst, fmi2Status status, int category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
void *vs_alloc(const fmi2CallbackFunctions *cb, size_t n, size_t size);
void vs_free(const fmi2CallbackFunctions *cb, void *ptr);
/* 1 if inst is non-NULL and in one of the modes of mode_mask (M_*), else 0 with an error logged. */
int vs_allowed(const vs_instance *inst, const char *func, unsigned mode_mask);
/* Shortest text that reads back as v, written like Python's repr(float) ("30.0", "0.001", "1e-05", "nan",
 * "inf"), so that this FMU's messages read exactly like the pythonfmu FMU's (and ParameterError's). */
const char *vs_repr(double v, char *buf, size_t size);
/* Forget the cached discrete matrices (they belong to the parameters they were computed with). */
void vs_clear_cache(vs_instance *inst);

#endif
