/* ef_camera — a camera file: how image pixels map to the lab's cm and s,
 * what the particles look like, and (for `render`) what the optics do.
 *
 *   [camera]  scale, x0, y0, fps, t0, particles, mask, background, blur
 *   [detect]  threshold, min_area, margin, merged
 *   [render]  width, height, level, contrast, noise, illumination,
 *             exposure, bits, seed
 *
 * One table (ef_camera.c) lists every key with its default, range, units
 * and doc; it drives parsing, --help and the echo into detect.ini and
 * render.ini.  Errors name the file and line, the key and what was
 * expected.  Paths (mask, background) are relative to the camera file.
 *
 * Pixels: column i, row j (row 0 at the top); pixel (i, j) covers
 * x in [x0 + i / scale, x0 + (i + 1) / scale] and
 * y in [y0 + (h - j - 1) / scale, y0 + (h - j) / scale] (y runs upward). */
#ifndef EF_CAMERA_H
#define EF_CAMERA_H

#include <stdio.h>

#include "ef_err.h"

enum { EF_CAMERA_PATH = 4096 };

typedef struct ef_camera {
    /* [camera] */
    double scale, x0, y0, fps, t0;
    int bright;                     /* particles = bright (else dark) */
    char mask[EF_CAMERA_PATH];      /* "" or a path (made relative to the file's folder) */
    char background[EF_CAMERA_PATH];
    double blur;                    /* the optics' Gaussian sigma, px */
    /* [detect] */
    double threshold;               /* NAN: automatic (Otsu) */
    double min_area, margin, merged;
    /* [render] */
    int width, height;              /* px; 0: the case domain's bounds */
    double level, contrast, noise, illumination, exposure;
    int bits;
    unsigned long long seed;
    /* where the file is, for paths and messages */
    char path[EF_CAMERA_PATH];
} ef_camera;

/* The defaults of every key (a camera with no file). */
void ef_camera_default(ef_camera *c);
/* Read a camera file over the defaults. */
int ef_camera_read(ef_camera *c, const char *path, ef_err *err);
/* Every key with its default, units and doc. */
void ef_camera_help(FILE *fp);
/* The camera as a file (every key), for the outputs' records. */
void ef_camera_write(const ef_camera *c, FILE *fp);

/* Pixel centres and cm (see above); h is the frame height in px. */
static inline double ef_camera_x(const ef_camera *c, double col) { return c->x0 + (col + 0.5) / c->scale; }
static inline double ef_camera_y(const ef_camera *c, double row, int h)
{
    return c->y0 + (h - row - 0.5) / c->scale;
}
static inline double ef_camera_col(const ef_camera *c, double x) { return (x - c->x0) * c->scale - 0.5; }
static inline double ef_camera_row(const ef_camera *c, double y, int h) { return h - (y - c->y0) * c->scale - 0.5; }

#endif
