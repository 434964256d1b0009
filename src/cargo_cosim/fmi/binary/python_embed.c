/*
 * Host-independent Python for the FMU binary (cargo_fmi2.h): libpython, the interpreter, the C API table.
 *
 * libpython. In a Python host (FMPy, libcosimpy, PyFMI) the process already has the Python symbols and a
 * running interpreter: nothing is loaded or started, the FMU uses the host's interpreter. A host without Python
 * (ecos, the cosim CLI, fmusim) has neither, and this binary does not link libpython (such a host could not even
 * load it: "undefined symbol: _Py_NoneStruct"). Then libpython is loaded RTLD_GLOBAL from the first of:
 * $CARGO_COSIM_LIBPYTHON (an explicit path, no fallback); the libpython of $CARGO_COSIM_PYTHON (a python3
 * executable, no fallback); <prefix>/lib/libpython3.Y.so[.1.0] for every PYTHONPATH entry
 * <prefix>/lib/python3.Y/...; the libpython of the `python3` on PATH; libpython3.Y.so.1.0 on the loader's
 * search path. LD_PRELOAD of libpython still works (then nothing is loaded). When the library came from a python3
 * executable ($CARGO_COSIM_PYTHON or PATH), that executable becomes the embedded interpreter's program name, so
 * its sys.path is the executable's own: a virtual environment's python3 (which links the base interpreter's
 * libpython) brings the venv's site-packages, where numpy and scipy are.
 *
 * The interpreter. Started once per process, by the first fmi2Instantiate, with Py_InitializeEx(0) (no signal
 * handlers in the host), and never finalized: finalizing an interpreter that loaded scipy's extension modules is
 * unsupported territory (with pythonfmu's binary, which did finalize from a library destructor, it corrupted the
 * heap of ecos after the run now and then); the process exit reclaims the memory. Nothing of this library is
 * referenced by a Python object (no C types, functions or capsules are handed to Python), so a host may dlclose
 * it at any time after the last fmi2FreeInstance, and the exit of a Python host is the interpreter's normal one.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <wchar.h>

#include "cargo_fmi2.h"

PyApi py;

static pthread_mutex_t ready_mutex = PTHREAD_MUTEX_INITIALIZER;
static int ready = 0;               /* 1: `py` is filled and an interpreter runs (under ready_mutex) */
static char failure[4608];          /* why the last attempt failed */
static wchar_t program_name[2048];  /* the python3 whose libpython was loaded, or empty */

static void *open_global(const char *path, char *tried, size_t size) {
    void *h = dlopen(path, RTLD_NOW | RTLD_GLOBAL);
    size_t used = strlen(tried);
    if (!h && used + 1 < size) snprintf(tried + used, size - used, "%s%s", used ? ", " : "", path);
    return h;
}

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

