/*
 * cargo-cosim's FMI 2.0 co-simulation binary for Python FMUs (cargo_fmi2.h): binaries/linux64/<id>.so.
 *
 * What an FMI call does: take the GIL, call the model's method (the declared interface, cargo_fmi2.h), convert
 * the values, forward what the model logged, release the GIL, return the status. In order of the FMI calls:
 *
 *  - fmi2Instantiate checks the GUID against the FMU's own (compiled in by the build, FMI 2.0.4 section 2.1.5),
 *    makes Python usable (python_embed.c), imports the model module (compiled in; it lives in resources/,
 *    which is on sys.path only for that import), and calls <ModelClass>.fmi2_instantiate(instance name,
 *    resources folder, visible). A failure returns NULL and says why and how to fix it on the host's logger
 *    (fmi2Fatal) and on stderr: ecos 0.7.2 shows FMU messages only at debug level, wraps the NULL in a handle of
 *    its own and ignores every status, so it then calls the FMU with a NULL instance (undefined in FMI 2.0) and
 *    would write the zeros of its buffers as results with exit status 0. Such a call ends the process instead
 *    (message on stderr, _exit(1)); hosts that honour the NULL never get that far.
 *  - Statuses. The model never raises on bad input: it logs the problem with fmi2Error (naming variable, value
 *    and allowed range) and, in do_step, returns False. A call returns the worst of its own status and of what
 *    was logged during it (an error logged makes fmi2Error, a warning with an OK call fmi2Warning); a do_step
 *    that returned False without logging an error is fmi2Discard. A Python exception (a bug) is logged with
 *    its type and text and gives fmi2Error; the instance lives on. Only an fmi2Fatal logged by the model, or a
 *    failed fmi2Reset (no model left), makes the instance dead: later calls return fmi2Error without calling
 *    Python, fmi2FreeInstance still releases everything.
 *  - Logging. Every message of status >= fmi2Warning reaches the host's logger; fmi2OK messages only when the
 *    host asked for debug logging (fmi2Instantiate's loggingOn, fmi2SetDebugLogging), and then only of the
 *    categories it named, if it named any. The message is the format argument of the FMI logger (hosts that do
 *    not format, such as FMPy, print it as is) with every '%' doubled, so that hosts that do format print the
 *    text unchanged and never read a Python '%' as a directive.
 *  - fmi2Get/fmi2Set of Real, Integer and Boolean: per value-reference array seen, the model hands out once a
 *    callable bound to that array's access plan (fmi2_reader/fmi2_writer); it is kept in a small table, and
 *    arrays beyond the table go to get_real/set_real (and so on). Strings go to get_string/set_string; the
 *    returned strings stay valid until the next fmi2GetString of the instance or its fmi2FreeInstance.
 *  - fmi2DoStep: do_step(t, h); fmi2GetRealStatus(fmi2LastSuccessfulTime) answers t + h after a successful
 *    step, t after a refused one (NaN before the first step).
 *  - FMU state: fmi2GetFMUstate keeps the Python object fmi2_get_state() returns as the opaque fmi2FMUstate (a
 *    state passed in is freed first: FMI says it is overwritten); fmi2FreeFMUstate drops it; serialization
 *    goes through fmi2_state_to_bytes / fmi2_state_from_bytes.
 *  - fmi2Reset builds a new model object the same way as fmi2Instantiate (back to the start values).
 *
 * Instances are independent (FMI allows one instance per thread): all state is in the Instance below, Python
 * is serialized by the GIL, and the one process-wide thing, the interpreter, is python_embed.c's.
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cargo_fmi2.h"
#include "fmi2Functions.h"

#if !defined(CARGO_COSIM_GUID) || !defined(CARGO_COSIM_MODEL_MODULE) || !defined(CARGO_COSIM_MODEL_IDENTIFIER)
#error "compile with -DCARGO_COSIM_GUID=... -DCARGO_COSIM_MODEL_MODULE=... -DCARGO_COSIM_MODEL_IDENTIFIER=..."
#endif

#define MAX_CATEGORIES 16
#define MAX_BOUND 32 /* a host reads and writes a handful of arrays per instance; beyond that: the methods */

