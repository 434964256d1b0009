/* The FMI 2.0 co-simulation interface of every native cargo-cosim FMU: the standard's functions on top of the
 * version-independent core (cosim.h, cosim.c) and one model (model.c). One file for all models.
 *
 * Errors are always passed to the host's logger (category logStatusError), whatever loggingOn says, so that a
 * host that reports fmi2Error can say why; warnings and call traces only when logging is on. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include "cosim.h"
#include "fmu_token.h" /* #define CV_TOKEN "{...}": generated from the FMU's content */

#define STATE_MAGIC 0x3253564f43474b43ULL /* serialized state of a cargo-cosim native FMI 2.0 FMU */

typedef struct {
    fmi2CallbackFunctions cb;
} host2;

static void emit2(const cv_instance *inst, cv_status status, const char *category, const char *message) {
    const host2 *host = (const host2 *)inst->host;
    char escaped[2048];
    size_t j = 0;
    if (host == NULL || host->cb.logger == NULL) return;
    for (size_t i = 0; message[i] != '\0' && j + 2 < sizeof escaped; ++i) { /* the message is a printf format */
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    host->cb.logger(host->cb.componentEnvironment, inst->name, (fmi2Status)status, category, escaped);
}

static void *alloc2(const fmi2CallbackFunctions *cb, size_t n, size_t size) {
    return cb->allocateMemory != NULL ? cb->allocateMemory(n, size) : NULL;
}

static void free2(const fmi2CallbackFunctions *cb, void *ptr) {
    if (ptr != NULL && cb->freeMemory != NULL) cb->freeMemory(ptr);
}

static void *model_alloc2(const cv_instance *inst, size_t size);
static void model_free2(const cv_instance *inst, void *ptr);

/* the instance and its host data in one allocation */
typedef struct {
    cv_instance inst;
    host2 host;
} instance2;

#define INST(c) ((cv_instance *)(c))
#define CB(inst) (&((host2 *)(inst)->host)->cb)

static void *model_alloc2(const cv_instance *inst, size_t size) { return alloc2(CB(inst), 1, size); }
static void model_free2(const cv_instance *inst, void *ptr) { free2(CB(inst), ptr); }

/* ---------------------------------------------------------------------------------------------------------- */
/* Common functions                                                                                            */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2SetDebugLogging", CV_M_ANY)) return fmi2Error;
    inst->logging_on = loggingOn ? 1 : 0;
    if (nCategories == 0) {
        inst->log_mask = CV_LOG_ERROR | CV_LOG_WARNING | CV_LOG_CALLS;
        return fmi2OK;
    }
    if (categories == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2SetDebugLogging: categories is NULL");
        return fmi2Error;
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
                   "fmi2SetDebugLogging: unknown log category '%s' (known: logStatusError, logStatusWarning, "
                   "logCalls)", categories[i] != NULL ? categories[i] : "(null)");
            return fmi2Error;
        }
    }
    inst->log_mask = mask;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL) return NULL; /* no logger to say why: the host gets NULL */
    instance2 probe; /* for logging before allocation */
    memset(&probe, 0, sizeof probe);
    probe.host.cb = *functions;
    probe.inst.host = &probe.host;
    probe.inst.emit = emit2;
    probe.inst.name = (char *)(instanceName != NULL ? instanceName : CV_MODEL_NAME);
    if (functions->allocateMemory == NULL || functions->freeMemory == NULL) {
        cv_log(&probe.inst, CV_ERROR_STATUS, CV_LOG_ERROR,
               "fmi2Instantiate: the callbacks allocateMemory and freeMemory must not be NULL (FMI 2.0 2.1.5)");
        return NULL;
    }
    if (instanceName == NULL || instanceName[0] == '\0') {
        cv_log(&probe.inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2Instantiate: instanceName must be a non-empty string");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        cv_log(&probe.inst, CV_ERROR_STATUS, CV_LOG_ERROR,
               "fmi2Instantiate: fmuType %d is not supported: this FMU implements co-simulation only", (int)fmuType);
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, CV_TOKEN) != 0) {
        cv_log(&probe.inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2Instantiate: GUID '%s' does not match this binary's '%s'",
               fmuGUID != NULL ? fmuGUID : "(null)", CV_TOKEN);
        return NULL;
    }
    instance2 *self = (instance2 *)alloc2(functions, 1, sizeof(instance2));
    if (self == NULL) return NULL;
    memset(self, 0, sizeof *self);
    self->host.cb = *functions;
    self->inst.host = &self->host;
    self->inst.emit = emit2;
    self->inst.alloc = model_alloc2;
    self->inst.dealloc = model_free2;
    const size_t len = strlen(instanceName);
    self->inst.name = (char *)alloc2(functions, len + 1, 1);
    if (self->inst.name == NULL) {
        free2(functions, self);
        return NULL;
    }
    memcpy(self->inst.name, instanceName, len + 1);
    self->inst.logging_on = loggingOn ? 1 : 0;
    self->inst.log_mask = CV_LOG_ERROR | CV_LOG_WARNING;
    cv_set_defaults(&self->inst.d);
    cv_log(&self->inst, CV_OK, CV_LOG_CALLS, "fmi2Instantiate");
    return self;
}

