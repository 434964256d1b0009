/*
 * cargo-cosim FMI 2.0 status shim: the binary <modelIdentifier>.so of every cargo-cosim FMU.
 *
 * It forwards every fmi2 call to pythonfmu's export library (shipped next to it as libpythonfmu-export.so) and
 * adds what pythonfmu 0.7 lacks (8. is at the end of this list):
 *  1. fmi2Error. pythonfmu maps a Python exception to fmi2Fatal (and frees the Python instance the host still
 *     holds), and a do_step that returns False to fmi2Discard; nothing yields fmi2Error. The Python side
 *     (CargoSlave) never raises: it logs the failure with status fmi2Error. This shim records the worst status
 *     logged during each call and returns fmi2Error when the call itself reported OK/Warning/Discard but an
 *     error was logged; a logged warning with an OK call gives fmi2Warning.
 *  2. Logging. pythonfmu drops every message unless the host switched debug logging on. The shim runs the inner
 *     instance with logging on and forwards to the host every message of status >= fmi2Warning, and OK messages
 *     only when the host asked for debug logging (of that category). The message is the format argument of
 *     the FMI logger (hosts that do not format, such as FMPy, print it as is) with every '%' doubled, so that
 *     hosts that do format print the text unchanged and never read a Python '%' as a directive.
 *  3. Exit in non-Python hosts. pythonfmu initializes Python in a thread of its own and finalizes it from its
 *     library destructor at process exit; with scipy's extension modules loaded (the road physics imports
 *     scipy.signal) that finalization intermittently corrupted the heap of ecos (abort/segfault after the
 *     run, results already written). Finalizing an interpreter that loaded scipy is unsupported territory
 *     (scipy/uarray shutdown issues), so the shim initializes the interpreter itself, once, before pythonfmu
 *     does (Py_InitializeEx(0): no signal handlers in the host) and never finalizes it: pythonfmu then finds
 *     Python initialized and leaves finalization alone, and the process exit reclaims the memory. In a Python
 *     host (FMPy, libcosimpy) the interpreter is already running and nothing changes.
 *  4. libpython in non-Python hosts. pythonfmu's library calls the Python C API but does not link libpython: in
 *     a host without Python symbols (ecos, the cosim CLI) its dlopen fails ("undefined symbol: _Py_NoneStruct").
 *     If no Py_IsInitialized is visible, the shim loads libpython itself, RTLD_GLOBAL, from the first of:
 *     $CARGO_COSIM_LIBPYTHON (an explicit path, no fallback); the libpython of $CARGO_COSIM_PYTHON (a python3
 *     executable, no fallback); <prefix>/lib/libpython3.Y.so[.1.0] for every PYTHONPATH entry
 *     <prefix>/lib/python3.Y/...; the libpython of the `python3` on PATH; libpython3.Y.so.1.0 on the loader's
 *     search path. LD_PRELOAD of libpython still works (then nothing is loaded). When the library came from a
 *     python3 executable ($CARGO_COSIM_PYTHON or PATH), that executable becomes the embedded interpreter's
 *     program name, so its sys.path is the executable's own: a virtual environment's python3 (which links the
 *     base interpreter's libpython) brings the venv's site-packages, where numpy and scipy are.
 *  5. Failures nobody can miss. A failed fmi2Instantiate returns NULL and logs the cause and the fix (fmi2Fatal),
 *     and also writes them to stderr: ecos 0.7.2 shows FMU messages only at debug level, wraps the NULL in a
 *     non-NULL handle of its own and ignores every status. Such a host then calls the FMU with a NULL instance
 *     (undefined in FMI 2.0) and would write the zeros of its buffers as results, exit status 0; the shim ends
 *     that process instead (message on stderr, _exit(1)). Hosts that honour the NULL never get that far.
 *  6. A clean process exit. pythonfmu's library keeps its interpreter guard in a namespace-scope
 *     std::shared_ptr<PyState> (PySlaveInstance.cpp) and also clears that pointer from an
 *     __attribute__((destructor)) function (onLibraryUnload -> finalizePythonInterpreter: pyState = nullptr).
 *     On dlclose the two run in a safe order (.fini_array first, then the C++ static destructors), but the
 *     library is never dlclosed (this shim keeps it loaded) and at exit() the order is reversed: the static
 *     destructors run from the atexit list first (~shared_ptr drops the last reference and deletes the
 *     128-byte control block, leaving the stale pointer in place), then _dl_fini runs onLibraryUnload, whose
 *     assignment decrements the use count inside the freed block, and frees it a second time if that word
 *     reads 1. Valgrind: "Invalid read of size 4 at finalizePythonInterpreter (_dl_fini) ... 8 bytes inside a
 *     block of size 128 free'd by operator delete (__run_exit_handlers)". Depending on what the freed chunk
 *     is by then, the decrement hits a malloc bin pointer (the intermittent "corrupted double-linked list"
 *     abort at teardown, after all results were written), the tcache key (silent), or a live object.
 *     The shim therefore calls finalizePythonInterpreter itself from an atexit handler registered right after
 *     it loaded the library: the atexit list runs last-registered first, so the pointer is already empty when
 *     the static destructor and onLibraryUnload run, and both are no-ops. In a shared object atexit binds to
 *     the shim's own image, so the handler also runs when the host unloads the shim (dlclose), which is just
 *     as safe: live instances hold their own reference to the PyState, only the library's own is dropped.
 *  7. Fast calls. fmi2Get/fmi2Set of Real, Integer and Boolean and fmi2DoStep call the model's Python methods
 *     directly (fast_calls.c: ~0.7 us less per call than pythonfmu's path) when the model registered itself
 *     (CargoSlave's _LAST_CREATED) and the Python C API is reachable; otherwise, and for every other call,
 *     pythonfmu's library is used. The instance is taken right after pythonfmu created it, under
 *     fast_mutex, and again after fmi2Reset (pythonfmu builds a new Python instance there). With fast doStep
 *     the shim answers fmi2GetRealStatus(fmi2LastSuccessfulTime) itself, as cppfmu would: t + h after a
 *     successful step, t after a refused one.
 *  8. The GUID. pythonfmu's fmi2Instantiate accepts any fmuGUID; the shim is compiled with the FMU's own
 *     (CARGO_COSIM_GUID, from the build) and refuses another one (FMI 2.0.4 section 2.1.5), saying both.
 * After an fmi2Fatal the instance is marked dead: every later call returns fmi2Error without touching the freed
 * Python objects, and fmi2FreeInstance does not call into the inner library (a leak instead of a crash).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <wchar.h>

#include "fast_calls.h"
#include "fmi2Functions.h"

#ifndef INNER_LIBRARY_NAME
#define INNER_LIBRARY_NAME "libpythonfmu-export.so"
#endif
#define MAX_CATEGORIES 16

typedef struct {
    fmi2GetTypesPlatformTYPE *GetTypesPlatform;
    fmi2GetVersionTYPE *GetVersion;
    fmi2SetDebugLoggingTYPE *SetDebugLogging;
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2ResetTYPE *Reset;
    fmi2GetRealTYPE *GetReal;
    fmi2GetIntegerTYPE *GetInteger;
    fmi2GetBooleanTYPE *GetBoolean;
    fmi2GetStringTYPE *GetString;
    fmi2SetRealTYPE *SetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2SetBooleanTYPE *SetBoolean;
    fmi2SetStringTYPE *SetString;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
    fmi2DoStepTYPE *DoStep;
    fmi2GetRealStatusTYPE *GetRealStatus;
    void (*FinalizePythonInterpreter)(void); /* pythonfmu's own, optional (see 6. above) */
} Inner;