enum {
#define METHOD_INDEX(field, name) M_##field,
    CARGO_FMI2_METHODS(METHOD_INDEX)
#undef METHOD_INDEX
    M_COUNT
};
static const char *const METHOD_NAMES[M_COUNT] = {
#define METHOD_NAME(field, name) name,
    CARGO_FMI2_METHODS(METHOD_NAME)
#undef METHOD_NAME
};
static const int GET_METHOD[3] = {M_get_real, M_get_integer, M_get_boolean};
static const int SET_METHOD[3] = {M_set_real, M_set_integer, M_set_boolean};

/* A value-reference array seen before, with the model's callable bound to its plan (NULL: use the method). */
typedef struct {
    int set, kind;
    size_t nvr;
    unsigned int *vr;
    PyObject *fn;
} Bound;

typedef struct {
    fmi2CallbackFunctions host;
    char *instance_name;
    char *resources;          /* the resources folder (a path, from fmuResourceLocation) */
    int visible;
    int host_logging;
    size_t n_categories;
    char *categories[MAX_CATEGORIES];
    fmi2Status worst;         /* the worst status logged during the current call */
    int dead;
    fmi2Real last_successful_time;
    PyObject *model_class;
    PyObject *model;
    PyObject *messages;       /* the list the model logs into: (status, category, text) tuples */
    PyObject *method[M_COUNT];
    Bound bound[MAX_BOUND];
    int n_bound;
    PyObject *strings;        /* the last fmi2GetString's values (they own the UTF-8 handed to the host) */
} Instance;

static int instantiate_failed = 0; /* a fmi2Instantiate of this process returned NULL (see the file comment) */
static const char FIX[] = "set CARGO_COSIM_PYTHON to a python3 that has numpy and scipy (a venv's bin/python3 "
                          "works), or preload libpython3.X.so (LD_PRELOAD) and put numpy and scipy on PYTHONPATH "
                          "(README: \"Using the FMUs in another simulator\")";

/* ------------------------------------------------------------------------------------------ logging */
static void host_log(Instance *s, fmi2Status status, const char *category, const char *message) {
    if (!s->host.logger) return;
    if (status == fmi2OK) {
        if (!s->host_logging) return;
        if (s->n_categories > 0) {
            size_t i;
            for (i = 0; i < s->n_categories; i++)
                if (category && strcmp(category, s->categories[i]) == 0) break;
            if (i == s->n_categories) return;
        }
    }
    char stack[1024];
    const char *text = message ? message : "";
    size_t n = 0, need = 1;
    const char *p;
    for (p = text; *p; p++) need += (*p == '%') ? 2 : 1;
    char *escaped = need <= sizeof stack ? stack : (char *)malloc(need);
    if (!escaped) return;
    for (p = text; *p; p++) {
        escaped[n++] = *p;
        if (*p == '%') escaped[n++] = '%';
    }
    escaped[n] = '\0';
    s->host.logger(s->host.componentEnvironment, s->instance_name, status, category ? category : "", escaped);
    if (escaped != stack) free(escaped);
}

static void logged(Instance *s, fmi2Status status, const char *category, const char *message) {
    if (status > s->worst) s->worst = status;
    host_log(s, status, category, message);
}

/* Forward and clear what the model logged (GIL held). */
static void drain_messages(Instance *s) {
    ssize_t n = s->messages ? py.List_Size(s->messages) : 0, i;
    if (n <= 0) {
        if (n < 0) py.Err_Clear();
        return;
    }
    for (i = 0; i < n; i++) {
        PyObject *item = py.List_GetItem(s->messages, i); /* borrowed, as are the tuple's items */
        PyObject *status = item ? py.Tuple_GetItem(item, 0) : NULL;
        PyObject *category = item ? py.Tuple_GetItem(item, 1) : NULL;
        PyObject *text = item ? py.Tuple_GetItem(item, 2) : NULL;
        long code = status ? py.Long_AsLong(status) : fmi2Error;
        const char *cat = category && category != py.None ? py.Unicode_AsUTF8(category) : "";
        const char *msg = text ? py.Unicode_AsUTF8(text) : NULL;
        if (py.Err_Occurred()) py.Err_Clear();
        if (code < fmi2OK || code > fmi2Pending) code = fmi2Error;
        logged(s, (fmi2Status)code, cat ? cat : "", msg ? msg : "(a log message that is not a (status, category, "
                                                                "text) tuple)");
    }
    py.List_SetSlice(s->messages, 0, n, NULL);
    if (py.Err_Occurred()) py.Err_Clear();
}

