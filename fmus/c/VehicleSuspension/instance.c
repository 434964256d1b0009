/* Helpers shared by the FMI functions of the C VehicleSuspension FMU: logging, memory, state checks. */
#include "instance.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const LOG_CATEGORIES[3] = {"logStatusError", "logStatusWarning", "logCalls"};

void vs_log(const vs_instance *inst, fmi2Status status, int category, const char *fmt, ...) {
    char msg[512], escaped[1024];
    va_list ap;
    if (inst->cb.logger == NULL) return;
    if (category != LOG_ERROR && !(inst->logging_on && (inst->log_mask & (unsigned)category))) return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    /* The logger's message is a printf format in FMI 2.0: escape any '%'. */
    size_t j = 0;
    for (size_t i = 0; msg[i] != '\0' && j + 2 < sizeof escaped; ++i) {
        if (msg[i] == '%') escaped[j++] = '%';
        escaped[j++] = msg[i];
    }
    escaped[j] = '\0';
    const char *cat = category == LOG_ERROR ? LOG_CATEGORIES[0] : category == LOG_WARNING ? LOG_CATEGORIES[1]
                                                                                           : LOG_CATEGORIES[2];
    inst->cb.logger(inst->cb.componentEnvironment, inst->name, status, cat, escaped);
}

void *vs_alloc(const fmi2CallbackFunctions *cb, size_t n, size_t size) {
    return cb->allocateMemory != NULL ? cb->allocateMemory(n, size) : calloc(n, size);
}

void vs_free(const fmi2CallbackFunctions *cb, void *ptr) {
    if (ptr == NULL) return;
    if (cb->freeMemory != NULL) cb->freeMemory(ptr);
    else free(ptr);
}

/* Common entry check: a non-NULL instance in one of the allowed modes. */
int vs_allowed(const vs_instance *inst, const char *func, unsigned mode_mask) {
    if (inst == NULL) return 0;
    if (!(mode_mask & (1u << inst->d.mode))) {
        static const char *const MODE_NAMES[] = {"instantiated", "initialization mode", "step mode", "terminated",
                                                 "error"};
        vs_log(inst, fmi2Error, LOG_ERROR, "%s is not allowed in the state '%s'", func, MODE_NAMES[inst->d.mode]);
        return 0;
    }
    vs_log(inst, fmi2OK, LOG_CALLS, "%s", func);
    return 1;
}

const char *vs_repr(double v, char *buf, size_t size) {
    if (isnan(v)) {
        snprintf(buf, size, "nan");
        return buf;
    }
    if (isinf(v)) {
        snprintf(buf, size, v > 0 ? "inf" : "-inf");
        return buf;
    }
    int digits = 1;
    for (; digits < 17; ++digits) { /* shortest round trip, as Python's repr */
        snprintf(buf, size, "%.*e", digits - 1, v);
        if (strtod(buf, NULL) == v) break;
    }
    const int exponent = v == 0.0 ? 0 : (int)floor(log10(fabs(strtod(buf, NULL))));
    if (exponent >= -4 && exponent < 16) { /* Python's repr: fixed notation in this range, with a '.' */
        const int decimals = digits - 1 - exponent > 0 ? digits - 1 - exponent : 0;
        snprintf(buf, size, "%.*f", decimals, v);
        if (strchr(buf, '.') == NULL && strlen(buf) + 2 < size) strcat(buf, ".0");
    } /* else keep %e, which writes the exponent as Python does: 1e-05, 1.5e+16 */
    return buf;
}

void vs_clear_cache(vs_instance *inst) {
    inst->n_cache = 0;
    inst->next_cache = 0;
}