typedef struct {
    fmi2Component inner;
    fmi2CallbackFunctions host;
    fmi2CallbackFunctions mine;
    fmi2Status worst;
    int dead;
    int host_logging;
    size_t n_categories;
    char *categories[MAX_CATEGORIES];
    char *instance_name;
    char *resource_location;
    FastCalls *fast;    /* the model's Python methods for fmi2Get/fmi2Set, NULL = pythonfmu's path (see 7.) */
    int stepped;        /* a fast doStep happened: last_successful_time is the answer (see 7.) */
    fmi2Real last_successful_time;
    char failure[2048]; /* the first error pythonfmu logged while instantiating (why it returned NULL) */
} Shim;

static Inner inner;
static int inner_loaded = 0;
static pthread_mutex_t inner_mutex = PTHREAD_MUTEX_INITIALIZER;
static pthread_mutex_t fast_mutex = PTHREAD_MUTEX_INITIALIZER; /* instance creation + taking it (see 7.) */
static char inner_error[4608];
static int instantiate_failed = 0; /* a fmi2Instantiate of this process returned NULL (see 5. above) */
static const char FIX[] = "set CARGO_COSIM_PYTHON to a python3 that has numpy and scipy (a venv's bin/python3 "
                          "works), or preload libpython3.X.so (LD_PRELOAD) and put numpy and scipy on PYTHONPATH "
                          "(README: \"Using the FMUs in another simulator\")";