/* "<what> failed: <type>: <text>" of the pending Python exception, into out (GIL held; clears it). */
static void exception_text(const char *what, char *out, size_t size) {
    PyObject *type = NULL, *value = NULL, *tb = NULL;
    py.Err_Fetch(&type, &value, &tb);
    PyObject *name = type ? py.Object_GetAttrString(type, "__name__") : NULL;
    PyObject *str = value ? py.Object_Str(value) : NULL;
    const char *type_name = name ? py.Unicode_AsUTF8(name) : NULL;
    const char *said = str ? py.Unicode_AsUTF8(str) : NULL;
    if (py.Err_Occurred()) py.Err_Clear();
    snprintf(out, size, "%s failed: %s: %s", what, type_name ? type_name : "exception", said ? said : "");
    if (name) py.DecRef(name);
    if (str) py.DecRef(str);
    if (type) py.DecRef(type);
    if (value) py.DecRef(value);
    if (tb) py.DecRef(tb);
}

/* A Python exception from a call (the model's methods do not raise; this is a bug): log it as an error. */
static fmi2Status python_error(Instance *s, const char *what) {
    char text[2048];
    exception_text(what, text, sizeof text);
    logged(s, fmi2Error, "logStatusError", text);
    return fmi2Error;
}

static fmi2Status finish(Instance *s, fmi2Status status) {
    if (status == fmi2Fatal || s->worst == fmi2Fatal) {
        s->dead = 1;
        return fmi2Fatal;
    }
    if (s->worst == fmi2Error && status != fmi2Error) return fmi2Error;
    if (s->worst == fmi2Warning && status == fmi2OK) return fmi2Warning;
    return status;
}

/* ------------------------------------------------------------------------------------------ instances */
/* "file:///a/b%20c" (also "file:/a", "file://localhost/a") -> "/a/b c"; 0 if not a local file URI. */
static int uri_to_path(const char *uri, char *out, size_t size) {
    const char *p;
    size_t n = 0;
    if (!uri) return 0;
    if (strncmp(uri, "file://localhost/", 17) == 0) p = uri + 16;
    else if (strncmp(uri, "file:///", 8) == 0) p = uri + 7;
    else if (strncmp(uri, "file:/", 6) == 0) p = uri + 5;
    else return 0;
    for (; *p && n + 1 < size; p++) {
        unsigned int byte;
        if (p[0] == '%' && p[1] && p[2] && sscanf(p + 1, "%2x", &byte) == 1) {
            out[n++] = (char)byte;
            p += 2;
        } else {
            out[n++] = *p;
        }
    }
    while (n > 1 && out[n - 1] == '/') n--;
    out[n] = '\0';
    return *p == '\0';
}

/* Drop every Python reference of the model object (GIL held); the class stays (fmi2Reset needs it). */
static void release_model(Instance *s) {
    int k;
    for (k = 0; k < s->n_bound; k++) {
        if (s->bound[k].fn) py.DecRef(s->bound[k].fn);
        free(s->bound[k].vr);
    }
    s->n_bound = 0;
    for (k = 0; k < M_COUNT; k++) {
        if (s->method[k]) py.DecRef(s->method[k]);
        s->method[k] = NULL;
    }
    if (s->strings) py.DecRef(s->strings);
    if (s->messages) py.DecRef(s->messages);
    if (s->model) py.DecRef(s->model);
    s->strings = s->messages = s->model = NULL;
}

/* model_class.fmi2_instantiate(name, resources, visible), its message list and its bound methods (GIL held).
 * 1 done; 0 with the Python exception pending. */
static int create_model(Instance *s) {
    PyObject *factory = py.Object_GetAttrString(s->model_class, CARGO_FMI2_FACTORY);
    PyObject *name = py.Unicode_FromString(s->instance_name), *resources = py.Unicode_FromString(s->resources);
    PyObject *visible = py.Bool_FromLong(s->visible);
    if (factory && name && resources && visible)
        s->model = py.Object_CallFunctionObjArgs(factory, name, resources, visible, NULL);
    if (factory) py.DecRef(factory);
    if (name) py.DecRef(name);
    if (resources) py.DecRef(resources);
    if (visible) py.DecRef(visible);
    if (!s->model) return 0;
    PyObject *messages = py.Object_GetAttrString(s->model, CARGO_FMI2_MESSAGES);
    if (messages) {
        s->messages = py.Object_CallFunctionObjArgs(messages, NULL);
        py.DecRef(messages);
    }
    if (!s->messages) return 0;
    if (py.List_Size(s->messages) < 0) return 0; /* not a list: TypeError pending */
    for (int k = 0; k < M_COUNT; k++)
        if (!(s->method[k] = py.Object_GetAttrString(s->model, METHOD_NAMES[k]))) return 0;
    return 1;
}

