/*
 * cargo-cosim's FMI 2.0 co-simulation binary for Python FMUs: the one header of binaries/linux64/<id>.so.
 *
 * Two sources share it:
 *   python_embed.c  host-independent Python: find and load libpython when the host has none, start the
 *                   interpreter once per process (never finalized), resolve the Python C API into `py`;
 *   fmi2_python.c   the FMI 2.0 functions: import the model module from resources/, construct the model
 *                   (a CargoSlave) and call it; statuses, logging, FMU state, strings, the GUID check.
 *
 * The Python side of the boundary is declared, not guessed: the binary calls exactly the methods listed in
 * CARGO_FMI2_METHODS below, and those are the members of the Protocol Fmi2Model in
 * cargo_cosim/fmi/runtime/binary_interface.py (its docstring states what each returns; a test keeps the two
 * lists equal and checks that CargoSlave implements them). No other attribute of a Python object is read.
 *
 * The binary does not link libpython (a host without Python symbols could not load it): every C API function
 * is resolved with dlsym at the first fmi2Instantiate, and only functions of the stable ABI are used.
 */
#ifndef CARGO_FMI2_H
#define CARGO_FMI2_H

#include <stddef.h>
#include <sys/types.h>

/* ------------------------------------------------------------------ the declared Python interface */
/* X(C field, Python name): the methods of Fmi2Model (binary_interface.py), bound once per instance. The class
 * method fmi2_instantiate (CARGO_FMI2_FACTORY) builds the instance; CARGO_FMI2_MESSAGES is called once per
 * instance and returns the list the model appends its log messages to, as (status, category, text) tuples. */
#define CARGO_FMI2_METHODS(X)                                         \
    X(setup_experiment, "setup_experiment")                           \
    X(enter_initialization_mode, "enter_initialization_mode")         \
    X(exit_initialization_mode, "exit_initialization_mode")           \
    X(do_step, "do_step")                                             \
    X(terminate, "terminate")                                         \
    X(get_real, "get_real")                                           \
    X(get_integer, "get_integer")                                     \
    X(get_boolean, "get_boolean")                                     \
    X(get_string, "get_string")                                       \
    X(set_real, "set_real")                                           \
    X(set_integer, "set_integer")                                     \
    X(set_boolean, "set_boolean")                                     \
    X(set_string, "set_string")                                       \
    X(reader, "fmi2_reader")                                          \
    X(writer, "fmi2_writer")                                          \
    X(get_state, "fmi2_get_state")                                    \
    X(set_state, "fmi2_set_state")                                    \
    X(state_to_bytes, "fmi2_state_to_bytes")                          \
    X(state_from_bytes, "fmi2_state_from_bytes")
#define CARGO_FMI2_FACTORY "fmi2_instantiate"
#define CARGO_FMI2_MESSAGES "fmi2_messages"

/* value kinds of fmi2_reader/fmi2_writer (binary_interface.py: KIND_REAL, KIND_INTEGER, KIND_BOOLEAN) */
enum { KIND_REAL = 0, KIND_INTEGER = 1, KIND_BOOLEAN = 2 };

/* ------------------------------------------------------------------ the Python C API (python_embed.c) */
typedef struct PyObj PyObject;

typedef struct {
    int (*GILState_Ensure)(void);
    void (*GILState_Release)(int);
    PyObject *(*Import_ImportModule)(const char *);
    PyObject *(*Object_GetAttrString)(PyObject *, const char *);
    PyObject *(*Object_CallFunctionObjArgs)(PyObject *, ...);
    PyObject *(*Object_Str)(PyObject *);
    int (*Object_IsTrue)(PyObject *);
    PyObject *(*Tuple_New)(ssize_t);
    int (*Tuple_SetItem)(PyObject *, ssize_t, PyObject *);
    PyObject *(*Tuple_GetItem)(PyObject *, ssize_t);
    ssize_t (*Tuple_Size)(PyObject *);
    PyObject *(*Long_FromUnsignedLong)(unsigned long);
    PyObject *(*Long_FromLong)(long);
    long (*Long_AsLong)(PyObject *);
    PyObject *(*Float_FromDouble)(double);
    double (*Float_AsDouble)(PyObject *);
    PyObject *(*Bool_FromLong)(long);
    ssize_t (*List_Size)(PyObject *);
    PyObject *(*List_GetItem)(PyObject *, ssize_t);
    int (*List_SetSlice)(PyObject *, ssize_t, ssize_t, PyObject *);
    int (*List_Insert)(PyObject *, ssize_t, PyObject *);
    PyObject *(*Unicode_FromString)(const char *);
    const char *(*Unicode_AsUTF8)(PyObject *);
    PyObject *(*Bytes_FromStringAndSize)(const char *, ssize_t);
    int (*Bytes_AsStringAndSize)(PyObject *, char **, ssize_t *);
    PyObject *(*Sys_GetObject)(const char *);
    PyObject *(*Err_Occurred)(void);
    void (*Err_Fetch)(PyObject **, PyObject **, PyObject **);
    void (*Err_Restore)(PyObject *, PyObject *, PyObject *);
    void (*Err_Clear)(void);
    void (*IncRef)(PyObject *);
    void (*DecRef)(PyObject *);
    PyObject *None;
} PyApi;

extern PyApi py;

/* Make the Python C API usable in this process: load libpython if the host has none, start the interpreter if
 * nobody has, fill `py`. Thread-safe, done once. 1 on success; 0 with the reason in `why`. */
int python_ready(char *why, size_t size);

/* The file name of the libpython in use (for messages), or "?". */
const char *python_library(void);

#endif
