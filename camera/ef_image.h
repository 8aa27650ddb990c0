/* ef_image — a grey camera frame, and the film it belongs to.
 *
 * A frame is w x h grey levels (float; the file's own levels, 0..255 for
 * 8 bit, 0..65535 for 16 bit), row 0 at the top as the camera stores it.
 * Colour is reduced to luma 0.299 R + 0.587 G + 0.114 B (ITU-R BT.601) on
 * the stored values: no gamma conversion, so a linear camera stays linear.
 *
 * A film is either a folder of PNG or TIFF frames (in natural name order:
 * frame_9 before frame_10) or a video file that FFmpeg's libraries decode.
 * Every frame must have the first frame's size; errors name the file and
 * the frame. */
#ifndef EF_IMAGE_H
#define EF_IMAGE_H

#include <stddef.h>

#include "ef_err.h"

typedef struct ef_image {
    int w, h;
    float *px;     /* w * h levels, row-major from the top row (owned) */
    double maxval; /* 255, 65535 or 1 (float TIFF): the full scale */
} ef_image;

/* Allocate a w x h frame of zeros; ef_image_fini frees it. */
int ef_image_init(ef_image *img, int w, int h, ef_err *err);
void ef_image_fini(ef_image *img);

/* Read a PNG (1..16 bit, grey, grey+alpha, palette, RGB, RGBA) or a TIFF
 * (8, 16 bit integer or 32 bit float samples, 1, 3 or 4 per pixel), chosen
 * by the file's signature; img is (re)allocated. */
int ef_image_read(const char *path, ef_image *img, ef_err *err);

/* Write a grey PNG of `bits` 8 or 16: levels rounded and clamped to
 * 0..2^bits - 1.  Written as PATH.part and renamed when complete. */
int ef_image_write_png(const char *path, const ef_image *img, int bits, ef_err *err);

typedef struct ef_film ef_film;

/* A folder of frames or a video file. */
ef_film *ef_film_open(const char *source, ef_err *err);
void ef_film_free(ef_film *f);
size_t ef_film_count(const ef_film *f);
/* Frame k (0-based) into img; its size must be the first frame's. */
int ef_film_frame(ef_film *f, size_t k, ef_image *img, ef_err *err);
/* "DIR/frame_0003.png" or "VIDEO frame 3", for messages. */
const char *ef_film_frame_name(ef_film *f, size_t k);
const char *ef_film_source(const ef_film *f);

#endif
