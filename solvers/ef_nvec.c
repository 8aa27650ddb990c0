/* ef_nvec — see ef_nvec.h.  The content extends the serial vector's (its
 * first member), so every serial operation not replaced here (compare,
 * invtest, constrmask, minquotient, the array getters) works on it as is;
 * clone, clone-empty and destroy are replaced so that clones are ef_nvec
 * too. */
#include "ef_nvec.h"

#include <math.h>
#include <stdlib.h>

#include "ef_par.h"

typedef struct nvec {
    struct _N_VectorContent_Serial s; /* first: the serial operations read it */
    int nt;                           /* threads for this vector's operations */
    double *part;                     /* a reduction's block sums */
} nvec;

#define C(v) ((nvec *)(v)->content)
#define D(v) (C(v)->s.data)
#define LEN(v) ((size_t)C(v)->s.length)

static int threads(N_Vector v) { return LEN(v) >= EF_NVEC_PAR_MIN ? C(v)->nt : 1; }
static size_t blocks(size_t n) { return n ? (n + EF_NVEC_BLOCK - 1) / EF_NVEC_BLOCK : 1; }

/* ---- create, clone, destroy --------------------------------------------- */

static void destroy(N_Vector v)
{
    if (!v) return;
    if (v->content) {
        if (C(v)->s.own_data) free(D(v));
        free(C(v)->part);
        free(v->content);
    }
    v->content = NULL;
    N_VFreeEmpty(v);
}

static nvec *content(sunindextype n, int nt)
{
    nvec *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->s.length = n;
    c->nt = nt > 0 ? nt : 1;
    if (!(c->part = malloc(blocks((size_t)n) * sizeof *c->part))) {
        free(c);
        return NULL;
    }
    return c;
}

static N_Vector clone_empty(N_Vector w)
{
    N_Vector v = N_VNewEmpty(w->sunctx);
    if (!v) return NULL;
    if (N_VCopyOps(w, v) != 0 || !(v->content = content(C(w)->s.length, C(w)->nt))) {
        N_VFreeEmpty(v);
        return NULL;
    }
    return v;
}

static N_Vector clone(N_Vector w)
{
    N_Vector v = clone_empty(w);
    if (!v) return NULL;
    if (LEN(w) && !(D(v) = malloc(LEN(w) * sizeof(double)))) {
        destroy(v);
        return NULL;
    }
    C(v)->s.own_data = SUNTRUE;
    return v;
}

/* ---- element-wise ------------------------------------------------------- */

/* Each kernel computes entries [i0, i1); k (the range) is unused. */
typedef struct args {
    double a, b;
    N_Vector x, y, z;
    int nv;
    const double *c;
    N_Vector *X, *Y, *Z;
} args;

#define ELEMENTWISE(name, expr)                                                                   \
    static void name##_range(const args *p, int k, size_t i0, size_t i1)                         \
    {                                                                                             \
        (void)k;                                                                                  \
        const double a = p->a, b = p->b;                                                          \
        const double *x = p->x ? D(p->x) : NULL, *y = p->y ? D(p->y) : NULL;                      \
        double *z = D(p->z);                                                                      \
        (void)a, (void)b, (void)x, (void)y;                                                       \
        for (size_t i = i0; i < i1; i++) z[i] = (expr);                                           \
    }

ELEMENTWISE(linearsum, a * x[i] + b * y[i])
ELEMENTWISE(scalesum, a * (x[i] + y[i]))
ELEMENTWISE(scalediff, a * (x[i] - y[i]))
ELEMENTWISE(constant, a)
ELEMENTWISE(prod, x[i] * y[i])
ELEMENTWISE(quot, x[i] / y[i])
ELEMENTWISE(scale, a * x[i])
ELEMENTWISE(absval, fabs(x[i]))
ELEMENTWISE(inv, 1.0 / x[i])
ELEMENTWISE(addconst, x[i] + b)

