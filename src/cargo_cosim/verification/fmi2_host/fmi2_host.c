/* A minimal FMI 2.0 co-simulation host, one source for Linux (dlopen) and Windows (LoadLibrary; cross-compiled
 * with MinGW-w64 and run under Wine by cargo_cosim.verification.windows): loads the binaries of several FMUs,
 * sets parameters, connects outputs to inputs and steps them together, Jacobi, inputs held over the step
 * (t_k = k h, never accumulated), writing every recorded value at every communication point with 17
 * significant digits. What it checks: that a native FMU's win64 binary runs in a Windows process and gives the
 * numbers of its linux64 binary.
 *
 * Usage: fmi2_host CONFIG OUT.csv. CONFIG, one directive per line (fields separated by single spaces):
 *   fmu NAME LIBRARY GUID            load LIBRARY (the FMU's binaries/<platform>/<id>.dll|.so) as NAME; on Linux
 *                                    its fmuResourceLocation is file://<unzipped FMU>/resources (two folders
 *                                    above LIBRARY), as hosts derive it; on Windows it is empty
 *   real NAME VR VALUE | int NAME VR VALUE   start values (set in initialization mode)
 *   connect FROM VR TO VR            Real output FROM.VR feeds Real input TO.VR
 *   record NAME VR LABEL             a Real column of OUT.csv
 *   run H N                          N steps of H seconds
 * Exit status: 0 ran, 1 an FMI call failed (its message on stderr), 2 bad usage or configuration. */
#ifndef _WIN32
#define _XOPEN_SOURCE 700 /* realpath */
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE library_t;
static library_t open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(library_t lib, const char *name) { return (void *)GetProcAddress(lib, name); }
#else
#include <dlfcn.h>
typedef void *library_t;
static library_t open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(library_t lib, const char *name) { return dlsym(lib, name); }
#endif

#include "fmi2Functions.h"

#define MAX_FMUS 8
#define MAX_ITEMS 256

typedef struct {
    char name[256];
    fmi2Component c;
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2TerminateTYPE *terminate;
    fmi2FreeInstanceTYPE *free_instance;
} fmu_t;

typedef struct { int fmu; unsigned vr; double value; int is_int; } start_t;
typedef struct { int from, to; unsigned from_vr, to_vr; } link_t;
typedef struct { int fmu; unsigned vr; char label[256]; } column_t;

static fmu_t fmus[MAX_FMUS];
static int n_fmus;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    if (status >= fmi2Error) fprintf(stderr, "%s [%s]: %s\n", instance, category, message);
}

static int find(const char *name) {
    for (int i = 0; i < n_fmus; ++i)
        if (strcmp(fmus[i].name, name) == 0) return i;
    return -1;
}

#define LOAD(field, type, fname)                                                                                \
    if ((f->field = (type *)symbol(lib, fname)) == NULL) {                                                      \
        fprintf(stderr, "fmi2_host: %s has no %s\n", path, fname);                                             \
        return 2;                                                                                                \
    }

static int load(const char *name, const char *path, const char *guid) {
    static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    if (n_fmus == MAX_FMUS) return 2;
    library_t lib = open_library(path);
    if (lib == NULL) {
        fprintf(stderr, "fmi2_host: cannot load %s\n", path);
        return 2;
    }
    fmu_t *f = &fmus[n_fmus];
    snprintf(f->name, sizeof f->name, "%s", name);
    LOAD(instantiate, fmi2InstantiateTYPE, "fmi2Instantiate")
    LOAD(setup, fmi2SetupExperimentTYPE, "fmi2SetupExperiment")
    LOAD(enter, fmi2EnterInitializationModeTYPE, "fmi2EnterInitializationMode")
    LOAD(exit_init, fmi2ExitInitializationModeTYPE, "fmi2ExitInitializationMode")
    LOAD(set_real, fmi2SetRealTYPE, "fmi2SetReal")
    LOAD(set_integer, fmi2SetIntegerTYPE, "fmi2SetInteger")
    LOAD(get_real, fmi2GetRealTYPE, "fmi2GetReal")
    LOAD(do_step, fmi2DoStepTYPE, "fmi2DoStep")
    LOAD(terminate, fmi2TerminateTYPE, "fmi2Terminate")
    LOAD(free_instance, fmi2FreeInstanceTYPE, "fmi2FreeInstance")
    char resources[4200] = "";
#ifndef _WIN32
    char absolute[4096]; /* PATH_MAX on Linux */
    char *slash;
    if (realpath(path, absolute) != NULL && (slash = strrchr(absolute, '/')) != NULL) { /* .../binaries/linux64/x.so */
        *slash = '\0';
        if ((slash = strrchr(absolute, '/')) != NULL) *slash = '\0';
        if ((slash = strrchr(absolute, '/')) != NULL) *slash = '\0';
        snprintf(resources, sizeof resources, "file://%s/resources", absolute);
    }
#endif
    f->c = f->instantiate(name, fmi2CoSimulation, guid, resources, &callbacks, fmi2False, fmi2False);
    if (f->c == NULL) {
        fprintf(stderr, "fmi2_host: fmi2Instantiate of %s failed\n", name);
        return 1;
    }
    n_fmus++;
    return 0;
}

#define CHECK(call, what)                                                                                       \
    if ((call) > fmi2Warning) {                                                                                 \
        fprintf(stderr, "fmi2_host: %s failed\n", what);                                                        \
        return 1;                                                                                                \
    }

