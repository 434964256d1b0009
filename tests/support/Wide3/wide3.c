/*
 * Wide3: a small FMI 3.0 co-simulation FMU for the master's tests (cargo-cosim, tests/) with the FMI 3.0 types that
 * no FMI 2.0 type holds exactly: Int64, UInt32, UInt64 and Binary. Written against the FMI 3.0 headers that FMPy
 * ships, as tests/support/Counter3.
 *
 * Model, per doStep(t, h): n' = n + 1 (the steps done), then
 *   i64_out = i64_in + n'     u32_out = u32_in + n' (mod 2^32)     u64_out = u64_in + n' (mod 2^64)
 *   bin_out = bin_in with every byte + 1 (mod 256)
 *   i64_low = i64_in mod 2^20, u64_low = u64_in mod 2^20 (Int32): the low bits of the 64-bit inputs, which a
 *             value that passed through a double on its way (2^53 + 1 -> 2^53) would not keep
 *   bin_len = the length of bin_in, bin_sum = the sum of its bytes (Int32)
 *   vec_out[i] = vec_in[i] + n' gains[i]   (i = 1..3: Float64 arrays of 3 and an Int32 array parameter of 3)
 * No direct feedthrough: outputs change in doStep only.
 *
 * Value references (modelDescription.xml beside this file):
 *   0 time (Float64)  1 i64_in   2 i64_out  3 u32_in   4 u32_out  5 u64_in  6 u64_out  7 bin_in  8 bin_out
 *   9 i64_low (Int32) 10 u64_low (Int32)  11 bin_len (Int32)  12 bin_sum (Int32)
 *  13 vec_in (Float64[3] input)  14 vec_out (Float64[3] output)  15 gains (Int32[3] parameter)
 * An array is read and written whole: nValues must be the sum of the sizes of the variables asked for.
 */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#define TOKEN "{5a1de3f0-0c64-4b8e-9d2b-6e7f8a9b0c31}"
#define N_VR 16
#define VEC 3
#define BIN 64

typedef enum { T_F64, T_I64, T_U32, T_U64, T_BIN, T_I32 } VarType;
static const VarType TYPES[N_VR] = {T_F64, T_I64, T_I64, T_U32, T_U32, T_U64, T_U64, T_BIN, T_BIN,
                                    T_I32, T_I32, T_I32, T_I32, T_F64, T_F64, T_I32};
static const int SETTABLE[N_VR] = {0, 1, 0, 1, 0, 1, 0, 1, 0, 0, 0, 0, 0, 1, 0, 1};
static const size_t SIZE[N_VR] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, VEC, VEC, VEC};

typedef struct {
    double time;
    long long n;
    fmi3Int64 i64[N_VR];
    fmi3UInt32 u32[N_VR];
    fmi3UInt64 u64[N_VR];
    fmi3Int32 i32[N_VR];
    fmi3Float64 vec_in[VEC], vec_out[VEC];
    fmi3Int32 gains[VEC];
    fmi3Byte bin[N_VR][BIN];
    size_t bin_size[N_VR];
} Instance;

static void outputs(Instance *m) {
    m->i32[9] = (fmi3Int32)(m->i64[1] & ((1LL << 20) - 1));
    m->i32[10] = (fmi3Int32)(m->u64[5] & ((1ULL << 20) - 1));
    m->i32[11] = (fmi3Int32)m->bin_size[7];
    int sum = 0;
    for (size_t k = 0; k < m->bin_size[7]; ++k) sum += m->bin[7][k];
    m->i32[12] = sum;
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
    for (int i = 0; i < VEC; ++i) { m->vec_in[i] = i + 1; m->gains[i] = 1; }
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

/* one getter/setter per type: the value reference must exist and have that type (else fmi3Error) */
#define ACCESS(NAME, CTYPE, TAG, FIELD)                                                                           \
    fmi3Status fmi3Get##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, CTYPE v[], size_t n) { \
        Instance *m = c;                                                                                       \
        if (n != nvr) return fmi3Error;                                                                        \
        for (size_t k = 0; k < nvr; ++k) {                                                                     \
            if (vr[k] >= N_VR || TYPES[vr[k]] != TAG) return fmi3Error;                                         \
            v[k] = m->FIELD[vr[k]];                                                                            \
        }                                                                                                      \
        return fmi3OK;                                                                                         \
    }                                                                                                          \
    fmi3Status fmi3Set##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const CTYPE v[],       \
                             size_t n) {                                                                       \
        Instance *m = c;                                                                                       \
        if (n != nvr) return fmi3Error;                                                                        \
        for (size_t k = 0; k < nvr; ++k) {                                                                     \
            if (vr[k] >= N_VR || TYPES[vr[k]] != TAG || !SETTABLE[vr[k]]) return fmi3Error;                    \
            m->FIELD[vr[k]] = v[k];                                                                            \
        }                                                                                                      \
        return fmi3OK;                                                                                         \
    }