/* Import the model module with resources/ on sys.path for that import only (GIL held); the class, or NULL
 * with the exception pending. */
static PyObject *model_class(const char *resources) {
    PyObject *path = py.Sys_GetObject("path"); /* borrowed */
    PyObject *entry = py.Unicode_FromString(resources);
    PyObject *module = NULL, *cls = NULL, *type = NULL, *value = NULL, *tb = NULL;
    if (!path || !entry || py.List_Insert(path, 0, entry) != 0) {
        if (entry) py.DecRef(entry);
        return NULL;
    }
    module = py.Import_ImportModule(CARGO_COSIM_MODEL_MODULE);
    py.Err_Fetch(&type, &value, &tb); /* the import's error, if any, waits while sys.path is restored */
    for (ssize_t i = 0, n = py.List_Size(path); i < n; i++) {
        const char *item = py.Unicode_AsUTF8(py.List_GetItem(path, i));
        if (item && strcmp(item, resources) == 0) {
            py.List_SetSlice(path, i, i + 1, NULL);
            break;
        }
    }
    if (py.Err_Occurred()) py.Err_Clear();
    py.Err_Restore(type, value, tb);
    py.DecRef(entry);
    if (module) {
        cls = py.Object_GetAttrString(module, CARGO_COSIM_MODEL_IDENTIFIER);
        py.DecRef(module);
    }
    return cls;
}

static void free_instance(Instance *s) {
    for (size_t i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->instance_name);
    free(s->resources);
    free(s);
}

/* fmi2Instantiate failed: tell the host's logger and stderr, with the fix (see the file comment). */
static fmi2Component instantiate_failure(Instance *s, const char *cause, const char *fix) {
    char text[8192];
    snprintf(text, sizeof text, "fmi2Instantiate failed: %s. Fix: %s", cause, fix);
    host_log(s, fmi2Fatal, "logStatusFatal", text);
    fprintf(stderr, "[cargo-cosim FMU %s] %s\n", s->instance_name, text);
    fflush(stderr);
    instantiate_failed = 1;
    free_instance(s);
    return NULL;
}

/* A call with a NULL instance: fmi2Error, but after a failed fmi2Instantiate the host ignored the NULL and would
 * produce results from nothing (ecos 0.7.2 writes zeros and exits 0): end the process instead. */
static fmi2Status null_instance(const char *function) {
    if (instantiate_failed) {
        fprintf(stderr, "[cargo-cosim FMU] %s called with a NULL instance after fmi2Instantiate failed (the host "
                "ignored the failure; its results would be meaningless): exiting with status 1. Fix: %s\n",
                function, FIX);
        fflush(stderr);
        _exit(1);
    }
    return fmi2Error;
}

#define INSTANCE(c) ((Instance *)(c))
/* Refuse a NULL or dead instance; start a call: nothing logged yet. */
#define GUARD(c)                                                                                 \
    do {                                                                                         \
        if (!(c)) return null_instance(__func__);                                                \
        if (INSTANCE(c)->dead) {                                                                 \
            host_log(INSTANCE(c), fmi2Error, "logStatusError",                                   \
                     "the instance had a fatal error before: only fmi2FreeInstance is allowed"); \
            return fmi2Error;                                                                    \
        }                                                                                        \
        INSTANCE(c)->worst = fmi2OK;                                                             \
    } while (0)

/* Call method `m` of the model with the given arguments (GIL held): the result or NULL (exception logged). */
#define CALL(s, m, what, ...) call_checked(s, py.Object_CallFunctionObjArgs((s)->method[m], __VA_ARGS__), what)
static PyObject *call_checked(Instance *s, PyObject *result, const char *what) {
    if (!result) python_error(s, what);
    return result;
}

