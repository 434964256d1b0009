/*
 * Counter3: a small FMI 3.0 co-simulation FMU for the master's tests (cargo-cosim, tests/), the FMI 3.0 sibling
 * of tests/support/StringCounter.
 *
 * Written against the FMI 3.0 headers that FMPy ships. It ends the simulation the FMI 3.0 way (fmi3DoStep returns
 * fmi3OK with *terminateSimulation = fmi3True; the step itself completed, so *lastSuccessfulTime = t + h, FMI 3.0.2
 * section 4.2.1) and has variables of the FMI 3.0 types the master exchanges: Float64, Float32, Int32, Int8,
 * UInt16, Boolean (one byte), String and an Enumeration (Int64 in the API).
 *
 * Model, per doStep(t, h):
 *   count' = count + k_in; when count' >= n_stop the FMU asks to terminate
 *   y      = (u + f_in + 1) t + count' + offset   (t the step's start: a function of the communication points
 *            only; offset a structural parameter, settable in Configuration Mode only)
 *   y32    = (fmi3Float32) y
 *   triple = 3 count'
 *   even   = (count' is even) != b_in
 *   phase  = 1 + count' mod 3            (Enumeration Phase: low = 1, mid = 2, high = 3)
 * No direct feedthrough: outputs change in doStep only.
 * How the step that reaches n_stop ends, by the parameter end_mode: 0 terminateSimulation = true (the standard
 * way); 1 earlyReturn = true at t + h/2 although the importer did not allow early return (a misbehaving FMU);
 * 2 status fmi3Discard without terminateSimulation (the step failed).
 *
 * Value references (modelDescription.xml beside this file):
 *   0 time (Float64, independent)   1 u (Float64 input)        2 f_in (Float32 input)   3 y (Float64 output)
 *   4 y32 (Float32 output)          5 k_in (Int32 input)       6 count (Int32 output)   7 n_stop (Int8 parameter)
 *   8 triple (UInt16 output)        9 b_in (Boolean input)    10 even (Boolean output) 11 label (String parameter)
 *  12 phase (Enumeration output)  13 end_mode (Int32 parameter)  14 offset (Float64 structural parameter)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#define TOKEN "{3c0d3b2e-77a1-4c55-9f0e-1a2b3c4d5e63}"
#define N_VR 15
#define TEXT 128

typedef enum { T_F64, T_F32, T_I32, T_I8, T_U16, T_BOOL, T_STR, T_ENUM } VarType;
static const VarType TYPES[N_VR] = {T_F64, T_F64, T_F32, T_F64, T_F32, T_I32, T_I32, T_I8, T_U16, T_BOOL,
                                    T_BOOL, T_STR, T_ENUM, T_I32, T_F64};
/* 1 settable, 2 settable in Configuration Mode only (a structural parameter) */
static const int SETTABLE[N_VR] = {0, 1, 1, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 2};

typedef struct {
    double f64[N_VR];
    float f32[N_VR];
    long long ints[N_VR]; /* Int32, Int8, UInt16, Enumeration */
    fmi3Boolean b[N_VR];
    char label[TEXT];
    const char *label_ptr;
    double time;
    int terminated;
    int configuring;
    fmi3LogMessageCallback log; /* the host's, to say why a call is refused */
    fmi3InstanceEnvironment environment;
} Instance;

static fmi3Status refuse(const Instance *m, fmi3ValueReference vr, const char *why) {
    char text[96];
    snprintf(text, sizeof text, "value reference %u %s", (unsigned)vr, why);
    if (m->log) m->log(m->environment, fmi3Error, "logStatusError", text);
    return fmi3Error;
}

static void outputs(Instance *m) {
    long long count = m->ints[6];
    m->f32[4] = (fmi3Float32)m->f64[3];
    m->ints[8] = 3 * count;
    m->b[10] = ((count % 2 == 0) != (m->b[9] != fmi3False)) ? fmi3True : fmi3False;
    m->ints[12] = 1 + count % 3;
}

#include "../fmi3_unsupported.h" /* what every test FMU defines alike, and what none supports */

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
    fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    if (!instantiationToken || strcmp(instantiationToken, TOKEN) != 0 || eventModeUsed) return NULL;
    Instance *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    m->log = logMessage;
    m->environment = instanceEnvironment;
    m->f64[1] = 0.5; m->f32[2] = 0.25f;
    m->ints[5] = 1; m->ints[7] = 20;
    snprintf(m->label, TEXT, "step");
    m->label_ptr = m->label;
    outputs(m);
    return m;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    ((Instance *)instance)->time = startTime;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) { outputs(instance); return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }
/* Configuration Mode: from Instantiated only; only structural parameters can be set in it (and only there) */
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) { ((Instance *)instance)->configuring = 1; return fmi3OK; }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) { ((Instance *)instance)->configuring = 0; return fmi3OK; }

