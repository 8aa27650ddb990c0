/* ef_detect — see ef_detect.h.
 *
 * One frame is three passes over buffers allocated once per film:
 * flood fill of the thresholded pixels (an explicit stack, 8-connected),
 * the rings grown one pixel layer at a time from every blob at once (a
 * pixel reached by two blobs in the same layer is contested and joins
 * neither), then one pass over the claimed pixels for the moments. */
#include "ef_detect.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

enum { CONTESTED = -1 };

struct ef_detector {
    int w, h, margin;
    const unsigned char *mask;
    int32_t *label;      /* 0: free; > 0: blob (1-based); CONTESTED */
    int32_t *pixels;     /* every claimed pixel, blob pixels first, then the rings' layers */
    int32_t *stack;
    uint8_t *layer;      /* ring layer (1..margin) that claimed a pixel, 0 otherwise */
    ef_blob *blobs;
    double *acc;         /* per blob: W, Su, Sv, Suu, Svv, Suv about its seed pixel, then the same for f */
    double *fcap;        /* per blob: the cap of f (INFINITY without a plateau) */
    size_t nblobs, cap;
    size_t nclaimed;     /* pixels[0..nclaimed): the last frame's claimed pixels */
};

ef_detector *ef_detector_create(int w, int h, const unsigned char *mask, int margin)
{
    ef_detector *d = calloc(1, sizeof *d);
    size_t n = (size_t)w * h;
    if (!d) return NULL;
    d->w = w, d->h = h, d->mask = mask, d->margin = margin;
    d->label = calloc(n, sizeof *d->label);
    d->pixels = malloc(n * sizeof *d->pixels);
    d->stack = malloc(n * sizeof *d->stack);
    d->layer = calloc(n, 1);
    if (!d->label || !d->pixels || !d->stack || !d->layer || margin > 250) {
        ef_detector_free(d);
        return NULL;
    }
    return d;
}

void ef_detector_free(ef_detector *d)
{
    if (!d) return;
    free(d->label), free(d->pixels), free(d->stack), free(d->layer), free(d->blobs), free(d->acc), free(d->fcap), free(d);
}

static const int DU[8] = { -1, 0, 1, -1, 1, -1, 0, 1 }, DV[8] = { -1, -1, -1, 0, 0, 1, 1, 1 };

static int new_blob(ef_detector *d)
{
    if (d->nblobs == d->cap) {
        size_t cap = d->cap ? 2 * d->cap : 64;
        ef_blob *b = realloc(d->blobs, cap * sizeof *b);
        if (b) d->blobs = b;
        double *a = realloc(d->acc, cap * 12 * sizeof *a);
        if (a) d->acc = a;
        double *c = realloc(d->fcap, cap * sizeof *c);
        if (c) d->fcap = c;
        if (!a || !b || !c) return -1;
        d->cap = cap;
    }
    memset(&d->blobs[d->nblobs], 0, sizeof d->blobs[0]);
    return (int)++d->nblobs;
}