static void *open_global(const char *path, char *tried, size_t size) {
    void *h = dlopen(path, RTLD_NOW | RTLD_GLOBAL);
    size_t used = strlen(tried);
    if (!h && used + 1 < size) snprintf(tried + used, size - used, "%s%s", used ? ", " : "", path);
    return h;
}

/* Make libpython's symbols global if the host has none (see 4. above). Called with inner_mutex held; on
 * failure inner_error names what was tried. */
/* Program name for the embedded interpreter (see 4. above): the python3 whose libpython was loaded, or empty. */
static wchar_t program_name[2048];

/* Ask the python3 executable `exe` for its libpython (LIBDIR/INSTSONAME) and for sys.executable; load the
 * library and, on success, keep the executable as the program name. 1 loaded, 0 not (tried names it). */
static int load_from_python(const char *exe, char *tried, size_t size) {
    char command[2304], path[2048] = "", executable[2048] = "";
    if (strchr(exe, '\'')) return 0; /* no shell quoting games: such a path is not tried */
    snprintf(command, sizeof command, "'%s' -c \"import sys, sysconfig as s; print((s.get_config_var('LIBDIR') or "
             "'') + '/' + (s.get_config_var('INSTSONAME') or '')); print(sys.executable)\" 2>/dev/null", exe);
    FILE *p = popen(command, "r");
    if (!p) return 0;
    int got = fgets(path, sizeof path, p) != NULL && fgets(executable, sizeof executable, p) != NULL;
    pclose(p);
    path[strcspn(path, "\n")] = '\0';
    executable[strcspn(executable, "\n")] = '\0';
    if (!got || !strstr(path, "/libpython")) {
        size_t used = strlen(tried);
        if (used + 1 < size) snprintf(tried + used, size - used, "%s%s (no libpython reported)", used ? ", " : "", exe);
        return 0;
    }
    if (!open_global(path, tried, size)) return 0;
    if (executable[0] == '/' && mbstowcs(program_name, executable, sizeof program_name / sizeof *program_name - 1)
                                    == (size_t)-1)
        program_name[0] = L'\0';
    return 1;
}

/* Make libpython's symbols global if the host has none (see 4. above). Called with inner_mutex held; on
 * failure inner_error names what was tried. */
