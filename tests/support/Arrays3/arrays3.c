/*
 * Arrays3: a small FMI 3.0 co-simulation FMU for the master's tests (cargo-cosim, tests/) with arrays of Float64,
 * String, Binary and Enumeration variables, each output a closed form of its inputs and of the steps done. Written
 * against the FMI 3.0 headers that FMPy ships, as tests/support/Wide3.
 *
 * Model, per doStep(t, h): n' = n + 1 (the steps done), then (i, k, r, c counted from 1)
 *   x_out = x_in + n'          v_out[i] = v_in[i] + i n'      w_out[i] = w_in[i] + 100 n'
 *   m_out[r,c] = (10 r + c) n'  (a 2x2 array)                  y_out = y_in + n'
 *   s_out[i] = s_in[i] in upper case (ASCII), then "#" and n' in decimal  ("ab" -> "AB#3" after 3 steps)
 *   b_out[i] = b_in[i] with every byte + n' (mod 256), b_len[i] = the length of b_in[i],
 *   b_wsum[i] = sum over k of k * (byte k of b_in[i])     (Int32: the bytes' order shows)
 *   mode_sum = modes[1] + 10 modes[2]  (the Enumeration Mode's values: off = 1, low = 2, high = 5)
 * Outputs change in doStep only (no direct feedthrough); before the first step they hold their start values.
 *
 * Value references (modelDescription.xml beside this file):
 *   0 time   1 x_in  2 x_out  3 v_in[3]  4 v_out[3]  5 w_in[2]  6 w_out[2]  7 m_out[2,2]  8 y_in  9 y_out
 *  10 s_in (String[3] input)  11 s_out (String[3] output)  12 b_in (Binary[2] input, at most 16 bytes each)
 *  13 b_out (Binary[2] output)  14 b_len (Int32[2])  15 b_wsum (Int32[2])  16 modes (Enumeration[2], Int64 in the
 *  API)  17 mode_sum (Int32)
 * An array is read and written whole: nValues must be the sum of the sizes of the variables asked for. A String
 * input longer than 31 bytes or a Binary input longer than 16 bytes is refused (fmi3Error), not cut.
 */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#define TOKEN "{0c9a7d52-3e1b-4f6a-8b2d-a13e5f7c9d04}"
#define NS 3
#define NB 2
#define TEXT 32
#define BIN 16

typedef struct {
    double time;
    long long n;
    fmi3Float64 x_in, x_out, v_in[3], v_out[3], w_in[2], w_out[2], m_out[4], y_in, y_out;
    char s_in[NS][TEXT], s_out[NS][TEXT + 24];
    const char *s_in_at[NS], *s_out_at[NS];
    fmi3Byte b_in[NB][BIN], b_out[NB][BIN];
    size_t b_in_size[NB], b_out_size[NB];
    fmi3Int32 b_len[NB], b_wsum[NB], mode_sum;
    fmi3Int64 modes[2];
} Instance;

#include "../fmi3_unsupported.h" /* what every test FMU defines alike, and what none supports */

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
    fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    if (!instantiationToken || strcmp(instantiationToken, TOKEN) != 0 || eventModeUsed) return NULL;
    Instance *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    /* the start values of modelDescription.xml */
    m->x_in = 0.5;
    for (int i = 0; i < 3; ++i) m->v_in[i] = i + 1;
    m->w_in[0] = 10; m->w_in[1] = 20;
    for (int i = 0; i < NS; ++i) {
        m->s_in[i][0] = (char)('a' + i);
        m->s_in_at[i] = m->s_in[i];
        m->s_out_at[i] = m->s_out[i];
    }
    m->b_in[0][0] = 0x01; m->b_in_size[0] = 1;
    m->modes[0] = 1; m->modes[1] = 2;
    return m;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    ((Instance *)instance)->time = startTime;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }

/* one variable's values: where they are, how many, whether the master may set them (NULL: not of this type) */
typedef struct { void *at; size_t size; int settable; } Values;

static Values f64_values(Instance *m, fmi3ValueReference vr) {
    switch (vr) {
    case 0: return (Values){&m->time, 1, 0};
    case 1: return (Values){&m->x_in, 1, 1};
    case 2: return (Values){&m->x_out, 1, 0};
    case 3: return (Values){m->v_in, 3, 1};
    case 4: return (Values){m->v_out, 3, 0};
    case 5: return (Values){m->w_in, 2, 1};
    case 6: return (Values){m->w_out, 2, 0};
    case 7: return (Values){m->m_out, 4, 0};
    case 8: return (Values){&m->y_in, 1, 1};
    case 9: return (Values){&m->y_out, 1, 0};
    default: return (Values){NULL, 0, 0};
    }
}
static Values i32_values(Instance *m, fmi3ValueReference vr) {
    switch (vr) {
    case 14: return (Values){m->b_len, NB, 0};
    case 15: return (Values){m->b_wsum, NB, 0};
    case 17: return (Values){&m->mode_sum, 1, 0};
    default: return (Values){NULL, 0, 0};
    }
}
static Values i64_values(Instance *m, fmi3ValueReference vr) {
    return vr == 16 ? (Values){m->modes, 2, 1} : (Values){NULL, 0, 0};
}

