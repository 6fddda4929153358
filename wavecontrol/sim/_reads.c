/* Compiled channel-history reads of wavecontrol (see kernels.py).
 *
 * read(tb, n, coef, rows, tau, rows_t, shifts, S, SI, cur, nxt, out, k0, k1,
 *      sptr, sfirst, skey, sta, stb, scoef[, counter, chunk])
 * advance(tb, n, cur, t_now, tau)
 * coupling(indptr, indices, data, w, d, y, out)
 *
 * The arithmetic and its order are those of ChannelHistory's numpy reads
 * (local time (s - a) / (b - a) clipped to [0, 1], then Horner from the
 * highest coefficient), so that the results are bit-identical; the
 * extension is built with floating-point contraction off for that reason.
 * The loops run without the GIL, so that callers may share the channels of
 * one read between threads (disjoint ranges k0 <= k < k1).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>
#if defined(_MSC_VER)
#include <intrin.h>
#endif

#include "_buffers.h"

/* a whole number (int, numpy integer) into *v; -1 with TypeError if not */
static int as_index(PyObject *obj, const char *name, Py_ssize_t *v)
{
    *v = PyNumber_AsSsize_t(obj, PyExc_OverflowError);
    if (*v == -1 && PyErr_Occurred()) {
        PyErr_Format(PyExc_TypeError, "%s must be a whole number", name);
        return -1;
    }
    return 0;
}

/* *p += d atomically; the value before */
static int64_t fetch_add(int64_t *p, int64_t d)
{
#if defined(_MSC_VER)
    return _InterlockedExchangeAdd64((volatile __int64 *)p, d);
#else
    return __atomic_fetch_add(p, d, __ATOMIC_RELAXED);
#endif
}

static double value(double s, double a, double b, const double *c)
{
    double th = s - a;
    th /= b - a;
    if (th < 0.0)
        th = 0.0;
    else if (th > 1.0)
        th = 1.0;
    double v = th * c[4];
    v += c[3];
    v *= th;
    v += c[2];
    v *= th;
    v += c[1];
    v *= th;
    v += c[0];
    return v;
}

typedef struct {
    const double *tb, *coef, *tau, *rows_t, *shifts, *S, *SI;
    const double *sta, *stb, *scoef;
    const int64_t *rows, *cur, *sptr, *sfirst, *skey;
    int64_t *nxt;
    double *out;
    /* channel k's values go to out + (k - obase) + r * ldo (obase 0, but
     * for the reads into a batch's buffer of `reduced`) */
    Py_ssize_t n, m, nrows, ldo, lds, ns, k0, k1, obase;
    /* reduced(): V (m, nv) and the channels of its columns (CSR indptr,
     * values or NULL for 1) */
    const int32_t *rptr;
    const double *rdata;
    double *V;
    Py_ssize_t nv;
    /* the channel at position j of the loop: kidx[j] (NULL: j itself;
     * reduced(): M's indices), below nch */
    const int32_t *kidx;
    Py_ssize_t nch;
} args;

/* rows of an ordered read held in local arrays (more take the loop's
 * general path) */
#define MAX_ORDERED 8

#if defined(__GNUC__) || defined(__clang__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#elif defined(_MSC_VER)
#define ALWAYS_INLINE __forceinline
#else
#define ALWAYS_INLINE inline
#endif

/* Whether row q of piece p has no sub-pieces of its own: the piece has
 * none, or (the sub-piece arrays present) its first-sub-piece entry for q
 * is -1.  A piece with sub-pieces for a few rows (a kink of a few signals
 * inside the step) is then read by the other rows as a plain piece. */
static ALWAYS_INLINE int plain(const args *A, int64_t p, int64_t q)
{
    if (A->sptr[p] == A->sptr[p + 1])
        return 1;
    return A->ns > 0 && A->sfirst[p * A->nrows + q] < 0;
}

/* Channel k of an ordered read (index times rt[r] + sh[r] increasing) whose
 * rows fall in one piece, or straddle one boundary, without sub-pieces of
 * its row:
 * its values written, 1; else 0 (the general path reads it).  Inlined with
 * m a constant for the methods' usual row counts, so that the rows' times
 * stay in registers and the row loops unroll. */