/* Make libpython's symbols global if the host has none (file comment); on failure `failure` says what was tried. */
static int load_libpython(void) {
    char tried[2048] = "", path[2048], versions[256] = "";
    const char *env;
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized")) return 1;
    if ((env = getenv("CARGO_COSIM_LIBPYTHON")) && *env) {
        if (open_global(env, tried, sizeof tried)) return 1;
        snprintf(failure, sizeof failure, "cannot load CARGO_COSIM_LIBPYTHON=%s: %s", env, dlerror());
        return 0;
    }
    if ((env = getenv("CARGO_COSIM_PYTHON")) && *env) {
        if (load_from_python(env, tried, sizeof tried)) return 1;
        snprintf(failure, sizeof failure, "cannot load the libpython of CARGO_COSIM_PYTHON=%s (tried: %s)",
                 env, tried[0] ? tried : env);
        return 0;
    }
    if ((env = getenv("PYTHONPATH"))) { /* <prefix>/lib/python3.Y/site-packages -> <prefix>/lib/libpython3.Y.so */
        const char *entry = env;
        while (*entry) {
            size_t n = strcspn(entry, ":");
            char item[1024], *pyfolder, *version;
            snprintf(item, sizeof item, "%.*s", (int)(n < sizeof item ? n : sizeof item - 1), entry);
            entry += n + (entry[n] == ':');
            if (!(pyfolder = strstr(item, "/python3."))) continue;
            version = pyfolder + strlen("/python");                    /* "3.Y/site-packages" */
            size_t minor = strspn(version + 2, "0123456789");
            if (minor == 0 || (version[2 + minor] != '/' && version[2 + minor] != '\0')) continue;
            version[2 + minor] = '\0';                                 /* "3.Y" */
            *pyfolder = '\0';                                          /* item = "<prefix>/lib" */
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
    snprintf(failure, sizeof failure, "this host has no Python and no libpython was found (tried: %s)",
             tried[0] ? tried : "nothing: no PYTHONPATH entry <prefix>/lib/python3.Y/..., no python3 on PATH");
    return 0;
}

/* Resolve the C API; 0 and `failure` naming the first missing symbol if this libpython lacks one. */
static int resolve_api(void) {
    const char *missing = NULL;
#define SYM(field, name)                                              \
    do {                                                              \
        *(void **)&py.field = dlsym(RTLD_DEFAULT, name);              \
        if (!py.field && !missing) missing = name;                    \
    } while (0)
    SYM(GILState_Ensure, "PyGILState_Ensure"); SYM(GILState_Release, "PyGILState_Release");
    SYM(Import_ImportModule, "PyImport_ImportModule"); SYM(Object_GetAttrString, "PyObject_GetAttrString");
    SYM(Object_CallFunctionObjArgs, "PyObject_CallFunctionObjArgs"); SYM(Object_Str, "PyObject_Str");
    SYM(Object_IsTrue, "PyObject_IsTrue");
    SYM(Tuple_New, "PyTuple_New"); SYM(Tuple_SetItem, "PyTuple_SetItem"); SYM(Tuple_GetItem, "PyTuple_GetItem");
    SYM(Tuple_Size, "PyTuple_Size");
    SYM(Long_FromUnsignedLong, "PyLong_FromUnsignedLong"); SYM(Long_FromLong, "PyLong_FromLong");
    SYM(Long_AsLong, "PyLong_AsLong"); SYM(Float_FromDouble, "PyFloat_FromDouble");
    SYM(Float_AsDouble, "PyFloat_AsDouble"); SYM(Bool_FromLong, "PyBool_FromLong");
    SYM(List_Size, "PyList_Size"); SYM(List_GetItem, "PyList_GetItem"); SYM(List_SetSlice, "PyList_SetSlice");
    SYM(List_Insert, "PyList_Insert");
    SYM(Unicode_FromString, "PyUnicode_FromString"); SYM(Unicode_AsUTF8, "PyUnicode_AsUTF8");
    SYM(Bytes_FromStringAndSize, "PyBytes_FromStringAndSize"); SYM(Bytes_AsStringAndSize, "PyBytes_AsStringAndSize");
    SYM(Sys_GetObject, "PySys_GetObject");
    SYM(Err_Occurred, "PyErr_Occurred"); SYM(Err_Fetch, "PyErr_Fetch"); SYM(Err_Restore, "PyErr_Restore"); SYM(Err_Clear, "PyErr_Clear");
    SYM(IncRef, "Py_IncRef"); SYM(DecRef, "Py_DecRef"); SYM(None, "_Py_NoneStruct");
#undef SYM
    if (missing) snprintf(failure, sizeof failure, "the libpython of this process lacks %s", missing);
    return missing == NULL;
}

/* Start the embedded interpreter if the host has none (file comment). */
static int start_interpreter(void) {
    typedef int IsInitializedFn(void);
    typedef void InitializeExFn(int);
    typedef void *SaveThreadFn(void);
    typedef void SetProgramNameFn(const wchar_t *);
    IsInitializedFn *is_initialized = (IsInitializedFn *)dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    InitializeExFn *initialize = (InitializeExFn *)dlsym(RTLD_DEFAULT, "Py_InitializeEx");
    SaveThreadFn *save_thread = (SaveThreadFn *)dlsym(RTLD_DEFAULT, "PyEval_SaveThread");
    SetProgramNameFn *set_program_name = (SetProgramNameFn *)dlsym(RTLD_DEFAULT, "Py_SetProgramName");
    if (!is_initialized || !initialize || !save_thread) {
        snprintf(failure, sizeof failure, "the libpython of this process lacks Py_InitializeEx or PyEval_SaveThread");
        return 0;
    }
    if (is_initialized()) return 1;
    /* the python3 the library came from (its venv and site-packages); else the library itself, so that the
     * prefix is the one that libpython belongs to (not that of whichever python3 is first on PATH) */
    if (!program_name[0]) {
        Dl_info info;
        if (!dladdr((void *)is_initialized, &info) || !info.dli_fname ||
            mbstowcs(program_name, info.dli_fname, sizeof program_name / sizeof *program_name - 1) == (size_t)-1)
            program_name[0] = L'\0';
    }
    if (set_program_name && program_name[0]) set_program_name(program_name);
    initialize(0);
    save_thread(); /* release the GIL: every FMI call takes it with PyGILState_Ensure */
    return 1;
}

int python_ready(char *why, size_t size) {
    pthread_mutex_lock(&ready_mutex);
    if (!ready) {
        failure[0] = '\0'; /* tried again at every fmi2Instantiate until it works, as the environment may change */
        if (load_libpython() && resolve_api() && start_interpreter()) ready = 1;
    }
    if (!ready) snprintf(why, size, "%s", failure[0] ? failure : "the Python C API is not available");
    pthread_mutex_unlock(&ready_mutex);
    return ready;
}

const char *python_library(void) {
    Dl_info info;
    void *symbol = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    return symbol && dladdr(symbol, &info) && info.dli_fname ? info.dli_fname : "?";
}
