/*
 * cargo-cosim FMU shim, fast calls (see fast_calls.h).
 *
 * Why: pythonfmu 0.7's fmi2GetReal/fmi2SetReal build a Python list of Py_BuildValue("i") items, call the method
 * by name with a format string, and afterwards build four attribute-name strings to drain the log queue: ~0.7 us
 * per call on top of the model's own Python (measured: getReal of one value 1.3 us from C, of which the model's
 * get_real is 0.6 us). Here, per value-reference array seen, the model hands out once a callable bound to that
 * array's access plan (CargoSlave's _fmi_reader/_fmi_writer, fmi/runtime/access.py), kept in a small table;
 * arrays beyond it go to the bound get_real, set_real (and so on) methods. The log queue is read only when not
 * empty. The model's methods never raise, and log a bad value reference or a refused set with fmi2Error, which
 * reaches the status shim through FastLog exactly as pythonfmu's own logging would.
 *
 * The Python C API is resolved with dlsym at run time (the shim does not link libpython: in a Python host the
 * symbols are the process's own, elsewhere the shim has loaded libpython RTLD_GLOBAL), using only functions of
 * the stable ABI. If any is missing, or CARGO_COSIM_FAST_CALLS=0, fast_attach returns NULL and every call goes
 * through pythonfmu as before. fmi2DoStep the same way (pythonfmu's path: a call by name with "(dd)"); the
 * status shim keeps the last successful time that pythonfmu's cppfmu layer would keep for fmi2GetRealStatus.
 */
#define _GNU_SOURCE
#include "fast_calls.h"

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

typedef struct PyObj PyObject;

typedef struct {
    int (*GILState_Ensure)(void);
    void (*GILState_Release)(int);
    PyObject *(*Import_ImportModule)(const char *);
    PyObject *(*Object_GetAttrString)(PyObject *, const char *);
    int (*Object_SetAttrString)(PyObject *, const char *, PyObject *);
    PyObject *(*Object_CallFunctionObjArgs)(PyObject *, ...);
    PyObject *(*Tuple_New)(ssize_t);
    int (*Tuple_SetItem)(PyObject *, ssize_t, PyObject *);
    PyObject *(*Long_FromUnsignedLong)(unsigned long);
    PyObject *(*Long_FromLong)(long);
    long (*Long_AsLong)(PyObject *);
    PyObject *(*Float_FromDouble)(double);
    double (*Float_AsDouble)(PyObject *);
    PyObject *(*Bool_FromLong)(long);
    ssize_t (*List_Size)(PyObject *);
    PyObject *(*List_GetItem)(PyObject *, ssize_t);
    int (*List_SetSlice)(PyObject *, ssize_t, ssize_t, PyObject *);
    int (*Object_IsTrue)(PyObject *);
    PyObject *(*Err_Occurred)(void);
    void (*Err_Fetch)(PyObject **, PyObject **, PyObject **);
    void (*Err_Clear)(void);
    PyObject *(*Object_Str)(PyObject *);
    const char *(*Unicode_AsUTF8)(PyObject *);
    void (*DecRef)(PyObject *);
    PyObject *None;
} PyApi;

static PyApi py;
static int py_state; /* 0 not tried, 1 loaded, -1 unavailable (read and written under the shim's mutex) */

static int load_api(void) {
    if (py_state) return py_state > 0;
    const char *off = getenv("CARGO_COSIM_FAST_CALLS");
    if (off && strcmp(off, "0") == 0) {
        py_state = -1;
        return 0;
    }
    int missing = 0;
#define SYM(field, name) \
    do { *(void **)&py.field = dlsym(RTLD_DEFAULT, name); if (!py.field) missing = 1; } while (0)
    SYM(GILState_Ensure, "PyGILState_Ensure"); SYM(GILState_Release, "PyGILState_Release");
    SYM(Import_ImportModule, "PyImport_ImportModule"); SYM(Object_GetAttrString, "PyObject_GetAttrString");
    SYM(Object_SetAttrString, "PyObject_SetAttrString");
    SYM(Object_CallFunctionObjArgs, "PyObject_CallFunctionObjArgs");
    SYM(Tuple_New, "PyTuple_New"); SYM(Tuple_SetItem, "PyTuple_SetItem");
    SYM(Long_FromUnsignedLong, "PyLong_FromUnsignedLong"); SYM(Long_FromLong, "PyLong_FromLong");
    SYM(Long_AsLong, "PyLong_AsLong"); SYM(Float_FromDouble, "PyFloat_FromDouble");
    SYM(Float_AsDouble, "PyFloat_AsDouble"); SYM(Bool_FromLong, "PyBool_FromLong");
    SYM(List_Size, "PyList_Size"); SYM(List_GetItem, "PyList_GetItem"); SYM(List_SetSlice, "PyList_SetSlice");
    SYM(Object_IsTrue, "PyObject_IsTrue"); SYM(Err_Occurred, "PyErr_Occurred"); SYM(Err_Fetch, "PyErr_Fetch");
    SYM(Err_Clear, "PyErr_Clear"); SYM(Object_Str, "PyObject_Str"); SYM(Unicode_AsUTF8, "PyUnicode_AsUTF8");
    SYM(DecRef, "Py_DecRef"); SYM(None, "_Py_NoneStruct");
#undef SYM
    py_state = missing ? -1 : 1;
    return !missing;
}