static ALWAYS_INLINE int
read_ordered(const args *A, Py_ssize_t k, Py_ssize_t slot, int64_t q,
             int64_t p, const double *rt, const double *sh,
             const Py_ssize_t m)
{
    const double *tb = A->tb;
    const Py_ssize_t n = A->n, nrows = A->nrows, ldo = A->ldo;
    const double tk = A->tau[k];
    double *o = A->out + (slot - A->obase);
    double s = rt[0] - tk;
    double si = s + sh[0];
    while (p < n - 1 && tb[p + 1] <= si)
        p++;
    const double b = tb[p + 1];
    s = rt[m - 1] - tk;
    si = s + sh[m - 1];
    if ((p == n - 1 || si < b) && plain(A, p, q)) {
        /* every row in one piece without sub-pieces */
        const double a = tb[p];
        const double *c = A->coef + (p * nrows + q) * 5;
        for (Py_ssize_t r = 0; r < m; r++)
            o[r * ldo] = value(rt[r] - tk, a, b, c);
        A->nxt[k] = p;
        return 1;
    }
    if (p < n - 1 && si < tb[p + 2] && plain(A, p, q) &&
        plain(A, p + 1, q)) {
        /* one piece boundary among the rows, no sub-pieces; the piece of
         * each row chosen without a branch (where the boundary falls
         * among the rows is random) */
        const double a = tb[p], b2 = tb[p + 2];
        const double *d = A->coef + (p * nrows + q) * 5;
        const double *e = d + nrows * 5;
        for (Py_ssize_t r = 0; r < m; r++) {
            s = rt[r] - tk;
            si = s + sh[r];
            const int left = si < b;
            o[r * ldo] = value(s, left ? a : b, left ? b : b2,
                               left ? d : e);
        }
        A->nxt[k] = si >= b ? p + 1 : p;
        return 1;
    }
    return 0;
}

/* channels ahead whose coefficients are fetched into the cache before
 * their turn */
#define PREFETCH 8

#if defined(__GNUC__) || defined(__clang__)
#define PREFETCH_LINE(p) __builtin_prefetch(p)
#elif defined(_MSC_VER) && (defined(_M_X64) || defined(_M_IX86))
#define PREFETCH_LINE(p) _mm_prefetch((const char *)(p), _MM_HINT_T0)
#else
#define PREFETCH_LINE(p) ((void)(p))
#endif

/* The coefficients channel k is likely to read (its row in its cursor's
 * piece and the next, 40 bytes each, so up to two cache lines each) asked
 * for ahead of time: where a channel's piece lies depends on its delay,
 * which the hardware cannot guess; about 20% less time a read of the 10^5
 * lattice, whose pieces are larger than the caches. */
static ALWAYS_INLINE void prefetch_piece(const args *A, Py_ssize_t k)
{
    if (k < 0 || k >= A->nch)
        return;
    const int64_t q = A->rows[k], p = A->cur[k];
    if (q < 0 || q >= A->nrows || p < 0 || p >= A->n)
        return;
    const double *c = A->coef + (p * A->nrows + q) * 5;
    PREFETCH_LINE(c);
    PREFETCH_LINE(c + 4);
    if (A->ns > 0 && A->sptr[p] < A->sptr[p + 1])
        PREFETCH_LINE(A->sfirst + p * A->nrows + q);
    if (p + 1 < A->n) {
        PREFETCH_LINE(c + A->nrows * 5);
        PREFETCH_LINE(c + A->nrows * 5 + 4);
    }
}

/* 0, or -1 if a cursor, row or sub-piece index lies outside the history
 * (nothing is read past that channel) */