static int load_libpython(void) {
    char tried[2048] = "", path[2048], versions[256] = "";
    const char *env;
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized")) return 1;
    if ((env = getenv("CARGO_COSIM_LIBPYTHON")) && *env) {
        if (open_global(env, tried, sizeof tried)) return 1;
        snprintf(inner_error, sizeof inner_error, "cannot load CARGO_COSIM_LIBPYTHON=%s: %s", env, dlerror());
        return 0;
    }
    if ((env = getenv("CARGO_COSIM_PYTHON")) && *env) {
        if (load_from_python(env, tried, sizeof tried)) return 1;
        snprintf(inner_error, sizeof inner_error, "cannot load the libpython of CARGO_COSIM_PYTHON=%s (tried: %s)",
                 env, tried[0] ? tried : env);
        return 0;
    }
    if ((env = getenv("PYTHONPATH"))) { /* <prefix>/lib/python3.Y/site-packages -> <prefix>/lib/libpython3.Y.so */
        const char *entry = env;
        while (*entry) {
            size_t n = strcspn(entry, ":");
            char item[1024], *py, *version;
            snprintf(item, sizeof item, "%.*s", (int)(n < sizeof item ? n : sizeof item - 1), entry);
            entry += n + (entry[n] == ':');
            if (!(py = strstr(item, "/python3."))) continue;
            version = py + strlen("/python");                        /* "3.Y/site-packages" */
            size_t minor = strspn(version + 2, "0123456789");
            if (minor == 0 || (version[2 + minor] != '/' && version[2 + minor] != '\0')) continue;
            version[2 + minor] = '\0';                                 /* "3.Y" */
            *py = '\0';                                                /* item = "<prefix>/lib" */
            snprintf(path, sizeof path, "%s/libpython%s.so.1.0", item, version);
            if (open_global(path, tried, sizeof tried)) return 1;
            snprintf(path, sizeof path, "%s/libpython%s.so", item, version);
            if (open_global(path, tried, sizeof tried)) return 1;
            if (strlen(versions) + strlen(version) + 2 < sizeof versions) {
                strcat(versions, version);
                strcat(versions, " ");
            }
        }
    }
    if (load_from_python("python3", tried, sizeof tried)) return 1; /* the python3 on PATH (popen's shell) */
    char *save = NULL;
    for (char *v = strtok_r(versions, " ", &save); v; v = strtok_r(NULL, " ", &save)) { /* the loader's search path */
        snprintf(path, sizeof path, "libpython%s.so.1.0", v);
        if (open_global(path, tried, sizeof tried)) return 1;
    }
    snprintf(inner_error, sizeof inner_error, "this host has no Python and no libpython was found (tried: %s)",
             tried[0] ? tried : "nothing: no PYTHONPATH entry <prefix>/lib/python3.Y/..., no python3 on PATH");
    return 0;
}


/* Start the embedded interpreter if the host has none (see 3. above); libpython is global by now (see 4.), as
 * pythonfmu's library needs it too. Called with inner_mutex held. */
static void ensure_python(void) {
    typedef int IsInitializedFn(void);
    typedef void InitializeExFn(int);
    typedef void *SaveThreadFn(void);
    typedef void SetProgramNameFn(const wchar_t *);
    IsInitializedFn *is_initialized = (IsInitializedFn *)dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    InitializeExFn *initialize = (InitializeExFn *)dlsym(RTLD_DEFAULT, "Py_InitializeEx");
    SaveThreadFn *save_thread = (SaveThreadFn *)dlsym(RTLD_DEFAULT, "PyEval_SaveThread");
    SetProgramNameFn *set_program_name = (SetProgramNameFn *)dlsym(RTLD_DEFAULT, "Py_SetProgramName");
    if (!is_initialized || !initialize || !save_thread || is_initialized()) return;
    /* the python3 the library came from (its venv and site-packages), else as pythonfmu: prefix from the build */
    if (set_program_name) set_program_name(program_name[0] ? program_name : L"./PythonFMU");
    initialize(0);
    save_thread(); /* release the GIL; pythonfmu takes it with PyGILState_Ensure on every call */
}

/* atexit handler (see 6. above): drop the pythonfmu library's own reference to its PyState before that
 * library's static destructors and its onLibraryUnload run. */
static void release_pythonfmu_state(void) {
    if (inner.FinalizePythonInterpreter) inner.FinalizePythonInterpreter();
}

static void *symbol(void *handle, const char *name, int *missing) {
    void *p = dlsym(handle, name);
    if (!p) *missing = 1;
    return p;
}

