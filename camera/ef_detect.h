/* ef_detect — particles in a camera frame, as ImageJ's "Analyze
 * Particles" + "Fit Ellipse" find them, but intensity-weighted:
 *   1. the signal: s = (B - I) / B for dark particles, (I - B) / B for
 *      bright ones, B the background (a relative signal: an uneven light
 *      scales I and B alike and cancels);
 *   2. blobs: 8-connected pixels with s >= threshold (outside the mask);
 *   3. each blob grows a ring of `margin` px (pixels nearer to no other
 *      blob), because the blurred edge carries signal the threshold cut;
 *   4. the moments of s over blob + ring: centre and covariance M.
 * Noise enters the moments from every pixel of the region, most from the
 * far ones.  The centre and the orientation are therefore taken from the
 * moments of f(s) = min(max(s - lo, 0), hi - lo), lo = 3 noise sigma and
 * hi = the blob's plateau (its interior pixels' mean) - 3 sigma: the
 * interior and the background become constants, free of noise, and only
 * the edge carries weight (a blob without an interior, a few px across,
 * keeps f = max(s - lo, 0): a cap would flatten its sub-pixel edge).  Any pointwise f keeps the blurred ellipse's
 * two mirror symmetries, so its moments keep the ellipse's centre and axes
 * (the pixel grid alone breaks them, slightly); only the axes' lengths
 * need the linear weighting and its blur correction below.
 * A uniform ellipse of full axes L, D has covariance diag(L^2, D^2) / 16
 * in its own frame; a Gaussian blur of sigma adds sigma^2 to both
 * eigenvalues and pixel integration adds 1/12 px^2 (box of width 1): so
 * L = 4 sqrt(lambda_1 - sigma^2 - 1/12), and the orientation, an
 * eigenvector, is unbiased by either.  Pure kernels; no I/O. */
#ifndef EF_DETECT_H
#define EF_DETECT_H

#include <stddef.h>

typedef struct ef_blob {
    double u, v;          /* centre (f-weighted), px: column, row (pixel (i, j)'s centre is i + 0.5, j + 0.5) */
    double fuu, fvv, fuv; /* f-weighted central second moments: the orientation */
    double muu, mvv, muv; /* s-weighted central second moments, px^2: the axes */
    double weight;        /* sum of s over blob and ring */
    double plateau;       /* mean s of the interior pixels (NAN if none) */
    int area;             /* pixels at or above the threshold */
    int edge;             /* blob or ring meets the frame's border or the mask */
} ef_blob;

typedef struct ef_detector ef_detector;

/* A detector for w x h frames; mask (w * h, non-zero: not fluid; borrowed,
 * may be NULL).  margin: the ring's width in px (0..50). */
ef_detector *ef_detector_create(int w, int h, const unsigned char *mask, int margin);
void ef_detector_free(ef_detector *d);

/* The blobs of one frame's signal s (w * h); noise: the signal's noise
 * sigma (0 if none).  *blobs stays valid until the next call.  Returns 0,
 * or -1 when out of memory. */
int ef_detector_frame(ef_detector *d, const float *s, double threshold, double noise, const ef_blob **blobs,
                      size_t *n);

/* The blob's ellipse: angle of the major axis from +u toward +v in
 * [0, pi) (f-moments), and full axes (px; s-moments, psf_var =
 * sigma_blur^2 taken out). */
void ef_blob_ellipse(const ef_blob *b, double psf_var, double *theta, double *major, double *minor);

/* Otsu's threshold of a histogram of nbins equal bins over [lo, hi): the
 * bin edge that maximises the between-class variance. */
double ef_detect_otsu(const double *count, size_t nbins, double lo, double hi);

/* inv = 1 / B over n pixels, 0 where B <= 0 or mask is set: once a film,
 * so that each frame's signal is a multiplication, not a division. */
void ef_detect_inverse(const float *bg, const unsigned char *mask, size_t n, float *inv);

/* s = (B - I) / B (dark) or (I - B) / B (bright) over n pixels, from
 * inv = 1 / B (ef_detect_inverse); 0 where inv is 0. */
void ef_detect_signal(const float *img, const float *inv, size_t n, int bright, float *s);

#endif
