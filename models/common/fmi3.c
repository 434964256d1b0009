/* The FMI 3.0 co-simulation interface of every native cargo-cosim FMU: the standard's functions on top of the
 * version-independent core (cosim.h, cosim.c) and one model (model.c). One file for all models.
 *
 * Float64 / Int32 / Boolean variables with the value references of the FMI 2.0 FMU (both come from the pythonfmu
 * FMU's declarations). Co-simulation only, no event mode, no intermediate update: every function of the FMI 3.0
 * API is exported (a host may look them all up) and the ones this kind of FMU does not provide return
 * fmi3Error with a message saying so. Errors are always logged (category logStatusError). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#include "cosim.h"
#include "fmu_token.h" /* #define CV_TOKEN "{...}": generated from the FMU's content */

#define STATE_MAGIC 0x3353564f43474b43ULL /* serialized state of a cargo-cosim native FMI 3.0 FMU */

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
} host3;

typedef struct {
    cv_instance inst;
    host3 host;
} instance3;

static void emit3(const cv_instance *inst, cv_status status, const char *category, const char *message) {
    const host3 *host = (const host3 *)inst->host;
    if (host == NULL || host->logger == NULL) return;
    host->logger(host->env, (fmi3Status)status, category, message); /* FMI 3.0: plain text, not a format */
}

#define INST(c) ((cv_instance *)(c))

static void *model_alloc3(const cv_instance *inst, size_t size) {
    (void)inst;
    return calloc(1, size);
}
static void model_free3(const cv_instance *inst, void *ptr) {
    (void)inst;
    free(ptr);
}
#define TIME_VR CV_N_VARIABLES /* the independent variable "time" (FMI 3.0 2.4.7), after the contract's */

static fmi3Status unsupported(fmi3Instance c, const char *func, const char *why) {
    cv_log(INST(c), CV_ERROR_STATUS, CV_LOG_ERROR, "%s: not supported by this FMU (%s)", func, why);
    return fmi3Error;
}

/* ---------------------------------------------------------------------------------------------------------- */
/* Common functions                                                                                            */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3SetDebugLogging", CV_M_ANY)) return fmi3Error;
    inst->logging_on = loggingOn ? 1 : 0;
    if (nCategories == 0) {
        inst->log_mask = CV_LOG_ERROR | CV_LOG_WARNING | CV_LOG_CALLS;
        return fmi3OK;
    }
    if (categories == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3SetDebugLogging: categories is NULL");
        return fmi3Error;
    }
    unsigned mask = 0;
    for (size_t i = 0; i < nCategories; ++i) {
        int found = 0;
        for (int k = 0; k < 3; ++k) {
            if (categories[i] != NULL && strcmp(categories[i], CV_LOG_CATEGORIES[k]) == 0) {
                mask |= 1u << k;
                found = 1;
            }
        }
        if (!found) {
            cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR,
                   "fmi3SetDebugLogging: unknown log category '%s' (known: logStatusError, logStatusWarning, "
                   "logCalls)", categories[i] != NULL ? categories[i] : "(null)");
            return fmi3Error;
        }
    }
    inst->log_mask = mask;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    if (logMessage != NULL)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateModelExchange: this FMU implements co-simulation only");
    (void)instanceName;
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage != NULL)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: this FMU implements co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed; (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    instance3 probe; /* for logging before allocation */
    memset(&probe, 0, sizeof probe);
    probe.host.env = instanceEnvironment;
    probe.host.logger = logMessage;
    probe.inst.host = &probe.host;
    probe.inst.emit = emit3;
    probe.inst.name = (char *)(instanceName != NULL ? instanceName : CV_MODEL_NAME);
    if (instanceName == NULL || instanceName[0] == '\0') {
        cv_log(&probe.inst, CV_ERROR_STATUS, CV_LOG_ERROR,
               "fmi3InstantiateCoSimulation: instanceName must be a non-empty string");
        return NULL;
    }
    if (instantiationToken == NULL || strcmp(instantiationToken, CV_TOKEN) != 0) {
        cv_log(&probe.inst, CV_ERROR_STATUS, CV_LOG_ERROR,
               "fmi3InstantiateCoSimulation: instantiationToken '%s' does not match this binary's '%s'",
               instantiationToken != NULL ? instantiationToken : "(null)", CV_TOKEN);
        return NULL;
    }
    if (eventModeUsed) {
        cv_log(&probe.inst, CV_ERROR_STATUS, CV_LOG_ERROR,
               "fmi3InstantiateCoSimulation: eventModeUsed = true is not allowed: this FMU has no event mode "
               "(hasEventMode=\"false\")");
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        cv_log(&probe.inst, CV_ERROR_STATUS, CV_LOG_ERROR,
               "fmi3InstantiateCoSimulation: intermediate variables are not supported "
               "(providesIntermediateUpdate=\"false\")");
        return NULL;
    }
    instance3 *self = (instance3 *)calloc(1, sizeof(instance3));
    if (self == NULL) return NULL;
    self->host = probe.host;
    self->inst.host = &self->host;
    self->inst.emit = emit3;
    self->inst.alloc = model_alloc3;
    self->inst.dealloc = model_free3;
    const size_t len = strlen(instanceName);
    self->inst.name = (char *)malloc(len + 1);
    if (self->inst.name == NULL) {
        free(self);
        return NULL;
    }
    memcpy(self->inst.name, instanceName, len + 1);
    self->inst.logging_on = loggingOn ? 1 : 0;
    self->inst.log_mask = CV_LOG_ERROR | CV_LOG_WARNING;
    cv_set_defaults(&self->inst.d);
    cv_log(&self->inst, CV_OK, CV_LOG_CALLS, "fmi3InstantiateCoSimulation");
    return self;
}

