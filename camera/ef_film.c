/* ef_film — a folder of frames or a video (FFmpeg's libavformat,
 * libavcodec, libswscale); see ef_image.h.
 *
 * A folder's frames are read when asked for.  A video is decoded once, at
 * open, into grey frames held in memory (16 bit a pixel: 58 MB for 250
 * frames of 1160 x 200), because detection reads the film twice (the
 * median background, then the particles) and seeking in a compressed
 * stream is neither exact nor cheap.
 *
 * FFmpeg's libraries are opened (dlopen) when the first video is read, not
 * linked: they pull in some 140 others (libjxl, libx265, GnuTLS, ...), 27 MB
 * resident and 50 ms at every start of every command, in every MPI rank,
 * and an instruction valgrind cannot run (libhwy's rdtscp at load).  The
 * sonames are the headers' major versions, so the ABI is the one compiled
 * against. */
#define _GNU_SOURCE /* strverscmp: frame_9 before frame_10 */
#include "ef_image.h"

#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>

/* Every FFmpeg function this file calls, by library. */
#define AV_FUNCS(X)                                                                                        \
    X(AVUTIL, av_strerror) X(AVUTIL, av_pix_fmt_desc_get) X(AVUTIL, av_log_set_level)                    \
    X(AVUTIL, av_frame_alloc) X(AVUTIL, av_frame_unref) X(AVUTIL, av_frame_free)                          \
    X(SWSCALE, sws_getCachedContext) X(SWSCALE, sws_scale) X(SWSCALE, sws_freeContext)                    \
    X(AVCODEC, av_packet_alloc) X(AVCODEC, av_packet_unref) X(AVCODEC, av_packet_free)                    \
    X(AVCODEC, avcodec_alloc_context3) X(AVCODEC, avcodec_parameters_to_context) X(AVCODEC, avcodec_open2) \
    X(AVCODEC, avcodec_send_packet) X(AVCODEC, avcodec_receive_frame) X(AVCODEC, avcodec_free_context)    \
    X(AVFORMAT, avformat_open_input) X(AVFORMAT, avformat_find_stream_info) X(AVFORMAT, av_find_best_stream) \
    X(AVFORMAT, av_read_frame) X(AVFORMAT, avformat_close_input)

typedef struct {
#define AV_POINTER(lib, fn) __typeof__(fn) *fn;
    AV_FUNCS(AV_POINTER)
#undef AV_POINTER
} av_api;

/* Loaded once per process and kept: a failure is kept too, with its message. */
static av_api av_loaded;
static char av_failure[512];
static pthread_once_t av_once = PTHREAD_ONCE_INIT;

enum { AVUTIL, SWSCALE, AVCODEC, AVFORMAT, AV_NLIB };

