/* ef_render — see ef_render.h. */
#include "ef_render.h"

#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_filter.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_vector.h>

/* Signed area of the unit disc inside the triangle (0, p, q): the segment
 * p -> q is cut where it crosses the circle; a piece inside the disc adds
 * its triangle with the origin (cross / 2), a piece outside adds the
 * circular sector it subtends (angle / 2). */
static double disc_triangle(double px, double py, double qx, double qy)
{
    double dx = qx - px, dy = qy - py;
    double A = dx * dx + dy * dy, B = px * dx + py * dy, C = px * px + py * py - 1;
    if (A == 0) return 0;
    double t[4] = { 0, 0, 0, 1 };
    int n = 1;
    double disc = B * B - A * C;
    if (disc > 0) {
        double s = sqrt(disc), t1 = (-B - s) / A, t2 = (-B + s) / A;
        if (t1 > 0 && t1 < 1) t[n++] = t1;
        if (t2 > 0 && t2 < 1) t[n++] = t2;
    }
    t[n++] = 1;
    double area = 0;
    for (int k = 0; k + 1 < n; k++) {
        double sx = px + t[k] * dx, sy = py + t[k] * dy;
        double ex = px + t[k + 1] * dx, ey = py + t[k + 1] * dy;
        double mx = 0.5 * (sx + ex), my = 0.5 * (sy + ey);
        double cross = sx * ey - sy * ex;
        if (mx * mx + my * my <= 1) area += 0.5 * cross;
        else area += 0.5 * atan2(cross, sx * ex + sy * ey);
    }
    return area;
}

double ef_render_pixel_coverage(double cu, double cv, double a, double b, double th, int i, int j)
{
    double c = cos(th), s = sin(th);
    double corner[4][2] = { { i, j }, { i + 1, j }, { i + 1, j + 1 }, { i, j + 1 } };
    double p[4][2];
    int inside = 0;
    for (int k = 0; k < 4; k++) {
        double du = corner[k][0] - cu, dv = corner[k][1] - cv;
        p[k][0] = (du * c + dv * s) / a;
        p[k][1] = (-du * s + dv * c) / b;
        inside += p[k][0] * p[k][0] + p[k][1] * p[k][1] <= 1;
    }
    if (inside == 4) return 1; /* the ellipse is convex: the whole square is in */
    double area = 0;
    for (int k = 0; k < 4; k++) area += disc_triangle(p[k][0], p[k][1], p[(k + 1) % 4][0], p[(k + 1) % 4][1]);
    area *= a * b; /* the map's Jacobian: unit-disc area -> pixel area */
    return area < 0 ? 0 : area > 1 ? 1 : area;
}

void ef_render_ellipse(float *cov, int w, int h, double cu, double cv, double a, double b, double th,
                       double weight)
{
    double c = cos(th), s = sin(th);
    double hu = sqrt(a * a * c * c + b * b * s * s), hv = sqrt(a * a * s * s + b * b * c * c);
    int i0 = (int)floor(cu - hu), i1 = (int)floor(cu + hu), j0 = (int)floor(cv - hv), j1 = (int)floor(cv + hv);
    if (i0 < 0) i0 = 0;
    if (j0 < 0) j0 = 0;
    if (i1 >= w) i1 = w - 1;
    if (j1 >= h) j1 = h - 1;
    for (int j = j0; j <= j1; j++)
        for (int i = i0; i <= i1; i++) {
            double f = ef_render_pixel_coverage(cu, cv, a, b, th, i, j);
            if (f > 0) cov[(size_t)j * w + i] += (float)(weight * f);
        }
}

/* Blur rows then columns by GSL's Gaussian kernel (window 8 sigma + 1,
 * normalised), the ends padded with the edge value as a frame's border
 * continues.  The kernel is GSL's; the convolution is applied here, in
 * place with one line of copy: gsl_filter_gaussian's moving-window
 * machinery made it 60 % of a render. */
static int blur(float *img, int w, int h, double sigma)
{
    int r = (int)ceil(4 * sigma), K = 2 * r + 1, n = w > h ? w : h;
    gsl_vector *ker = gsl_vector_alloc((size_t)K);
    float *line = malloc((size_t)(n + 2 * r) * sizeof *line);
    if (!ker || !line) {
        gsl_vector_free(ker), free(line);
        return GSL_ENOMEM;
    }
    gsl_filter_gaussian_kernel((double)(K - 1) / (2 * sigma), 0, 1, ker);
    const double *kw = ker->data; /* contiguous: a fresh vector's stride is 1 */
    for (int pass = 0; pass < 2; pass++) {
        int len = pass ? h : w, lines = pass ? w : h;
        size_t step = pass ? (size_t)w : 1;
        for (int l = 0; l < lines; l++) {
            float *at = img + (pass ? (size_t)l : (size_t)l * w);
            for (int k = -r; k < len + r; k++) line[k + r] = at[(size_t)(k < 0 ? 0 : k >= len ? len - 1 : k) * step];
            for (int k = 0; k < len; k++) {
                double sum = 0;
                for (int q = 0; q < K; q++) sum += kw[q] * line[k + q];
                at[(size_t)k * step] = (float)sum;
            }
        }
    }
    gsl_vector_free(ker), free(line);
    return 0;
}

int ef_render_compose(float *img, const float *cov, const float *wall, int w, int h, const ef_render_look *look,
                      gsl_rng *rng)
{
    double sign = look->bright ? 1 : -1;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            size_t k = (size_t)j * w + i;
            double f = cov[k] > 1 ? 1 : cov[k];
            if (wall && wall[k] > f) f = wall[k] > 1 ? 1 : wall[k];
            double light = look->level * (1 + look->illumination * ((i + 0.5) / w - 0.5));
            img[k] = (float)(light * (1 + sign * look->contrast * f));
        }
    if (look->blur > 0 && blur(img, w, h, look->blur)) return GSL_ENOMEM;
    if (look->noise > 0)
        for (size_t k = 0; k < (size_t)w * h; k++) img[k] += (float)gsl_ran_gaussian_ziggurat(rng, look->noise);
    return 0;
}
