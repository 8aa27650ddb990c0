/* ef_image — frames from PNG (libpng) and TIFF (libtiff); see ef_image.h. */
#include "ef_image.h"

#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <png.h>
#include <tiffio.h>

enum { EF_IMAGE_MAX_SIDE = 1 << 15 }; /* 32768 px a side: beyond any camera */
#define EF_IMAGE_MAX_PIXELS (1L << 26)  /* 67 Mpx (256 MB of float): beyond any camera's frame */

int ef_image_init(ef_image *img, int w, int h, ef_err *err)
{
    if (w < 1 || h < 1 || w > EF_IMAGE_MAX_SIDE || h > EF_IMAGE_MAX_SIDE || (long)w * h > EF_IMAGE_MAX_PIXELS)
        return ef_err_set(err, EF_EINPUT, "a %d x %d frame (expected 1 to %d pixels a side, %ld in all)", w, h,
                          EF_IMAGE_MAX_SIDE, EF_IMAGE_MAX_PIXELS);
    float *px = calloc((size_t)w * (size_t)h, sizeof *px);
    if (!px) return ef_err_set(err, EF_ENOMEM, "out of memory for a %d x %d frame", w, h);
    free(img->px);
    img->px = px, img->w = w, img->h = h, img->maxval = 255;
    return 0;
}

/* A w x h frame, its buffer kept when the size is unchanged (a film's
 * frames are read one after another into one image). */
static int ensure(ef_image *img, int w, int h, ef_err *err)
{
    if (img->px && img->w == w && img->h == h) return 0;
    return ef_image_init(img, w, h, err);
}

void ef_image_fini(ef_image *img)
{
    free(img->px);
    img->px = NULL, img->w = img->h = 0;
}

static float luma(double r, double g, double b) { return (float)(0.299 * r + 0.587 * g + 0.114 * b); }

/* ---- PNG ------------------------------------------------------------ */

typedef struct png_ctx {
    jmp_buf jmp;
    char msg[256];
} png_ctx;

static void png_fail(png_structp png, png_const_charp msg)
{
    png_ctx *c = png_get_error_ptr(png);
    snprintf(c->msg, sizeof c->msg, "%s", msg);
    longjmp(c->jmp, 1);
}

static void png_quiet(png_structp png, png_const_charp msg) { (void)png, (void)msg; }

static int read_png(const char *path, FILE *fp, ef_image *img, ef_err *err)
{
    png_ctx ctx = { .msg = "" };
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, png_fail, png_quiet);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    png_bytep volatile data = NULL;
    if (!info) {
        png_destroy_read_struct(&png, NULL, NULL);
        return ef_err_set(err, EF_ENOMEM, "%s: out of memory for the PNG reader", path);
    }
    if (setjmp(ctx.jmp)) {
        png_destroy_read_struct(&png, &info, NULL);
        free(data);
        return ef_err_set(err, EF_EINPUT, "%s: not a readable PNG (libpng: %s)", path, ctx.msg);
    }
    png_init_io(png, fp);
    png_read_info(png, info);
    int type = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (type == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
    png_read_update_info(png, info);
    png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    int ch = png_get_channels(png, info), bytes = png_get_bit_depth(png, info) == 16 ? 2 : 1;
    if (w > EF_IMAGE_MAX_SIDE || h > EF_IMAGE_MAX_SIDE || (ch != 1 && ch != 3)) {
        png_destroy_read_struct(&png, &info, NULL);
        return ef_err_set(err, EF_EINPUT, "%s: a %u x %u PNG with %d channels (expected at most %d a side, "
                          "grey or colour)", path, (unsigned)w, (unsigned)h, ch, EF_IMAGE_MAX_SIDE);
    }
    size_t stride = png_get_rowbytes(png, info);
    /* deflate compresses at most 1032:1, so a header claiming more pixels than its file could
     * hold is refused before anything is allocated (make fuzz: a 200-byte file claiming 3.4 GB) */
    long here = ftell(fp);
    fseek(fp, 0, SEEK_END);
    long size = ftell(fp);
    fseek(fp, here, SEEK_SET);
    if (size >= 0 && (double)stride * h > 1032.0 * (double)size) {
        png_destroy_read_struct(&png, &info, NULL);
        return ef_err_set(err, EF_EINPUT, "%s: claims %u x %u pixels, which no PNG of %ld bytes can hold (deflate "
                          "compresses at most 1032:1)", path, (unsigned)w, (unsigned)h, size);
    }
    if (ensure(img, (int)w, (int)h, err)) {
        png_destroy_read_struct(&png, &info, NULL);
        return ef_err_prefix(err, "%s", path);
    }
    img->maxval = bytes == 2 ? 65535 : 255;
    data = malloc(stride);
    if (!data) png_error(png, "out of memory");
    for (png_uint_32 j = 0; j < h; j++) {
        png_read_row(png, data, NULL);
        float *out = img->px + (size_t)j * w;
        if (ch == 1 && bytes == 1)
            for (png_uint_32 i = 0; i < w; i++) out[i] = data[i];
        else
            for (png_uint_32 i = 0; i < w; i++) {
                double v[3];
                for (int c = 0; c < ch; c++) {
                    const png_byte *q = data + ((size_t)i * ch + c) * bytes;
                    v[c] = bytes == 2 ? (q[0] << 8 | q[1]) : q[0]; /* PNG is big-endian */
                }
                out[i] = ch == 1 ? (float)v[0] : luma(v[0], v[1], v[2]);
            }
    }
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    free(data);
    return 0;
}