static void av_load(void)
{
    static const char *const soname[AV_NLIB] = {
        "libavutil.so." AV_STRINGIFY(LIBAVUTIL_VERSION_MAJOR),
        "libswscale.so." AV_STRINGIFY(LIBSWSCALE_VERSION_MAJOR),
        "libavcodec.so." AV_STRINGIFY(LIBAVCODEC_VERSION_MAJOR),
        "libavformat.so." AV_STRINGIFY(LIBAVFORMAT_VERSION_MAJOR),
    };
    void *handle[AV_NLIB];
    for (int k = 0; k < AV_NLIB; k++)
        if (!(handle[k] = dlopen(soname[k], RTLD_NOW | RTLD_LOCAL))) {
            /* Debian's package is the soname without ".so.": libavutil57 */
            int base = (int)(strstr(soname[k], ".so.") - soname[k]);
            snprintf(av_failure, sizeof av_failure, "reading a video needs FFmpeg's %s (Debian package %.*s%s): %s",
                     soname[k], base, soname[k], soname[k] + base + 4, dlerror());
            return;
        }
    av_api api;
#define AV_SYMBOL(lib, fn)                                                                                 \
    {                                                                                                      \
        void *sym = dlsym(handle[lib], #fn);                                                               \
        if (!sym) {                                                                                        \
            snprintf(av_failure, sizeof av_failure, "FFmpeg's %s has no %s: %s", soname[lib], #fn, dlerror()); \
            return;                                                                                        \
        }                                                                                                  \
        memcpy(&api.fn, &sym, sizeof sym); /* POSIX: a dlsym address converts to a function's */           \
    }
    AV_FUNCS(AV_SYMBOL)
#undef AV_SYMBOL
    av_loaded = api;
}

/* FFmpeg's functions, or NULL with the reason (for the video at source) in err. */
static const av_api *ffmpeg(const char *source, ef_err *err)
{
    pthread_once(&av_once, av_load);
    if (av_failure[0]) {
        ef_err_set(err, EF_EIO, "%s: %s", source, av_failure);
        return NULL;
    }
    return &av_loaded;
}

struct ef_film {
    char source[4096];
    size_t n;
    char **names;     /* folder: the frames' paths */
    uint16_t **video; /* video: the decoded frames */
    int w, h;         /* the first frame's size (0 until read) */
    double maxval;
    char name[4200];
};

static int is_frame_file(const char *name)
{
    const char *dot = strrchr(name, '.');
    return dot && (!strcasecmp(dot, ".png") || !strcasecmp(dot, ".tif") || !strcasecmp(dot, ".tiff"));
}

static int by_name(const void *a, const void *b)
{
    return strverscmp(*(char *const *)a, *(char *const *)b);
}

static int open_folder(ef_film *f, ef_err *err)
{
    DIR *d = opendir(f->source);
    if (!d) return ef_err_set(err, EF_EIO, "%s: cannot open the folder: %s", f->source, strerror(errno));
    size_t cap = 0;
    for (struct dirent *e; (e = readdir(d));) {
        if (e->d_name[0] == '.' || !is_frame_file(e->d_name)) continue;
        if (f->n == cap) {
            char **more = realloc(f->names, (cap = cap ? 2 * cap : 256) * sizeof *more);
            if (!more) { closedir(d); return ef_err_set(err, EF_ENOMEM, "out of memory"); }
            f->names = more;
        }
        if (!(f->names[f->n] = strdup(e->d_name))) { closedir(d); return ef_err_set(err, EF_ENOMEM, "out of memory"); }
        f->n++;
    }
    closedir(d);
    if (f->n == 0)
        return ef_err_set(err, EF_EINPUT, "%s: the folder holds no frames (expected .png, .tif or .tiff files)",
                          f->source);
    qsort(f->names, f->n, sizeof *f->names, by_name);
    return 0;
}

static const char *av_msg(const av_api *av, int code, char *buf, size_t size)
{
    av->av_strerror(code, buf, size);
    return buf;
}

/* Keep one decoded picture as grey (8 or 16 bit by the source's depth). */
static int keep_frame(const av_api *av, ef_film *f, AVFrame *pic, struct SwsContext **sws, size_t *cap, ef_err *err)
{
    if (!f->w) {
        const AVPixFmtDescriptor *d = av->av_pix_fmt_desc_get(pic->format);
        f->w = pic->width, f->h = pic->height;
        f->maxval = d && d->comp[0].depth > 8 ? 65535 : 255;
    }
    if (pic->width != f->w || pic->height != f->h)
        return ef_err_set(err, EF_EINPUT, "%s: frame %zu is %d x %d, the first frame %d x %d", f->source, f->n,
                          pic->width, pic->height, f->w, f->h);
    *sws = av->sws_getCachedContext(*sws, f->w, f->h, pic->format, f->w, f->h, AV_PIX_FMT_GRAY16LE, SWS_POINT,
                                    NULL, NULL, NULL);
    if (!*sws) return ef_err_set(err, EF_EINPUT, "%s: frame %zu: no conversion to grey", f->source, f->n);
    if (f->n == *cap) {
        uint16_t **more = realloc(f->video, (*cap = *cap ? 2 * *cap : 256) * sizeof *more);
        if (!more) return ef_err_set(err, EF_ENOMEM, "out of memory");
        f->video = more;
    }
    uint16_t *g = malloc((size_t)f->w * f->h * sizeof *g);
    if (!g) return ef_err_set(err, EF_ENOMEM, "%s: out of memory for frame %zu", f->source, f->n);
    uint8_t *dst[4] = { (uint8_t *)g };
    int stride[4] = { f->w * 2 };
    av->sws_scale(*sws, (const uint8_t *const *)pic->data, pic->linesize, 0, f->h, dst, stride);
    /* GRAY16 scales 8 bit sources by 257; keep the source's own levels */
    if (f->maxval == 255)
        for (size_t k = 0; k < (size_t)f->w * f->h; k++) g[k] = (uint16_t)((g[k] + 128) / 257);
    f->video[f->n++] = g;
    return 0;
}

static int open_video(ef_film *f, ef_err *err)
{
    const av_api *av = ffmpeg(f->source, err);
    if (!av) return EF_EIO;
    AVFormatContext *fmt = NULL;
    AVCodecContext *dec = NULL;
    AVPacket *pkt = av->av_packet_alloc();
    AVFrame *pic = av->av_frame_alloc();
    struct SwsContext *sws = NULL;
    char m[128];
    size_t cap = 0;
    int rc = 0, r;
    if (!pkt || !pic) { rc = ef_err_set(err, EF_ENOMEM, "out of memory"); goto done; }
    av->av_log_set_level(AV_LOG_QUIET);
    if ((r = av->avformat_open_input(&fmt, f->source, NULL, NULL)) < 0
        || (r = av->avformat_find_stream_info(fmt, NULL)) < 0) {
        rc = ef_err_set(err, EF_EINPUT, "%s: neither a folder of frames nor a video FFmpeg can read (%s)",
                        f->source, av_msg(av, r, m, sizeof m));
        goto done;
    }
    const AVCodec *codec = NULL;
    int s = av->av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    if (s < 0 || !codec) {
        rc = ef_err_set(err, EF_EINPUT, "%s: holds no video stream FFmpeg can decode", f->source);
        goto done;
    }
    if (!(dec = av->avcodec_alloc_context3(codec))
        || av->avcodec_parameters_to_context(dec, fmt->streams[s]->codecpar) < 0
        || (r = av->avcodec_open2(dec, codec, NULL)) < 0) {
        rc = ef_err_set(err, EF_EINPUT, "%s: the %s decoder does not open", f->source, codec->name);
        goto done;
    }
    /* read every packet, then flush the decoder (NULL packet) */
    for (int flushing = 0; !rc;) {
        if (!flushing) {
            r = av->av_read_frame(fmt, pkt);
            if (r == AVERROR_EOF) flushing = 1;
            else if (r < 0) {
                rc = ef_err_set(err, EF_EINPUT, "%s: cannot read past frame %zu (%s)", f->source, f->n,
                                av_msg(av, r, m, sizeof m));
                break;
            }
            if (!flushing && pkt->stream_index != s) { av->av_packet_unref(pkt); continue; }
        }
        r = av->avcodec_send_packet(dec, flushing ? NULL : pkt);
        if (!flushing) av->av_packet_unref(pkt);
        if (r < 0 && r != AVERROR(EAGAIN) && r != AVERROR_EOF) {
            rc = ef_err_set(err, EF_EINPUT, "%s: frame %zu does not decode (%s)", f->source, f->n,
                            av_msg(av, r, m, sizeof m));
            break;
        }
        while (!rc && (r = av->avcodec_receive_frame(dec, pic)) >= 0) {
            rc = keep_frame(av, f, pic, &sws, &cap, err);
            av->av_frame_unref(pic);
        }
        if (!rc && r != AVERROR(EAGAIN) && r != AVERROR_EOF)
            rc = ef_err_set(err, EF_EINPUT, "%s: frame %zu does not decode (%s)", f->source, f->n,
                            av_msg(av, r, m, sizeof m));
        if (flushing || r == AVERROR_EOF) break;
    }
    if (!rc && f->n == 0) rc = ef_err_set(err, EF_EINPUT, "%s: the video decodes to no frames", f->source);
done:
    av->sws_freeContext(sws);
    av->av_frame_free(&pic);
    av->av_packet_free(&pkt);
    av->avcodec_free_context(&dec);
    av->avformat_close_input(&fmt);
    return rc;
}

ef_film *ef_film_open(const char *source, ef_err *err)
{
    ef_film *f = calloc(1, sizeof *f);
    if (!f) { ef_err_set(err, EF_ENOMEM, "out of memory"); return NULL; }
    snprintf(f->source, sizeof f->source, "%s", source);
    struct stat st;
    int rc;
    if (stat(source, &st) != 0) rc = ef_err_set(err, EF_EIO, "%s: no such folder or video: %s", source, strerror(errno));
    else rc = S_ISDIR(st.st_mode) ? open_folder(f, err) : open_video(f, err);
    if (rc) { ef_film_free(f); return NULL; }
    return f;
}

void ef_film_free(ef_film *f)
{
    if (!f) return;
    for (size_t k = 0; k < f->n; k++) {
        if (f->names) free(f->names[k]);
        if (f->video) free(f->video[k]);
    }
    free(f->names), free(f->video), free(f);
}

size_t ef_film_count(const ef_film *f) { return f->n; }
const char *ef_film_source(const ef_film *f) { return f->source; }

const char *ef_film_frame_name(ef_film *f, size_t k)
{
    if (f->names) snprintf(f->name, sizeof f->name, "%s/%s", f->source, f->names[k]);
    else snprintf(f->name, sizeof f->name, "%s frame %zu", f->source, k);
    return f->name;
}

int ef_film_frame(ef_film *f, size_t k, ef_image *img, ef_err *err)
{
    if (k >= f->n) return ef_err_set(err, EF_EINPUT, "%s: no frame %zu (the film has %zu)", f->source, k, f->n);
    if (f->video) {
        if (img->w != f->w || img->h != f->h) {
            int rc = ef_image_init(img, f->w, f->h, err);
            if (rc) return rc;
        }
        img->maxval = f->maxval;
        for (size_t i = 0; i < (size_t)f->w * f->h; i++) img->px[i] = f->video[k][i];
        return 0;
    }
    if (!f->w && k) { /* sizes are judged against frame 0 */
        int rc = ef_film_frame(f, 0, img, err);
        if (rc) return rc;
    }
    const char *path = ef_film_frame_name(f, k);
    int rc = ef_image_read(path, img, err);
    if (rc) return rc;
    if (!f->w) f->w = img->w, f->h = img->h, f->maxval = img->maxval;
    if (img->w != f->w || img->h != f->h)
        return ef_err_set(err, EF_EINPUT, "%s: a %d x %d frame, but the film's first frame (%s) is %d x %d", path,
                          img->w, img->h, f->names[0], f->w, f->h);
    return 0;
}