static int loop(const args *A)
{
    const double *tb = A->tb, *coef = A->coef;
    const Py_ssize_t n = A->n, m = A->m, nrows = A->nrows, ns = A->ns;
    int ordered = A->S == NULL && m > 0;
    if (ordered)
        for (Py_ssize_t r = 0; r + 1 < m; r++)
            if (A->rows_t[r + 1] + A->shifts[r + 1] <=
                A->rows_t[r] + A->shifts[r])
                ordered = 0;
    /* the rows' times in local arrays (the compiler cannot keep them in
     * registers across the writes of out otherwise) */
    double rt[MAX_ORDERED], sh[MAX_ORDERED];
    const int local = ordered && m <= MAX_ORDERED;
    for (Py_ssize_t r = 0; local && r < m; r++) {
        rt[r] = A->rows_t[r];
        sh[r] = A->shifts[r];
    }
    const int32_t *kidx = A->kidx;
    for (Py_ssize_t j = A->k0; j < A->k1; j++) {
        const Py_ssize_t k = kidx ? kidx[j] : j;
        if (k < 0 || k >= A->nch)
            return -1;
        if (j + PREFETCH < A->k1)
            prefetch_piece(A, kidx ? kidx[j + PREFETCH] : j + PREFETCH);
        const int64_t q = A->rows[k];
        const int64_t p0 = A->cur[k];
        if (q < 0 || q >= nrows || p0 < 0 || p0 >= n)
            return -1;
        int64_t p = p0;
        if (local) {
            /* (the row counts of dopri5's stages and of one time) */
            const int done =
                m == 5 ? read_ordered(A, k, j, q, p, rt, sh, 5)
                : m == 1 ? read_ordered(A, k, j, q, p, rt, sh, 1)
                : read_ordered(A, k, j, q, p, rt, sh, m);
            if (done)
                continue;
        } else if (ordered && read_ordered(A, k, j, q, p, A->rows_t,
                                           A->shifts, m)) {
            continue;
        }
        p = p0;
        const double tk = A->tau[k];
        double *o = A->out + (j - A->obase);
        /* general: rows in any order, sub-pieces */
        double a = 0.0, b = 0.0;
        const double *c = NULL;
        int loaded = 0;
        double pb = 0.0, prev = 0.0;
        int have_prev = 0;
        int64_t key = -1, e = -1;
        for (Py_ssize_t r = 0; r < m; r++) {
            double s, si;
            if (A->S == NULL) {
                s = A->rows_t[r] - tk;
                si = s + A->shifts[r];
            } else {
                s = A->S[r * A->lds + k];
                si = A->SI[r * A->lds + k];
            }
            if (have_prev && si < prev) {       /* rows out of order */
                p = p0;
                loaded = 0;
            }
            prev = si;
            have_prev = 1;
            int load = 0;
            if (!loaded || (pb <= si && p < n - 1)) {
                while (p < n - 1 && tb[p + 1] <= si)
                    p++;
                pb = tb[p + 1];
                loaded = 1;
                e = -1;
                if (A->sptr[p] < A->sptr[p + 1]) {
                    /* sptr says the piece has sub-pieces: there must be
                     * some (sfirst is empty when ns = 0) */
                    if (ns == 0)
                        return -1;
                    e = A->sfirst[p * nrows + q];
                    key = p * nrows + q;
                    if (e >= ns)
                        return -1;
                }
                load = 1;
            }
            if (e >= 0) {
                /* this row's own sub-pieces of the piece: walk forward */
                while (e + 1 < ns && A->skey[e + 1] == key &&
                       A->sta[e + 1] <= si) {
                    e++;
                    load = 1;
                }
            }
            if (load) {
                if (e >= 0) {
                    a = A->sta[e];
                    b = A->stb[e];
                    c = A->scoef + e * 5;
                } else {
                    a = tb[p];
                    b = pb;
                    c = coef + (p * nrows + q) * 5;
                }
            }
            o[r * A->ldo] = value(s, a, b, c);
        }
        A->nxt[k] = p;
    }
    return 0;
}

/* The buffers and arguments shared by read() and reduced(): argv holds
 * (tb, n, coef, rows, tau, rows_t, shifts, X7, X8, cur, nxt, out, k0, k1,
 * sptr, sfirst, skey, sta, stb, scoef[, data][, counter, chunk]); X7, X8
 * are S, SI (or None, None) for read() and indptr, indices for reduced(),
 * whose `out` is V (m, nv), k0, k1 a range of its columns, and `data` M's
 * values (or None).  0, or -1 with the error set (B released). */