static const char *METHODS[2][3] = {{"get_real", "get_integer", "get_boolean"},
                                    {"set_real", "set_integer", "set_boolean"}};

/* A value-reference array seen before, with the model's callable bound to its plan (NULL: use the method). */
typedef struct {
    int dir, kind; /* dir 0 get, 1 set */
    size_t nvr;
    unsigned int *vr;
    PyObject *fn;
} Bound;
#define MAX_BOUND 32 /* a host reads and writes a handful of arrays per instance; beyond that: the methods */

struct FastCalls {
    PyObject *self;
    PyObject *method[2][3]; /* [get/set][kind], bound */
    PyObject *factory[2];   /* _fmi_reader, _fmi_writer */
    PyObject *do_step;      /* bound */
    Bound bound[MAX_BOUND];
    int n_bound;
    PyObject *log_queue;    /* the model's pythonfmu log queue (a list) */
    FastLog *log;
    void *env;
};

/* "file:///a/b%20c" (also "file:/a", "file://localhost/a") -> "/a/b c"; 0 if not a local file URI. */
static int uri_to_path(const char *uri, char *out, size_t size) {
    const char *p;
    size_t n = 0;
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
    out[n] = '\0';
    return *p == '\0';
}

/* The model module's name from resources/slavemodule.txt (as pythonfmu reads it). */
static int model_module(const char *resource_location, char *out, size_t size) {
    char path[4096];
    if (!resource_location || !uri_to_path(resource_location, path, sizeof path - 20)) return 0;
    size_t len = strlen(path);
    while (len > 1 && path[len - 1] == '/') path[--len] = '\0';
    strcat(path, "/slavemodule.txt");
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    int ok = fgets(out, (int)size, f) != NULL;
    fclose(f);
    out[strcspn(out, "\r\n")] = '\0';
    return ok && out[0];
}

static void forward_log(FastCalls *f) {
    ssize_t n = py.List_Size(f->log_queue), i;
    if (n <= 0) {
        if (n < 0) py.Err_Clear();
        return;
    }
    for (i = 0; i < n; i++) {
        PyObject *item = py.List_GetItem(f->log_queue, i); /* borrowed */
        PyObject *status = item ? py.Object_GetAttrString(item, "status") : NULL;
        PyObject *value = status ? py.Object_GetAttrString(status, "value") : NULL; /* Fmi2Status is an Enum */
        if (!value) py.Err_Clear();
        long code = py.Long_AsLong(value ? value : status);
        PyObject *msg = item ? py.Object_GetAttrString(item, "msg") : NULL;
        PyObject *category = item ? py.Object_GetAttrString(item, "category") : NULL;
        const char *text = msg ? py.Unicode_AsUTF8(msg) : NULL;
        const char *cat = (category && category != py.None) ? py.Unicode_AsUTF8(category) : "";
        if (py.Err_Occurred()) py.Err_Clear();
        f->log(f->env, (int)code, cat ? cat : "", text ? text : "(a log message that is not text)");
        if (value) py.DecRef(value);
        if (status) py.DecRef(status);
        if (msg) py.DecRef(msg);
        if (category) py.DecRef(category);
    }
    py.List_SetSlice(f->log_queue, 0, n, NULL);
    if (py.Err_Occurred()) py.Err_Clear();
}