/* one getter/setter per type: the value reference must exist and have that type (else fmi3Error) */
#define ACCESS(NAME, CTYPE, CHECK, GET, SET)                                                                      \
    fmi3Status fmi3Get##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, CTYPE v[], size_t n) { \
        Instance *m = c;                                                                                       \
        if (n != nvr) return fmi3Error;                                                                        \
        for (size_t k = 0; k < nvr; ++k) {                                                                     \
            if (vr[k] >= N_VR || !(CHECK)) return fmi3Error;                                                    \
            v[k] = GET;                                                                                        \
        }                                                                                                      \
        return fmi3OK;                                                                                         \
    }                                                                                                          \
    fmi3Status fmi3Set##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const CTYPE v[],       \
                             size_t n) {                                                                       \
        Instance *m = c;                                                                                       \
        if (n != nvr) return fmi3Error;                                                                        \
        for (size_t k = 0; k < nvr; ++k) {                                                                     \
            if (vr[k] >= N_VR || !(CHECK)) return fmi3Error;                                                    \
            if (!SETTABLE[vr[k]]) return refuse(m, vr[k], "is not settable (an output or a constant)");          \
            if ((SETTABLE[vr[k]] == 2) != (m->configuring != 0)) return fmi3Error;                              \
            SET;                                                                                               \
        }                                                                                                      \
        return fmi3OK;                                                                                         \
    }

ACCESS(Float64, fmi3Float64, TYPES[vr[k]] == T_F64, vr[k] == 0 ? m->time : m->f64[vr[k]], m->f64[vr[k]] = v[k])
ACCESS(Float32, fmi3Float32, TYPES[vr[k]] == T_F32, m->f32[vr[k]], m->f32[vr[k]] = v[k])
ACCESS(Int32, fmi3Int32, TYPES[vr[k]] == T_I32, (fmi3Int32)m->ints[vr[k]], m->ints[vr[k]] = v[k])
ACCESS(Int8, fmi3Int8, TYPES[vr[k]] == T_I8, (fmi3Int8)m->ints[vr[k]], m->ints[vr[k]] = v[k])
ACCESS(UInt16, fmi3UInt16, TYPES[vr[k]] == T_U16, (fmi3UInt16)m->ints[vr[k]], m->ints[vr[k]] = v[k])
ACCESS(Int64, fmi3Int64, TYPES[vr[k]] == T_ENUM, m->ints[vr[k]], m->ints[vr[k]] = v[k])
ACCESS(Boolean, fmi3Boolean, TYPES[vr[k]] == T_BOOL, m->b[vr[k]], m->b[vr[k]] = v[k])
ACCESS(String, fmi3String, TYPES[vr[k]] == T_STR, m->label_ptr, snprintf(m->label, TEXT, "%s", v[k] ? v[k] : ""))

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Instance *m = instance;
    double t = currentCommunicationPoint, h = communicationStepSize;
    if (m->terminated) return fmi3Error; /* stepping after the end: an error (the master must not do it) */
    long long next = m->ints[6] + m->ints[5];
    m->f64[3] = (m->f64[1] + (double)m->f32[2] + 1.0) * t + (double)next + m->f64[14];
    m->ints[6] = next;
    m->time = t + h;
    outputs(m);
    m->terminated = next >= m->ints[7];
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = m->time;
    if (m->terminated && m->ints[13] == 1) { /* misbehaving: returns early though not allowed */
        m->time = t + 0.5 * h;
        *earlyReturn = fmi3True;
        *lastSuccessfulTime = m->time;
    } else if (m->terminated && m->ints[13] == 2) {
        return fmi3Discard;
    } else if (m->terminated) {
        *terminateSimulation = fmi3True;
    }
    return fmi3OK;
}

/* everything else: not supported (the model description declares no such capability) */
fmi3Status fmi3GetUInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    fmi3UInt8 values[], size_t nValues) UNSUPPORTED
fmi3Status fmi3GetInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    fmi3Int16 values[], size_t nValues) UNSUPPORTED
fmi3Status fmi3GetUInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    fmi3UInt32 values[], size_t nValues) UNSUPPORTED
fmi3Status fmi3GetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    fmi3UInt64 values[], size_t nValues) UNSUPPORTED
fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    size_t valueSizes[], fmi3Binary values[], size_t nValues) UNSUPPORTED
fmi3Status fmi3SetUInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    const fmi3UInt8 values[], size_t nValues) UNSUPPORTED
fmi3Status fmi3SetInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    const fmi3Int16 values[], size_t nValues) UNSUPPORTED
fmi3Status fmi3SetUInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    const fmi3UInt32 values[], size_t nValues) UNSUPPORTED
fmi3Status fmi3SetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    const fmi3UInt64 values[], size_t nValues) UNSUPPORTED
fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    const size_t valueSizes[], const fmi3Binary values[], size_t nValues) UNSUPPORTED