static int setup(PyObject *const *argv, Py_ssize_t nargs, bufs *B, args *A,
                 int reduced)
{
    const char *fn = B->fn;
    const Py_ssize_t base = reduced ? 21 : 20;
    if (nargs != base && nargs != base + 2) {
        PyErr_Format(PyExc_TypeError,
                     "%s: %zd or %zd arguments expected, got %zd", fn, base,
                     base + 2, nargs);
        return -1;
    }
    Py_ssize_t n, k0, k1;
    if (as_index(argv[1], "n", &n) || as_index(argv[12], "k0", &k0) ||
        as_index(argv[13], "k1", &k1))
        return -1;
    const int times = !reduced && argv[7] != Py_None;
    const int unit = reduced && argv[20] == Py_None;
    /* B->v: tb coef rows tau cur nxt out sptr sfirst skey sta stb scoef,
     * then rows_t shifts (or S SI), then indptr [data] of reduced() */
    if (take(B, argv[0], "tb", 'd', 1, 0) ||
        take(B, argv[2], "coef", 'd', 3, 0) ||
        take(B, argv[3], "rows", 'q', 1, 0) ||
        take(B, argv[4], "tau", 'd', 1, 0) ||
        take(B, argv[9], "cur", 'q', 1, 0) ||
        take(B, argv[10], "nxt", 'q', 1, 1) ||
        take(B, argv[11], reduced ? "V" : "out", 'd', 2, 1) ||
        take(B, argv[14], "sptr", 'q', 1, 0) ||
        take(B, argv[15], "sfirst", 'q', 2, 0) ||
        take(B, argv[16], "skey", 'q', 1, 0) ||
        take(B, argv[17], "sta", 'd', 1, 0) ||
        take(B, argv[18], "stb", 'd', 1, 0) ||
        take(B, argv[19], "scoef", 'd', 2, 0) ||
        (times ? take(B, argv[7], "S", 'd', 2, 0) ||
                 take(B, argv[8], "SI", 'd', 2, 0)
               : take(B, argv[5], "rows_t", 'd', 1, 0) ||
                 take(B, argv[6], "shifts", 'd', 1, 0)) ||
        (reduced && take(B, argv[7], "indptr", 'i', 1, 0)) ||
        (reduced && take(B, argv[8], "indices", 'i', 1, 0)) ||
        (reduced && !unit && take(B, argv[20], "data", 'd', 1, 0))) {
        release(B);
        return -1;
    }
    const Py_buffer *tb = &B->v[0], *coef = &B->v[1], *rows = &B->v[2],
                    *tau = &B->v[3], *cur = &B->v[4], *nxt = &B->v[5],
                    *out = &B->v[6], *sptr = &B->v[7], *sfirst = &B->v[8],
                    *skey = &B->v[9], *sta = &B->v[10], *stb = &B->v[11],
                    *scoef = &B->v[12], *x = &B->v[13], *y = &B->v[14];
    const Py_ssize_t nch = rows->shape[0], ns = skey->shape[0];
    const Py_ssize_t m = out->shape[0];
    /* reduced(): out's columns are V's, k0 <= k1 a range of them */
    const Py_ssize_t ncols = reduced ? out->shape[1] : nch;
    const char *bad = NULL;
    if (n < 1 || tb->shape[0] < n + 1 || coef->shape[0] < n ||
        coef->shape[2] != 5 || sptr->shape[0] < n + 1)
        bad = "history arrays (tb, coef, sptr) shorter than n pieces";
    else if (tau->shape[0] != nch || cur->shape[0] != nch ||
             nxt->shape[0] != nch || (!reduced && out->shape[1] != nch))
        bad = "rows, tau, cur, nxt and the columns of out differ in length";
    else if (k0 < 0 || k1 < k0 || k1 > ncols)
        bad = reduced ? "column range k0, k1 outside V"
                      : "channel range k0, k1 outside the channels";
    else if (sta->shape[0] != ns || stb->shape[0] != ns ||
             scoef->shape[0] != ns || scoef->shape[1] != 5 ||
             (ns > 0 && (sfirst->shape[0] < n ||
                         sfirst->shape[1] != coef->shape[1])))
        bad = "sub-piece arrays differ in length";
    else if (times ? x->shape[0] != m || x->shape[1] != nch ||
                     y->shape[0] != m || y->shape[1] != nch
                   : x->shape[0] != m || y->shape[0] != m)
        bad = times ? "S and SI must be shaped like out"
                    : "rows_t and shifts must have one entry per row of out";
    else if (reduced && (B->v[15].shape[0] != ncols + 1 ||
                         (!unit && B->v[17].shape[0] !=
                                       B->v[16].shape[0])))
        bad = "indptr must have V's columns + 1 entries and data as many "
              "as indices";
    else if (reduced && m > MAX_ORDERED)
        bad = "V has more rows than a reduced read takes (8)";
    if (!bad && reduced) {
        /* channel k of V's column v: indptr[v] <= k < indptr[v + 1] */
        const int32_t *ptr = B->v[15].buf;
        const Py_ssize_t nnz = B->v[16].shape[0];
        for (Py_ssize_t v = 0; v < ncols && !bad; v++)
            if (ptr[v] < 0 || ptr[v + 1] < ptr[v] || ptr[v + 1] > nnz)
                bad = "indptr must increase from >= 0 to at most the "
                      "number of indices";
    }
    if (bad) {
        PyErr_Format(PyExc_ValueError, "%s: %s", fn, bad);
        release(B);
        return -1;
    }
    memset(A, 0, sizeof *A);
    A->tb = tb->buf;
    A->coef = coef->buf;
    A->rows = rows->buf;
    A->tau = tau->buf;
    A->cur = cur->buf;
    A->nxt = nxt->buf;
    A->out = out->buf;
    A->sptr = sptr->buf;
    A->sfirst = sfirst->buf;
    A->skey = skey->buf;
    A->sta = sta->buf;
    A->stb = stb->buf;
    A->scoef = scoef->buf;
    if (times) {
        A->S = x->buf;
        A->SI = y->buf;
    } else {
        A->rows_t = x->buf;
        A->shifts = y->buf;
    }
    if (reduced) {
        A->rptr = B->v[15].buf;
        A->kidx = B->v[16].buf;
        A->rdata = unit ? NULL : B->v[17].buf;
        A->V = out->buf;
        A->nv = ncols;
    }
    A->n = n;
    A->nch = nch;
    A->m = m;
    A->nrows = coef->shape[1];
    A->ldo = nch;
    A->lds = nch;
    A->ns = ns;
    A->k0 = k0;
    A->k1 = k1;
    return 0;
}

