/* FMI-version independent helpers of the native cargo-cosim FMUs; see cosim.h. The checks and messages here
 * are those of the pythonfmu FMUs (cargo_cosim.fmi.runtime.slave.CargoSlave), so that both implementations
 * refuse the same calls with the same words (tests/fmus/test_native_bad_calls.py runs one table on both). */
#include "cosim.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CV_VARIABLE_TABLE
#include "model_variables.h" /* second inclusion: the table itself */

const char *const CV_LOG_CATEGORIES[3] = {"logStatusError", "logStatusWarning", "logCalls"};

void cv_log(const cv_instance *inst, cv_status status, int category, const char *fmt, ...) {
    char msg[1024];
    va_list ap;
    if (inst == NULL || inst->emit == NULL) return;
    if (category != CV_LOG_ERROR && !(inst->logging_on && (inst->log_mask & (unsigned)category))) return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    const char *cat = category == CV_LOG_ERROR     ? CV_LOG_CATEGORIES[0]
                      : category == CV_LOG_WARNING ? CV_LOG_CATEGORIES[1]
                                                   : CV_LOG_CATEGORIES[2];
    inst->emit(inst, status, cat, msg);
}

const char *cv_repr(double v, char *buf, size_t size) {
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

void cv_set_defaults(cv_data *d) {
    memset(d, 0, sizeof *d);
    for (int vr = 0; vr < CV_N_VARIABLES; ++vr) {
        const cv_variable *var = &CV_VARIABLES[vr];
        if (var->type == CV_REAL) d->v.r[var->slot] = var->start;
        else if (var->type == CV_INTEGER) d->v.i[var->slot] = (int)var->start;
        else d->v.b[var->slot] = var->start != 0.0;
    }
    model_defaults(&d->m);
    d->mode = CV_INSTANTIATED;
    d->outputs_stale = 1;
}

int cv_allowed(const cv_instance *inst, const char *func, unsigned mode_mask) {
    if (inst == NULL) return 0;
    if (!(mode_mask & (1u << inst->d.mode))) {
        static const char *const MODE_NAMES[] = {"instantiated", "initialization mode", "step mode", "terminated",
                                                 "error"};
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s is not allowed in the state '%s'", func,
               MODE_NAMES[inst->d.mode]);
        return 0;
    }
    cv_log(inst, CV_OK, CV_LOG_CALLS, "%s", func);
    return 1;
}

const char *cv_name(unsigned vr) { return vr < CV_N_VARIABLES ? CV_VARIABLES[vr].name : NULL; }

static const char *type_name(cv_type type) {
    return type == CV_REAL ? "Real" : type == CV_INTEGER ? "Integer" : "Boolean";
}

static int known(const cv_instance *inst, const char *func, unsigned vr, cv_type type) {
    if (vr >= CV_N_VARIABLES) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: unknown value reference %u (this FMU has 0..%d)", func, vr,
               CV_N_VARIABLES - 1);
        return 0;
    }
    if (CV_VARIABLES[vr].type != type) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: %s (value reference %u) is a %s variable, not %s", func,
               CV_VARIABLES[vr].name, vr, type_name(CV_VARIABLES[vr].type), type_name(type));
        return 0;
    }
    return 1;
}

int cv_gettable(const cv_instance *inst, const char *func, unsigned vr, cv_type type) {
    return known(inst, func, vr, type);
}

int cv_settable(const cv_instance *inst, const char *func, unsigned vr, cv_type type) {
    if (!known(inst, func, vr, type)) return 0;
    const cv_variable *var = &CV_VARIABLES[vr];
    if (var->causality == CV_OUTPUT) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: %s is an output and cannot be set", func, var->name);
        return 0;
    }
    if (var->causality == CV_CALCULATED_PARAMETER) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: %s is a calculated parameter and cannot be set", func,
               var->name);
        return 0;
    }
    if (var->causality == CV_PARAMETER && !var->tunable && inst->d.mode == CV_STEP) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: %s is a fixed parameter: it can only be set before "
               "the end of initialization", func, var->name);
        return 0;
    }
    return 1;
}

void cv_refresh_outputs(cv_instance *inst) {
    if (inst->d.outputs_stale && (inst->d.mode == CV_STEP || inst->d.mode == CV_TERMINATED)) {
        model_outputs(inst);
        inst->d.outputs_stale = 0;
    }
}