/* A Python exception from a fast call (CargoSlave's methods do not raise; this is a bug): log it as an error. */
static void log_exception(FastCalls *f, const char *what) {
    PyObject *type = NULL, *value = NULL, *tb = NULL;
    char text[1024];
    py.Err_Fetch(&type, &value, &tb);
    PyObject *str = value ? py.Object_Str(value) : NULL;
    const char *said = str ? py.Unicode_AsUTF8(str) : NULL;
    if (py.Err_Occurred()) py.Err_Clear();
    snprintf(text, sizeof text, "%s failed: %s", what, said ? said : "a Python exception");
    f->log(f->env, 3 /* fmi2Error */, "logStatusError", text);
    if (str) py.DecRef(str);
    if (type) py.DecRef(type);
    if (value) py.DecRef(value);
    if (tb) py.DecRef(tb);
}

/* Drop the references of f and free it; the GIL is held. */
static void release(FastCalls *f) {
    int k;
    for (k = 0; k < f->n_bound; k++) {
        if (f->bound[k].fn) py.DecRef(f->bound[k].fn);
        free(f->bound[k].vr);
    }
    for (k = 0; k < 2; k++)
        if (f->factory[k]) py.DecRef(f->factory[k]);
    for (k = 0; k < 6; k++)
        if (f->method[k / 3][k % 3]) py.DecRef(f->method[k / 3][k % 3]);
    if (f->do_step) py.DecRef(f->do_step);
    if (f->log_queue) py.DecRef(f->log_queue);
    if (f->self) py.DecRef(f->self);
    free(f);
}

FastCalls *fast_attach(const char *resource_location, FastLog *log, void *env) {
    char module[512], registry[600];
    int k, ok;
    if (!load_api() || !model_module(resource_location, module, sizeof module)) return NULL;
    snprintf(registry, sizeof registry, "%s_lib.fmi.runtime.slave", module); /* the bundle (fmi/build.py) */
    int gil = py.GILState_Ensure();
    FastCalls *f = (FastCalls *)calloc(1, sizeof *f);
    PyObject *mod = f ? py.Import_ImportModule(registry) : NULL;
    if (f) {
        f->log = log;
        f->env = env;
        f->self = mod ? py.Object_GetAttrString(mod, "_LAST_CREATED") : NULL;
    }
    ok = f && f->self && f->self != py.None;
    if (ok) py.Object_SetAttrString(mod, "_LAST_CREATED", py.None); /* taken: it must not outlive its instance */
    for (k = 0; ok && k < 6; k++)
        ok = (f->method[k / 3][k % 3] = py.Object_GetAttrString(f->self, METHODS[k / 3][k % 3])) != NULL;
    ok = ok && (f->do_step = py.Object_GetAttrString(f->self, "do_step")) != NULL;
    ok = ok && (f->factory[0] = py.Object_GetAttrString(f->self, "_fmi_reader")) != NULL;
    ok = ok && (f->factory[1] = py.Object_GetAttrString(f->self, "_fmi_writer")) != NULL;
    ok = ok && (f->log_queue = py.Object_GetAttrString(f->self, "log_queue")) != NULL;
    if (!ok && f) {
        release(f);
        f = NULL;
    }
    if (py.Err_Occurred()) py.Err_Clear();
    if (mod) py.DecRef(mod);
    py.GILState_Release(gil);
    return f;
}

void fast_detach(FastCalls *f) {
    if (!f) return;
    int gil = py.GILState_Ensure();
    release(f);
    py.GILState_Release(gil);
}

static PyObject *references(const unsigned int vr[], size_t nvr) {
    PyObject *t = py.Tuple_New((ssize_t)nvr);
    size_t i;
    for (i = 0; t && i < nvr; i++) py.Tuple_SetItem(t, (ssize_t)i, py.Long_FromUnsignedLong(vr[i]));
    return t;
}

/* The callable bound to this array's plan (borrowed), asking the model once per new array; NULL: use the
 * method (the plan is an error, which the method logs on every call, or the table is full). GIL held. */