ACCESS(Int64, fmi3Int64, T_I64, i64)
ACCESS(UInt32, fmi3UInt32, T_U32, u32)
ACCESS(UInt64, fmi3UInt64, T_U64, u64)

/* Float64 (time, vec_in, vec_out) and Int32 (scalars 9..12, gains): arrays are read and written whole */
static fmi3Float64 *f64_values(Instance *m, fmi3ValueReference vr) {
    return vr == 0 ? &m->time : vr == 13 ? m->vec_in : vr == 14 ? m->vec_out : NULL;
}
static fmi3Int32 *i32_values(Instance *m, fmi3ValueReference vr) {
    return vr == 15 ? m->gains : (vr < N_VR && TYPES[vr] == T_I32) ? &m->i32[vr] : NULL;
}
#define ARRAY_ACCESS(NAME, CTYPE, VALUES)                                                                         \
    fmi3Status fmi3Get##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, CTYPE v[], size_t n) { \
        Instance *m = c;                                                                                       \
        size_t at = 0;                                                                                         \
        for (size_t k = 0; k < nvr; ++k) {                                                                     \
            CTYPE *src = VALUES(m, vr[k]);                                                                     \
            if (!src || at + SIZE[vr[k]] > n) return fmi3Error;                                                \
            for (size_t i = 0; i < SIZE[vr[k]]; ++i) v[at++] = src[i];                                         \
        }                                                                                                      \
        return at == n ? fmi3OK : fmi3Error;                                                                   \
    }                                                                                                          \
    fmi3Status fmi3Set##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const CTYPE v[],       \
                             size_t n) {                                                                       \
        Instance *m = c;                                                                                       \
        size_t at = 0;                                                                                         \
        for (size_t k = 0; k < nvr; ++k) {                                                                     \
            CTYPE *dst = VALUES(m, vr[k]);                                                                     \
            if (!dst || !SETTABLE[vr[k]] || at + SIZE[vr[k]] > n) return fmi3Error;                            \
            for (size_t i = 0; i < SIZE[vr[k]]; ++i) dst[i] = v[at++];                                         \
        }                                                                                                      \
        return at == n ? fmi3OK : fmi3Error;                                                                   \
    }
ARRAY_ACCESS(Float64, fmi3Float64, f64_values)
ARRAY_ACCESS(Int32, fmi3Int32, i32_values)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[],
                         fmi3Binary v[], size_t n) {
    Instance *m = c;
    if (n != nvr) return fmi3Error;
    for (size_t k = 0; k < nvr; ++k) {
        if (vr[k] >= N_VR || TYPES[vr[k]] != T_BIN) return fmi3Error;
        sizes[k] = m->bin_size[vr[k]];
        v[k] = m->bin[vr[k]];
    }
    return fmi3OK;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary v[], size_t n) {
    Instance *m = c;
    if (n != nvr) return fmi3Error;
    for (size_t k = 0; k < nvr; ++k) {
        if (vr[k] >= N_VR || TYPES[vr[k]] != T_BIN || !SETTABLE[vr[k]] || sizes[k] > BIN) return fmi3Error;
        if (sizes[k]) memcpy(m->bin[vr[k]], v[k], sizes[k]);
        m->bin_size[vr[k]] = sizes[k];
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Instance *m = instance;
    m->n += 1;
    m->i64[2] = m->i64[1] + m->n;
    m->u32[4] = m->u32[3] + (fmi3UInt32)m->n;
    m->u64[6] = m->u64[5] + (fmi3UInt64)m->n;
    for (size_t k = 0; k < m->bin_size[7]; ++k) m->bin[8][k] = (fmi3Byte)(m->bin[7][k] + 1);
    for (int i = 0; i < VEC; ++i) m->vec_out[i] = m->vec_in[i] + (double)m->n * m->gains[i];
    m->bin_size[8] = m->bin_size[7];
    outputs(m);
    m->time = currentCommunicationPoint + communicationStepSize;
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = m->time;
    return fmi3OK;
}

/* everything else: not supported (the model description declares no such capability) */
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) UNSUPPORTED
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) UNSUPPORTED
UNSUPPORTED_ACCESS(Float32, fmi3Float32)
UNSUPPORTED_ACCESS(Int8, fmi3Int8)
UNSUPPORTED_ACCESS(UInt8, fmi3UInt8)
UNSUPPORTED_ACCESS(Int16, fmi3Int16)
UNSUPPORTED_ACCESS(UInt16, fmi3UInt16)
UNSUPPORTED_ACCESS(Boolean, fmi3Boolean)
UNSUPPORTED_ACCESS(String, fmi3String)
