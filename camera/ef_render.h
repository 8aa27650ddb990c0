/* ef_render — a synthetic camera: ellipses rasterised by their exact pixel
 * coverage, then the optics (Gaussian blur), the lighting (level, a linear
 * illumination gradient, the particles' contrast) and the sensor (Gaussian
 * noise).  Pure kernels: the caller owns every buffer.
 *
 * Image coordinates here: column u, row v, pixel (i, j) is the unit square
 * [i, i + 1] x [j, j + 1]; angles are measured from +u toward +v. */
#ifndef EF_RENDER_H
#define EF_RENDER_H

#include <gsl/gsl_rng.h>

/* The area of the ellipse (centre cu, cv; semi-axes a >= b > 0; angle th)
 * inside the unit pixel [i, i + 1] x [j, j + 1], exact to rounding: the
 * pixel mapped into the frame where the ellipse is the unit disc is a
 * parallelogram, and the disc's area inside a convex polygon is a sum of
 * signed disc-triangle areas over its edges (triangle pieces and circular
 * sectors). */
double ef_render_pixel_coverage(double cu, double cv, double a, double b, double th, int i, int j);

/* Add the ellipse's coverage, times weight, into cov (w x h, row-major). */
void ef_render_ellipse(float *cov, int w, int h, double cu, double cv, double a, double b, double th,
                       double weight);

/* The frame from the coverage of the particles (cov, clamped to 1 where
 * they overlap) and of the walls (wall, NULL for none; opaque):
 *   I = level (1 + g (u / w - 1/2)) (1 -/+ contrast c)   (dark / bright)
 * then blurred by a Gaussian of sigma px (GSL's filter, edges padded),
 * then noise N(0, noise^2) from rng.  img and tmp are w x h. */
typedef struct ef_render_look {
    double level, contrast, illumination, blur, noise;
    int bright;
} ef_render_look;

int ef_render_compose(float *img, const float *cov, const float *wall, int w, int h, const ef_render_look *look,
                      gsl_rng *rng);

#endif