/* A method with no interesting result: fmi2OK, or fmi2Error if it raised (then logged). */
static fmi2Status ignore_result(PyObject *result) {
    if (!result) return fmi2Error;
    py.DecRef(result);
    return fmi2OK;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    char path[4096], why[4608];
    if (!functions) return NULL;
    Instance *s = (Instance *)calloc(1, sizeof(Instance));
    if (!s) return NULL;
    s->host = *functions;
    s->instance_name = strdup(instanceName ? instanceName : "");
    s->host_logging = loggingOn;
    s->visible = visible;
    s->last_successful_time = NAN;
    if (!s->instance_name) return instantiate_failure(s, "out of memory", "free some memory");
    if (!fmuGUID || strcmp(fmuGUID, CARGO_COSIM_GUID) != 0) { /* FMI 2.0.4 2.1.5: the host's GUID must match */
        char cause[512];
        snprintf(cause, sizeof cause, "the GUID %s given by the host does not match this FMU's %s (a modelDescription "
                 "of another FMU or of another build of it)", fmuGUID ? fmuGUID : "(NULL)", CARGO_COSIM_GUID);
        return instantiate_failure(s, cause, "instantiate with the guid of this FMU's modelDescription.xml");
    }
    if (fmuType != fmi2CoSimulation)
        return instantiate_failure(s, "this FMU supports co-simulation only (fmuType fmi2CoSimulation)",
                                   "instantiate it as a co-simulation FMU");
    if (!uri_to_path(fmuResourceLocation, path, sizeof path)) {
        char cause[4352];
        snprintf(cause, sizeof cause, "fmuResourceLocation %s is not a file URI of the FMU's resources folder",
                 fmuResourceLocation ? fmuResourceLocation : "(NULL)");
        return instantiate_failure(s, cause, "pass file:///<unzipped FMU>/resources");
    }
    if (!(s->resources = strdup(path))) return instantiate_failure(s, "out of memory", "free some memory");
    if (!python_ready(why, sizeof why)) return instantiate_failure(s, why, FIX);
    int gil = py.GILState_Ensure();
    int ok = (s->model_class = model_class(s->resources)) != NULL && create_model(s);
    if (!ok) {
        char cause[4096], text[3072];
        exception_text("importing and constructing " CARGO_COSIM_MODEL_IDENTIFIER, text, sizeof text);
        drain_messages(s);
        release_model(s);
        if (s->model_class) py.DecRef(s->model_class);
        py.GILState_Release(gil);
        snprintf(cause, sizeof cause, "the model's Python code did not load in the Python of %s: %s",
                 python_library(), text);
        return instantiate_failure(s, cause, FIX);
    }
    drain_messages(s);
    py.GILState_Release(gil);
    return s;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *s = INSTANCE(c);
    if (!s) return;
    int gil = py.GILState_Ensure();
    release_model(s);
    if (s->model_class) py.DecRef(s->model_class);
    py.GILState_Release(gil);
    free_instance(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *s = INSTANCE(c);
    size_t i;
    GUARD(c);
    for (i = 0; i < s->n_categories; i++) free(s->categories[i]);
    s->n_categories = 0;
    s->host_logging = loggingOn;
    for (i = 0; categories && i < nCategories && i < MAX_CATEGORIES; i++)
        if (categories[i] && (s->categories[s->n_categories] = strdup(categories[i]))) s->n_categories++;
    return fmi2OK;
}

/* The body of a call into Python: GIL, the statements given set `status`, messages forwarded, the combined status. */
#define PYTHON_CALL(c, ...)                   \
    do {                                      \
        Instance *s = INSTANCE(c);            \
        fmi2Status status = fmi2OK;           \
        GUARD(c);                             \
        int gil = py.GILState_Ensure();       \
        __VA_ARGS__;                          \
        drain_messages(s);                    \
        py.GILState_Release(gil);             \
        return finish(s, status);             \
    } while (0)

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    PYTHON_CALL(c, {
        PyObject *start = py.Float_FromDouble(startTime);
        PyObject *stop = stopTimeDefined ? py.Float_FromDouble(stopTime) : (py.IncRef(py.None), py.None);
        PyObject *tol = toleranceDefined ? py.Float_FromDouble(tolerance) : (py.IncRef(py.None), py.None);
        status = ignore_result(start && stop && tol ? CALL(s, M_setup_experiment, "setup_experiment", start, stop,
                                                           tol, NULL)
                                                    : call_checked(s, NULL, "setup_experiment"));
        if (start) py.DecRef(start);
        if (stop) py.DecRef(stop);
        if (tol) py.DecRef(tol);
    });
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    PYTHON_CALL(c, status = ignore_result(CALL(s, M_enter_initialization_mode, "enter_initialization_mode", NULL)));
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    PYTHON_CALL(c, status = ignore_result(CALL(s, M_exit_initialization_mode, "exit_initialization_mode", NULL)));
}
fmi2Status fmi2Terminate(fmi2Component c) {
    PYTHON_CALL(c, status = ignore_result(CALL(s, M_terminate, "terminate", NULL)));
}
fmi2Status fmi2Reset(fmi2Component c) {
    PYTHON_CALL(c, {
        release_model(s);
        s->last_successful_time = NAN;
        if (!create_model(s)) {
            python_error(s, "fmi2Reset (constructing " CARGO_COSIM_MODEL_IDENTIFIER " again)");
            release_model(s);
            status = fmi2Fatal; /* no model object left: only fmi2FreeInstance makes sense now */
        }
    });
}