static int load_inner(void) {
    pthread_mutex_lock(&inner_mutex);
    if (!inner_loaded && !load_libpython()) {
        pthread_mutex_unlock(&inner_mutex);
        return 0;
    }
    ensure_python();
    if (!inner_loaded) {
        Dl_info info;
        char path[4096];
        if (!dladdr((void *)&load_inner, &info) || !info.dli_fname) {
            snprintf(inner_error, sizeof inner_error, "cannot locate the shim library itself");
        } else {
            const char *slash = strrchr(info.dli_fname, '/');
            size_t dir = slash ? (size_t)(slash - info.dli_fname + 1) : 0;
            snprintf(path, sizeof path, "%.*s%s", (int)dir, info.dli_fname, INNER_LIBRARY_NAME);
            void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
            if (!h) {
                const char *why = dlerror();
                snprintf(inner_error, sizeof inner_error, "cannot load %s: %s", path, why ? why : "");
            } else {
                int missing = 0;
#define LOAD(name) inner.name = (fmi2##name##TYPE *)symbol(h, "fmi2" #name, &missing)
                LOAD(GetTypesPlatform); LOAD(GetVersion); LOAD(SetDebugLogging); LOAD(Instantiate);
                LOAD(FreeInstance); LOAD(SetupExperiment); LOAD(EnterInitializationMode);
                LOAD(ExitInitializationMode); LOAD(Terminate); LOAD(Reset); LOAD(GetReal); LOAD(GetInteger);
                LOAD(GetBoolean); LOAD(GetString); LOAD(SetReal); LOAD(SetInteger); LOAD(SetBoolean);
                LOAD(SetString); LOAD(GetFMUstate); LOAD(SetFMUstate); LOAD(FreeFMUstate);
                LOAD(SerializedFMUstateSize); LOAD(SerializeFMUstate); LOAD(DeSerializeFMUstate); LOAD(DoStep);
                LOAD(GetRealStatus);
#undef LOAD
                /* registered after the dlopen above ran the library's constructors, so it runs before the
                 * static destructors those registered (see 6. above) */
                inner.FinalizePythonInterpreter = (void (*)(void))dlsym(h, "finalizePythonInterpreter");
                if (inner.FinalizePythonInterpreter) atexit(release_pythonfmu_state);
                if (missing) {
                    snprintf(inner_error, sizeof inner_error, "%s lacks an fmi2 function", path);
                } else {
                    inner_loaded = 1;
                }
            }
        }
    }
    pthread_mutex_unlock(&inner_mutex);
    return inner_loaded;
}

static void host_log(Shim *s, fmi2Status status, const char *category, const char *message) {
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

/* Logger given to the inner instance: the message is already complete text (pythonfmu passes no arguments). */
static void shim_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                        fmi2String message, ...) {
    Shim *s = (Shim *)env;
    (void)name;
    if (!s) return;
    if (status > s->worst) s->worst = status;
    if (!s->inner && status >= fmi2Error && !s->failure[0])
        snprintf(s->failure, sizeof s->failure, "%s", message ? message : "");
    host_log(s, status, category, message);
}

static void fast_log(void *env, int status, const char *category, const char *message) {
    shim_logger((fmi2ComponentEnvironment)env, NULL, (fmi2Status)status, category, message);
}

static fmi2Status finish(Shim *s, fmi2Status status) {
    if (status == fmi2Fatal || s->worst == fmi2Fatal) {
        s->dead = 1;
        return fmi2Fatal;
    }
    if (status == fmi2Pending) return status;
    if (s->worst == fmi2Error && status != fmi2Error) return fmi2Error;
    if (s->worst == fmi2Warning && status == fmi2OK) return fmi2Warning;
    return status;
}

/* fmi2Instantiate failed: tell the host's logger and stderr, with the fix (see 5. above). */
static fmi2Component instantiate_failure(Shim *s, const char *cause, const char *fix) {
    char text[8192];
    snprintf(text, sizeof text, "fmi2Instantiate failed: %s. Fix: %s", cause, fix);
    host_log(s, fmi2Fatal, "logStatusFatal", text);
    fprintf(stderr, "[cargo-cosim FMU %s] %s\n", s->instance_name, text);
    fflush(stderr);
    instantiate_failed = 1;
    free(s->instance_name);
    free(s->resource_location);
    free(s);
    return NULL;
}

/* A call with a NULL instance: fmi2Error, but after a failed fmi2Instantiate the host ignored the NULL and would
 * produce results from nothing (ecos 0.7.2 writes zeros and exits 0): end the process instead (see 5. above). */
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

