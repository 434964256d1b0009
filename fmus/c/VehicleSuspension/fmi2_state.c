/* FMU state of the C VehicleSuspension FMU: fmi2Get/Set/FreeFMUstate and (de)serialization.
 * A state is a copy of vs_data (parameters, inputs, model state, time, mode): complete, since the
 * cached discrete matrices are a function of the parameters and are dropped when a restored state changes them. */
#include <string.h>

#include "instance.h"

#define VS_STATE_MAGIC 0x3153564d55464356ULL /* "VCFUMVS1": serialized state of this FMU, layout version 1 */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    vs_instance *inst = (vs_instance *)c;
    if (!vs_allowed(inst, "fmi2GetFMUstate", M_ANY)) return fmi2Error;
    if (FMUstate == NULL) return fmi2Error;
    vs_data *copy = (vs_data *)*FMUstate;
    if (copy == NULL) {
        copy = (vs_data *)vs_alloc(&inst->cb, 1, sizeof(vs_data));
        if (copy == NULL) {
            vs_log(inst, fmi2Error, LOG_ERROR, "fmi2GetFMUstate: out of memory");
            return fmi2Error;
        }
    }
    *copy = inst->d;
    *FMUstate = copy;
    return fmi2OK;
}

static void restore(vs_instance *inst, const vs_data *d) {
    if (memcmp(inst->d.p, d->p, sizeof d->p) != 0) vs_clear_cache(inst); /* cached matrices belong to p */
    inst->d = *d;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    vs_instance *inst = (vs_instance *)c;
    if (!vs_allowed(inst, "fmi2SetFMUstate", M_ANY)) return fmi2Error;
    if (FMUstate == NULL) {
        vs_log(inst, fmi2Error, LOG_ERROR, "fmi2SetFMUstate: the state is NULL");
        return fmi2Error;
    }
    restore(inst, (const vs_data *)FMUstate);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    vs_instance *inst = (vs_instance *)c;
    if (!vs_allowed(inst, "fmi2FreeFMUstate", M_ANY)) return fmi2Error;
    if (FMUstate == NULL) return fmi2OK;
    vs_free(&inst->cb, *FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

/* Serialized layout: uint64 magic, uint64 sizeof(vs_data), then vs_data as bytes (same binary only). */
#define SERIALIZED_SIZE (2 * sizeof(unsigned long long) + sizeof(vs_data))

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    vs_instance *inst = (vs_instance *)c;
    if (!vs_allowed(inst, "fmi2SerializedFMUstateSize", M_ANY)) return fmi2Error;
    if (FMUstate == NULL || size == NULL) return fmi2Error;
    *size = SERIALIZED_SIZE;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    vs_instance *inst = (vs_instance *)c;
    if (!vs_allowed(inst, "fmi2SerializeFMUstate", M_ANY)) return fmi2Error;
    if (FMUstate == NULL || serializedState == NULL || size < SERIALIZED_SIZE) {
        vs_log(inst, fmi2Error, LOG_ERROR, "fmi2SerializeFMUstate: need a buffer of %zu bytes, got %zu",
               (size_t)SERIALIZED_SIZE, size);
        return fmi2Error;
    }
    const unsigned long long header[2] = {VS_STATE_MAGIC, (unsigned long long)sizeof(vs_data)};
    memcpy(serializedState, header, sizeof header);
    memcpy(serializedState + sizeof header, FMUstate, sizeof(vs_data));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    vs_instance *inst = (vs_instance *)c;
    if (!vs_allowed(inst, "fmi2DeSerializeFMUstate", M_ANY)) return fmi2Error;
    unsigned long long header[2] = {0, 0};
    if (serializedState == NULL || FMUstate == NULL || size != SERIALIZED_SIZE) {
        vs_log(inst, fmi2Error, LOG_ERROR, "fmi2DeSerializeFMUstate: expected %zu bytes, got %zu",
               (size_t)SERIALIZED_SIZE, size);
        return fmi2Error;
    }
    memcpy(header, serializedState, sizeof header);
    if (header[0] != VS_STATE_MAGIC || header[1] != sizeof(vs_data)) {
        vs_log(inst, fmi2Error, LOG_ERROR, "fmi2DeSerializeFMUstate: not a state of this FMU (bad header)");
        return fmi2Error;
    }
    vs_data d;
    memcpy(&d, serializedState + sizeof header, sizeof d);
    if ((int)d.mode < MODE_INSTANTIATED || (int)d.mode > MODE_ERROR) {
        vs_log(inst, fmi2Error, LOG_ERROR, "fmi2DeSerializeFMUstate: corrupt state (mode %d)", (int)d.mode);
        return fmi2Error;
    }
    fmi2Status status = fmi2GetFMUstate(c, FMUstate); /* allocates, or reuses *FMUstate */
    if (status != fmi2OK) return status;
    *(vs_data *)*FMUstate = d;
    return fmi2OK;
}