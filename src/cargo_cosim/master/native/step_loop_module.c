/*
 * cargo_cosim.master.native._step_loop: the CPython extension around the stepping interpreter (step_loop.c),
 * built by `pip install` (setup.py; an optional extension: without a C compiler the package installs and the master runs
 * its Python interpreter instead, cargo_cosim.master.native says why).
 *
 * A Program holds the C arrays of step_loop.h (operations, extrapolation states, row stores); Python fills them
 * field by field through set_op / set_extrap / set_store with plain numbers and addresses, so the layout exists in
 * step_loop.h only. run_rows calls cc_run_rows with the GIL held (a Python-implemented FMU takes the GIL in every
 * FMI function: held, that is a counter update, not a lock handoff); other Python threads wait until it returns
 * (the engine asks for at most a block of rows per call). The codes of step_loop.h are module constants.
 *
 * The caller keeps every buffer an address points into alive while the Program can run (cargo_cosim.master.native
 * holds them beside it).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <stddef.h>
#include <string.h>

#include "step_loop.h"

#ifndef CC_SOURCES_DIGEST
#define CC_SOURCES_DIGEST "" /* setup.py defines it: SHA-256 of the sources, checked by cargo_cosim.master.native */
#endif

typedef struct {
    PyObject_HEAD
    Op *ops;
    Py_ssize_t n_ops;
    Extrap *extraps;
    Py_ssize_t n_extraps;
    Store *stores;
    Py_ssize_t n_stores;
} Program;

/* an address argument: an int (a C address) or None (NULL) */
static int as_address(PyObject *obj, void **out) {
    if (obj == Py_None) {
        *out = NULL;
        return 1;
    }
    if (!PyLong_Check(obj)) {
        PyErr_Format(PyExc_TypeError, "an address must be an int or None, not %.100s", Py_TYPE(obj)->tp_name);
        return 0;
    }
    *out = PyLong_AsVoidPtr(obj);
    return !(*out == NULL && PyErr_Occurred());
}

static int check_index(Py_ssize_t index, Py_ssize_t size, const char *what) {
    if (index < 0 || index >= size) {
        PyErr_Format(PyExc_IndexError, "%s index %zd out of range 0..%zd", what, index, size - 1);
        return 0;
    }
    return 1;
}

static void Program_dealloc(Program *self) {
    PyMem_Free(self->ops);
    PyMem_Free(self->extraps);
    PyMem_Free(self->stores);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *Program_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    static char *keywords[] = {"n_ops", "n_extraps", "n_stores", NULL};
    Py_ssize_t n_ops, n_extraps, n_stores;
    Program *self;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "nnn", keywords, &n_ops, &n_extraps, &n_stores)) return NULL;
    if (n_ops < 0 || n_extraps < 0 || n_stores < 0) {
        PyErr_SetString(PyExc_ValueError, "negative size");
        return NULL;
    }
    self = (Program *)type->tp_alloc(type, 0);
    if (self == NULL) return NULL;
    /* (at least one element each: PyMem_Calloc(0) may return NULL) */
    self->ops = PyMem_Calloc((size_t)(n_ops ? n_ops : 1), sizeof(Op));
    self->extraps = PyMem_Calloc((size_t)(n_extraps ? n_extraps : 1), sizeof(Extrap));
    self->stores = PyMem_Calloc((size_t)(n_stores ? n_stores : 1), sizeof(Store));
    self->n_ops = n_ops;
    self->n_extraps = n_extraps;
    self->n_stores = n_stores;
    if (self->ops == NULL || self->extraps == NULL || self->stores == NULL) {
        Py_DECREF(self);
        return PyErr_NoMemory();
    }
    return (PyObject *)self;
}

