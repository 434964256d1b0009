/*
 * Gain3: a small FMI 3.0 co-simulation FMU for the master's tests (cargo-cosim, tests/) whose arrays are sized by a
 * structural parameter. Written against the FMI 3.0 headers that FMPy ships, as tests/support/Wide3.
 *
 * Model (static, no state): with n the structural parameter (1 <= n <= N_MAX, set in Configuration Mode only),
 *   y[i] = k[i] u[i] + bias      (i = 1..n)
 *   total = sum over i of k[i] u[i]   (a local variable)
 *   m = 4, half = 0.5                  (constant outputs)
 *   label_out[i] = label[i] followed by '!'        (String arrays of n elements)
 *   blob_out[i] = blob[i] with every byte + 1 (mod 256)   (Binary arrays of n elements)
 *   blob_sum[i] = 1000 (bytes of blob[i]) + the sum of its bytes   (Float64[n]: a master records no Binary)
 * Outputs are computed when read, so y has direct feedthrough from u and bias. Defaults (as the modelDescription
 * states for n = 3, and for every element up to N_MAX, so also for the elements a larger n adds): k[i] = i,
 * u[i] = i / 4, bias = 0, label[i] = "L<i>", blob[i] = the one byte i. They are not zero (or empty) so that a
 * master which sets an array whole from wrong values of the elements it does not drive (zeros, empty values)
 * changes the outputs visibly.
 *
 * Value references (modelDescription.xml beside this file):
 *   0 time (Float64)  1 n (UInt64 structural parameter)  2 k (Float64[n] parameter)  3 u (Float64[n] input)
 *   4 y (Float64[n] output)  5 bias (Float64 input)  6 total (Float64 local)  7 m (UInt64 constant output)
 *   8 half (Float64 constant output)  9 label (String[n] input, at most 15 bytes each)  10 label_out (String[n]
 *   output)  11 blob (Binary[n] input, at most 8 bytes each)  12 blob_out (Binary[n] output)  13 blob_sum (Float64[n] output)
 * An array is read and written whole: nValues must be the sum of the sizes of the variables asked for. A longer
 * String or Binary input is refused (fmi3Error), not cut.
 */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#define TOKEN "{9e4b7c21-3f58-4d0a-b6c1-2d8e5f7a9b04}"
#define N_MAX 16
#define TEXT 16 /* bytes of a label, the terminating NUL included */
#define BIN 8   /* bytes of a blob at most */

typedef enum { INSTANTIATED, CONFIGURING, INITIALIZING, STEPPING } Mode;

typedef struct {
    Mode mode;
    double time;
    fmi3UInt64 n;
    fmi3Float64 k[N_MAX], u[N_MAX], y[N_MAX], blob_sum[N_MAX];
    fmi3Float64 bias, total, half;
    char label[N_MAX][TEXT], label_out[N_MAX][TEXT + 1];
    const char *label_at[N_MAX], *label_out_at[N_MAX]; /* the fmi3String pointers fmi3GetString hands out */
    fmi3Byte blob[N_MAX][BIN], blob_out[N_MAX][BIN];
    size_t blob_size[N_MAX];
} Instance;

static void outputs(Instance *m) {
    m->total = 0.0;
    for (fmi3UInt64 i = 0; i < m->n; ++i) {
        m->y[i] = m->k[i] * m->u[i] + m->bias;
        m->total += m->k[i] * m->u[i];
        strcpy(m->label_out[i], m->label[i]);
        strcat(m->label_out[i], "!");
        m->blob_sum[i] = 1000.0 * (double)m->blob_size[i];
        for (size_t b = 0; b < m->blob_size[i]; ++b) {
            m->blob_out[i][b] = (fmi3Byte)(m->blob[i][b] + 1);
            m->blob_sum[i] += m->blob[i][b];
        }
    }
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
    m->mode = INSTANTIATED;
    m->n = 3;
    m->half = 0.5;
    for (int i = 0; i < N_MAX; ++i) {
        m->k[i] = i + 1;
        m->u[i] = 0.25 * (i + 1);
        m->label[i][0] = 'L';
        if (i + 1 < 10) {
            m->label[i][1] = (char)('0' + i + 1);
        } else {
            m->label[i][1] = '1';
            m->label[i][2] = (char)('0' + i + 1 - 10);
        }
        m->label_at[i] = m->label[i];
        m->label_out_at[i] = m->label_out[i];
        m->blob[i][0] = (fmi3Byte)(i + 1);
        m->blob_size[i] = 1;
    }
    outputs(m);
    return m;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

/* Configuration Mode: from Instantiated only; n can be set there and only there */
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    Instance *m = instance;
    if (m->mode != INSTANTIATED) return fmi3Error;
    m->mode = CONFIGURING;
    return fmi3OK;
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    Instance *m = instance;
    if (m->mode != CONFIGURING) return fmi3Error;
    m->mode = INSTANTIATED;
    outputs(m);
    return fmi3OK;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    Instance *m = instance;
    if (m->mode != INSTANTIATED) return fmi3Error;
    m->mode = INITIALIZING;
    m->time = startTime;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Instance *m = instance;
    if (m->mode != INITIALIZING) return fmi3Error;
    m->mode = STEPPING;
    outputs(m);
    return fmi3OK;
}
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }

/* Float64: time (0), k (2, n values), u (3, n), y (4, n), bias (5), total (6), half (8), blob_sum (13, n) */
static fmi3Float64 *f64_values(Instance *m, fmi3ValueReference vr, size_t *size) {
    *size = ((vr >= 2 && vr <= 4) || vr == 13) ? (size_t)m->n : 1;
    switch (vr) {
        case 0: return &m->time;
        case 2: return m->k;
        case 3: return m->u;
        case 4: return m->y;
        case 5: return &m->bias;
        case 6: return &m->total;
        case 8: return &m->half;
        case 13: return m->blob_sum;
        default: return NULL;
    }
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 v[], size_t n) {
    Instance *m = c;
    size_t at = 0, size;
    outputs(m);
    for (size_t j = 0; j < nvr; ++j) {
        fmi3Float64 *src = f64_values(m, vr[j], &size);
        if (!src || at + size > n) return fmi3Error;
        for (size_t i = 0; i < size; ++i) v[at++] = src[i];
    }
    return at == n ? fmi3OK : fmi3Error;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 v[],
                          size_t n) {
    Instance *m = c;
    size_t at = 0, size;
    for (size_t j = 0; j < nvr; ++j) {
        fmi3Float64 *dst = f64_values(m, vr[j], &size);
        int settable = vr[j] == 3 || vr[j] == 5 || (vr[j] == 2 && (m->mode == INSTANTIATED || m->mode == INITIALIZING));
        if (!dst || !settable || m->mode == CONFIGURING || at + size > n) return fmi3Error;
        for (size_t i = 0; i < size; ++i) dst[i] = v[at++];
    }
    return at == n ? fmi3OK : fmi3Error;
}

/* UInt64: n (1), settable in Configuration Mode only, within [1, N_MAX]; m (7), the constant 4 */
fmi3Status fmi3GetUInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 v[], size_t n) {
    Instance *m = c;
    if (n != nvr) return fmi3Error;
    for (size_t j = 0; j < nvr; ++j) {
        if (vr[j] == 1) v[j] = m->n;
        else if (vr[j] == 7) v[j] = 4;
        else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetUInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt64 v[],
                         size_t n) {
    Instance *m = c;
    if (n != nvr) return fmi3Error;
    for (size_t j = 0; j < nvr; ++j) {
        if (vr[j] != 1 || m->mode != CONFIGURING || v[j] < 1 || v[j] > N_MAX) return fmi3Error;
        m->n = v[j];
    }
    return fmi3OK;
}

/* String: label (9, settable, not in Configuration Mode) and label_out (10), n values each; the pointers handed
 * out stay valid until the next call */
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String v[], size_t n) {
    Instance *m = c;
    size_t at = 0;
    outputs(m);
    for (size_t j = 0; j < nvr; ++j) {
        if ((vr[j] != 9 && vr[j] != 10) || at + m->n > n) return fmi3Error;
        for (fmi3UInt64 i = 0; i < m->n; ++i) v[at++] = vr[j] == 9 ? m->label_at[i] : m->label_out_at[i];
    }
    return at == n ? fmi3OK : fmi3Error;
}
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String v[],
                         size_t n) {
    Instance *m = c;
    size_t at = 0;
    for (size_t j = 0; j < nvr; ++j) {
        if (vr[j] != 9 || m->mode == CONFIGURING || at + m->n > n) return fmi3Error;
        for (fmi3UInt64 i = 0; i < m->n; ++i, ++at) {
            const char *text = v[at] ? v[at] : "";
            if (strlen(text) >= TEXT) return fmi3Error;
            strcpy(m->label[i], text);
        }
    }
    return at == n ? fmi3OK : fmi3Error;
}

/* Binary: blob (11, settable, not in Configuration Mode) and blob_out (12), n values each */
fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[], fmi3Binary v[],
                         size_t n) {
    Instance *m = c;
    size_t at = 0;
    outputs(m);
    for (size_t j = 0; j < nvr; ++j) {
        if ((vr[j] != 11 && vr[j] != 12) || at + m->n > n) return fmi3Error;
        for (fmi3UInt64 i = 0; i < m->n; ++i, ++at) {
            sizes[at] = m->blob_size[i];
            v[at] = vr[j] == 11 ? m->blob[i] : m->blob_out[i];
        }
    }
    return at == n ? fmi3OK : fmi3Error;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary v[], size_t n) {
    Instance *m = c;
    size_t at = 0;
    for (size_t j = 0; j < nvr; ++j) {
        if (vr[j] != 11 || m->mode == CONFIGURING || at + m->n > n) return fmi3Error;
        for (fmi3UInt64 i = 0; i < m->n; ++i, ++at) {
            if (sizes[at] > BIN || (sizes[at] && !v[at])) return fmi3Error;
            if (sizes[at]) memcpy(m->blob[i], v[at], sizes[at]);
            m->blob_size[i] = sizes[at];
        }
    }
    return at == n ? fmi3OK : fmi3Error;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Instance *m = instance;
    if (m->mode != STEPPING) return fmi3Error;
    m->time = currentCommunicationPoint + communicationStepSize;
    outputs(m);
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = m->time;
    return fmi3OK;
}

/* everything else: not supported (the model description declares no such capability) */
UNSUPPORTED_ACCESS(Float32, fmi3Float32)
UNSUPPORTED_ACCESS(Int8, fmi3Int8)
UNSUPPORTED_ACCESS(UInt8, fmi3UInt8)
UNSUPPORTED_ACCESS(Int16, fmi3Int16)
UNSUPPORTED_ACCESS(UInt16, fmi3UInt16)
UNSUPPORTED_ACCESS(Boolean, fmi3Boolean)
UNSUPPORTED_ACCESS(Int32, fmi3Int32)
UNSUPPORTED_ACCESS(UInt32, fmi3UInt32)
UNSUPPORTED_ACCESS(Int64, fmi3Int64)