/* channels of one batch of a reduced read (their values in a local
 * buffer of MAX_ORDERED x RBUF doubles) */
#define RBUF 512

/* The sums of V's columns u0 <= u < u1, whose channels c <= k < c + w
 * were read into buf (rows of w): each from `from` (0, or the part of the
 * column summed in an earlier batch), in stored order.  Inlined with m a
 * constant for dopri5's five rows. */
static ALWAYS_INLINE void
sum_columns(const args *A, const double *buf, int64_t c, Py_ssize_t w,
            Py_ssize_t u0, Py_ssize_t u1, const double *from, double *to,
            const Py_ssize_t m)
{
    const int32_t *ptr = A->rptr;
    const double *data = A->rdata;
    const Py_ssize_t nv = A->nv;
    for (Py_ssize_t u = u0; u < u1; u++) {
        const int64_t lo = (ptr[u] > c ? ptr[u] : c) - c;
        const int64_t hi = (ptr[u + 1] < c + w ? ptr[u + 1] : c + w) - c;
        /* the rows' sums side by side (independent chains, in registers
         * for a constant m), each over the channels in order */
        double s[MAX_ORDERED];
        for (Py_ssize_t r = 0; r < m; r++)
            s[r] = from ? from[r] : 0.0;
        if (data)
            for (int64_t j = lo; j < hi; j++) {
                const double a = data[c + j];
                for (Py_ssize_t r = 0; r < m; r++)
                    s[r] += a * buf[r * w + j];
            }
        else
            for (int64_t j = lo; j < hi; j++)
                for (Py_ssize_t r = 0; r < m; r++)
                    s[r] += buf[r * w + j];
        for (Py_ssize_t r = 0; r < m; r++) {
            if (to)
                to[r] = s[r];
            else
                A->V[r * nv + u] = s[r];
        }
    }
}

/* one batch: the channels c <= k < c + w read into buf, then the sums of
 * the columns u0 <= u < u1 (from / to: a column continued across
 * batches, see sum_columns); 0 or -1 */
static int reduced_batch(args *A, double *buf, int64_t c, Py_ssize_t w,
                         Py_ssize_t u0, Py_ssize_t u1, const double *from,
                         double *to)
{
    A->k0 = c;
    A->k1 = c + w;
    A->obase = c;
    A->ldo = w;
    A->out = buf;
    if (w > 0 && loop(A) < 0)
        return -1;
    if (A->m == 5)
        sum_columns(A, buf, c, w, u0, u1, from, to, 5);
    else
        sum_columns(A, buf, c, w, u0, u1, from, to, A->m);
    return 0;
}

