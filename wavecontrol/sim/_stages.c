/* Compiled stage arithmetic of the Dormand-Prince method (see
 * stage_kernels.py).
 *
 * combine(out, x, h, coeffs, K)
 *     out[j] = x[j] + h * sum_{s < ns} coeffs[s] K[s, j], ns = len(coeffs)
 * dense(Qh, h, P, K)
 *     Qh[j, c] = sum_s (h P[s, c]) K[s, j]   (Qh (nx, 4) apart from K)
 * error(ev, h, E, K, x, x_new, atol, rtol)
 *     ev[j] = h sum_s E[s] K[s, j] / (atol + rtol max(|x[j]|, |x_new[j]|))
 * distance2(a, b)
 *     sum_j (a[j] - b[j])^2, added in j order (a float)
 *
 * Each is one pass over the states, without temporaries and without the
 * GIL, on one thread (no BLAS: for large systems OpenBLAS spreads these
 * small products over threads whose spinning takes the cores from the
 * compiled history reads).  The order of the operations is the one of the
 * numpy expressions they replace: each sum starts with its first product
 * and adds the others in s order, then the factor h (or the products
 * h P[s, c], formed first as numpy's h * P), then x; products with a zero
 * coefficient are kept (an inf or nan stage gives nan, as in numpy).
 * Floating-point contraction is off (setup.py), so no fused multiply-add
 * changes the roundings; BLAS kernels may sum in another order or fuse,
 * so the results agree with numpy's to a few ulps, not bit for bit
 * (distance2 sums in j order where numpy's dot sums in blocks).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#define MAXS 16                     /* stages of dense() */
#define BLOCK 512                   /* states summed at a time (sums) */
#define NC 4                        /* columns of the dense output */

#include "_buffers.h"

/* a C-contiguous float64 buffer of `ndim` dimensions, writable if asked,
 * into *out; -1 with TypeError if obj is not one */
static int take_d(bufs *b, PyObject *obj, const char *name, int ndim,
                  int writable, Py_buffer **out)
{
    if (take(b, obj, name, 'd', ndim, writable))
        return -1;
    *out = &b->v[b->n - 1];
    return 0;
}

static int number(PyObject *obj, const char *fn, double *v)
{
    *v = PyFloat_AsDouble(obj);
    if (*v == -1.0 && PyErr_Occurred()) {
        PyErr_Format(PyExc_TypeError, "%s: h must be a real number", fn);
        return -1;
    }
    return 0;
}

static int nargs_is(Py_ssize_t nargs, Py_ssize_t n, const char *fn)
{
    if (nargs == n)
        return 0;
    PyErr_Format(PyExc_TypeError, "%s: %zd arguments expected, got %zd", fn,
                 n, nargs);
    return -1;
}

/* acc[i] = sum_{r < ns} c[r] K[r, i] for i < m, K's rows nx apart: the
 * products added in r order for each i (the loops run over i innermost,
 * a block at a time, so that they vectorise without reordering a sum) */
static void sums(double *acc, const double *c, Py_ssize_t ns,
                 const double *K, Py_ssize_t nx, Py_ssize_t m)
{
    const double c0 = c[0];
    for (Py_ssize_t i = 0; i < m; i++)
        acc[i] = c0 * K[i];
    for (Py_ssize_t r = 1; r < ns; r++) {
        const double cr = c[r], *k = K + r * nx;
        for (Py_ssize_t i = 0; i < m; i++)
            acc[i] += cr * k[i];
    }
}

/* K has at least ns rows of nx columns; -1 with ValueError if not */
static int stages_fit(const Py_buffer *K, Py_ssize_t ns, Py_ssize_t nx,
                      const char *fn)
{
    if (K->shape[1] == nx && K->shape[0] >= ns)
        return 0;
    PyErr_Format(PyExc_ValueError,
                 "%s: K must have at least %zd rows of %zd states; got "
                 "(%zd, %zd)", fn, ns, nx, K->shape[0], K->shape[1]);
    return -1;
}