void fmi3FreeInstance(fmi3Instance c) {
    cv_instance *inst = INST(c);
    if (inst == NULL) return;
    model_free(inst);
    free(inst->name);
    free(inst);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    cv_instance *inst = INST(c);
    (void)toleranceDefined;
    (void)tolerance; /* fixed-step models: no tolerance to honour */
    if (!cv_allowed(inst, "fmi3EnterInitializationMode", CV_M_INST)) return fmi3Error;
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        char a[40], b[40];
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3EnterInitializationMode: startTime = %s s, stopTime = %s s: "
               "need a finite startTime <= stopTime", cv_repr(startTime, a, sizeof a), cv_repr(stopTime, b, sizeof b));
        return fmi3Error;
    }
    inst->d.time = startTime;
    inst->d.start_time = startTime;
    inst->d.mode = CV_INIT;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3ExitInitializationMode", CV_M_INIT)) return fmi3Error;
    return (fmi3Status)cv_exit_initialization(inst); /* no event mode: straight to step mode */
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) { return unsupported(c, "fmi3EnterEventMode", "hasEventMode=\"false\""); }

fmi3Status fmi3Terminate(fmi3Instance c) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3Terminate", CV_M_STEP)) return fmi3Error;
    cv_refresh_outputs(inst);
    inst->d.mode = CV_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance c) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3Reset", CV_M_ANY)) return fmi3Error;
    cv_set_defaults(&inst->d);
    return fmi3OK;
}

/* ---------------------------------------------------------------------------------------------------------- */
/* Variable access: scalars only, so nValues must equal nValueReferences                                      */

static int check_arrays(cv_instance *inst, const char *func, const void *vr, size_t nvr, const void *values,
                        size_t nValues) {
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: the value reference or value array is NULL", func);
        return 0;
    }
    if (nValues != nvr) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: nValues = %u != nValueReferences = %u (all variables are "
               "scalars)", func, (unsigned)nValues, (unsigned)nvr);
        return 0;
    }
    return 1;
}