/* V[:, v] for the columns k0 <= v < k1 of a reduced read: the channels'
 * values read in batches of whole columns into a local buffer, then each
 * column's sum over its channels, from 0 and in stored order (a CSR
 * product's order, so that V equals M @ W to the bit, W the plain read);
 * a column of more than RBUF channels in several batches. */
static int reduced_loop(const args *A0)
{
    args A = *A0;
    double buf[MAX_ORDERED * RBUF];
    double part[MAX_ORDERED];
    const int32_t *ptr = A0->rptr;
    Py_ssize_t u = A0->k0;
    const Py_ssize_t v1 = A0->k1;
    while (u < v1) {
        const int64_t c = ptr[u];
        if (ptr[u + 1] - c > RBUF) {
            /* one long column, RBUF channels at a time */
            int64_t k = c;
            const double *from = NULL;
            for (; ptr[u + 1] - k > RBUF; k += RBUF) {
                if (reduced_batch(&A, buf, k, RBUF, u, u + 1, from, part))
                    return -1;
                from = part;
            }
            if (reduced_batch(&A, buf, k, ptr[u + 1] - k, u, u + 1, from,
                              NULL))
                return -1;
            u++;
            continue;
        }
        Py_ssize_t ue = u + 1;
        while (ue < v1 && ptr[ue + 1] - c <= RBUF)
            ue++;
        if (reduced_batch(&A, buf, c, ptr[ue] - c, u, ue, NULL, NULL))
            return -1;
        u = ue;
    }
    return 0;
}

/* body(A) over A's range k0 <= k < k1, or (22 arguments of read(), 23 of
 * reduced(): a shared counter and a chunk) over the chunks of it this
 * caller takes from the counter, without the GIL; 0, or -1 with the error
 * set.  B released. */
static int run(PyObject *const *argv, Py_ssize_t nargs, bufs *B, args *A,
               int (*body)(const args *))
{
    const char *fn = B->fn;
    int rc = 0;
    if (nargs == 22 || nargs == 23) {
        /* k0 <= k < k1 shared with other callers in chunks: each takes
         * the next chunk from the counter until none is left */
        Py_ssize_t chunk;
        if (as_index(argv[nargs - 1], "chunk", &chunk) ||
            take(B, argv[nargs - 2], "counter", 'q', 1, 1)) {
            release(B);
            return -1;
        }
        if (chunk < 1 || B->v[B->n - 1].shape[0] < 1) {
            PyErr_Format(PyExc_ValueError, "%s: chunk must be >= 1 and "
                         "counter hold one int64", fn);
            release(B);
            return -1;
        }
        int64_t *counter = B->v[B->n - 1].buf;
        if (*counter < 0) {
            PyErr_Format(PyExc_ValueError,
                         "%s: the counter must start at >= 0", fn);
            release(B);
            return -1;
        }
        const Py_ssize_t k0 = A->k0, k1 = A->k1;
        Py_BEGIN_ALLOW_THREADS
        for (;;) {
            int64_t c = fetch_add(counter, chunk);
            if (c < 0) {                /* changed under us: refuse */
                rc = -1;
                break;
            }
            if (c >= k1 - k0)
                break;
            A->k0 = k0 + c;
            A->k1 = k1 - A->k0 > chunk ? A->k0 + chunk : k1;
            if ((rc = body(A)) < 0)
                break;
        }
        Py_END_ALLOW_THREADS
    } else {
        Py_BEGIN_ALLOW_THREADS
        rc = body(A);
        Py_END_ALLOW_THREADS
    }
    release(B);
    if (rc < 0) {
        PyErr_Format(PyExc_ValueError,
                     "%s: a channel's row, cursor or sub-piece index lies "
                     "outside the history", fn);
        return -1;
    }
    return 0;
}

static PyObject *reads_read(PyObject *self, PyObject *const *argv,
                            Py_ssize_t nargs)
{
    (void)self;
    bufs B = {.n = 0, .fn = "read"};
    args A;
    if (setup(argv, nargs, &B, &A, 0) || run(argv, nargs, &B, &A, loop))
        return NULL;
    Py_RETURN_NONE;
}