#define ARRAY_ACCESS(NAME, CTYPE, VALUES)                                                                         \
    fmi3Status fmi3Get##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, CTYPE v[], size_t n) { \
        Instance *m = c;                                                                                       \
        size_t at = 0;                                                                                         \
        for (size_t k = 0; k < nvr; ++k) {                                                                     \
            Values src = VALUES(m, vr[k]);                                                                     \
            if (!src.at || at + src.size > n) return fmi3Error;                                                \
            for (size_t i = 0; i < src.size; ++i) v[at++] = ((CTYPE *)src.at)[i];                              \
        }                                                                                                      \
        return at == n ? fmi3OK : fmi3Error;                                                                   \
    }                                                                                                          \
    fmi3Status fmi3Set##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const CTYPE v[],       \
                             size_t n) {                                                                       \
        Instance *m = c;                                                                                       \
        size_t at = 0;                                                                                         \
        for (size_t k = 0; k < nvr; ++k) {                                                                     \
            Values dst = VALUES(m, vr[k]);                                                                     \
            if (!dst.at || !dst.settable || at + dst.size > n) return fmi3Error;                               \
            for (size_t i = 0; i < dst.size; ++i) ((CTYPE *)dst.at)[i] = v[at++];                              \
        }                                                                                                      \
        return at == n ? fmi3OK : fmi3Error;                                                                   \
    }
ARRAY_ACCESS(Float64, fmi3Float64, f64_values)
ARRAY_ACCESS(Int32, fmi3Int32, i32_values)
ARRAY_ACCESS(Int64, fmi3Int64, i64_values)

/* String arrays: s_in (10, settable) and s_out (11); the pointers handed out stay valid until the next call */
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String v[], size_t n) {
    Instance *m = c;
    size_t at = 0;
    for (size_t k = 0; k < nvr; ++k) {
        if ((vr[k] != 10 && vr[k] != 11) || at + NS > n) return fmi3Error;
        for (int i = 0; i < NS; ++i) v[at++] = vr[k] == 10 ? m->s_in_at[i] : m->s_out_at[i];
    }
    return at == n ? fmi3OK : fmi3Error;
}
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String v[],
                         size_t n) {
    Instance *m = c;
    size_t at = 0;
    for (size_t k = 0; k < nvr; ++k) {
        if (vr[k] != 10 || at + NS > n) return fmi3Error;
        for (int i = 0; i < NS; ++i, ++at) {
            const char *text = v[at] ? v[at] : "";
            if (strlen(text) >= TEXT) return fmi3Error;
            strcpy(m->s_in[i], text);
        }
    }
    return at == n ? fmi3OK : fmi3Error;
}

/* Binary arrays: b_in (12, settable) and b_out (13) */
fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[],
                         fmi3Binary v[], size_t n) {
    Instance *m = c;
    size_t at = 0;
    for (size_t k = 0; k < nvr; ++k) {
        if ((vr[k] != 12 && vr[k] != 13) || at + NB > n) return fmi3Error;
        for (int i = 0; i < NB; ++i, ++at) {
            sizes[at] = vr[k] == 12 ? m->b_in_size[i] : m->b_out_size[i];
            v[at] = vr[k] == 12 ? m->b_in[i] : m->b_out[i];
        }
    }
    return at == n ? fmi3OK : fmi3Error;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary v[], size_t n) {
    Instance *m = c;
    size_t at = 0;
    for (size_t k = 0; k < nvr; ++k) {
        if (vr[k] != 12 || at + NB > n) return fmi3Error;
        for (int i = 0; i < NB; ++i, ++at) {
            if (sizes[at] > BIN || (sizes[at] && !v[at])) return fmi3Error;
            if (sizes[at]) memcpy(m->b_in[i], v[at], sizes[at]);
            m->b_in_size[i] = sizes[at];
        }
    }
    return at == n ? fmi3OK : fmi3Error;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Instance *m = instance;
    m->n += 1;
    const double n = (double)m->n;
    m->x_out = m->x_in + n;
    for (int i = 0; i < 3; ++i) m->v_out[i] = m->v_in[i] + (i + 1) * n;
    for (int i = 0; i < 2; ++i) m->w_out[i] = m->w_in[i] + 100 * n;
    for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c) m->m_out[2 * r + c] = (10 * (r + 1) + (c + 1)) * n;
    m->y_out = m->y_in + n;
    for (int i = 0; i < NS; ++i) {
        char upper[TEXT];
        size_t k = 0;
        for (; m->s_in[i][k]; ++k) upper[k] = (char)toupper((unsigned char)m->s_in[i][k]);
        upper[k] = '\0';
        snprintf(m->s_out[i], sizeof m->s_out[i], "%s#%lld", upper, m->n);
    }
    for (int i = 0; i < NB; ++i) {
        int wsum = 0;
        for (size_t k = 0; k < m->b_in_size[i]; ++k) {
            m->b_out[i][k] = (fmi3Byte)(m->b_in[i][k] + m->n);
            wsum += (int)(k + 1) * m->b_in[i][k];
        }
        m->b_out_size[i] = m->b_in_size[i];
        m->b_len[i] = (fmi3Int32)m->b_in_size[i];
        m->b_wsum[i] = wsum;
    }
    m->mode_sum = (fmi3Int32)(m->modes[0] + 10 * m->modes[1]);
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
UNSUPPORTED_ACCESS(UInt32, fmi3UInt32)
UNSUPPORTED_ACCESS(UInt64, fmi3UInt64)