#define SET_MODES (CV_M_INST | CV_M_INIT | CV_M_STEP)

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3GetFloat64", CV_M_ANY)) return fmi3Error;
    if (!check_arrays(inst, "fmi3GetFloat64", vr, nvr, values, nValues)) return fmi3Error;
    cv_refresh_outputs(inst);
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] == TIME_VR) {
            values[i] = inst->d.time;
            continue;
        }
        if (!cv_gettable(inst, "fmi3GetFloat64", vr[i], CV_REAL)) return fmi3Error;
        values[i] = inst->d.v.r[CV_VARIABLES[vr[i]].slot];
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[],
                        size_t nValues) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3GetInt32", CV_M_ANY)) return fmi3Error;
    if (!check_arrays(inst, "fmi3GetInt32", vr, nvr, values, nValues)) return fmi3Error;
    cv_refresh_outputs(inst);
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_gettable(inst, "fmi3GetInt32", vr[i], CV_INTEGER)) return fmi3Error;
        values[i] = inst->d.v.i[CV_VARIABLES[vr[i]].slot];
    }
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean values[],
                          size_t nValues) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3GetBoolean", CV_M_ANY)) return fmi3Error;
    if (!check_arrays(inst, "fmi3GetBoolean", vr, nvr, values, nValues)) return fmi3Error;
    cv_refresh_outputs(inst);
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_gettable(inst, "fmi3GetBoolean", vr[i], CV_BOOLEAN)) return fmi3Error;
        values[i] = inst->d.v.b[CV_VARIABLES[vr[i]].slot] ? fmi3True : fmi3False;
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 values[],
                          size_t nValues) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3SetFloat64", SET_MODES)) return fmi3Error;
    if (!check_arrays(inst, "fmi3SetFloat64", vr, nvr, values, nValues)) return fmi3Error;
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] == TIME_VR) {
            cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3SetFloat64: time is the independent variable and "
                   "cannot be set");
            return fmi3Error;
        }
        if (!cv_settable(inst, "fmi3SetFloat64", vr[i], CV_REAL)) return fmi3Error;
        inst->d.v.r[CV_VARIABLES[vr[i]].slot] = values[i];
    }
    inst->d.outputs_stale = 1;
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3SetInt32", SET_MODES)) return fmi3Error;
    if (!check_arrays(inst, "fmi3SetInt32", vr, nvr, values, nValues)) return fmi3Error;
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_settable(inst, "fmi3SetInt32", vr[i], CV_INTEGER)) return fmi3Error;
        inst->d.v.i[CV_VARIABLES[vr[i]].slot] = values[i];
    }
    inst->d.outputs_stale = 1;
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Boolean values[],
                          size_t nValues) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3SetBoolean", SET_MODES)) return fmi3Error;
    if (!check_arrays(inst, "fmi3SetBoolean", vr, nvr, values, nValues)) return fmi3Error;
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_settable(inst, "fmi3SetBoolean", vr[i], CV_BOOLEAN)) return fmi3Error;
        inst->d.v.b[CV_VARIABLES[vr[i]].slot] = values[i] ? 1 : 0;
    }
    inst->d.outputs_stale = 1;
    return fmi3OK;
}

/* Types this FMU has no variables of: an empty call is fine, anything else names the type. */
#define NO_VARIABLES(func, ctype, qualifier)                                                                      \
    fmi3Status func(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, qualifier ctype values[],          \
                    size_t nValues) {                                                                            \
        cv_instance *inst = INST(c);                                                                             \
        (void)vr; (void)values; (void)nValues;                                                                   \
        if (!cv_allowed(inst, #func, CV_M_ANY)) return fmi3Error;                                                \
        if (nvr == 0) return fmi3OK;                                                                             \
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: this FMU has no variables of this type", #func);        \
        return fmi3Error;                                                                                        \
    }
#define CONST_ const
#define NOTHING_
NO_VARIABLES(fmi3GetFloat32, fmi3Float32, NOTHING_)
NO_VARIABLES(fmi3GetInt8, fmi3Int8, NOTHING_)
NO_VARIABLES(fmi3GetUInt8, fmi3UInt8, NOTHING_)
NO_VARIABLES(fmi3GetInt16, fmi3Int16, NOTHING_)
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16, NOTHING_)
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32, NOTHING_)
NO_VARIABLES(fmi3GetInt64, fmi3Int64, NOTHING_)
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64, NOTHING_)
NO_VARIABLES(fmi3GetString, fmi3String, NOTHING_)
NO_VARIABLES(fmi3SetFloat32, fmi3Float32, CONST_)
NO_VARIABLES(fmi3SetInt8, fmi3Int8, CONST_)
NO_VARIABLES(fmi3SetUInt8, fmi3UInt8, CONST_)
NO_VARIABLES(fmi3SetInt16, fmi3Int16, CONST_)
NO_VARIABLES(fmi3SetUInt16, fmi3UInt16, CONST_)
NO_VARIABLES(fmi3SetUInt32, fmi3UInt32, CONST_)
NO_VARIABLES(fmi3SetInt64, fmi3Int64, CONST_)
NO_VARIABLES(fmi3SetUInt64, fmi3UInt64, CONST_)
NO_VARIABLES(fmi3SetString, fmi3String, CONST_)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    (void)vr; (void)valueSizes; (void)values; (void)nValues;
    if (nvr == 0 && c != NULL) return fmi3OK;
    return unsupported(c, "fmi3GetBinary", "no Binary variables");
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    (void)vr; (void)valueSizes; (void)values; (void)nValues;
    if (nvr == 0 && c != NULL) return fmi3OK;
    return unsupported(c, "fmi3SetBinary", "no Binary variables");
}
fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    (void)vr; (void)values;
    if (nvr == 0 && c != NULL) return fmi3OK;
    return unsupported(c, "fmi3GetClock", "no clocks");
}
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
    (void)vr; (void)values;
    if (nvr == 0 && c != NULL) return fmi3OK;
    return unsupported(c, "fmi3SetClock", "no clocks");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference; (void)nDependencies;
    return unsupported(c, "fmi3GetNumberOfVariableDependencies", "the dependencies are in the modelDescription");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
    (void)dependencyKinds; (void)nDependencies;
    return unsupported(c, "fmi3GetVariableDependencies", "the dependencies are in the modelDescription");
}