static PyObject *stages_combine(PyObject *self, PyObject *const *argv,
                                Py_ssize_t nargs)
{
    (void)self;
    if (nargs_is(nargs, 5, "combine"))
        return NULL;
    bufs B = {.n = 0, .fn = "combine"};
    Py_buffer *vo, *vx = NULL, *vc, *vk;
    double h;
    if (number(argv[2], "combine", &h) ||
        take_d(&B, argv[0], "out", 1, 1, &vo) ||
        (argv[1] != Py_None && take_d(&B, argv[1], "x", 1, 0, &vx)) ||
        take_d(&B, argv[3], "coeffs", 1, 0, &vc) ||
        take_d(&B, argv[4], "K", 2, 0, &vk))
        goto fail;
    const Py_ssize_t nx = vo->shape[0], ns = vc->shape[0];
    if (vx && vx->shape[0] != nx) {
        PyErr_Format(PyExc_ValueError, "combine: x has %zd states, out %zd",
                     vx->shape[0], nx);
        goto fail;
    }
    if (ns < 1) {
        PyErr_SetString(PyExc_ValueError, "combine: coeffs is empty");
        goto fail;
    }
    if (stages_fit(vk, ns, nx, "combine"))
        goto fail;
    double *out = vo->buf;
    const double *x = vx ? vx->buf : NULL, *c = vc->buf, *K = vk->buf;
    Py_BEGIN_ALLOW_THREADS
    double acc[BLOCK];
    for (Py_ssize_t j0 = 0; j0 < nx; j0 += BLOCK) {
        const Py_ssize_t m = nx - j0 < BLOCK ? nx - j0 : BLOCK;
        sums(acc, c, ns, K + j0, nx, m);
        double *o = out + j0;
        if (x) {
            const double *xj = x + j0;
            for (Py_ssize_t i = 0; i < m; i++)
                o[i] = xj[i] + h * acc[i];
        } else {
            for (Py_ssize_t i = 0; i < m; i++)
                o[i] = h * acc[i];
        }
    }
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
fail:
    release(&B);
    return NULL;
}

static PyObject *stages_dense(PyObject *self, PyObject *const *argv,
                              Py_ssize_t nargs)
{
    (void)self;
    if (nargs_is(nargs, 4, "dense"))
        return NULL;
    bufs B = {.n = 0, .fn = "dense"};
    Py_buffer *vq, *vp, *vk;
    double h;
    if (number(argv[1], "dense", &h) ||
        take_d(&B, argv[0], "Qh", 2, 1, &vq) ||
        take_d(&B, argv[2], "P", 2, 0, &vp) ||
        take_d(&B, argv[3], "K", 2, 0, &vk))
        goto fail;
    const Py_ssize_t nx = vq->shape[0], ns = vp->shape[0];
    if (vq->shape[1] != NC || vp->shape[1] != NC || ns < 1 || ns > MAXS) {
        PyErr_Format(PyExc_ValueError,
                     "dense: Qh must be (states, %d) and P (stages, %d) with "
                     "1 to %d stages; got (%zd, %zd) and (%zd, %zd)", NC, NC,
                     MAXS, nx, vq->shape[1], ns, vp->shape[1]);
        goto fail;
    }
    if (vk->shape[0] != ns || vk->shape[1] != nx) {
        PyErr_Format(PyExc_ValueError,
                     "dense: K must be (%zd, %zd), a row per row of P and a "
                     "column per row of Qh; got (%zd, %zd)", ns, nx,
                     vk->shape[0], vk->shape[1]);
        goto fail;
    }
    double *Q = vq->buf;
    const double *P = vp->buf, *K = vk->buf;
    /* the products h P[s, c] formed first (numpy's h * P) */
    double hp[MAXS][NC];
    for (Py_ssize_t r = 0; r < ns; r++)
        for (int c = 0; c < NC; c++)
            hp[r][c] = h * P[r * NC + c];
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t j = 0; j < nx; j++) {
        const double *k = K + j;
        double q[NC];
        for (int c = 0; c < NC; c++)
            q[c] = hp[0][c] * k[0];
        for (Py_ssize_t r = 1; r < ns; r++) {
            const double kr = k[r * nx];
            for (int c = 0; c < NC; c++)
                q[c] += hp[r][c] * kr;
        }
        double *o = Q + j * NC;
        for (int c = 0; c < NC; c++)
            o[c] = q[c];
    }
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
fail:
    release(&B);
    return NULL;
}

/* a tolerance: 1 value for every state or one per state; its stride in *d */
static int tolerance(const Py_buffer *v, Py_ssize_t nx, const char *name,
                     Py_ssize_t *d)
{
    if (v->shape[0] == 1 || v->shape[0] == nx) {
        *d = v->shape[0] == 1 ? 0 : 1;
        return 0;
    }
    PyErr_Format(PyExc_ValueError,
                 "error: %s must have 1 or %zd values; got %zd", name, nx,
                 v->shape[0]);
    return -1;
}

