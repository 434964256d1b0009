/*
 * StringCounter: a small FMI 2.0 co-simulation FMU for the master's third-party-style tests (cargo-cosim, tests/).
 *
 * Written against the FMI 2.0 headers that FMPy ships, in the spirit of the Modelica Reference FMUs: it ends the
 * simulation the FMI 2.0 way (fmi2DoStep returns fmi2Discard, fmi2GetBooleanStatus(fmi2Terminated) is true,
 * fmi2GetRealStatus(fmi2LastSuccessfulTime) says where the state stopped, FMI 2.0.4 section 4.2.3) and has
 * Real, Integer, Boolean, String and Enumeration variables.
 *
 * Model, per doStep(t, h):
 *   count' = count + k_in; when count' >= n_stop the step stops at t + h/2 (an "event" halfway)
 *   y      = (gain u + 1) t + count'     (t the step's start: a function of the communication points only, so
 *                                         hosts whose h differ by an ulp, t_k+1 - t_k against a constant h,
 *                                         compute the same y)
 *   even   = (count' is even) != b_in
 *   phase  = 1 + count' mod 3            (Enumeration Phase: low = 1, mid = 2, high = 3)
 *   s_out  = "<label> <count'> <s_in>"   (label and s_in cut to 100 bytes each)
 * The outputs are computed in doStep and at exitInitializationMode only (no direct feedthrough).
 *
 * Value references (modelDescription.xml beside this file):
 *   Real     0 gain (parameter), 1 u (input), 2 y (output)
 *   Integer  0 n_stop (parameter), 1 k_in (input), 2 count (output), 3 phase (output, Enumeration)
 *   Boolean  0 b_in (input), 1 even (output)
 *   String   0 label (parameter), 1 s_in (input), 2 s_out (output)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define GUID "{6f1c1b58-3b0e-4d6e-9a53-5c0f1e2d7a41}"
#define TEXT 256

typedef struct {
    fmi2CallbackFunctions cb;
    fmi2String name;
    fmi2Real r[3];
    fmi2Integer i[4];
    fmi2Boolean b[2];
    char s[3][TEXT];
    const char *s_ptr[3];
    fmi2Real time;
    fmi2Boolean terminated;
} Instance;

static void outputs(Instance *m) {
    fmi2Integer count = m->i[2];
    m->b[1] = ((count % 2 == 0) != (m->b[0] != 0)) ? fmi2True : fmi2False;
    m->i[3] = 1 + count % 3;
    snprintf(m->s[2], TEXT, "%.100s %d %.100s", m->s[0], (int)count, m->s[1]);
}

static void copy_text(char *dst, const char *src) {
    snprintf(dst, TEXT, "%s", src ? src : "");
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)location; (void)visible; (void)logging;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) return NULL;
    Instance *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    if (cb) m->cb = *cb;
    m->name = name;
    m->r[0] = 2.0; m->r[1] = 0.5; m->r[2] = 0.0;
    m->i[0] = 20; m->i[1] = 1; m->i[2] = 0; m->i[3] = 1;
    m->b[0] = fmi2False; m->b[1] = fmi2True;
    copy_text(m->s[0], "step");
    copy_text(m->s[1], "none");
    for (int k = 0; k < 3; ++k) m->s_ptr[k] = m->s[k];
    outputs(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
    ((Instance *)c)->time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { outputs((Instance *)c); return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { (void)c; return fmi2Error; }

#define CHECK_VR(vr, n) do { if ((vr) >= (n)) return fmi2Error; } while (0)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Instance *m = c;
    for (size_t k = 0; k < n; ++k) { CHECK_VR(vr[k], 3); v[k] = m->r[vr[k]]; }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Instance *m = c;
    for (size_t k = 0; k < n; ++k) { CHECK_VR(vr[k], 4); v[k] = m->i[vr[k]]; }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Instance *m = c;
    for (size_t k = 0; k < n; ++k) { CHECK_VR(vr[k], 2); v[k] = m->b[vr[k]]; }
    return fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    Instance *m = c;
    for (size_t k = 0; k < n; ++k) { CHECK_VR(vr[k], 3); v[k] = m->s_ptr[vr[k]]; }
    return fmi2OK;
}
/* setting an output is not allowed (FMI 2.0.4 section 2.2.7): vr 2 (y, count, s_out) and Integer 3 are refused */
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Instance *m = c;
    for (size_t k = 0; k < n; ++k) { CHECK_VR(vr[k], 2); m->r[vr[k]] = v[k]; }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Instance *m = c;
    for (size_t k = 0; k < n; ++k) { CHECK_VR(vr[k], 2); m->i[vr[k]] = v[k]; }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Instance *m = c;
    for (size_t k = 0; k < n; ++k) { CHECK_VR(vr[k], 1); m->b[vr[k]] = v[k]; }
    return fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    Instance *m = c;
    for (size_t k = 0; k < n; ++k) { CHECK_VR(vr[k], 2); copy_text(m->s[vr[k]], v[k]); }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Instance *m = c;
    (void)no_prior;
    if (m->terminated) return fmi2Error;  /* stepping after the end: an error (the master must not do it) */
    fmi2Integer next = m->i[2] + m->i[1];
    int ends = next >= m->i[0];
    m->r[2] = (m->r[0] * m->r[1] + 1.0) * t + (fmi2Real)next;
    m->i[2] = next;
    m->time = ends ? t + 0.5 * h : t + h;
    outputs(m);
    if (ends) {
        m->terminated = fmi2True;
        if (m->cb.logger)
            m->cb.logger(m->cb.componentEnvironment, m->name, fmi2OK, "logEvents", "count %d reached n_stop",
                         (int)next);
        return fmi2Discard;
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) {
    (void)c; (void)s; (void)v;
    return fmi2Discard;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Instance *)c)->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) {
    (void)c; (void)s; (void)v;
    return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    if (s != fmi2Terminated) return fmi2Discard;
    *v = ((Instance *)c)->terminated;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) {
    (void)c; (void)s; (void)v;
    return fmi2Discard;
}

/* not supported (canGetAndSetFMUstate etc. are false in the model description) */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)c; (void)s; (void)n;
    return fmi2Error;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)c; (void)s; (void)b; (void)n;
    return fmi2Error;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)c; (void)b; (void)n; (void)s;
    return fmi2Error;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                        fmi2Real df[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)df;
    return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}