static PyObject *Program_set_op(Program *self, PyObject *args) {
    Py_ssize_t index;
    int code, flags;
    long long n, jump;
    PyObject *fn, *inst, *vr, *dst, *src;
    double factor, offset;
    Op op;
    if (!PyArg_ParseTuple(args, "niiLLOOOOOdd", &index, &code, &flags, &n, &jump, &fn, &inst, &vr, &dst, &src,
                          &factor, &offset))
        return NULL;
    if (!check_index(index, self->n_ops, "operation")) return NULL;
    memset(&op, 0, sizeof op);
    if (!as_address(fn, &op.fn) || !as_address(inst, &op.inst) || !as_address(vr, &op.vr) ||
        !as_address(dst, &op.dst) || !as_address(src, &op.src))
        return NULL;
    if (code < OP_STEP || code > OP_GETSET3) {
        PyErr_Format(PyExc_ValueError, "unknown operation code %d", code);
        return NULL;
    }
    /* the interpreter trusts its jumps and state indices: check them here, once */
    if ((code == OP_IF_RECORD || code == OP_JUMP) && (jump < 0 || jump > self->n_ops)) {
        PyErr_Format(PyExc_ValueError, "jump target %lld out of range 0..%zd", jump, self->n_ops);
        return NULL;
    }
    if ((code == OP_EXTRAP_RUN || code == OP_EXTRAP_END || code == OP_EXTRAP_EXACT) &&
        !check_index((Py_ssize_t)jump, self->n_extraps, "extrapolation state"))
        return NULL;
    op.code = code;
    op.flags = flags;
    op.n = n;
    op.jump = jump;
    op.factor = factor;
    op.offset = offset;
    self->ops[index] = op;
    Py_RETURN_NONE;
}

static PyObject *Program_set_extrap(Program *self, PyObject *args) {
    Py_ssize_t index, i, n_hist;
    PyObject *dst, *src, *history, *seq;
    double factor, offset;
    int forward, quadratic, start;
    Extrap *e;
    void *dst_p, *src_p;
    if (!PyArg_ParseTuple(args, "nOOddpppO", &index, &dst, &src, &factor, &offset, &forward, &quadratic, &start,
                          &history))
        return NULL;
    if (!check_index(index, self->n_extraps, "extrapolation state")) return NULL;
    if (!as_address(dst, &dst_p) || !as_address(src, &src_p)) return NULL;
    seq = PySequence_Fast(history, "history must be a sequence of floats");
    if (seq == NULL) return NULL;
    n_hist = PySequence_Fast_GET_SIZE(seq);
    if (n_hist > 3) {
        Py_DECREF(seq);
        PyErr_SetString(PyExc_ValueError, "history holds at most 3 samples");
        return NULL;
    }
    e = &self->extraps[index];
    for (i = 0; i < n_hist; i++) {
        double v = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, i));
        if (v == -1.0 && PyErr_Occurred()) {
            Py_DECREF(seq);
            return NULL;
        }
        e->hist[i] = v;
    }
    Py_DECREF(seq);
    e->dst = dst_p;
    e->src = src_p;
    e->factor = factor;
    e->offset = offset;
    e->forward = forward;
    e->quadratic = quadratic;
    e->start = start;
    e->n_hist = (int32_t)n_hist;
    Py_RETURN_NONE;
}

static PyObject *Program_history(Program *self, PyObject *arg) {
    Py_ssize_t index = PyLong_AsSsize_t(arg), i;
    PyObject *out;
    Extrap *e;
    if (index == -1 && PyErr_Occurred()) return NULL;
    if (!check_index(index, self->n_extraps, "extrapolation state")) return NULL;
    e = &self->extraps[index];
    out = PyTuple_New(e->n_hist);
    if (out == NULL) return NULL;
    for (i = 0; i < e->n_hist; i++) {
        PyObject *v = PyFloat_FromDouble(e->hist[i]);
        if (v == NULL) {
            Py_DECREF(out);
            return NULL;
        }
        PyTuple_SET_ITEM(out, i, v);
    }
    return out;
}

static PyObject *Program_set_store(Program *self, PyObject *args) {
    Py_ssize_t index;
    PyObject *block, *view;
    long long n_cols;
    int is_int;
    void *block_p, *view_p;
    if (!PyArg_ParseTuple(args, "nOOLp", &index, &block, &view, &n_cols, &is_int)) return NULL;
    if (!check_index(index, self->n_stores, "store")) return NULL;
    if (!as_address(block, &block_p) || !as_address(view, &view_p)) return NULL;
    self->stores[index].block = block_p;
    self->stores[index].view = view_p;
    self->stores[index].n_cols = n_cols;
    self->stores[index].is_int = is_int;
    Py_RETURN_NONE;
}