/* ------------------------------------------------------------------------------------------ values */
static PyObject *references(const fmi2ValueReference vr[], size_t nvr) {
    PyObject *t = py.Tuple_New((ssize_t)nvr);
    for (size_t i = 0; t && i < nvr; i++) py.Tuple_SetItem(t, (ssize_t)i, py.Long_FromUnsignedLong(vr[i]));
    return t;
}

/* The callable bound to this array's plan (borrowed), asking the model once per new array; NULL: use the
 * method (the plan is an error, which the method logs on every call, or the table is full). GIL held. */
static PyObject *bound_for(Instance *s, int set, int kind, const fmi2ValueReference vr[], size_t nvr) {
    int i;
    for (i = 0; i < s->n_bound; i++) {
        Bound *b = &s->bound[i];
        if (b->set == set && b->kind == kind && b->nvr == nvr && memcmp(b->vr, vr, nvr * sizeof *vr) == 0)
            return b->fn;
    }
    if (s->n_bound == MAX_BOUND) return NULL;
    Bound *b = &s->bound[s->n_bound];
    PyObject *key = references(vr, nvr), *index = py.Long_FromLong(kind);
    b->vr = (unsigned int *)malloc((nvr ? nvr : 1) * sizeof *vr);
    b->fn = key && index && b->vr ? py.Object_CallFunctionObjArgs(s->method[set ? M_writer : M_reader], index, key,
                                                                  NULL)
                                  : NULL;
    if (key) py.DecRef(key);
    if (index) py.DecRef(index);
    if (!b->fn && py.Err_Occurred()) python_error(s, set ? "fmi2_writer" : "fmi2_reader");
    if (!b->vr) {
        if (b->fn) py.DecRef(b->fn);
        return NULL;
    }
    if (b->fn == py.None) {
        py.DecRef(b->fn);
        b->fn = NULL;
    }
    memcpy(b->vr, vr, nvr * sizeof *vr);
    b->set = set;
    b->kind = kind;
    b->nvr = nvr;
    s->n_bound++;
    return b->fn;
}

static fmi2Status get_values(Instance *s, int kind, const fmi2ValueReference vr[], size_t nvr, void *values) {
    static const char *const what[3] = {"get_real", "get_integer", "get_boolean"};
    PyObject *fn = bound_for(s, 0, kind, vr, nvr), *key = NULL, *got;
    fmi2Status status = fmi2OK;
    if (fn) {
        got = py.Object_CallFunctionObjArgs(fn, NULL);
    } else {
        key = references(vr, nvr);
        got = key ? py.Object_CallFunctionObjArgs(s->method[GET_METHOD[kind]], key, NULL) : NULL;
    }
    if (!got || py.List_Size(got) != (ssize_t)nvr) {
        if (py.Err_Occurred()) status = python_error(s, what[kind]);
        else logged(s, status = fmi2Error, "logStatusError", "fmi2Get: the model returned a wrong number of values");
    } else {
        for (size_t i = 0; i < nvr; i++) {
            PyObject *item = py.List_GetItem(got, (ssize_t)i);
            if (kind == KIND_REAL) ((fmi2Real *)values)[i] = py.Float_AsDouble(item);
            else if (kind == KIND_INTEGER) ((fmi2Integer *)values)[i] = (fmi2Integer)py.Long_AsLong(item);
            else ((fmi2Boolean *)values)[i] = py.Object_IsTrue(item) > 0;
        }
        if (py.Err_Occurred()) status = python_error(s, what[kind]);
    }
    if (got) py.DecRef(got);
    if (key) py.DecRef(key);
    return status;
}