/* reduced(tb, n, coef, rows, tau, rows_t, shifts, indptr, indices, cur,
 * nxt, V, v0, v1, sptr, sfirst, skey, sta, stb, scoef, data[, counter,
 * chunk]): V[r, v] = sum over indptr[v] <= j < indptr[v + 1] of data[j]
 * times channel indices[j]'s value at row r (data None: 1), for
 * v0 <= v < v1, the values read as read() does (rows_t, shifts; nxt
 * receives the cursors of the channels read). */
static PyObject *reads_reduced(PyObject *self, PyObject *const *argv,
                               Py_ssize_t nargs)
{
    (void)self;
    bufs B = {.n = 0, .fn = "reduced"};
    args A;
    if (setup(argv, nargs, &B, &A, 1) ||
        run(argv, nargs, &B, &A, reduced_loop))
        return NULL;
    Py_RETURN_NONE;
}

static PyObject *reads_advance(PyObject *self, PyObject *const *argv,
                         Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 5) {
        PyErr_Format(PyExc_TypeError,
                     "advance: 5 arguments expected, got %zd", nargs);
        return NULL;
    }
    bufs B = {.n = 0, .fn = "advance"};
    Py_ssize_t n;
    if (as_index(argv[1], "n", &n))
        return NULL;
    double t_now = PyFloat_AsDouble(argv[3]);
    if (t_now == -1.0 && PyErr_Occurred())
        return NULL;
    if (take(&B, argv[0], "tb", 'd', 1, 0) ||
        take(&B, argv[2], "cur", 'q', 1, 1) ||
        take(&B, argv[4], "tau", 'd', 1, 0))
        goto fail;
    const double *tb = B.v[0].buf, *tau = B.v[2].buf;
    int64_t *cur = B.v[1].buf;
    Py_ssize_t nch = B.v[1].shape[0];
    if (n < 1 || B.v[0].shape[0] < n + 1 || B.v[2].shape[0] != nch) {
        PyErr_SetString(PyExc_ValueError,
                        "advance: tb shorter than n, or cur and tau differ "
                        "in length");
        goto fail;
    }
    int rc = 0;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t k = 0; k < nch; k++) {
        int64_t p = cur[k];
        if (p < 0 || p >= n) {
            rc = -1;
            break;
        }
        const double si = t_now - tau[k];
        while (p < n - 1 && tb[p + 1] <= si)
            p++;
        cur[k] = p;
    }
    Py_END_ALLOW_THREADS
    release(&B);
    if (rc < 0) {
        PyErr_SetString(PyExc_ValueError,
                        "advance: a cursor lies outside the history");
        return NULL;
    }
    Py_RETURN_NONE;
fail:
    release(&B);
    return NULL;
}

/* coupling(indptr, indices, data, w, d, y, out): out = A w + d * y, A the
 * CSR matrix (indptr, indices, data) with int32 indices, d * y elementwise.
 * Each row's sum starts at 0 and adds the products in stored order, then
 * d[i] y[i]: scipy's product A @ w followed by numpy's += d * y, in one
 * pass and bit-identical to them.  data None: every stored entry is 1 (the
 * products are the values themselves, exactly; the values of A are then
 * not read, a third of the pass's memory traffic). */