static PyObject *bound_for(FastCalls *f, int dir, int kind, const unsigned int vr[], size_t nvr) {
    int i;
    for (i = 0; i < f->n_bound; i++) {
        Bound *b = &f->bound[i];
        if (b->dir == dir && b->kind == kind && b->nvr == nvr && memcmp(b->vr, vr, nvr * sizeof *vr) == 0)
            return b->fn;
    }
    if (f->n_bound == MAX_BOUND) return NULL;
    Bound *b = &f->bound[f->n_bound];
    PyObject *key = references(vr, nvr), *index = py.Long_FromLong(kind);
    b->vr = (unsigned int *)malloc((nvr ? nvr : 1) * sizeof *vr);
    b->fn = (key && index && b->vr) ? py.Object_CallFunctionObjArgs(f->factory[dir], index, key, NULL) : NULL;
    if (key) py.DecRef(key);
    if (index) py.DecRef(index);
    if (py.Err_Occurred()) py.Err_Clear();
    if (!b->vr) {
        if (b->fn) py.DecRef(b->fn);
        return NULL;
    }
    if (b->fn == py.None) {
        py.DecRef(b->fn);
        b->fn = NULL;
    }
    memcpy(b->vr, vr, nvr * sizeof *vr);
    b->dir = dir;
    b->kind = kind;
    b->nvr = nvr;
    f->n_bound++;
    return b->fn;
}

int fast_get(FastCalls *f, int kind, const unsigned int vr[], size_t nvr, void *values) {
    int status = 0, gil = py.GILState_Ensure();
    PyObject *fn = bound_for(f, 0, kind, vr, nvr), *key = NULL, *got;
    if (fn) {
        got = py.Object_CallFunctionObjArgs(fn, NULL);
    } else {
        key = references(vr, nvr);
        got = key ? py.Object_CallFunctionObjArgs(f->method[0][kind], key, NULL) : NULL;
    }
    if (!got || py.List_Size(got) != (ssize_t)nvr) {
        if (py.Err_Occurred()) log_exception(f, METHODS[0][kind]);
        else f->log(f->env, 3, "logStatusError", "fmi2Get: the model returned a wrong number of values");
        status = 3;
    } else {
        size_t i;
        for (i = 0; i < nvr; i++) {
            PyObject *item = py.List_GetItem(got, (ssize_t)i);
            if (kind == FAST_REAL) ((double *)values)[i] = py.Float_AsDouble(item);
            else if (kind == FAST_INTEGER) ((int *)values)[i] = (int)py.Long_AsLong(item);
            else ((int *)values)[i] = py.Object_IsTrue(item) > 0;
        }
        if (py.Err_Occurred()) {
            log_exception(f, METHODS[0][kind]);
            status = 3;
        }
    }
    if (got) py.DecRef(got);
    if (key) py.DecRef(key);
    forward_log(f);
    py.GILState_Release(gil);
    return status;
}

int fast_set(FastCalls *f, int kind, const unsigned int vr[], size_t nvr, const void *values) {
    int status = 0, gil = py.GILState_Ensure();
    PyObject *fn = bound_for(f, 1, kind, vr, nvr), *key = NULL, *put = py.Tuple_New((ssize_t)nvr), *done = NULL;
    size_t i;
    for (i = 0; put && i < nvr; i++) {
        PyObject *item = kind == FAST_REAL ? py.Float_FromDouble(((const double *)values)[i])
                         : kind == FAST_INTEGER ? py.Long_FromLong(((const int *)values)[i])
                                                : py.Bool_FromLong(((const int *)values)[i]);
        py.Tuple_SetItem(put, (ssize_t)i, item);
    }
    if (put && fn) {
        done = py.Object_CallFunctionObjArgs(fn, put, NULL);
    } else if (put && (key = references(vr, nvr))) {
        done = py.Object_CallFunctionObjArgs(f->method[1][kind], key, put, NULL);
    }
    if (!done) {
        log_exception(f, METHODS[1][kind]);
        status = 3;
    } else {
        py.DecRef(done);
    }
    if (put) py.DecRef(put);
    if (key) py.DecRef(key);
    forward_log(f);
    py.GILState_Release(gil);
    return status;
}

int fast_do_step(FastCalls *f, double current_time, double step_size) {
    int status, gil = py.GILState_Ensure();
    PyObject *t = py.Float_FromDouble(current_time), *h = py.Float_FromDouble(step_size);
    PyObject *done = (t && h) ? py.Object_CallFunctionObjArgs(f->do_step, t, h, NULL) : NULL;
    if (!done) {
        log_exception(f, "do_step");
        status = 3;
    } else {
        int ok = py.Object_IsTrue(done);
        if (ok < 0) py.Err_Clear();
        status = ok > 0 ? 0 : 2; /* fmi2OK, or fmi2Discard as pythonfmu returns for False */
        py.DecRef(done);
    }
    if (t) py.DecRef(t);
    if (h) py.DecRef(h);
    forward_log(f);
    py.GILState_Release(gil);
    return status;
}