static fmi2Status set_values(Instance *s, int kind, const fmi2ValueReference vr[], size_t nvr, const void *values) {
    static const char *const what[3] = {"set_real", "set_integer", "set_boolean"};
    PyObject *fn = bound_for(s, 1, kind, vr, nvr), *key = NULL, *put = py.Tuple_New((ssize_t)nvr), *done = NULL;
    for (size_t i = 0; put && i < nvr; i++) {
        PyObject *item = kind == KIND_REAL      ? py.Float_FromDouble(((const fmi2Real *)values)[i])
                         : kind == KIND_INTEGER ? py.Long_FromLong(((const fmi2Integer *)values)[i])
                                                : py.Bool_FromLong(((const fmi2Boolean *)values)[i]);
        py.Tuple_SetItem(put, (ssize_t)i, item);
    }
    if (put && fn) done = py.Object_CallFunctionObjArgs(fn, put, NULL);
    else if (put && (key = references(vr, nvr)))
        done = py.Object_CallFunctionObjArgs(s->method[SET_METHOD[kind]], key, put, NULL);
    fmi2Status status = done ? fmi2OK : python_error(s, what[kind]);
    if (done) py.DecRef(done);
    if (put) py.DecRef(put);
    if (key) py.DecRef(key);
    return status;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    PYTHON_CALL(c, status = get_values(s, KIND_REAL, vr, nvr, value));
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    PYTHON_CALL(c, status = get_values(s, KIND_INTEGER, vr, nvr, value));
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    PYTHON_CALL(c, status = get_values(s, KIND_BOOLEAN, vr, nvr, value));
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    PYTHON_CALL(c, status = set_values(s, KIND_REAL, vr, nvr, value));
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    PYTHON_CALL(c, status = set_values(s, KIND_INTEGER, vr, nvr, value));
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    PYTHON_CALL(c, status = set_values(s, KIND_BOOLEAN, vr, nvr, value));
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    PYTHON_CALL(c, {
        PyObject *key = references(vr, nvr);
        PyObject *got = key ? CALL(s, M_get_string, "get_string", key, NULL) : call_checked(s, NULL, "get_string");
        if (key) py.DecRef(key);
        if (!got) {
            status = fmi2Error;
        } else if (py.List_Size(got) != (ssize_t)nvr) {
            if (py.Err_Occurred()) py.Err_Clear();
            logged(s, status = fmi2Error, "logStatusError", "fmi2GetString: the model returned a wrong number of values");
            py.DecRef(got);
        } else {
            for (size_t i = 0; i < nvr; i++) value[i] = py.Unicode_AsUTF8(py.List_GetItem(got, (ssize_t)i));
            if (py.Err_Occurred()) status = python_error(s, "get_string");
            if (s->strings) py.DecRef(s->strings);
            s->strings = got; /* keeps the UTF-8 alive until the next fmi2GetString */
        }
    });
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    PYTHON_CALL(c, {
        PyObject *key = references(vr, nvr), *put = py.Tuple_New((ssize_t)nvr);
        for (size_t i = 0; put && i < nvr; i++)
            py.Tuple_SetItem(put, (ssize_t)i, py.Unicode_FromString(value[i] ? value[i] : ""));
        status = ignore_result(key && put && !py.Err_Occurred() ? CALL(s, M_set_string, "set_string", key, put, NULL)
                                                                : call_checked(s, NULL, "set_string"));
        if (key) py.DecRef(key);
        if (put) py.DecRef(put);
    });
}

/* ------------------------------------------------------------------------------------------ FMU state */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    if (c && !state) return fmi2Error;
    PYTHON_CALL(c, {
        if (*state) py.DecRef((PyObject *)*state); /* FMI: the given state is overwritten */
        *state = NULL;
        PyObject *got = CALL(s, M_get_state, "fmi2_get_state", NULL);
        *state = (fmi2FMUstate)got;
        status = got ? fmi2OK : fmi2Error;
    });
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    PYTHON_CALL(c, {
        if (!state) logged(s, status = fmi2Error, "logStatusError", "fmi2SetFMUstate: the state is NULL");
        else status = ignore_result(CALL(s, M_set_state, "fmi2_set_state", (PyObject *)state, NULL));
    });
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    GUARD(c);
    if (!state || !*state) return fmi2OK;
    int gil = py.GILState_Ensure();
    py.DecRef((PyObject *)*state);
    py.GILState_Release(gil);
    *state = NULL;
    return fmi2OK;
}