cv_status cv_parameter_error(const cv_instance *inst, const char *name, double value, const char *unit,
                             const char *allowed) {
    char text[40];
    cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: initialization failed: %s = %s%s%s is not allowed: must be %s",
           inst->name, name, cv_repr(value, text, sizeof text), unit[0] ? " " : "", unit, allowed);
    return CV_ERROR_STATUS;
}

/* pythonfmu's repr of a bound: "0.001" for a Real, "2" for an Integer */
static const char *bound_text(cv_type type, double bound, char *buf, size_t size) {
    if (type == CV_INTEGER) {
        snprintf(buf, size, "%d", (int)bound);
        return buf;
    }
    return cv_repr(bound, buf, size);
}

/* CargoSlave._check_declared_ranges: every parameter and input finite and inside its declared [min, max]. */
static int check_declared_ranges(const cv_instance *inst) {
    char low[40], high[40], allowed[96], text[40];
    for (int vr = 0; vr < CV_N_VARIABLES; ++vr) {
        const cv_variable *var = &CV_VARIABLES[vr];
        if (var->causality != CV_PARAMETER && var->causality != CV_INPUT) continue;
        if (var->type == CV_BOOLEAN) continue;
        const double value = var->type == CV_REAL ? inst->d.v.r[var->slot] : (double)inst->d.v.i[var->slot];
        if (var->type == CV_REAL && !isfinite(value)) {
            cv_parameter_error(inst, var->name, value, var->unit, "finite");
            return 0;
        }
        int bad = 0;
        if (var->has_min && var->has_max) {
            bad = !(var->min <= value && value <= var->max);
            snprintf(allowed, sizeof allowed, "in [%s, %s]", bound_text(var->type, var->min, low, sizeof low),
                     bound_text(var->type, var->max, high, sizeof high));
        } else if (var->has_min) {
            bad = !(value >= var->min);
            snprintf(allowed, sizeof allowed, ">= %s", bound_text(var->type, var->min, low, sizeof low));
        } else if (var->has_max) {
            bad = !(value <= var->max);
            snprintf(allowed, sizeof allowed, "<= %s", bound_text(var->type, var->max, high, sizeof high));
        }
        if (bad) {
            if (var->type == CV_INTEGER) {
                snprintf(text, sizeof text, "%d", inst->d.v.i[var->slot]);
                cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR,
                       "%s: initialization failed: %s = %s is not allowed: must be %s", inst->name, var->name, text,
                       allowed);
            } else {
                cv_parameter_error(inst, var->name, value, var->unit, allowed);
            }
            return 0;
        }
    }
    return 1;
}

cv_status cv_exit_initialization(cv_instance *inst) {
    if (!check_declared_ranges(inst) || model_setup(inst) != 0) {
        inst->d.mode = CV_ERROR;
        return CV_ERROR_STATUS;
    }
    inst->d.mode = CV_STEP;
    inst->d.outputs_stale = 1;
    return CV_OK;
}

cv_status cv_do_step(cv_instance *inst, double t, double h) {
    char value[40], time[40];
    for (int vr = 0; vr < CV_N_VARIABLES; ++vr) {
        const cv_variable *var = &CV_VARIABLES[vr];
        if (var->causality != CV_INPUT || var->type != CV_REAL || isfinite(inst->d.v.r[var->slot])) continue;
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR, "%s: input %s = %s at t = %s s is not allowed: must be finite",
               inst->name, var->name, cv_repr(inst->d.v.r[var->slot], value, sizeof value),
               cv_repr(t, time, sizeof time));
        inst->d.mode = CV_ERROR;
        return CV_ERROR_STATUS;
    }
    if (!(h > 0.0) || !isfinite(h) || !isfinite(t)) {
        cv_log(inst, CV_ERROR_STATUS, CV_LOG_ERROR,
               "%s: communication step size = %s s is not allowed: must be > 0 and finite", inst->name,
               cv_repr(h, value, sizeof value));
        inst->d.mode = CV_ERROR;
        return CV_ERROR_STATUS;
    }
    if (model_step(inst, t, h) != 0) {
        inst->d.mode = CV_ERROR;
        return CV_ERROR_STATUS;
    }
    inst->d.time = t + h; /* from the master's grid: never accumulated here */
    inst->d.outputs_stale = 1;
    return CV_OK;
}