int ef_image_write_png(const char *path, const ef_image *img, int bits, ef_err *err)
{
    char part[4096];
    snprintf(part, sizeof part, "%s.part", path);
    FILE *fp = fopen(part, "wb");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", part, strerror(errno));
    png_ctx ctx = { .msg = "" };
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, png_fail, png_quiet);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    png_bytep volatile row = NULL;
    if (!info || setjmp(ctx.jmp)) {
        png_destroy_write_struct(&png, &info);
        free(row);
        fclose(fp);
        remove(part);
        return ef_err_set(err, EF_EIO, "%s: cannot write the PNG (libpng: %s)", path, ctx.msg);
    }
    png_init_io(png, fp);
    /* frames are written and read many times per test: speed over size */
    png_set_compression_level(png, 1);
    png_set_IHDR(png, info, (png_uint_32)img->w, (png_uint_32)img->h, bits, PNG_COLOR_TYPE_GRAY,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    int bytes = bits == 16 ? 2 : 1;
    double top = bits == 16 ? 65535 : 255;
    row = malloc((size_t)img->w * bytes);
    if (!row) png_error(png, "out of memory");
    for (int j = 0; j < img->h; j++) {
        const float *in = img->px + (size_t)j * img->w;
        for (int i = 0; i < img->w; i++) {
            double v = nearbyint(in[i]);
            unsigned q = v <= 0 ? 0 : v >= top ? (unsigned)top : (unsigned)v;
            if (bytes == 2) row[2 * i] = (png_byte)(q >> 8), row[2 * i + 1] = (png_byte)(q & 255);
            else row[i] = (png_byte)q;
        }
        png_write_row(png, row);
    }
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    free(row);
    if (fclose(fp) != 0 || rename(part, path) != 0) {
        remove(part);
        return ef_err_set(err, EF_EIO, "%s: cannot write: %s", path, strerror(errno));
    }
    return 0;
}

/* ---- TIFF ----------------------------------------------------------- */

/* libtiff reports through a process-wide handler; the last message is kept
 * per thread for the error that follows it. */
static _Thread_local char tiff_msg[256];

__attribute__((format(printf, 2, 0))) static void tiff_error(const char *module, const char *fmt, va_list ap)
{
    (void)module;
    vsnprintf(tiff_msg, sizeof tiff_msg, fmt, ap);
}