void fmi2FreeInstance(fmi2Component c) {
    cv_instance *inst = INST(c);
    if (inst == NULL) return;
    fmi2CallbackFunctions cb = *CB(inst);
    model_free(inst);
    free2(&cb, inst->name);
    free2(&cb, inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    cv_instance *inst = INST(c);
    (void)toleranceDefined;
    (void)tolerance; /* fixed-step models: no tolerance to honour */
    if (!cv_allowed(inst, "fmi2SetupExperiment", CV_M_INST)) return fmi2Error;
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        char a[40], b[40];
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2SetupExperiment: startTime = %s s, stopTime = %s s: need a "
               "finite startTime <= stopTime", cv_repr(startTime, a, sizeof a), cv_repr(stopTime, b, sizeof b));
        return fmi2Error;
    }
    inst->d.time = startTime;
    inst->d.start_time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2EnterInitializationMode", CV_M_INST)) return fmi2Error;
    inst->d.mode = CV_INIT;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2ExitInitializationMode", CV_M_INIT)) return fmi2Error;
    return (fmi2Status)cv_exit_initialization(inst);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2Terminate", CV_M_STEP)) return fmi2Error;
    cv_refresh_outputs(inst); /* the final values stay readable */
    inst->d.mode = CV_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2Reset", CV_M_ANY)) return fmi2Error;
    cv_set_defaults(&inst->d);
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------------------------- */
/* Variable access                                                                                             */

#define CHECK_ARRAYS(func)                                                                                       \
    if (nvr > 0 && (vr == NULL || value == NULL)) {                                                              \
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: the value reference or value array is NULL", func);     \
        return fmi2Error;                                                                                        \
    }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2GetReal", CV_M_ANY)) return fmi2Error;
    CHECK_ARRAYS("fmi2GetReal")
    cv_refresh_outputs(inst);
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_gettable(inst, "fmi2GetReal", vr[i], CV_REAL)) return fmi2Error;
        value[i] = inst->d.v.r[CV_VARIABLES[vr[i]].slot];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2GetInteger", CV_M_ANY)) return fmi2Error;
    CHECK_ARRAYS("fmi2GetInteger")
    cv_refresh_outputs(inst);
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_gettable(inst, "fmi2GetInteger", vr[i], CV_INTEGER)) return fmi2Error;
        value[i] = inst->d.v.i[CV_VARIABLES[vr[i]].slot];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2GetBoolean", CV_M_ANY)) return fmi2Error;
    CHECK_ARRAYS("fmi2GetBoolean")
    cv_refresh_outputs(inst);
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_gettable(inst, "fmi2GetBoolean", vr[i], CV_BOOLEAN)) return fmi2Error;
        value[i] = inst->d.v.b[CV_VARIABLES[vr[i]].slot] ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    cv_instance *inst = INST(c);
    (void)vr;
    (void)value;
    if (!cv_allowed(inst, "fmi2GetString", CV_M_ANY)) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2GetString: this FMU has no String variables");
    return fmi2Error;
}

#define SET_MODES (CV_M_INST | CV_M_INIT | CV_M_STEP)

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2SetReal", SET_MODES)) return fmi2Error;
    CHECK_ARRAYS("fmi2SetReal")
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_settable(inst, "fmi2SetReal", vr[i], CV_REAL)) return fmi2Error;
        inst->d.v.r[CV_VARIABLES[vr[i]].slot] = value[i]; /* ranges are checked where the value is used */
    }
    inst->d.outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2SetInteger", SET_MODES)) return fmi2Error;
    CHECK_ARRAYS("fmi2SetInteger")
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_settable(inst, "fmi2SetInteger", vr[i], CV_INTEGER)) return fmi2Error;
        inst->d.v.i[CV_VARIABLES[vr[i]].slot] = value[i];
    }
    inst->d.outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2SetBoolean", SET_MODES)) return fmi2Error;
    CHECK_ARRAYS("fmi2SetBoolean")
    for (size_t i = 0; i < nvr; ++i) {
        if (!cv_settable(inst, "fmi2SetBoolean", vr[i], CV_BOOLEAN)) return fmi2Error;
        inst->d.v.b[CV_VARIABLES[vr[i]].slot] = value[i] ? 1 : 0;
    }
    inst->d.outputs_stale = 1;
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    cv_instance *inst = INST(c);
    (void)vr;
    (void)value;
    if (!cv_allowed(inst, "fmi2SetString", SET_MODES)) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2SetString: this FMU has no String variables");
    return fmi2Error;
}