/* fmi2_state_to_bytes(state) as a new bytes object, with its data and size; NULL if it failed (logged). */
static PyObject *state_bytes(Instance *s, fmi2FMUstate state, char **data, ssize_t *size) {
    if (!state) {
        logged(s, fmi2Error, "logStatusError", "fmi2SerializeFMUstate: the state is NULL");
        return NULL;
    }
    PyObject *bytes = CALL(s, M_state_to_bytes, "fmi2_state_to_bytes", (PyObject *)state, NULL);
    if (bytes && py.Bytes_AsStringAndSize(bytes, data, size) != 0) {
        python_error(s, "fmi2_state_to_bytes");
        py.DecRef(bytes);
        bytes = NULL;
    }
    return bytes;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    PYTHON_CALL(c, {
        char *data;
        ssize_t n;
        PyObject *bytes = state_bytes(s, state, &data, &n);
        status = bytes && size ? fmi2OK : fmi2Error;
        if (bytes && size) *size = (size_t)n;
        if (bytes) py.DecRef(bytes);
    });
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte serializedState[], size_t size) {
    PYTHON_CALL(c, {
        char *data;
        ssize_t n;
        PyObject *bytes = state_bytes(s, state, &data, &n);
        status = bytes ? fmi2OK : fmi2Error;
        if (bytes && (size_t)n > size) {
            char text[256];
            snprintf(text, sizeof text, "fmi2SerializeFMUstate: a buffer of %zu bytes is too small for the state's "
                     "%zd (ask fmi2SerializedFMUstateSize)", size, n);
            logged(s, status = fmi2Error, "logStatusError", text);
        } else if (bytes) {
            memcpy(serializedState, data, (size_t)n);
        }
        if (bytes) py.DecRef(bytes);
    });
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *state) {
    if (c && !state) return fmi2Error;
    PYTHON_CALL(c, {
        PyObject *bytes = py.Bytes_FromStringAndSize(serializedState, (ssize_t)size);
        PyObject *got = bytes ? CALL(s, M_state_from_bytes, "fmi2_state_from_bytes", bytes, NULL)
                              : call_checked(s, NULL, "fmi2DeSerializeFMUstate");
        if (bytes) py.DecRef(bytes);
        *state = (fmi2FMUstate)got;
        status = got ? fmi2OK : fmi2Error;
    });
}

/* ------------------------------------------------------------------------------------------ stepping */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    PYTHON_CALL(c, {
        PyObject *t = py.Float_FromDouble(currentCommunicationPoint), *h = py.Float_FromDouble(communicationStepSize);
        PyObject *done = t && h ? CALL(s, M_do_step, "do_step", t, h, NULL) : call_checked(s, NULL, "do_step");
        if (!done) {
            status = fmi2Error;
        } else {
            int accepted = py.Object_IsTrue(done);
            if (accepted < 0) status = python_error(s, "do_step");
            else status = accepted ? fmi2OK : fmi2Discard; /* False: the model refused the step (it logged why) */
            py.DecRef(done);
        }
        s->last_successful_time = status == fmi2OK ? currentCommunicationPoint + communicationStepSize
                                                   : currentCommunicationPoint;
        if (t) py.DecRef(t);
        if (h) py.DecRef(h);
    });
}

static fmi2Status unsupported(fmi2Component c, const char *what) {
    if (!c) return null_instance(what);
    GUARD(c);
    host_log(INSTANCE(c), fmi2Error, "logStatusError", what);
    return fmi2Error;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative is not supported (providesDirectionalDerivative=false)");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives is not supported (canInterpolateInputs=false)");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives is not supported (maxOutputDerivativeOrder=0)");
}
fmi2Status fmi2CancelStep(fmi2Component c) {
    return unsupported(c, "fmi2CancelStep is not supported (canRunAsynchronuously=false)");
}
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStatus is not supported");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    GUARD(c);
    if (s == fmi2LastSuccessfulTime && value) {
        *value = INSTANCE(c)->last_successful_time;
        return fmi2OK;
    }
    host_log(INSTANCE(c), fmi2Discard, "logStatusDiscard", "Invalid status inquiry for fmi2GetRealStatus");
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetIntegerStatus is not supported");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetBooleanStatus is not supported");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStringStatus is not supported");
}