/* ---------------------------------------------------------------------------------------------------------- */
/* FMU state: a byte copy of cv_data (complete: the model state is plain data)                                */

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *FMUState) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3GetFMUState", CV_M_ANY)) return fmi3Error;
    if (FMUState == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3GetFMUState: FMUState is NULL");
        return fmi3Error;
    }
    cv_data *copy = (cv_data *)*FMUState;
    if (copy == NULL) {
        copy = (cv_data *)malloc(sizeof(cv_data));
        if (copy == NULL) {
            cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3GetFMUState: out of memory");
            return fmi3Error;
        }
    }
    *copy = inst->d;
    *FMUState = copy;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState FMUState) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3SetFMUState", CV_M_ANY)) return fmi3Error;
    if (FMUState == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3SetFMUState: the state is NULL");
        return fmi3Error;
    }
    inst->d = *(const cv_data *)FMUState;
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *FMUState) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3FreeFMUState", CV_M_ANY)) return fmi3Error;
    if (FMUState == NULL) return fmi3OK;
    free(*FMUState);
    *FMUState = NULL;
    return fmi3OK;
}

#define SERIALIZED_SIZE (2 * sizeof(unsigned long long) + sizeof(cv_data))

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState FMUState, size_t *size) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3SerializedFMUStateSize", CV_M_ANY)) return fmi3Error;
    if (FMUState == NULL || size == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3SerializedFMUStateSize: the state or size is NULL");
        return fmi3Error;
    }
    *size = SERIALIZED_SIZE;
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3SerializeFMUState", CV_M_ANY)) return fmi3Error;
    if (FMUState == NULL || serializedState == NULL || size < SERIALIZED_SIZE) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3SerializeFMUState: need a buffer of %u bytes, got %u",
               (unsigned)SERIALIZED_SIZE, (unsigned)size);
        return fmi3Error;
    }
    const unsigned long long header[2] = {STATE_MAGIC, (unsigned long long)sizeof(cv_data)};
    memcpy(serializedState, header, sizeof header);
    memcpy(serializedState + sizeof header, FMUState, sizeof(cv_data));
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi3DeserializeFMUState", CV_M_ANY)) return fmi3Error;
    unsigned long long header[2] = {0, 0};
    if (serializedState == NULL || FMUState == NULL || size != SERIALIZED_SIZE) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3DeserializeFMUState: expected %u bytes, got %u",
               (unsigned)SERIALIZED_SIZE, (unsigned)size);
        return fmi3Error;
    }
    memcpy(header, serializedState, sizeof header);
    if (header[0] != STATE_MAGIC || header[1] != sizeof(cv_data)) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3DeserializeFMUState: not a state of this FMU (bad header)");
        return fmi3Error;
    }
    cv_data d;
    memcpy(&d, serializedState + sizeof header, sizeof d);
    if ((int)d.mode < CV_INSTANTIATED || (int)d.mode > CV_ERROR) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3DeserializeFMUState: corrupt state (mode %d)", (int)d.mode);
        return fmi3Error;
    }
    fmi3Status status = fmi3GetFMUState(c, FMUState);
    if (status != fmi3OK) return status;
    *(cv_data *)*FMUState = d;
    return fmi3OK;
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return unsupported(c, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives=\"false\"");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return unsupported(c, "fmi3GetAdjointDerivative", "providesAdjointDerivatives=\"false\"");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) {
    return unsupported(c, "fmi3EnterConfigurationMode", "no structural parameters");
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) {
    return unsupported(c, "fmi3ExitConfigurationMode", "no structural parameters");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    (void)vr; (void)nvr; (void)intervals; (void)qualifiers;
    return unsupported(c, "fmi3GetIntervalDecimal", "no clocks");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions; (void)qualifiers;
    return unsupported(c, "fmi3GetIntervalFraction", "no clocks");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[]) {
    (void)vr; (void)nvr; (void)shifts;
    return unsupported(c, "fmi3GetShiftDecimal", "no clocks");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    return unsupported(c, "fmi3GetShiftFraction", "no clocks");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    (void)vr; (void)nvr; (void)intervals;
    return unsupported(c, "fmi3SetIntervalDecimal", "no clocks");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    return unsupported(c, "fmi3SetIntervalFraction", "no clocks");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 shifts[]) {
    (void)vr; (void)nvr; (void)shifts;
    return unsupported(c, "fmi3SetShiftDecimal", "no clocks");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    return unsupported(c, "fmi3SetShiftFraction", "no clocks");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) {
    return unsupported(c, "fmi3EvaluateDiscreteStates", "hasEventMode=\"false\"");
}
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate; (void)terminateSimulation; (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged; (void)nextEventTimeDefined; (void)nextEventTime;
    return unsupported(c, "fmi3UpdateDiscreteStates", "hasEventMode=\"false\"");
}