#define SHIM(c) ((Shim *)(c))
#define GUARD(c)                                                                              \
    do {                                                                                      \
        if (!(c)) return null_instance(__func__);                                             \
        if (SHIM(c)->dead) {                                                                  \
            host_log(SHIM(c), fmi2Error, "logStatusError",                                    \
                     "the instance had a fatal error before: only fmi2FreeInstance is allowed"); \
            return fmi2Error;                                                                 \
        }                                                                                     \
        SHIM(c)->worst = fmi2OK;                                                              \
    } while (0)
#define FORWARD(c, call) do { GUARD(c); return finish(SHIM(c), inner.call); } while (0)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    if (!functions) return NULL;
    Shim *s = (Shim *)calloc(1, sizeof(Shim));
    if (!s) return NULL;
    s->host = *functions;
    s->instance_name = strdup(instanceName ? instanceName : "");
    s->host_logging = loggingOn;
#ifdef CARGO_COSIM_GUID
    if (!fmuGUID || strcmp(fmuGUID, CARGO_COSIM_GUID) != 0) { /* FMI 2.0.4 2.1.5: the host's GUID must match */
        char cause[512];
        snprintf(cause, sizeof cause, "the GUID %s given by the host does not match this FMU's %s (a modelDescription "
                 "of another FMU or of another build of it)", fmuGUID ? fmuGUID : "(NULL)", CARGO_COSIM_GUID);
        return instantiate_failure(s, cause, "instantiate with the guid of this FMU's modelDescription.xml");
    }
#endif
    if (!load_inner()) return instantiate_failure(s, inner_error, FIX);
    s->mine = *functions;
    s->mine.logger = shim_logger;
    s->mine.componentEnvironment = s;
    s->resource_location = strdup(fmuResourceLocation ? fmuResourceLocation : "");
    pthread_mutex_lock(&fast_mutex);
    s->inner = inner.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &s->mine, visible, fmi2True);
    if (s->inner) s->fast = fast_attach(s->resource_location, fast_log, s);
    pthread_mutex_unlock(&fast_mutex);
    if (!s->inner) {
        Dl_info python;
        char cause[4096];
        void *symbol_in_python = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
        const char *library = symbol_in_python && dladdr(symbol_in_python, &python) && python.dli_fname
                                  ? python.dli_fname : "?";
        snprintf(cause, sizeof cause, "the model's Python code did not load in the Python of %s: %s", library,
                 s->failure[0] ? s->failure : "(pythonfmu logged no reason)");
        return instantiate_failure(s, cause, FIX);
    }
    return s;
}