static PyObject *reads_coupling(PyObject *self, PyObject *const *argv,
                                Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 7) {
        PyErr_Format(PyExc_TypeError,
                     "coupling: 7 arguments expected, got %zd", nargs);
        return NULL;
    }
    bufs B = {.n = 0, .fn = "coupling"};
    const int unit = argv[2] == Py_None;
    if (take(&B, argv[0], "indptr", 'i', 1, 0) ||
        take(&B, argv[1], "indices", 'i', 1, 0) ||
        take(&B, argv[3], "w", 'd', 1, 0) ||
        take(&B, argv[4], "d", 'd', 1, 0) ||
        take(&B, argv[5], "y", 'd', 1, 0) ||
        take(&B, argv[6], "out", 'd', 1, 1) ||
        (!unit && take(&B, argv[2], "data", 'd', 1, 0))) {
        release(&B);
        return NULL;
    }
    const int32_t *ptr = B.v[0].buf, *idx = B.v[1].buf;
    const double *w = B.v[2].buf, *d = B.v[3].buf, *y = B.v[4].buf;
    const double *data = unit ? NULL : B.v[6].buf;
    double *out = B.v[5].buf;
    const Py_ssize_t n = B.v[5].shape[0], nnz = B.v[1].shape[0],
                     ncols = B.v[2].shape[0];
    if (B.v[0].shape[0] != n + 1 || (!unit && B.v[6].shape[0] != nnz) ||
        B.v[3].shape[0] != n || B.v[4].shape[0] != n) {
        PyErr_SetString(PyExc_ValueError,
                        "coupling: indptr must have len(out) + 1 entries, "
                        "data as many as indices, d and y len(out)");
        release(&B);
        return NULL;
    }
    int rc = 0;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n && rc == 0; i++) {
        const int32_t lo = ptr[i], hi = ptr[i + 1];
        if (lo < 0 || hi < lo || hi > nnz) {
            rc = -1;
            break;
        }
        double s = 0.0;
        for (int32_t j = lo; j < hi; j++) {
            const int32_t c = idx[j];
            if (c < 0 || c >= ncols) {
                rc = -1;
                break;
            }
            s += data ? data[j] * w[c] : w[c];
        }
        s += d[i] * y[i];
        out[i] = s;
    }
    Py_END_ALLOW_THREADS
    release(&B);
    if (rc < 0) {
        PyErr_SetString(PyExc_ValueError,
                        "coupling: indptr or indices outside the matrix");
        return NULL;
    }
    Py_RETURN_NONE;
}

/* store(slab, x, Q): slab[i, 0] = x[i], slab[i, 1:5] = Q[i, :] for the
 * rows i of a history piece (slab (nrows, 5), x (nrows,), Q (nrows, 4)):
 * the piece of a step whose entries are its states, written in one pass
 * (numpy's two strided assignments take 4-5 times as long for 10^5
 * rows). */
static PyObject *reads_store(PyObject *self, PyObject *const *argv,
                             Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 3) {
        PyErr_Format(PyExc_TypeError,
                     "store: 3 arguments expected, got %zd", nargs);
        return NULL;
    }
    bufs B = {.n = 0, .fn = "store"};
    if (take(&B, argv[0], "slab", 'd', 2, 1) ||
        take(&B, argv[1], "x", 'd', 1, 0) ||
        take(&B, argv[2], "Q", 'd', 2, 0)) {
        release(&B);
        return NULL;
    }
    const Py_ssize_t n = B.v[0].shape[0];
    if (B.v[0].shape[1] != 5 || B.v[1].shape[0] != n ||
        B.v[2].shape[0] != n || B.v[2].shape[1] != 4) {
        PyErr_SetString(PyExc_ValueError,
                        "store: slab must be (rows, 5), x (rows,) and Q "
                        "(rows, 4)");
        release(&B);
        return NULL;
    }
    double *o = B.v[0].buf;
    const double *x = B.v[1].buf, *q = B.v[2].buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++) {
        double *r = o + 5 * i;
        const double *qi = q + 4 * i;
        r[0] = x[i];
        r[1] = qi[0];
        r[2] = qi[1];
        r[3] = qi[2];
        r[4] = qi[3];
    }
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"read", (PyCFunction)(void (*)(void))reads_read, METH_FASTCALL,
     "Delayed values of channels k0 <= k < k1 (see kernels.read_rows)."},
    {"reduced", (PyCFunction)(void (*)(void))reads_reduced, METH_FASTCALL,
     "Sums of delayed values over the channels of each column of V (see "
     "kernels.read_reduced)."},
    {"store", (PyCFunction)(void (*)(void))reads_store, METH_FASTCALL,
     "A history piece from the states and their dense output (see "
     "kernels.store_piece)."},
    {"advance", (PyCFunction)(void (*)(void))reads_advance, METH_FASTCALL,
     "Cursors moved forward to the pieces holding t_now - tau."},
    {"coupling", (PyCFunction)(void (*)(void))reads_coupling, METH_FASTCALL,
     "A w + d * y for a CSR matrix A (see kernels.coupling)."},
    {NULL, NULL, 0, NULL}
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_reads",
    "Compiled channel-history reads (see wavecontrol.sim.kernels).", -1, methods,
    NULL, NULL, NULL, NULL
};

PyMODINIT_FUNC PyInit__reads(void)
{
    return PyModule_Create(&module);
}