/* ---------------------------------------------------------------------------------------------------------- */
/* FMU state: a byte copy of cv_data (complete: the model state is plain data)                                */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2GetFMUstate", CV_M_ANY)) return fmi2Error;
    if (FMUstate == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2GetFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    cv_data *copy = (cv_data *)*FMUstate;
    if (copy == NULL) {
        copy = (cv_data *)alloc2(CB(inst), 1, sizeof(cv_data));
        if (copy == NULL) {
            cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2GetFMUstate: out of memory");
            return fmi2Error;
        }
    }
    *copy = inst->d;
    *FMUstate = copy;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2SetFMUstate", CV_M_ANY)) return fmi2Error;
    if (FMUstate == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2SetFMUstate: the state is NULL");
        return fmi2Error;
    }
    inst->d = *(const cv_data *)FMUstate;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2FreeFMUstate", CV_M_ANY)) return fmi2Error;
    if (FMUstate == NULL) return fmi2OK;
    free2(CB(inst), *FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

/* Serialized layout: uint64 magic, uint64 sizeof(cv_data), then cv_data as bytes (same binary only). */
#define SERIALIZED_SIZE (2 * sizeof(unsigned long long) + sizeof(cv_data))

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2SerializedFMUstateSize", CV_M_ANY)) return fmi2Error;
    if (FMUstate == NULL || size == NULL) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2SerializedFMUstateSize: the state or size is NULL");
        return fmi2Error;
    }
    *size = SERIALIZED_SIZE;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2SerializeFMUstate", CV_M_ANY)) return fmi2Error;
    if (FMUstate == NULL || serializedState == NULL || size < SERIALIZED_SIZE) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2SerializeFMUstate: need a buffer of %u bytes, got %u",
               (unsigned)SERIALIZED_SIZE, (unsigned)size);
        return fmi2Error;
    }
    const unsigned long long header[2] = {STATE_MAGIC, (unsigned long long)sizeof(cv_data)};
    memcpy(serializedState, header, sizeof header);
    memcpy(serializedState + sizeof header, FMUstate, sizeof(cv_data));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    cv_instance *inst = INST(c);
    if (!cv_allowed(inst, "fmi2DeSerializeFMUstate", CV_M_ANY)) return fmi2Error;
    unsigned long long header[2] = {0, 0};
    if (serializedState == NULL || FMUstate == NULL || size != SERIALIZED_SIZE) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2DeSerializeFMUstate: expected %u bytes, got %u",
               (unsigned)SERIALIZED_SIZE, (unsigned)size);
        return fmi2Error;
    }
    memcpy(header, serializedState, sizeof header);
    if (header[0] != STATE_MAGIC || header[1] != sizeof(cv_data)) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2DeSerializeFMUstate: not a state of this FMU (bad header)");
        return fmi2Error;
    }
    cv_data d;
    memcpy(&d, serializedState + sizeof header, sizeof d);
    if ((int)d.mode < CV_INSTANTIATED || (int)d.mode > CV_ERROR) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "fmi2DeSerializeFMUstate: corrupt state (mode %d)", (int)d.mode);
        return fmi2Error;
    }
    fmi2Status status = fmi2GetFMUstate(c, FMUstate); /* allocates, or reuses *FMUstate */
    if (status != fmi2OK) return status;
    *(cv_data *)*FMUstate = d;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    cv_log(INST(c), CV_ERROR_STATUS, CV_LOG_ERROR,
           "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=\"false\")");
    return fmi2Error;
}

/* ---------------------------------------------------------------------------------------------------------- */
/* Co-simulation                                                                                               */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)order; (void)value;
    cv_instance *inst = INST(c);
    if (inst == NULL) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR,
           "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=\"false\")");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)order; (void)value;
    cv_instance *inst = INST(c);
    if (inst == NULL) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR,
           "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=\"0\")");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    cv_instance *inst = INST(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!cv_allowed(inst, "fmi2DoStep", CV_M_STEP)) return fmi2Error;
    return (fmi2Status)cv_do_step(inst, currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    cv_log(INST(c), CV_ERROR_STATUS, CV_LOG_ERROR,
           "fmi2CancelStep: steps are synchronous (canRunAsynchronuously=\"false\")");
    return fmi2Error;
}

static fmi2Status no_status(fmi2Component c, const char *func) {
    cv_log(INST(c), CV_DISCARD, CV_LOG_ERROR, "%s: no asynchronous status to report", func);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    cv_instance *inst = INST(c);
    if (s == fmi2LastSuccessfulTime && inst != NULL && value != NULL) {
        *value = inst->d.time;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetRealStatus");
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetBooleanStatus");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStringStatus");
}