int ef_detector_frame(ef_detector *d, const float *s, double threshold, double noise, const ef_blob **blobs,
                      size_t *n)
{
    const int w = d->w, h = d->h;
    const unsigned char *mask = d->mask;
    /* label and layer are all 0 between frames: each frame clears what it claimed */
    for (size_t p = 0; p < d->nclaimed; p++) d->label[d->pixels[p]] = 0, d->layer[d->pixels[p]] = 0;
    d->nblobs = 0;
    size_t np = 0;
    /* 1. blobs */
    for (int k0 = 0; k0 < w * h; k0++) {
        if (d->label[k0] || s[k0] < threshold || (mask && mask[k0])) continue;
        int L = new_blob(d);
        if (L < 0) return -1;
        ef_blob *b = &d->blobs[L - 1];
        b->u = k0 % w + 0.5, b->v = k0 / w + 0.5; /* the seed: the moments' origin */
        size_t top = 0;
        d->stack[top++] = k0;
        d->label[k0] = L;
        double interior = 0;
        int ninterior = 0;
        while (top) {
            int k = d->stack[--top], u = k % w, v = k / w, above = 0;
            d->pixels[np++] = k;
            b->area++;
            for (int q = 0; q < 8; q++) {
                int uu = u + DU[q], vv = v + DV[q];
                if (uu < 0 || vv < 0 || uu >= w || vv >= h) { b->edge = 1; continue; }
                int kk = vv * w + uu;
                if (mask && mask[kk]) { b->edge = 1; continue; }
                if (s[kk] < threshold) continue;
                above++;
                if (d->label[kk]) continue;
                d->label[kk] = L;
                d->stack[top++] = kk;
            }
            if (above == 8) interior += s[k], ninterior++;
        }
        b = &d->blobs[L - 1];
        b->plateau = ninterior ? interior / ninterior : NAN;
    }
    /* 2. rings, a layer at a time; a layer's new pixels are pixels[from..np) */
    size_t from = 0;
    for (int layer = 0; layer < d->margin; layer++) {
        size_t end = np;
        for (size_t p = from; p < end; p++) {
            int k = d->pixels[p], L = d->label[k];
            if (L <= 0) continue;
            int u = k % w, v = k / w;
            for (int q = 0; q < 8; q++) {
                int uu = u + DU[q], vv = v + DV[q];
                if (uu < 0 || vv < 0 || uu >= w || vv >= h || (mask && mask[vv * w + uu])) {
                    d->blobs[L - 1].edge = 1;
                    continue;
                }
                int kk = vv * w + uu;
                int32_t *lab = &d->label[kk];
                if (*lab == 0) {
                    *lab = L;
                    d->layer[kk] = (uint8_t)(layer + 1);
                    d->pixels[np++] = kk;
                } else if (*lab != L && *lab != CONTESTED && d->layer[kk] == layer + 1) {
                    *lab = CONTESTED; /* as near to another blob: nobody's */
                }
            }
        }
        from = end;
    }
    d->nclaimed = np;
    /* 3. moments about each blob's seed pixel (no cancellation): of s, and of f(s) */
    double *acc = d->acc;
    if (d->nblobs) memset(acc, 0, d->nblobs * 12 * sizeof *acc);
    /* f = min(max(s - lo, 0), cap); a blob too small for an interior (a few px across) or too faint
     * for a plateau above the noise has no cap, or its sub-pixel edge would be flattened into a
     * thresholded shape */
    const double lo = 3 * noise;
    for (size_t i = 0; i < d->nblobs; i++) {
        double cap = d->blobs[i].plateau - 6 * noise;
        d->fcap[i] = cap > 3 * noise ? cap : INFINITY;
    }
    for (size_t p = 0; p < np; p++) {
        int k = d->pixels[p], L = d->label[k];
        if (L <= 0) continue;
        double *a = acc + 12 * (size_t)(L - 1), cap = d->fcap[L - 1];
        const ef_blob *b = &d->blobs[L - 1];
        double u = k % w + 0.5 - b->u, v = k / w + 0.5 - b->v, x = s[k];
        double f = x - lo;
        f = f < 0 ? 0 : f > cap ? cap : f;
        a[0] += x, a[1] += x * u, a[2] += x * v, a[3] += x * u * u, a[4] += x * v * v, a[5] += x * u * v;
        a[6] += f, a[7] += f * u, a[8] += f * v, a[9] += f * u * u, a[10] += f * v * v, a[11] += f * u * v;
    }
    for (size_t i = 0; i < d->nblobs; i++) {
        const double *a = acc + 12 * i, *g = a + 6;
        ef_blob *b = &d->blobs[i];
        double mu = a[1] / a[0], mv = a[2] / a[0];
        b->weight = a[0];
        b->muu = a[3] / a[0] - mu * mu;
        b->mvv = a[4] / a[0] - mv * mv;
        b->muv = a[5] / a[0] - mu * mv;
        if (g[0] > 0) {
            double fu = g[1] / g[0], fv = g[2] / g[0];
            b->fuu = g[3] / g[0] - fu * fu, b->fvv = g[4] / g[0] - fv * fv, b->fuv = g[5] / g[0] - fu * fv;
            b->u += fu, b->v += fv;
        } else { /* no pixel on the ramp: the linear moments */
            b->fuu = b->muu, b->fvv = b->mvv, b->fuv = b->muv;
            b->u += mu, b->v += mv;
        }
    }
    *blobs = d->blobs;
    *n = d->nblobs;
    return 0;
}

void ef_blob_ellipse(const ef_blob *b, double psf_var, double *theta, double *major, double *minor)
{
    double half = 0.5 * (b->muu + b->mvv), dif = 0.5 * (b->muu - b->mvv);
    double r = hypot(dif, b->muv), l1 = half + r, l2 = half - r, off = psf_var + 1.0 / 12;
    double th = 0.5 * atan2(2 * b->fuv, b->fuu - b->fvv);
    if (th < 0) th += M_PI;
    if (th >= M_PI) th -= M_PI;
    *theta = th;
    *major = 4 * sqrt(l1 > off ? l1 - off : 0);
    *minor = 4 * sqrt(l2 > off ? l2 - off : 0);
}

double ef_detect_otsu(const double *count, size_t nbins, double lo, double hi)
{
    double total = 0, sum = 0;
    for (size_t k = 0; k < nbins; k++) total += count[k], sum += (k + 0.5) * count[k];
    double w0 = 0, s0 = 0, best = -1;
    size_t cut = nbins / 2;
    for (size_t k = 0; k + 1 < nbins; k++) {
        w0 += count[k], s0 += (k + 0.5) * count[k];
        double w1 = total - w0;
        if (w0 <= 0 || w1 <= 0) continue;
        double m0 = s0 / w0, m1 = (sum - s0) / w1, between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if (between > best) best = between, cut = k + 1;
    }
    return lo + (hi - lo) * (double)cut / (double)nbins;
}

void ef_detect_inverse(const float *bg, const unsigned char *mask, size_t n, float *inv)
{
    for (size_t k = 0; k < n; k++) inv[k] = bg[k] > 0 && !(mask && mask[k]) ? 1.0f / bg[k] : 0.0f;
}

void ef_detect_signal(const float *img, const float *inv, size_t n, int bright, float *s)
{
    const float sign = bright ? 1.0f : -1.0f;
    for (size_t k = 0; k < n; k++) s[k] = inv[k] > 0 ? sign * (img[k] * inv[k] - 1.0f) : 0.0f;
}