/* ---------------------------------------------------------------------------------------------------------- */
/* Model exchange and scheduled execution: not this FMU's interfaces                                           */

#define ME_ONLY "co-simulation only"
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return unsupported(c, "fmi3EnterContinuousTimeMode", ME_ONLY); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint; (void)enterEventMode; (void)terminateSimulation;
    return unsupported(c, "fmi3CompletedIntegratorStep", ME_ONLY);
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) {
    (void)time;
    return unsupported(c, "fmi3SetTime", ME_ONLY);
}
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 continuousStates[], size_t nContinuousStates) {
    (void)continuousStates; (void)nContinuousStates;
    return unsupported(c, "fmi3SetContinuousStates", ME_ONLY);
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 derivatives[], size_t nContinuousStates) {
    (void)derivatives; (void)nContinuousStates;
    return unsupported(c, "fmi3GetContinuousStateDerivatives", ME_ONLY);
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    (void)eventIndicators; (void)nEventIndicators;
    return unsupported(c, "fmi3GetEventIndicators", ME_ONLY);
}
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    (void)continuousStates; (void)nContinuousStates;
    return unsupported(c, "fmi3GetContinuousStates", ME_ONLY);
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t nContinuousStates) {
    (void)nominals; (void)nContinuousStates;
    return unsupported(c, "fmi3GetNominalsOfContinuousStates", ME_ONLY);
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *nEventIndicators) {
    (void)nEventIndicators;
    return unsupported(c, "fmi3GetNumberOfEventIndicators", ME_ONLY);
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *nContinuousStates) {
    (void)nContinuousStates;
    return unsupported(c, "fmi3GetNumberOfContinuousStates", ME_ONLY);
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clockReference, fmi3Float64 activationTime) {
    (void)clockReference; (void)activationTime;
    return unsupported(c, "fmi3ActivateModelPartition", ME_ONLY);
}

/* ---------------------------------------------------------------------------------------------------------- */
/* Co-simulation                                                                                               */

fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    return unsupported(c, "fmi3EnterStepMode", "no event mode: step mode follows fmi3ExitInitializationMode");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    (void)vr; (void)orders; (void)values; (void)nValues;
    if (nvr == 0 && c != NULL) return fmi3OK;
    return unsupported(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder=\"0\"");
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    cv_instance *inst = INST(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!cv_allowed(inst, "fmi3DoStep", CV_M_STEP)) return fmi3Error;
    if (eventHandlingNeeded == NULL || terminateSimulation == NULL || earlyReturn == NULL ||
        lastSuccessfulTime == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi3DoStep: an output argument is NULL");
        return fmi3Error;
    }
    const fmi3Status status = (fmi3Status)cv_do_step(inst, currentCommunicationPoint, communicationStepSize);
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = inst->d.time;
    return status;
}