static int read_tiff(const char *path, ef_image *img, ef_err *err)
{
    TIFFSetErrorHandler(tiff_error);
    TIFFSetWarningHandler(NULL);
    tiff_msg[0] = 0;
    TIFF *tif = TIFFOpen(path, "r");
    if (!tif) return ef_err_set(err, EF_EINPUT, "%s: not a readable TIFF (libtiff: %s)", path, tiff_msg);
    uint32_t w = 0, h = 0;
    uint16_t bps = 1, spp = 1, fmt = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG, photo = PHOTOMETRIC_MINISBLACK;
    TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h);
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bps);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &fmt);
    TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &planar);
    TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photo);
    int ok_depth = (fmt == SAMPLEFORMAT_UINT && (bps == 8 || bps == 16)) || (fmt == SAMPLEFORMAT_IEEEFP && bps == 32);
    const char *why = !ok_depth ? "samples (expected 8 or 16 bit integers or 32 bit floats)"
                    : (spp != 1 && spp != 3 && spp != 4) ? "samples per pixel (expected 1, 3 or 4)"
                    : planar != PLANARCONFIG_CONTIG ? "planar layout (expected interleaved samples)"
                    : TIFFIsTiled(tif) ? "tiles (expected strips)"
                    : photo == PHOTOMETRIC_PALETTE ? "palette (expected grey or RGB)" : NULL;
    if (why) {
        TIFFClose(tif);
        return ef_err_set(err, EF_EINPUT, "%s: unsupported TIFF %s: %u bit, %u samples a pixel", path, why,
                          (unsigned)bps, (unsigned)spp);
    }
    /* an uncompressed TIFF must hold its pixels (a header can claim any size: make fuzz) */
    uint16_t comp = COMPRESSION_NONE;
    TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &comp);
    FILE *fs = fopen(path, "rb");
    long fsize = -1;
    if (fs && fseek(fs, 0, SEEK_END) == 0) fsize = ftell(fs);
    if (fs) fclose(fs);
    if (comp == COMPRESSION_NONE && fsize >= 0 && (double)w * h * spp * (bps / 8) > (double)fsize) {
        TIFFClose(tif);
        return ef_err_set(err, EF_EINPUT, "%s: an uncompressed TIFF claiming %u x %u pixels, but the file has %ld bytes",
                          path, (unsigned)w, (unsigned)h, fsize);
    }
    int rc = w > EF_IMAGE_MAX_SIDE || h > EF_IMAGE_MAX_SIDE ? ef_image_init(img, -1, -1, err)
                                                             : ensure(img, (int)w, (int)h, err);
    if (rc) {
        TIFFClose(tif);
        return ef_err_prefix(err, "%s", path);
    }
    img->maxval = fmt == SAMPLEFORMAT_IEEEFP ? 1 : bps == 16 ? 65535 : 255;
    /* a row must hold w pixels of spp samples as the tags say: a file's other tags can make
     * libtiff's row shorter (found by make fuzz: 9 bytes for 5 RGB pixels, read past its end) */
    tmsize_t row = TIFFScanlineSize(tif);
    if (row < (tmsize_t)w * spp * (bps / 8)) {
        TIFFClose(tif);
        return ef_err_set(err, EF_EINPUT, "%s: inconsistent TIFF: a row of %ld bytes cannot hold %u pixels of %u "
                          "samples of %u bit", path, (long)row, (unsigned)w, (unsigned)spp, (unsigned)bps);
    }
    unsigned char *buf = _TIFFmalloc(row);
    if (!buf) {
        TIFFClose(tif);
        return ef_err_set(err, EF_ENOMEM, "%s: out of memory", path);
    }
    int colour = spp >= 3;
    for (uint32_t j = 0; j < h; j++) {
        if (TIFFReadScanline(tif, buf, j, 0) < 0) {
            _TIFFfree(buf);
            TIFFClose(tif);
            return ef_err_set(err, EF_EINPUT, "%s: row %u cannot be read (libtiff: %s)", path, (unsigned)j,
                              tiff_msg);
        }
        float *out = img->px + (size_t)j * w;
        for (uint32_t i = 0; i < w; i++) {
            double v[3];
            for (int c = 0; c < (colour ? 3 : 1); c++) {
                size_t k = (size_t)i * spp + c;
                if (bps == 8) v[c] = buf[k];
                else if (bps == 16) { uint16_t s; memcpy(&s, buf + 2 * k, 2); v[c] = s; } /* host order */
                else { float s; memcpy(&s, buf + 4 * k, 4); v[c] = s; }
            }
            double g = colour ? luma(v[0], v[1], v[2]) : v[0];
            if (photo == PHOTOMETRIC_MINISWHITE) g = img->maxval - g;
            out[i] = (float)g;
        }
    }
    _TIFFfree(buf);
    TIFFClose(tif);
    return 0;
}

int ef_image_read(const char *path, ef_image *img, ef_err *err)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open the frame: %s", path, strerror(errno));
    unsigned char sig[8] = { 0 };
    size_t n = fread(sig, 1, sizeof sig, fp);
    int rc;
    if (n == 8 && !png_sig_cmp(sig, 0, 8)) {
        rewind(fp);
        rc = read_png(path, fp, img, err);
        fclose(fp);
    } else {
        fclose(fp);
        if (n >= 4 && ((sig[0] == 'I' && sig[1] == 'I') || (sig[0] == 'M' && sig[1] == 'M')))
            rc = read_tiff(path, img, err);
        else
            rc = ef_err_set(err, EF_EINPUT, "%s: neither a PNG nor a TIFF (its first bytes are no signature)", path);
    }
    for (size_t k = 0; !rc && k < (size_t)img->w * img->h; k++)
        if (!isfinite(img->px[k]))
            return ef_err_set(err, EF_EINPUT, "%s: pixel (%zu, %zu) is not a finite number", path,
                              k % (size_t)img->w, k / (size_t)img->w);
    return rc;
}