static PyObject *stages_error(PyObject *self, PyObject *const *argv,
                              Py_ssize_t nargs)
{
    (void)self;
    if (nargs_is(nargs, 8, "error"))
        return NULL;
    bufs B = {.n = 0, .fn = "error"};
    Py_buffer *ve, *vc, *vk, *vx, *vn, *va, *vr;
    double h;
    if (number(argv[1], "error", &h) ||
        take_d(&B, argv[0], "ev", 1, 1, &ve) ||
        take_d(&B, argv[2], "E", 1, 0, &vc) ||
        take_d(&B, argv[3], "K", 2, 0, &vk) ||
        take_d(&B, argv[4], "x", 1, 0, &vx) ||
        take_d(&B, argv[5], "x_new", 1, 0, &vn) ||
        take_d(&B, argv[6], "atol", 1, 0, &va) ||
        take_d(&B, argv[7], "rtol", 1, 0, &vr))
        goto fail;
    const Py_ssize_t nx = ve->shape[0], ns = vc->shape[0];
    Py_ssize_t da, dr;
    if (vx->shape[0] != nx || vn->shape[0] != nx) {
        PyErr_Format(PyExc_ValueError,
                     "error: x and x_new must have %zd states, as ev; got %zd "
                     "and %zd", nx, vx->shape[0], vn->shape[0]);
        goto fail;
    }
    if (ns < 1) {
        PyErr_SetString(PyExc_ValueError, "error: E is empty");
        goto fail;
    }
    if (stages_fit(vk, ns, nx, "error") ||
        tolerance(va, nx, "atol", &da) || tolerance(vr, nx, "rtol", &dr))
        goto fail;
    double *ev = ve->buf;
    const double *c = vc->buf, *K = vk->buf, *x = vx->buf, *xn = vn->buf,
                 *atol = va->buf, *rtol = vr->buf;
    Py_BEGIN_ALLOW_THREADS
    double acc[BLOCK];
    for (Py_ssize_t j0 = 0; j0 < nx; j0 += BLOCK) {
        const Py_ssize_t m = nx - j0 < BLOCK ? nx - j0 : BLOCK;
        sums(acc, c, ns, K + j0, nx, m);
        for (Py_ssize_t i = 0; i < m; i++) {
            const Py_ssize_t j = j0 + i;
            /* numpy's maximum: a nan on either side is the result */
            const double a = fabs(x[j]), b = fabs(xn[j]);
            const double mx = (a >= b || a != a) ? a : b;
            const double scale = atol[j * da] + rtol[j * dr] * mx;
            ev[j] = (h * acc[i]) / scale;
        }
    }
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
fail:
    release(&B);
    return NULL;
}

static PyObject *stages_distance2(PyObject *self, PyObject *const *argv,
                                  Py_ssize_t nargs)
{
    (void)self;
    if (nargs_is(nargs, 2, "distance2"))
        return NULL;
    bufs B = {.n = 0, .fn = "distance2"};
    Py_buffer *va, *vb;
    if (take_d(&B, argv[0], "a", 1, 0, &va) ||
        take_d(&B, argv[1], "b", 1, 0, &vb))
        goto fail;
    const Py_ssize_t n = va->shape[0];
    if (vb->shape[0] != n) {
        PyErr_Format(PyExc_ValueError,
                     "distance2: a and b differ in length (%zd and %zd)", n,
                     vb->shape[0]);
        goto fail;
    }
    const double *a = va->buf, *b = vb->buf;
    double s = 0.0;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t j = 0; j < n; j++) {
        const double d = a[j] - b[j];
        s += d * d;
    }
    Py_END_ALLOW_THREADS
    release(&B);
    return PyFloat_FromDouble(s);
fail:
    release(&B);
    return NULL;
}

static PyMethodDef methods[] = {
    {"combine", (PyCFunction)(void (*)(void))stages_combine, METH_FASTCALL,
     "out = x + h * coeffs @ K[:len(coeffs)] (see stage_kernels.combine)."},
    {"dense", (PyCFunction)(void (*)(void))stages_dense, METH_FASTCALL,
     "Qh = ((h * P).T @ K).T into (nx, 4) Qh (see stage_kernels.dense)."},
    {"error", (PyCFunction)(void (*)(void))stages_error, METH_FASTCALL,
     "The scaled error estimate (see stage_kernels.error)."},
    {"distance2", (PyCFunction)(void (*)(void))stages_distance2,
     METH_FASTCALL, "sum((a - b) ** 2) (see stage_kernels.distance2)."},
    {NULL, NULL, 0, NULL}
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_stages",
    "Compiled Dormand-Prince stage arithmetic (see "
    "wavecontrol.sim.stage_kernels).", -1, methods, NULL, NULL, NULL, NULL
};

PyMODINIT_FUNC PyInit__stages(void)
{
    return PyModule_Create(&module);
}