void fmi2FreeInstance(fmi2Component c) {
    Shim *s = SHIM(c);
    size_t i;
    if (!s) return;
    fast_detach(s->fast);
    if (!s->dead) inner.FreeInstance(s->inner);
    for (i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->instance_name);
    free(s->resource_location);
    free(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Shim *s = SHIM(c);
    size_t i;
    GUARD(c);
    for (i = 0; i < s->n_categories; i++) free(s->categories[i]);
    s->n_categories = 0;
    s->host_logging = loggingOn;
    for (i = 0; i < nCategories && i < MAX_CATEGORIES; i++) s->categories[s->n_categories++] = strdup(categories[i]);
    return fmi2OK; /* the inner instance keeps logging everything to the shim */
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    FORWARD(c, SetupExperiment(SHIM(c)->inner, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime));
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { FORWARD(c, EnterInitializationMode(SHIM(c)->inner)); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { FORWARD(c, ExitInitializationMode(SHIM(c)->inner)); }
fmi2Status fmi2Terminate(fmi2Component c) { FORWARD(c, Terminate(SHIM(c)->inner)); }
fmi2Status fmi2Reset(fmi2Component c) {
    Shim *s = SHIM(c);
    fmi2Status status;
    GUARD(c);
    pthread_mutex_lock(&fast_mutex);  /* pythonfmu builds a new Python instance: take that one (see 7.) */
    fast_detach(s->fast);
    s->fast = NULL;
    s->stepped = 0;
    status = inner.Reset(s->inner);
    if (status <= fmi2Warning) s->fast = fast_attach(s->resource_location, fast_log, s);
    pthread_mutex_unlock(&fast_mutex);
    return finish(s, status);
}

/* fmi2Get/fmi2Set of a fast kind: the model's methods (see 7.), else pythonfmu's */
#define FAST_GET(c, kind, inner_call)                                                          \
    do {                                                                                       \
        GUARD(c);                                                                              \
        if (SHIM(c)->fast) return finish(SHIM(c), (fmi2Status)fast_get(SHIM(c)->fast, kind, vr, nvr, value)); \
        return finish(SHIM(c), inner.inner_call);                                              \
    } while (0)
#define FAST_SET(c, kind, inner_call)                                                          \
    do {                                                                                       \
        GUARD(c);                                                                              \
        if (SHIM(c)->fast) return finish(SHIM(c), (fmi2Status)fast_set(SHIM(c)->fast, kind, vr, nvr, value)); \
        return finish(SHIM(c), inner.inner_call);                                              \
    } while (0)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    FAST_GET(c, FAST_REAL, GetReal(SHIM(c)->inner, vr, nvr, value));
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    FAST_GET(c, FAST_INTEGER, GetInteger(SHIM(c)->inner, vr, nvr, value));
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    FAST_GET(c, FAST_BOOLEAN, GetBoolean(SHIM(c)->inner, vr, nvr, value));
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    FORWARD(c, GetString(SHIM(c)->inner, vr, nvr, value));
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    FAST_SET(c, FAST_REAL, SetReal(SHIM(c)->inner, vr, nvr, value));
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    FAST_SET(c, FAST_INTEGER, SetInteger(SHIM(c)->inner, vr, nvr, value));
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    FAST_SET(c, FAST_BOOLEAN, SetBoolean(SHIM(c)->inner, vr, nvr, value));
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    FORWARD(c, SetString(SHIM(c)->inner, vr, nvr, value));
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    GUARD(c);
    if (state && *state) {  /* FMI: overwrite the given state; pythonfmu would leak it, so free it first */
        inner.FreeFMUstate(SHIM(c)->inner, state);
        *state = NULL;
    }
    return finish(SHIM(c), inner.GetFMUstate(SHIM(c)->inner, state));
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) { FORWARD(c, SetFMUstate(SHIM(c)->inner, state)); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    GUARD(c);
    if (!state || !*state) return fmi2OK;
    fmi2Status status = finish(SHIM(c), inner.FreeFMUstate(SHIM(c)->inner, state));
    *state = NULL;
    return status;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    FORWARD(c, SerializedFMUstateSize(SHIM(c)->inner, state, size));
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    FORWARD(c, SerializeFMUstate(SHIM(c)->inner, state, bytes, size));
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    FORWARD(c, DeSerializeFMUstate(SHIM(c)->inner, bytes, size, state));
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Shim *s = SHIM(c);
    GUARD(c);
    if (s->fast) {
        fmi2Status status = (fmi2Status)fast_do_step(s->fast, currentCommunicationPoint, communicationStepSize);
        s->stepped = 1;
        s->last_successful_time = status == fmi2OK ? currentCommunicationPoint + communicationStepSize
                                                   : currentCommunicationPoint;
        return finish(s, status);
    }
    return finish(s, inner.DoStep(s->inner, currentCommunicationPoint, communicationStepSize,
                                  noSetFMUStatePriorToCurrentPoint));
}

static fmi2Status unsupported(fmi2Component c, const char *what) {
    if (!c) return null_instance(what);
    GUARD(c);
    host_log(SHIM(c), fmi2Error, "logStatusError", what);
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
    if (c && !SHIM(c)->dead && SHIM(c)->stepped && s == fmi2LastSuccessfulTime && value) {
        *value = SHIM(c)->last_successful_time; /* the fast doStep's (see 7.) */
        return fmi2OK;
    }
    FORWARD(c, GetRealStatus(SHIM(c)->inner, s, value));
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
