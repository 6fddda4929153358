/* Buffers of the compiled extensions' arguments (`_reads.c`,
 * `_stages.c`): C-contiguous arrays taken with their item type and number
 * of dimensions checked, each error naming the function and the argument,
 * and all released together. */
#ifndef WAVECONTROL_BUFFERS_H
#define WAVECONTROL_BUFFERS_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#define NB 20                       /* buffers of one call, at most */

typedef struct {
    Py_buffer v[NB];
    int n;
    const char *fn;                 /* the function, for error messages */
} bufs;

static void release(bufs *b)
{
    for (int j = 0; j < b->n; j++)
        PyBuffer_Release(&b->v[j]);
    b->n = 0;
}

/* a C-contiguous buffer of `ndim` dimensions, writable if asked, of
 * 8-byte items ('d': float64, 'q': int64) or 4-byte ones ('i': int32) */
static int take(bufs *b, PyObject *obj, const char *name, char kind,
                int ndim, int writable)
{
    const char *type = kind == 'd' ? "float64" : kind == 'i' ? "int32"
                                                             : "int64";
    if (b->n >= NB) {
        PyErr_Format(PyExc_RuntimeError, "%s: more than %d array arguments",
                     b->fn, NB);
        return -1;
    }
    Py_buffer *v = &b->v[b->n];
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT |
                (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, v, flags) < 0) {
        PyErr_Format(PyExc_TypeError,
                     "%s: %s must be a C-contiguous%s %s array", b->fn, name,
                     writable ? " writable" : "", type);
        return -1;
    }
    b->n++;
    const char *f = v->format ? v->format : "B";
    if (f[0] == '<' || f[0] == '=' || f[0] == '@')
        f++;
    int ok;
    if (kind == 'd')
        ok = v->itemsize == 8 && f[0] == 'd';
    else if (kind == 'i')
        ok = v->itemsize == 4 && (f[0] == 'i' || f[0] == 'l');
    else
        ok = v->itemsize == 8 && (f[0] == 'l' || f[0] == 'q');
    if (!ok || f[1] != '\0' || v->ndim != ndim) {
        PyErr_Format(PyExc_TypeError,
                     "%s: %s must be a %d-d array of %s", b->fn, name, ndim,
                     type);
        return -1;
    }
    return 0;
}

#endif