int main(int argc, char **argv) {
    static start_t starts[MAX_ITEMS];
    static link_t links[MAX_ITEMS];
    static column_t columns[MAX_ITEMS];
    int n_starts = 0, n_links = 0, n_columns = 0, rc;
    double h = 0.0;
    long n_steps = -1;
    char line[1024], a[256], b[512], c[256], d[256];
    if (argc != 3) {
        fprintf(stderr, "usage: fmi2_host CONFIG OUT.csv\n");
        return 2;
    }
    FILE *config = fopen(argv[1], "r");
    if (config == NULL) {
        fprintf(stderr, "fmi2_host: cannot read %s\n", argv[1]);
        return 2;
    }
    while (fgets(line, sizeof line, config) != NULL) {
        if (sscanf(line, "fmu %255s %511s %255s", a, b, c) == 3) {
            if ((rc = load(a, b, c)) != 0) return rc;
        } else if (n_starts < MAX_ITEMS && sscanf(line, "real %255s %255s %255s", a, c, d) == 3) {
            starts[n_starts++] = (start_t){find(a), (unsigned)strtoul(c, NULL, 10), strtod(d, NULL), 0};
        } else if (n_starts < MAX_ITEMS && sscanf(line, "int %255s %255s %255s", a, c, d) == 3) {
            starts[n_starts++] = (start_t){find(a), (unsigned)strtoul(c, NULL, 10), strtod(d, NULL), 1};
        } else if (n_links < MAX_ITEMS && sscanf(line, "connect %255s %255s %511s %255s", a, c, b, d) == 4) {
            links[n_links++] = (link_t){find(a), find(b), (unsigned)strtoul(c, NULL, 10), (unsigned)strtoul(d, NULL, 10)};
        } else if (n_columns < MAX_ITEMS && sscanf(line, "record %255s %255s %255s", a, c, d) == 3) {
            columns[n_columns] = (column_t){find(a), (unsigned)strtoul(c, NULL, 10), ""};
            snprintf(columns[n_columns++].label, sizeof columns[0].label, "%s", d);
        } else if (sscanf(line, "run %255s %ld", a, &n_steps) == 2) {
            h = strtod(a, NULL);
        } else if (line[0] != '\n' && line[0] != '#') {
            fprintf(stderr, "fmi2_host: %s: cannot read the line: %s", argv[1], line);
            return 2;
        }
    }
    fclose(config);
    for (int i = 0; i < n_starts; ++i)
        if (starts[i].fmu < 0) return 2;
    for (int i = 0; i < n_links; ++i)
        if (links[i].from < 0 || links[i].to < 0) return 2;
    for (int i = 0; i < n_columns; ++i)
        if (columns[i].fmu < 0) return 2;
    if (!(h > 0.0) || n_steps < 0) {
        fprintf(stderr, "fmi2_host: no 'run H N' line\n");
        return 2;
    }
    FILE *out = fopen(argv[2], "w");
    if (out == NULL) return 2;
    for (int i = 0; i < n_fmus; ++i) {
        fmu_t *f = &fmus[i];
        CHECK(f->setup(f->c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment")
        CHECK(f->enter(f->c), "fmi2EnterInitializationMode")
    }
    for (int i = 0; i < n_starts; ++i) {
        fmu_t *f = &fmus[starts[i].fmu];
        if (starts[i].is_int) {
            const fmi2Integer v = (fmi2Integer)starts[i].value;
            CHECK(f->set_integer(f->c, &starts[i].vr, 1, &v), "fmi2SetInteger")
        } else {
            CHECK(f->set_real(f->c, &starts[i].vr, 1, &starts[i].value), "fmi2SetReal")
        }
    }
    for (int i = 0; i < n_fmus; ++i) CHECK(fmus[i].exit_init(fmus[i].c), "fmi2ExitInitializationMode")
    /* the coupled initial values: outputs propagated to inputs until they settle (at most n_links passes) */
    for (int pass = 0; pass <= n_links; ++pass) {
        for (int i = 0; i < n_links; ++i) {
            double value;
            CHECK(fmus[links[i].from].get_real(fmus[links[i].from].c, &links[i].from_vr, 1, &value), "fmi2GetReal")
            CHECK(fmus[links[i].to].set_real(fmus[links[i].to].c, &links[i].to_vr, 1, &value), "fmi2SetReal")
        }
    }
    fprintf(out, "time");
    for (int i = 0; i < n_columns; ++i) fprintf(out, ",%s", columns[i].label);
    fprintf(out, "\n");
    static double values[MAX_ITEMS];
    for (long k = 0; k <= n_steps; ++k) {
        const double t = k * h;
        if (k > 0) { /* Jacobi: every input from the outputs at t_(k-1), then every FMU steps */
            for (int i = 0; i < n_links; ++i)
                CHECK(fmus[links[i].from].get_real(fmus[links[i].from].c, &links[i].from_vr, 1, &values[i]),
                      "fmi2GetReal")
            for (int i = 0; i < n_links; ++i)
                CHECK(fmus[links[i].to].set_real(fmus[links[i].to].c, &links[i].to_vr, 1, &values[i]), "fmi2SetReal")
            for (int i = 0; i < n_fmus; ++i) CHECK(fmus[i].do_step(fmus[i].c, (k - 1) * h, h, fmi2True), "fmi2DoStep")
        }
        fprintf(out, "%.17g", t);
        for (int i = 0; i < n_columns; ++i) {
            double value;
            CHECK(fmus[columns[i].fmu].get_real(fmus[columns[i].fmu].c, &columns[i].vr, 1, &value), "fmi2GetReal")
            fprintf(out, ",%.17g", value);
        }
        fprintf(out, "\n");
    }
    fclose(out);
    for (int i = 0; i < n_fmus; ++i) {
        fmus[i].terminate(fmus[i].c);
        fmus[i].free_instance(fmus[i].c);
    }
    return 0;
}