static PyObject *Program_run_rows(Program *self, PyObject *args) {
    double t0, h, h_last;
    long long n, stride, row_begin, row_end, row_base, k, rows_done;
    int64_t k_io, done;
    Failure fail;
    int rc;
    if (!PyArg_ParseTuple(args, "ddLdLLLLLL", &t0, &h, &n, &h_last, &stride, &row_begin, &row_end, &row_base, &k,
                          &rows_done))
        return NULL;
    k_io = k;
    done = rows_done;
    rc = cc_run_rows(self->ops, self->n_ops, self->extraps, self->stores, self->n_stores, t0, h, n, h_last, stride,
                     row_begin, row_end, row_base, &k_io, &done, &fail);
    return Py_BuildValue("(iLLLLd)", rc, (long long)k_io, (long long)done, (long long)fail.op,
                         (long long)fail.status, fail.time_s);
}

static PyMethodDef Program_methods[] = {
    {"set_op", (PyCFunction)Program_set_op, METH_VARARGS,
     "set_op(index, code, flags, n, jump, fn, inst, vr, dst, src, factor, offset): operation `index` (Op)"},
    {"set_extrap", (PyCFunction)Program_set_extrap, METH_VARARGS,
     "set_extrap(index, dst, src, factor, offset, forward, quadratic, start, history): extrapolation state `index`"},
    {"history", (PyCFunction)Program_history, METH_O, "history(index): extrapolation state `index`'s samples"},
    {"set_store", (PyCFunction)Program_set_store, METH_VARARGS,
     "set_store(index, block, view, n_cols, is_int): row store `index` (Store)"},
    {"run_rows", (PyCFunction)Program_run_rows, METH_VARARGS,
     "run_rows(t0, h, n, h_last, stride, row_begin, row_end, row_base, k, rows_done) -> "
     "(rc, k, rows_done, failed_op, status, time_s): cc_run_rows"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject ProgramType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "cargo_cosim.master.native._step_loop.Program",
    .tp_basicsize = sizeof(Program),
    .tp_dealloc = (destructor)Program_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Program(n_ops, n_extraps, n_stores): the arrays of one program of the stepping interpreter",
    .tp_methods = Program_methods,
    .tp_new = Program_new,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "_step_loop",
    .m_doc = "The native stepping loop (step_loop.h).",
    .m_size = -1,
};

PyMODINIT_FUNC PyInit__step_loop(void) {
    PyObject *m, *offsets;
    if (PyType_Ready(&ProgramType) < 0) return NULL;
    m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    Py_INCREF(&ProgramType);
    if (PyModule_AddObject(m, "Program", (PyObject *)&ProgramType) < 0) {
        Py_DECREF(&ProgramType);
        Py_DECREF(m);
        return NULL;
    }
#define ADD(name) if (PyModule_AddIntConstant(m, #name, name) < 0) goto fail
    ADD(CC_OK); ADD(CC_WARNING); ADD(CC_DISCARD); ADD(CC_ERROR); ADD(CC_FATAL); ADD(CC_PENDING);
    ADD(OP_STEP); ADD(OP_GETSET); ADD(OP_COPY_REAL); ADD(OP_COPY_INT); ADD(OP_EXTRAP_RUN); ADD(OP_EXTRAP_END);
    ADD(OP_EXTRAP_EXACT); ADD(OP_IF_RECORD); ADD(OP_JUMP); ADD(OP_COPY_MAPPED); ADD(OP_STEP3); ADD(OP_GETSET3);
    ADD(OP_FLAG_AT_END); ADD(OP_FLAG_MULTIPLY); ADD(OP_FLAG_ADD); ADD(OP_FLAG_BOOL_GET); ADD(OP_FLAG_BOOL_SET);
#undef ADD
    if (PyModule_AddStringConstant(m, "SOURCES_DIGEST", CC_SOURCES_DIGEST) < 0) goto fail;
    offsets = Py_BuildValue("(nnnnn)", (Py_ssize_t)offsetof(Step3Out, event_handling_needed),
                            (Py_ssize_t)offsetof(Step3Out, terminate_simulation),
                            (Py_ssize_t)offsetof(Step3Out, early_return),
                            (Py_ssize_t)offsetof(Step3Out, last_successful_time), (Py_ssize_t)sizeof(Step3Out));
    if (offsets == NULL || PyModule_AddObject(m, "STEP3_OUT_LAYOUT", offsets) < 0) {
        Py_XDECREF(offsets);
        goto fail;
    }
    return m;
fail:
    Py_DECREF(m);
    return NULL;
}