#define RUN(name, zv, ...)                                                                        \
    do {                                                                                          \
        const args p_ = { __VA_ARGS__ };                                                          \
        EF_PAR_RANGES(threads(zv), LEN(zv), name##_range, &p_);                                   \
    } while (0)

/* as the serial vector computes it: its other special cases (a or b = +-1)
 * give a x + b y's bits anyway, these two do not */
static void op_linearsum(double a, N_Vector x, double b, N_Vector y, N_Vector z)
{
    if (a == b) RUN(scalesum, z, .a = a, .x = x, .y = y, .z = z);
    else if (a == -b) RUN(scalediff, z, .a = a, .x = x, .y = y, .z = z);
    else RUN(linearsum, z, .a = a, .b = b, .x = x, .y = y, .z = z);
}
static void op_const(double c, N_Vector z) { RUN(constant, z, .a = c, .z = z); }
static void op_prod(N_Vector x, N_Vector y, N_Vector z) { RUN(prod, z, .x = x, .y = y, .z = z); }
static void op_div(N_Vector x, N_Vector y, N_Vector z) { RUN(quot, z, .x = x, .y = y, .z = z); }
static void op_scale(double c, N_Vector x, N_Vector z) { RUN(scale, z, .a = c, .x = x, .z = z); }
static void op_abs(N_Vector x, N_Vector z) { RUN(absval, z, .x = x, .z = z); }
static void op_inv(N_Vector x, N_Vector z) { RUN(inv, z, .x = x, .z = z); }
static void op_addconst(N_Vector x, double b, N_Vector z) { RUN(addconst, z, .b = b, .x = x, .z = z); }

/* z = sum_j c_j X_j, each entry summed in the order of j (z may be an X_j:
 * an entry is written after its terms are read) */
static void lincomb_range(const args *p, int k, size_t i0, size_t i1)
{
    (void)k;
    double *z = D(p->z);
    for (size_t i = i0; i < i1; i++) {
        double s = p->c[0] * D(p->X[0])[i];
        for (int j = 1; j < p->nv; j++) s += p->c[j] * D(p->X[j])[i];
        z[i] = s;
    }
}

static int op_linearcombination(int nv, double *c, N_Vector *X, N_Vector z)
{
    RUN(lincomb, z, .nv = nv, .c = c, .X = X, .z = z);
    return 0;
}

/* Z_j = c_j x + Y_j */
static void scaleaddmulti_range(const args *p, int k, size_t i0, size_t i1)
{
    (void)k;
    const double *x = D(p->x);
    for (int j = 0; j < p->nv; j++) {
        const double *y = D(p->Y[j]);
        double *z = D(p->Z[j]);
        for (size_t i = i0; i < i1; i++) z[i] = p->c[j] * x[i] + y[i];
    }
}

static int op_scaleaddmulti(int nv, double *c, N_Vector x, N_Vector *Y, N_Vector *Z)
{
    RUN(scaleaddmulti, x, .nv = nv, .c = c, .x = x, .Y = Y, .Z = Z);
    return 0;
}

/* ---- reductions over fixed blocks ---------------------------------------- */

enum { R_DOT, R_WSQR, R_WSQR_MASK, R_L1, R_MAX, R_MIN };

typedef struct red {
    int kind;
    const double *x, *w, *m;
    size_t n;
    double *part;
} red;

/* blocks [b0, b1): part[b] = the block's sum (or max, min), in index order */
static void reduce_range(const red *r, int k, size_t b0, size_t b1)
{
    (void)k;
    const double *x = r->x, *w = r->w, *m = r->m;
    const size_t n = r->n;
    for (size_t b = b0; b < b1; b++) {
        const size_t i0 = b * EF_NVEC_BLOCK, i1 = i0 + EF_NVEC_BLOCK < n ? i0 + EF_NVEC_BLOCK : n;
        double s = r->kind == R_MIN ? INFINITY : 0.0;
        switch (r->kind) {
        case R_DOT:
            for (size_t i = i0; i < i1; i++) s += x[i] * w[i];
            break;
        case R_WSQR:
            for (size_t i = i0; i < i1; i++) s += (x[i] * w[i]) * (x[i] * w[i]);
            break;
        case R_WSQR_MASK:
            for (size_t i = i0; i < i1; i++)
                if (m[i] > 0.0) s += (x[i] * w[i]) * (x[i] * w[i]);
            break;
        case R_L1:
            for (size_t i = i0; i < i1; i++) s += fabs(x[i]);
            break;
        case R_MAX:
            for (size_t i = i0; i < i1; i++) s = fabs(x[i]) > s ? fabs(x[i]) : s;
            break;
        default:
            for (size_t i = i0; i < i1; i++) s = x[i] < s ? x[i] : s;
            break;
        }
        r->part[b] = s;
    }
}

/* the reduction of kind over x (with w, m), its blocks combined in order */
static double reduce(int kind, N_Vector xv, N_Vector wv, N_Vector mv)
{
    const size_t n = LEN(xv), nb = blocks(n);
    const red r = { kind, D(xv), wv ? D(wv) : NULL, mv ? D(mv) : NULL, n, C(xv)->part };
    /* the threads take ranges of whole blocks: no block depends on them */
    EF_PAR_RANGES(threads(xv), nb, reduce_range, &r);
    double s = r.part[0];
    for (size_t b = 1; b < nb; b++) {
        if (kind == R_MAX) s = r.part[b] > s ? r.part[b] : s;
        else if (kind == R_MIN) s = r.part[b] < s ? r.part[b] : s;
        else s += r.part[b];
    }
    return n ? s : (kind == R_MIN ? INFINITY : 0.0);
}

static double op_dotprod(N_Vector x, N_Vector y) { return reduce(R_DOT, x, y, NULL); }
static double op_maxnorm(N_Vector x) { return reduce(R_MAX, x, NULL, NULL); }
static double op_min(N_Vector x) { return reduce(R_MIN, x, NULL, NULL); }
static double op_l1norm(N_Vector x) { return reduce(R_L1, x, NULL, NULL); }
static double op_wsqrsum(N_Vector x, N_Vector w) { return reduce(R_WSQR, x, w, NULL); }
static double op_wsqrsummask(N_Vector x, N_Vector w, N_Vector m) { return reduce(R_WSQR_MASK, x, w, m); }
static double op_wrmsnorm(N_Vector x, N_Vector w) { return sqrt(op_wsqrsum(x, w) / (double)LEN(x)); }
static double op_wrmsnormmask(N_Vector x, N_Vector w, N_Vector m)
{
    return sqrt(op_wsqrsummask(x, w, m) / (double)LEN(x));
}
static double op_wl2norm(N_Vector x, N_Vector w) { return sqrt(op_wsqrsum(x, w)); }

N_Vector ef_nvec_new(sunindextype n, int nt, SUNContext ctx)
{
    N_Vector v = N_VNewEmpty_Serial(n, ctx);
    if (!v) return NULL;
    /* the serial vector's operations, then ours over them */
    struct _N_VectorContent_Serial *serial = v->content;
    nvec *c = content(n, nt);
    if (!c) {
        N_VDestroy(v);
        return NULL;
    }
    free(serial);
    v->content = c;
    N_Vector_Ops o = v->ops;
    o->nvclone = clone, o->nvcloneempty = clone_empty, o->nvdestroy = destroy;
    o->nvlinearsum = op_linearsum, o->nvconst = op_const, o->nvprod = op_prod, o->nvdiv = op_div;
    o->nvscale = op_scale, o->nvabs = op_abs, o->nvinv = op_inv, o->nvaddconst = op_addconst;
    o->nvdotprod = op_dotprod, o->nvmaxnorm = op_maxnorm, o->nvwrmsnorm = op_wrmsnorm;
    o->nvwrmsnormmask = op_wrmsnormmask, o->nvmin = op_min, o->nvwl2norm = op_wl2norm, o->nvl1norm = op_l1norm;
    o->nvlinearcombination = op_linearcombination, o->nvscaleaddmulti = op_scaleaddmulti;
    o->nvdotprodmulti = NULL; /* the generic one: our dot products */
    o->nvdotprodlocal = op_dotprod, o->nvmaxnormlocal = op_maxnorm, o->nvminlocal = op_min;
    o->nvl1normlocal = op_l1norm, o->nvwsqrsumlocal = op_wsqrsum, o->nvwsqrsummasklocal = op_wsqrsummask;
    /* the vector-array operations fall back to the ones above */
    o->nvlinearsumvectorarray = NULL, o->nvscalevectorarray = NULL, o->nvconstvectorarray = NULL;
    o->nvwrmsnormvectorarray = NULL, o->nvwrmsnormmaskvectorarray = NULL;
    o->nvscaleaddmultivectorarray = NULL, o->nvlinearcombinationvectorarray = NULL;
    if (n && !(c->s.data = malloc((size_t)n * sizeof(double)))) {
        destroy(v);
        return NULL;
    }
    c->s.own_data = SUNTRUE;
    return v;
}
