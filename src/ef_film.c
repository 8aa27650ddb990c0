/* ef_film — see ef_film.h. */
#include "ef_film.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gsl/gsl_histogram.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_float.h>
#include <gsl/gsl_statistics_double.h>

#include "ef_camera.h"
#include "ef_case.h"
#include "ef_detect.h"
#include "ef_domain.h"
#include "ef_frames.h"
#include "ef_image.h"
#include "ef_output.h"
#include "ef_render.h"
#include "ef_reference.h"
#include "ef_rng.h"
#include "ef_track.h"
#include "ef_version.h"

enum { PATH = 4096 + 64 };

/* ---- files written as NAME.part, renamed when all are complete ------- */

static FILE *part_open(const char *dir, const char *name, ef_err *err)
{
    char p[PATH];
    snprintf(p, sizeof p, "%s/%s.part", dir, name);
    FILE *fp = fopen(p, "w");
    if (!fp) ef_err_set(err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
    return fp;
}

static int part_close(FILE *fp, const char *dir, const char *name, int ok, ef_err *err)
{
    char a[PATH], b[PATH];
    snprintf(a, sizeof a, "%s/%s.part", dir, name);
    snprintf(b, sizeof b, "%s/%s", dir, name);
    int bad = fp && (ferror(fp) | (fclose(fp) != 0));
    if (!ok || bad) {
        remove(a);
        return bad && ok ? ef_err_set(err, EF_EIO, "%s: cannot write", a) : 0;
    }
    if (rename(a, b) != 0) return ef_err_set(err, EF_EIO, "%s: cannot rename: %s", a, strerror(errno));
    return 0;
}

/* Make outdir and remove the results a command writes there, so a failed
 * command never leaves an earlier result that looks like its own. */
static int prepare(const char *dir, const char *const *names, int n, ef_err *err)
{
    if (ef_output_mkdirs(dir) != 0) return ef_err_set(err, EF_EIO, "%s: cannot create: %s", dir, strerror(errno));
    for (int k = 0; k < n; k++) {
        char p[PATH];
        snprintf(p, sizeof p, "%s/%s", dir, names[k]);
        remove(p);
        snprintf(p, sizeof p, "%s/%s.part", dir, names[k]);
        remove(p);
    }
    return 0;
}

/* Remove a folder of frames this module wrote (frame_*.png only). */
static void remove_frames(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return;
    for (struct dirent *e; (e = readdir(d));) {
        if (strncmp(e->d_name, "frame_", 6)) continue;
        char p[PATH];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        remove(p);
    }
    closedir(d);
    rmdir(dir);
}

/* ---- a run directory ------------------------------------------------- */

static int load_run(const char *rundir, ef_case *c, ef_domain **dom, ef_err *err)
{
    char p[PATH];
    if (ef_case_init(c, err)) return err->code;
    snprintf(p, sizeof p, "%s/run.failed.ini", rundir);
    if (access(p, F_OK) == 0)
        return ef_err_set(err, EF_EINPUT, "%s holds a failed run (run.failed.ini): there is no complete record",
                          rundir);
    snprintf(p, sizeof p, "%s/run.ini", rundir);
    int rc = ef_case_read(c, p, err);
    if (rc) return rc;
    ef_sim_def def;
    ef_case_sim_def(c, NULL, &def);
    *dom = ef_domain_create(&def.domain, err);
    return *dom ? 0 : err->code;
}

/* ---- render ---------------------------------------------------------- */

typedef struct render_ctx {
    const ef_camera *cam;
    const ef_domain *dom;
    double a, b;           /* semi-axes, px */
    int w, h;
    float *cov, *img, *wall;
    ef_image out;
    const char *dir;       /* the frames' folder (frames.part) */
    long frames, first, last;
    double period[2];
    int periodic;
} render_ctx;

static void draw(render_ctx *r, double x, double y, double th, double weight)
{
    const ef_camera *cam = r->cam;
    ef_domain_wrap(r->dom, &x, &y, NULL);
    /* the image's v runs down, so angles turn the other way */
    for (int ix = -1; ix <= 1; ix++)
        for (int iy = -1; iy <= 1; iy++) {
            if ((ix && !(r->periodic & EF_PERIODIC_X)) || (iy && !(r->periodic & EF_PERIODIC_Y))) continue;
            double u = (x + ix * r->period[0] - cam->x0) * cam->scale;
            double v = r->h - (y + iy * r->period[1] - cam->y0) * cam->scale;
            ef_render_ellipse(r->cov, r->w, r->h, u, v, r->a, r->b, -th, weight);
        }
}

static int render_frame(void *ctx, double t, const double *y, size_t n, ef_err *err)
{
    render_ctx *r = ctx;
    const ef_camera *cam = r->cam;
    double k = (t - cam->t0) * cam->fps;
    long frame = lround(k);
    if (fabs(k - (double)frame) > 1e-6 * fmax(1, fabs(k)) || frame < 0) return 0; /* not a camera time */
    memset(r->cov, 0, (size_t)r->w * r->h * sizeof *r->cov);
    for (size_t i = 0; i < n; i++) {
        const double *p = y + 6 * i;
        /* motion blur: sub-exposures a fifth of a pixel of travel apart */
        double travel = (hypot(p[2], p[3]) + fabs(p[5]) * r->a / cam->scale) * cam->exposure * cam->scale;
        int K = cam->exposure > 0 ? (int)fmin(256, fmax(1, ceil(travel / 0.2))) : 1;
        for (int s = 0; s < K; s++) {
            double tau = cam->exposure * ((s + 0.5) / K - 0.5);
            draw(r, p[0] + p[2] * tau, p[1] + p[3] * tau, p[4] + p[5] * tau, 1.0 / K);
        }
    }
    ef_render_look look = { cam->level, cam->contrast, cam->illumination, cam->blur, cam->noise, cam->bright };
    gsl_rng *rng = ef_rng_stream(cam->seed, (uint32_t)frame); /* one stream a frame: any order, same bytes */
    if (!rng) return ef_err_set(err, EF_ENOMEM, "out of memory");
    int rc = ef_render_compose(r->out.px, r->cov, r->wall, r->w, r->h, &look, rng);
    gsl_rng_free(rng);
    if (rc) return ef_err_set(err, EF_ENOMEM, "out of memory for the blur");
    char p[PATH + 32];
    snprintf(p, sizeof p, "%s/frame_%05ld.png", r->dir, frame);
    if ((rc = ef_image_write_png(p, &r->out, cam->bits, err))) return rc;
    if (!r->frames) r->first = frame;
    r->last = frame;
    r->frames++;
    return 0;
}

int ef_film_render(const char *rundir, const char *campath, const char *outdir, FILE *report, ef_err *err)
{
    static const char *const names[] = { "mask.png", "camera.ini", "render.ini" };
    ef_case c;
    ef_domain *dom = NULL;
    ef_camera cam;
    render_ctx r = { 0 };
    char frames_dir[PATH], done_dir[PATH];
    snprintf(frames_dir, sizeof frames_dir, "%s/frames.part", outdir);
    snprintf(done_dir, sizeof done_dir, "%s/frames", outdir);
    int rc = load_run(rundir, &c, &dom, err);
    if (!rc) rc = ef_camera_read(&cam, campath, err);
    if (!rc) rc = prepare(outdir, names, 3, err);
    if (!rc) {
        remove_frames(done_dir), remove_frames(frames_dir);
        if (mkdir(frames_dir, 0777) != 0) rc = ef_err_set(err, EF_EIO, "%s: cannot create: %s", frames_dir, strerror(errno));
    }
    double box[4];
    int bounded = dom && ef_domain_bounds(dom, box);
    if (!rc) {
        r.w = cam.width, r.h = cam.height;
        if ((!r.w || !r.h) && !bounded)
            rc = ef_err_set(err, EF_EINPUT, "%s: [render] width and height are needed: the run's domain (%s) has no "
                            "bounds to fill the frame with", campath, ef_domain_kind(dom));
        if (!r.w) r.w = (int)ceil((box[1] - cam.x0) * cam.scale - 1e-6);
        if (!r.h) r.h = (int)ceil((box[3] - cam.y0) * cam.scale - 1e-6);
        if (!rc && (r.w < 1 || r.h < 1 || r.w > 32768 || r.h > 32768))
            rc = ef_err_set(err, EF_EINPUT, "%s: the frame would be %d x %d px (x0 = %g, y0 = %g cm against the "
                            "domain's %g..%g x %g..%g cm at %g px/cm)", campath, r.w, r.h, cam.x0, cam.y0, box[0],
                            box[1], box[2], box[3], cam.scale);
    }
    if (!rc) {
        size_t npx = (size_t)r.w * r.h;
        r.cam = &cam, r.dom = dom, r.a = 0.5 * c.length * cam.scale, r.b = 0.5 * c.width * cam.scale;
        r.periodic = ef_domain_periods(dom, r.period);
        r.dir = frames_dir;
        r.cov = malloc(npx * sizeof *r.cov);
        r.wall = malloc(npx * sizeof *r.wall);
        rc = ef_image_init(&r.out, r.w, r.h, err);
        if (!rc && (!r.cov || !r.wall)) rc = ef_err_set(err, EF_ENOMEM, "out of memory for %d x %d frames", r.w, r.h);
    }
    ef_image mask = { 0 };
    if (!rc) rc = ef_image_init(&mask, r.w, r.h, err);
    if (!rc) {
        /* the walls: the part of each pixel outside the fluid domain (4 x 4 samples) */
        for (int j = 0; j < r.h; j++)
            for (int i = 0; i < r.w; i++) {
                int out = 0;
                for (int q = 0; q < 16; q++) {
                    double x = cam.x0 + (i + (q % 4 + 0.5) / 4) / cam.scale;
                    double y = cam.y0 + (r.h - j - (q / 4 + 0.5) / 4) / cam.scale;
                    out += !ef_domain_contains(dom, x, y);
                }
                r.wall[(size_t)j * r.w + i] = out / 16.0f;
                mask.px[(size_t)j * r.w + i] = out ? 255 : 0;
            }
        char p[PATH];
        ef_output_frames_path(rundir, c.format, p, sizeof p);
        rc = ef_frames_read(p, (size_t)c.count, render_frame, &r, NULL, err);
        if (!rc && !r.frames)
            rc = ef_err_set(err, EF_EINPUT, "%s: no frame falls on the camera's times t0 + k / fps (t0 = %g s, fps = "
                            "%g; the run records %g s to %g s at %g fps): set [camera] t0 and fps", p, cam.t0, cam.fps,
                            c.warmup, c.warmup + c.duration, c.fps);
    }
    if (!rc) {
        char p[PATH];
        snprintf(p, sizeof p, "%s/mask.png", outdir);
        rc = ef_image_write_png(p, &mask, 8, err);
    }
    if (!rc) {
        FILE *fp = part_open(outdir, "camera.ini", err);
        if (!fp) rc = err->code;
        else {
            ef_camera film = cam;
            snprintf(film.mask, sizeof film.mask, "mask.png");
            film.background[0] = 0;
            fprintf(fp, "; the camera that filmed %s (ellipflow render): detect reads it as it is\n", rundir);
            ef_camera_write(&film, fp);
            rc = part_close(fp, outdir, "camera.ini", 1, err);
        }
    }
    if (!rc && rename(frames_dir, done_dir) != 0)
        rc = ef_err_set(err, EF_EIO, "%s: cannot rename to %s: %s", frames_dir, done_dir, strerror(errno));
    if (!rc) {
        FILE *fp = part_open(outdir, "render.ini", err);
        if (!fp) rc = err->code;
        else {
            fprintf(fp, "; ellipflow %s render: %s filmed by %s\n[render.out]\nrun = %s\nframes = %ld\n"
                    "first_frame = %ld\nlast_frame = %ld\nwidth_px = %d\nheight_px = %d\n"
                    "particle_px = %.4g x %.4g\n\n", EF_VERSION, rundir, campath, rundir, r.frames, r.first, r.last,
                    r.w, r.h, 2 * r.a, 2 * r.b);
            ef_camera_write(&cam, fp);
            rc = part_close(fp, outdir, "render.ini", 1, err);
        }
    }
    if (!rc && report)
        fprintf(report, "%s: %ld frames of %d x %d px (a particle %.1f x %.1f px) in %s/frames, mask.png, camera.ini\n",
                rundir, r.frames, r.w, r.h, 2 * r.a, 2 * r.b, outdir);
    if (rc) remove_frames(frames_dir);
    ef_image_fini(&mask), ef_image_fini(&r.out);
    free(r.cov), free(r.wall);
    ef_domain_free(dom);
    ef_case_fini(&c);
    return rc;
}

/* ---- detect ---------------------------------------------------------- */

typedef struct det_row {
    long frame;
    double u, v, theta, major, minor; /* px, rad (image frame) */
    int area, edge;
} det_row;

/* The per-pixel median of up to 25 frames spread over the film (a pixel
 * lies under a particle in a few per cent of the frames, so 13 of 25
 * covered is beyond any film that can be detected).  The frames stay in
 * *stack (K of them) for the threshold. */
enum { KMAX = 25 };
static int median_background(ef_film *film, ef_image *frame, float *bg, float **stack, size_t *K, ef_err *err)
{
    size_t n = ef_film_count(film), npx = (size_t)frame->w * frame->h;
    *K = n < KMAX ? n : KMAX;
    float *st = *stack = malloc(*K * npx * sizeof *st), col[KMAX];
    if (!st) return ef_err_set(err, EF_ENOMEM, "out of memory for the median background (%zu frames)", *K);
    int rc = 0;
    for (size_t k = 0; k < *K && !rc; k++) {
        size_t f = *K > 1 ? (size_t)llround((double)k * (n - 1) / (*K - 1)) : 0;
        if (!(rc = ef_film_frame(film, f, frame, err))) memcpy(st + k * npx, frame->px, npx * sizeof *st);
    }
    for (size_t p = 0; !rc && p < npx; p++) {
        for (size_t k = 0; k < *K; k++) col[k] = st[k * npx + p];
        bg[p] = (float)gsl_stats_float_median(col, 1, *K);
    }
    return rc;
}

/* An image the frames' size (the mask, the background): what names it in errors. */
static int read_frame_sized(const char *path, const char *what, int w, int h, ef_image *img, ef_err *err)
{
    int rc = ef_image_read(path, img, err);
    if (!rc && (img->w != w || img->h != h))
        rc = ef_err_set(err, EF_EINPUT, "%s: the %s is %d x %d px, the frames %d x %d", path, what, img->w, img->h, w, h);
    return rc;
}

static int read_mask(const char *path, int w, int h, unsigned char **mask, ef_err *err)
{
    ef_image m = { 0 };
    int rc = read_frame_sized(path, "mask", w, h, &m, err);
    if (!rc && !(*mask = malloc((size_t)w * h))) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k < (size_t)w * h; k++) (*mask)[k] = m.px[k] > 0;
    ef_image_fini(&m);
    return rc;
}

int ef_film_detect(const char *source, const char *campath, const char *casefile, const char *outdir,
                   FILE *report, ef_err *err)
{
    static const char *const names[] = { "detections.csv", "detect.ini", "histogram.csv" };
    ef_camera cam;
    ef_case c;
    int have_case = 0;
    ef_film *film = NULL;
    ef_image frame = { 0 };
    unsigned char *mask = NULL;
    float *bg = NULL, *s = NULL, *stack = NULL; /* stack: the background's frames */
    size_t nstack = 0;
    det_row *rows = NULL;
    size_t nrows = 0, cap = 0;
    ef_detector *det = NULL;
    int rc = ef_camera_read(&cam, campath, err);
    if (!rc) rc = prepare(outdir, names, 3, err);
    if (!rc && casefile) {
        have_case = 1;
        if (!(rc = ef_case_init(&c, err))) rc = ef_case_read(&c, casefile, err);
    }
    if (!rc && !(film = ef_film_open(source, err))) rc = err->code;
    size_t n = film ? ef_film_count(film) : 0;
    if (!rc && n < 3 && !cam.background[0])
        rc = ef_err_set(err, EF_EINPUT, "%s: a %zu-frame film: the median background needs 3 frames or more (or "
                        "give an empty-channel shot as [camera] background in %s)", source, n, campath);
    if (!rc) rc = ef_film_frame(film, 0, &frame, err);
    const int w = frame.w, h = frame.h;
    const size_t npx = (size_t)w * h;
    if (!rc && have_case) {
        /* the frame must cover the case's domain (to half a pixel) */
        ef_sim_def def;
        ef_case_sim_def(&c, NULL, &def);
        ef_domain *dom = ef_domain_create(&def.domain, err);
        double box[4], tol = 0.5 / cam.scale;
        if (!dom) rc = err->code;
        else if (ef_domain_bounds(dom, box)
                 && (box[0] < cam.x0 - tol || box[1] > cam.x0 + w / cam.scale + tol || box[2] < cam.y0 - tol
                     || box[3] > cam.y0 + h / cam.scale + tol))
            rc = ef_err_set(err, EF_EINPUT, "%s: the frame covers x %g..%g, y %g..%g cm (%d x %d px at %g px/cm from "
                            "x0 = %g, y0 = %g), but the case %s's domain is %g..%g x %g..%g cm", campath, cam.x0,
                            cam.x0 + w / cam.scale, cam.y0, cam.y0 + h / cam.scale, w, h, cam.scale, cam.x0, cam.y0,
                            casefile, box[0], box[1], box[2], box[3]);
        ef_domain_free(dom);
    }
    if (!rc && cam.mask[0]) rc = read_mask(cam.mask, w, h, &mask, err);
    if (!rc && (!(bg = malloc(npx * sizeof *bg)) || !(s = malloc(npx * sizeof *s))))
        rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    if (!rc && cam.background[0]) {
        ef_image b = { 0 };
        rc = read_frame_sized(cam.background, "background", w, h, &b, err);
        if (!rc) memcpy(bg, b.px, npx * sizeof *bg);
        ef_image_fini(&b);
    } else if (!rc) {
        rc = median_background(film, &frame, bg, &stack, &nstack, err);
    }
    if (!rc) ef_detect_inverse(bg, mask, npx, bg); /* bg holds 1 / B from here */
    /* the threshold: Otsu's over the signal of the background's frames (or
     * up to 11 frames), and at least 5 noise sigma (the noise from the
     * median absolute signal) */
    double threshold = cam.threshold, noise = NAN, otsu = NAN;
    if (!rc) {
        enum { NB = 512 };
        const double lo = -0.5, hi = 1.5;
        double count[NB] = { 0 };
        size_t K = nstack ? nstack : n < 11 ? n : 11;
        float *absdev = malloc(npx * sizeof *absdev);
        if (!absdev) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
        for (size_t k = 0; k < K && !rc; k++) {
            const float *img = stack ? stack + k * npx : frame.px;
            size_t f = K > 1 ? (size_t)llround((double)k * (n - 1) / (K - 1)) : 0;
            if (!stack && (rc = ef_film_frame(film, f, &frame, err))) break;
            ef_detect_signal(img, bg, npx, cam.bright, s);
            for (size_t p = 0; p < npx; p++) {
                double x = s[p] < lo ? lo : s[p] >= hi ? hi - 1e-9 : s[p];
                count[(size_t)((x - lo) / (hi - lo) * NB)]++;
                if (k == 0) absdev[p] = fabsf(s[p]);
            }
            if (k == 0) noise = 1.4826 * gsl_stats_float_median(absdev, 1, npx);
        }
        free(absdev);
        free(stack);
        stack = NULL;
        if (!rc) {
            /* Otsu above the noise: the background's mode is cut at 3 sigma so that the split is
             * between the background's tail and the particles */
            size_t from = (size_t)ceil((3 * noise - lo) / (hi - lo) * NB);
            if (from >= NB) from = NB - 1;
            otsu = ef_detect_otsu(count + from, NB - from, lo + (hi - lo) * from / NB, hi);
            if (isnan(threshold)) threshold = fmax(otsu, 5 * noise);
            if (!(threshold > 0) || threshold >= 1.5)
                rc = ef_err_set(err, EF_EINPUT, "%s: no particles stand out from the background (threshold %g, "
                                "noise %g): check [camera] particles = %s", source, threshold, noise,
                                cam.bright ? "bright" : "dark");
        }
    }
    int margin = isnan(cam.margin) ? (int)fmax(1, ceil(3 * cam.blur)) : (int)cam.margin;
    if (!rc && !(det = ef_detector_create(w, h, mask, margin))) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    for (size_t f = 0; !rc && f < n; f++) {
        if ((rc = ef_film_frame(film, f, &frame, err))) break;
        ef_detect_signal(frame.px, bg, npx, cam.bright, s);
        const ef_blob *blobs;
        size_t nb;
        if (ef_detector_frame(det, s, threshold, isnan(noise) ? 0 : noise, &blobs, &nb)) { rc = ef_err_set(err, EF_ENOMEM, "out of memory"); break; }
        if (nrows + nb > cap) {
            size_t c2 = cap ? cap : 1024;
            while (c2 < nrows + nb) c2 *= 2;
            det_row *more = realloc(rows, c2 * sizeof *more);
            if (!more) { rc = ef_err_set(err, EF_ENOMEM, "out of memory"); break; }
            rows = more, cap = c2;
        }
        for (size_t b = 0; b < nb; b++) {
            det_row *d = &rows[nrows++];
            d->frame = (long)f, d->u = blobs[b].u, d->v = blobs[b].v, d->area = blobs[b].area, d->edge = blobs[b].edge;
            ef_blob_ellipse(&blobs[b], cam.blur * cam.blur, &d->theta, &d->major, &d->minor);
        }
    }
    /* the typical particle: the case's, or the film's median blob */
    double area_t = NAN, major_t = NAN;
    const char *typical_how = "the case";
    if (!rc && have_case) {
        area_t = M_PI / 4 * c.length * c.width * cam.scale * cam.scale;
        major_t = c.length * cam.scale;
    } else if (!rc) {
        typical_how = "the film's median blob";
        double *a = malloc((nrows + 1) * sizeof *a), *m = malloc((nrows + 1) * sizeof *m);
        size_t k = 0;
        if (!a || !m) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
        for (size_t i = 0; !rc && i < nrows; i++)
            if (!rows[i].edge && rows[i].area >= cam.min_area)
                a[k] = M_PI / 4 * rows[i].major * rows[i].minor, m[k++] = rows[i].major;
        if (k) {
            gsl_sort(a, 1, k), gsl_sort(m, 1, k);
            area_t = gsl_stats_median_from_sorted_data(a, 1, k), major_t = gsl_stats_median_from_sorted_data(m, 1, k);
        }
        free(a), free(m);
    }
    long nflag[4] = { 0 }; /* ok, merged, edge, small */
    static const char *const flag_name[4] = { "ok", "merged", "edge", "small" };
    FILE *fp = rc ? NULL : part_open(outdir, "detections.csv", err);
    if (!rc && !fp) rc = err->code;
    if (fp) {
        fprintf(fp, "frame,t,x,y,theta,major,minor,area_px,flag\n");
        for (size_t i = 0; i < nrows; i++) {
            const det_row *d = &rows[i];
            /* merged by the blob's own ellipse (blur taken out), not its thresholded pixels, which
             * grow with the blur and shrink with the threshold */
            double ellipse_area = M_PI / 4 * d->major * d->minor;
            int flag = d->area < cam.min_area ? 3 : d->edge ? 2
                     : (ellipse_area > cam.merged * area_t || d->major > 1.3 * major_t) ? 1 : 0;
            nflag[flag]++;
            double th = M_PI - d->theta; /* the image's v runs down: y up turns the angle over */
            if (th >= M_PI) th -= M_PI;
            fprintf(fp, "%ld,%.10g,%.8g,%.8g,%.8g,%.6g,%.6g,%d,%s\n", d->frame, cam.t0 + d->frame / cam.fps,
                    cam.x0 + d->u / cam.scale, cam.y0 + (h - d->v) / cam.scale, th, d->major / cam.scale,
                    d->minor / cam.scale, d->area, flag_name[flag]);
        }
    }
    FILE *ini = rc ? NULL : part_open(outdir, "detect.ini", err);
    if (!rc && !ini) rc = err->code;
    if (ini) {
        fprintf(ini, "; ellipflow %s detect: %s\n[detect.out]\nsource = %s\nframes = %zu\nwidth_px = %d\n"
                "height_px = %d\nbackground = %s\nnoise_sigma = %.6g\notsu = %.6g\nthreshold_used = %.6g\n"
                "margin_used = %d\ntypical_ellipse_area_px = %.6g\ntypical_major_px = %.6g\ntypical_from = %s\n"
                "ok = %ld\nmerged = %ld\nedge = %ld\nsmall = %ld\n\n", EF_VERSION, source, source, n, w, h,
                cam.background[0] ? cam.background : "the per-pixel median of the film", noise, otsu, threshold,
                margin, area_t, major_t, typical_how, nflag[0], nflag[1], nflag[2], nflag[3]);
        ef_camera_write(&cam, ini);
    }
    /* with a case: the film's orientation histogram, as a run's histogram.csv (ok particles in its
     * detection region, Omega_H for the channel), from detections.csv before it is committed */
    int histogram = 0;
    if (!rc && have_case && fflush(fp) == 0) {
        ef_sim_def def;
        ef_case_sim_def(&c, NULL, &def);
        ef_domain *dom = ef_domain_create(&def.domain, err);
        ef_reference ref;
        ef_err quiet = { 0 };
        char p[PATH];
        snprintf(p, sizeof p, "%s/detections.csv.part", outdir);
        if (!dom) rc = err->code;
        else if (ef_reference_read_in(p, dom, &ref, &quiet) == 0) {
            FILE *hf = part_open(outdir, "histogram.csv", err);
            if (!hf) rc = err->code;
            else {
                fprintf(hf, "bin_lo_deg,bin_hi_deg,count,frequency\n");
                for (int b = 0; b < EF_NBINS; b++)
                    fprintf(hf, "%d,%d,%.0f,%.10g\n", 10 * b, 10 * b + 10,
                            nearbyint(ref.freq[b] * (double)ref.samples), ref.freq[b]);
                rc = part_close(hf, outdir, "histogram.csv", 1, err);
                histogram = !rc;
            }
        } else if (report) {
            fprintf(report, "note: no histogram.csv: fewer than 2 ok particles in the case's detection region\n");
        }
        ef_domain_free(dom);
    }
    /* detections.csv, then the record */
    int r1 = fp ? part_close(fp, outdir, "detections.csv", rc == 0, err) : 0;
    if (!rc) rc = r1;
    int r2 = ini ? part_close(ini, outdir, "detect.ini", rc == 0, err) : 0;
    if (!rc) rc = r2;
    if (rc && histogram) { /* nothing complete-looking of a failed detect */
        char p[PATH];
        snprintf(p, sizeof p, "%s/histogram.csv", outdir);
        remove(p);
    }
    if (!rc && report)
        fprintf(report, "%s: %zu frames of %d x %d px, threshold %.3f (noise %.3f): %ld ok, %ld merged, %ld edge, "
                "%ld small; wrote %s/detections.csv, detect.ini%s\n", source, n, w, h, threshold, noise, nflag[0],
                nflag[1], nflag[2], nflag[3], outdir, histogram ? ", histogram.csv" : "");
    ef_detector_free(det);
    free(rows), free(bg), free(s), free(mask), free(stack);
    ef_image_fini(&frame);
    ef_film_free(film);
    if (have_case) ef_case_fini(&c);
    return rc;
}

/* ---- detections.csv and tracks.csv ----------------------------------- */

typedef struct det_in {
    int film;
    long frame;
    double t, x, y, theta, major;
    int ok;
    long line;
} det_in;

typedef struct det_set {
    det_in *d;
    size_t n, cap;
    char (*film)[128];
    int nfilms;
} det_set;

static int col_of(char *const *cols, int ncols, const char *name)
{
    for (int k = 0; k < ncols; k++)
        if (!strcmp(cols[k], name)) return k;
    return -1;
}

/* Split a CSV line in place (no quoting: ellipflow's files never quote). */
static int split(char *line, char **cols, int max)
{
    int n = 0;
    line[strcspn(line, "\r\n")] = 0;
    for (char *p = line; n < max;) {
        cols[n++] = p;
        char *c = strchr(p, ',');
        if (!c) break;
        *c = 0, p = c + 1;
    }
    return n;
}

static int film_index(det_set *s, const char *label, ef_err *err)
{
    for (int f = 0; f < s->nfilms; f++)
        if (!strcmp(s->film[f], label)) return f;
    char (*more)[128] = realloc(s->film, (size_t)(s->nfilms + 1) * sizeof *more);
    if (!more) return ef_err_set(err, EF_ENOMEM, "out of memory");
    s->film = more;
    snprintf(s->film[s->nfilms], sizeof s->film[0], "%s", label);
    return s->nfilms++;
}

/* Read a detections.csv into s: every row (all = 1) or the ok ones.  Frame
 * times are checked: one time a frame, rising with the frame at one rate. */
static int read_detections(const char *path, det_set *s, int all, ef_err *err)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open: %s", path, strerror(errno));
    char buf[2048], *cols[32];
    int rc = 0;
    long line = 1;
    if (!fgets(buf, sizeof buf, fp)) {
        fclose(fp);
        return ef_err_set(err, EF_EINPUT, "%s: empty (expected the header frame,t,x,y,theta,major,minor,area_px,flag)",
                          path);
    }
    int nc = split(buf, cols, 32);
    int cf = col_of(cols, nc, "frame"), ct = col_of(cols, nc, "t"), cx = col_of(cols, nc, "x"),
        cy = col_of(cols, nc, "y"), cth = col_of(cols, nc, "theta"), cflag = col_of(cols, nc, "flag"),
        cmaj = col_of(cols, nc, "major"), cfilm = col_of(cols, nc, "film");
    const char *need[] = { "frame", "t", "x", "y", "theta", "flag" };
    int have[] = { cf, ct, cx, cy, cth, cflag };
    char missing[128] = "";
    for (int k = 0; k < 6; k++)
        if (have[k] < 0) snprintf(missing + strlen(missing), sizeof missing - strlen(missing), "%s%s",
                                  missing[0] ? ", " : "", need[k]);
    if (missing[0]) {
        fclose(fp);
        return ef_err_set(err, EF_EINPUT, "%s:1: the header lacks the column(s) %s (expected a detections.csv of "
                          "ellipflow detect: frame,t,x,y,theta,major,minor,area_px,flag)", path, missing);
    }
    int base = -1; /* the file's own film when it has no film column */
    if (cfilm < 0 && (base = film_index(s, path, err)) < 0) { fclose(fp); return err->code; }
    size_t first = s->n;
    while (!rc && fgets(buf, sizeof buf, fp)) {
        line++;
        if (!strchr(buf, '\n')) { rc = ef_err_set(err, EF_EINPUT, "%s:%ld: the line has no newline: the file is cut off", path, line); break; }
        if (buf[0] == '\n' || buf[0] == '#') continue;
        int n = split(buf, cols, 32);
        if (n < nc) { rc = ef_err_set(err, EF_EINPUT, "%s:%ld: %d columns, the header has %d", path, line, n, nc); break; }
        det_in d = { .line = line };
        char *end;
        double v[5];
        const int at[5] = { cf, ct, cx, cy, cth };
        for (int k = 0; k < 5 && !rc; k++) {
            v[k] = strtod(cols[at[k]], &end);
            if (end == cols[at[k]] || *end || !isfinite(v[k]))
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d (%s): expected a finite number, got '%s'", path,
                                line, at[k] + 1, need[k], cols[at[k]]);
        }
        if (rc) break;
        if (v[0] < 0 || v[0] != floor(v[0]) || v[0] > 1e15) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: frame '%s': expected a whole number >= 0", path, line, cols[cf]);
            break;
        }
        d.frame = (long)v[0], d.t = v[1], d.x = v[2], d.y = v[3], d.theta = v[4];
        d.major = cmaj >= 0 ? strtod(cols[cmaj], NULL) : NAN;
        d.ok = !strcmp(cols[cflag], "ok");
        if (!d.ok && strcmp(cols[cflag], "merged") && strcmp(cols[cflag], "edge") && strcmp(cols[cflag], "small")) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: flag '%s': expected ok, merged, edge or small", path, line, cols[cflag]);
            break;
        }
        if ((d.film = base >= 0 ? base : film_index(s, cols[cfilm], err)) < 0) { rc = err->code; break; }
        if (!all && !d.ok) continue;
        if (s->n == s->cap) {
            det_in *more = realloc(s->d, (s->cap = s->cap ? 2 * s->cap : 4096) * sizeof *more);
            if (!more) { rc = ef_err_set(err, EF_ENOMEM, "out of memory"); break; }
            s->d = more;
        }
        s->d[s->n++] = d;
    }
    fclose(fp);
    /* frame times: t = t0 + frame / fps, one t0 and fps a film */
    for (int f = 0; !rc && f < s->nfilms; f++) {
        const det_in *a = NULL, *b = NULL;
        for (size_t k = first; k < s->n; k++) {
            const det_in *d = &s->d[k];
            if (d->film != f) continue;
            if (!a) a = d;
            else if (d->frame != a->frame && (!b || d->frame != b->frame)) b = b ? b : d;
        }
        if (!a || !b) continue;
        double rate = (b->t - a->t) / (double)(b->frame - a->frame);
        for (size_t k = first; k < s->n && !rc; k++) {
            const det_in *d = &s->d[k];
            if (d->film != f) continue;
            double want = a->t + rate * (double)(d->frame - a->frame);
            if (!(rate > 0) || fabs(d->t - want) > 1e-6 * fmax(1, fabs(want)))
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: t = %.10g is not frame %ld's time (frames %ld and %ld are at "
                                "%.10g s and %.10g s, so frame %ld is at %.10g s)", path, d->line, d->t, d->frame,
                                a->frame, b->frame, a->t, b->t, d->frame, want);
        }
    }
    return rc;
}

static int by_film_frame(const void *p, const void *q)
{
    const det_in *a = p, *b = q;
    if (a->film != b->film) return a->film - b->film;
    if (a->frame != b->frame) return (a->frame > b->frame) - (a->frame < b->frame);
    return (a->line > b->line) - (a->line < b->line);
}

typedef struct track_row {
    int film;
    long track;
    double t, x, y, theta;
} track_row;

static int by_film_track_t(const void *p, const void *q)
{
    const track_row *a = p, *b = q;
    if (a->film != b->film) return a->film - b->film;
    if (a->track != b->track) return (a->track > b->track) - (a->track < b->track);
    return (a->t > b->t) - (a->t < b->t);
}

int ef_film_track(int nfiles, const char *const *files, double max_speed, int memory, const char *outdir, FILE *report,
                  ef_err *err)
{
    static const char *const names[] = { "tracks.csv", "tracks.ini" };
    det_set s = { 0 };
    int rc = prepare(outdir, names, 2, err);
    for (int k = 0; !rc && k < nfiles; k++) rc = read_detections(files[k], &s, 0, err);
    if (!rc && s.n == 0) rc = ef_err_set(err, EF_EINPUT, "%s: no ok detections to track", files[0]);
    if (!rc) qsort(s.d, s.n, sizeof *s.d, by_film_frame);
    /* the default gate: one particle length per frame interval */
    double speed = max_speed, fps = NAN, major_med = 0;
    const char *speed_how = "--max-speed";
    if (!rc) {
        double *m = malloc(s.n * sizeof *m), *dt = malloc(s.n * sizeof *dt);
        size_t km = 0, kd = 0;
        if (!m || !dt) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
        for (size_t k = 0; !rc && k < s.n; k++) {
            if (isfinite(s.d[k].major) && s.d[k].major > 0) m[km++] = s.d[k].major;
            if (k && s.d[k].film == s.d[k - 1].film && s.d[k].frame > s.d[k - 1].frame)
                dt[kd++] = (s.d[k].t - s.d[k - 1].t) / (double)(s.d[k].frame - s.d[k - 1].frame);
        }
        if (!rc && kd) {
            gsl_sort(dt, 1, kd);
            fps = 1 / gsl_stats_median_from_sorted_data(dt, 1, kd);
        }
        if (!rc && km) {
            gsl_sort(m, 1, km);
            major_med = gsl_stats_median_from_sorted_data(m, 1, km);
        }
        if (!rc && !(speed > 0)) {
            speed_how = "the median major axis per frame interval";
            if (!km || !isfinite(fps))
                rc = ef_err_set(err, EF_EINPUT, "%s: give --max-speed (cm/s): the detections have no major axes or no "
                                "two frames to take a default from", files[0]);
            else speed = major_med * fps;
        }
        free(m), free(dt);
    }
    ef_detection *in = rc ? NULL : malloc(s.n * sizeof *in);
    long *track = rc ? NULL : malloc(s.n * sizeof *track);
    double *theta = rc ? NULL : malloc(s.n * sizeof *theta);
    track_row *out = rc ? NULL : malloc(s.n * sizeof *out);
    if (!rc && (!in || !track || !theta || !out)) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    long ntracks = 0;
    ef_track_opts o = { speed, memory, 0.5 * major_med };
    for (size_t a = 0; !rc && a < s.n;) {
        size_t b = a;
        while (b < s.n && s.d[b].film == s.d[a].film) b++;
        for (size_t k = a; k < b; k++) in[k] = (ef_detection){ s.d[k].frame, s.d[k].t, s.d[k].x, s.d[k].y, s.d[k].theta };
        long nt = ef_track_link(in + a, b - a, &o, track + a, theta + a);
        if (nt < 0) { rc = ef_err_set(err, EF_ENOMEM, "out of memory while tracking"); break; }
        ntracks += nt;
        for (size_t k = a; k < b; k++)
            out[k] = (track_row){ s.d[k].film, track[k], s.d[k].t, s.d[k].x, s.d[k].y, theta[k] };
        a = b;
    }
    FILE *fp = rc ? NULL : part_open(outdir, "tracks.csv", err);
    if (!rc && !fp) rc = err->code;
    if (fp) {
        qsort(out, s.n, sizeof *out, by_film_track_t);
        int films = s.nfilms > 1;
        fprintf(fp, "%st,track,x,y,theta\n", films ? "film," : "");
        for (size_t k = 0; k < s.n; k++) {
            if (films) fprintf(fp, "%s,", s.film[out[k].film]);
            fprintf(fp, "%.10g,%ld,%.8g,%.8g,%.8g\n", out[k].t, out[k].track, out[k].x, out[k].y, out[k].theta);
        }
    }
    FILE *ini = rc ? NULL : part_open(outdir, "tracks.ini", err);
    if (!rc && !ini) rc = err->code;
    if (ini) {
        fprintf(ini, "; ellipflow %s track\n[track]\ninputs =", EF_VERSION);
        for (int k = 0; k < nfiles; k++) fprintf(ini, " %s", files[k]);
        fprintf(ini, "\nfilms = %d\nmax_speed = %.6g\nmax_speed_from = %s\nmemory = %d\ntheta_weight = %.6g\nfps = %.6g\n"
                "detections = %zu\ntracks = %ld\nmean_points_per_track = %.4g\n", s.nfilms, speed, speed_how, memory,
                0.5 * major_med, fps, s.n, ntracks, ntracks ? (double)s.n / ntracks : 0.0);
    }
    int r1 = fp ? part_close(fp, outdir, "tracks.csv", rc == 0, err) : 0;
    if (!rc) rc = r1;
    int r2 = ini ? part_close(ini, outdir, "tracks.ini", rc == 0, err) : 0;
    if (!rc) rc = r2;
    if (!rc && report)
        fprintf(report, "%zu ok detections in %d film(s): %ld tracks, %.1f points each on average (max speed %.3g cm/s, "
                "memory %d frames); wrote %s/tracks.csv, tracks.ini\n", s.n, s.nfilms, ntracks,
                ntracks ? (double)s.n / ntracks : 0.0, speed, memory, outdir);
    free(in), free(track), free(theta), free(out), free(s.d), free(s.film);
    return rc;
}

/* ---- film-check ------------------------------------------------------ */

typedef struct truth {
    double *y;       /* frames x n x 6 */
    double *t;
    size_t n, frames, cap;
} truth;

static int keep_truth(void *ctx, double t, const double *y, size_t n, ef_err *err)
{
    truth *tr = ctx;
    if (tr->frames == tr->cap) {
        size_t c = tr->cap ? 2 * tr->cap : 256;
        double *a = realloc(tr->y, c * n * 6 * sizeof *a), *b = a ? realloc(tr->t, c * sizeof *b) : NULL;
        if (a) tr->y = a;
        if (!a || !b) return ef_err_set(err, EF_ENOMEM, "out of memory for frames.csv");
        tr->t = b, tr->cap = c;
    }
    memcpy(tr->y + tr->frames * n * 6, y, n * 6 * sizeof *y);
    tr->t[tr->frames++] = t;
    return 0;
}

/* The record frame at time t (to 1e-6 s), or -1. */
static long frame_at(const truth *tr, double t)
{
    size_t lo = 0, hi = tr->frames;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (tr->t[mid] < t - 1e-6) lo = mid + 1;
        else hi = mid;
    }
    return lo < tr->frames && fabs(tr->t[lo] - t) <= 1e-6 ? (long)lo : -1;
}

/* The true particle nearest (x, y) at frame f within r, or -1. */
static long nearest(const truth *tr, size_t f, double x, double y, double r, const double *period)
{
    long best = -1;
    double bd = r * r;
    for (size_t i = 0; i < tr->n; i++) {
        const double *p = tr->y + (f * tr->n + i) * 6;
        double dx = ef_domain_min_image(x - p[0], period[0]), dy = ef_domain_min_image(y - p[1], period[1]);
        if (dx * dx + dy * dy < bd) bd = dx * dx + dy * dy, best = (long)i;
    }
    return best;
}

int ef_film_check(const char *rundir, const char *detpath, const char *trackpath, FILE *report, ef_err *err)
{
    ef_case c;
    ef_domain *dom = NULL;
    truth tr = { 0 };
    det_set s = { 0 };
    int rc = load_run(rundir, &c, &dom, err);
    char p[PATH];
    if (!rc) ef_output_frames_path(rundir, c.format, p, sizeof p);
    if (!rc) tr.n = (size_t)c.count, rc = ef_frames_read(p, tr.n, keep_truth, &tr, NULL, err);
    if (!rc) rc = read_detections(detpath, &s, 1, err);
    double period[2] = { 0, 0 };
    if (dom) ef_domain_periods(dom, period);
    const double l = c.length, d = c.width;
    /* isolated: no other centre within 1.2 l, and the ellipse grown by l/10 inside the fluid */
    long isolated = 0, found = 0, edge_excluded = 0, ok_total = 0, ok_false = 0, matched_frames = 0;
    double se_c = 0, se_th = 0;
    long *claims = rc ? NULL : calloc(tr.n, sizeof *claims);
    if (!rc && !claims) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    qsort(s.d, s.n, sizeof *s.d, by_film_frame);
    for (size_t a = 0; !rc && a < s.n;) {
        size_t b = a;
        while (b < s.n && s.d[b].frame == s.d[a].frame && s.d[b].film == s.d[a].film) b++;
        long f = frame_at(&tr, s.d[a].t);
        if (f < 0) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: t = %.10g is no frame time of %s", detpath, s.d[a].line,
                            s.d[a].t, p);
            break;
        }
        matched_frames++;
        memset(claims, 0, tr.n * sizeof *claims);
        for (size_t k = a; k < b; k++) {
            if (!s.d[k].ok) continue;
            ok_total++;
            long i = nearest(&tr, (size_t)f, s.d[k].x, s.d[k].y, 0.5 * d, period);
            if (i < 0) ok_false++;
            /* an ok blob holding two centres within l/2 is two particles measured as one */
            long i2 = -1;
            for (size_t j = 0; j < tr.n && i >= 0; j++) {
                const double *q = tr.y + ((size_t)f * tr.n + j) * 6;
                double dx = ef_domain_min_image(s.d[k].x - q[0], period[0]), dy = ef_domain_min_image(s.d[k].y - q[1], period[1]);
                if ((long)j != i && dx * dx + dy * dy < 0.25 * l * l) i2 = (long)j;
            }
            if (i >= 0 && i2 >= 0) ok_false++;
            else if (i >= 0) claims[i]++;
        }
        for (size_t i = 0; i < tr.n; i++) {
            const double *q = tr.y + ((size_t)f * tr.n + i) * 6;
            int iso = 1;
            for (size_t j = 0; j < tr.n && iso; j++) {
                const double *o = tr.y + ((size_t)f * tr.n + j) * 6;
                double dx = ef_domain_min_image(q[0] - o[0], period[0]), dy = ef_domain_min_image(q[1] - o[1], period[1]);
                if (j != i && dx * dx + dy * dy < 1.44 * l * l) iso = 0;
            }
            for (int k = 0; k < 24 && iso; k++) {
                double ph = 2 * M_PI * k / 24, ca = cos(ph), sa = sin(ph), ct = cos(q[4]), st = sin(q[4]);
                double ex = 0.6 * l * ca, ey = 0.5 * d * sa + 0.1 * l * sa;
                double x = q[0] + ex * ct - ey * st, y = q[1] + ex * st + ey * ct;
                iso = ef_domain_contains(dom, x, y);
            }
            if (!iso) continue;
            /* a particle whose detection was honestly flagged edge (the frame's border) is not counted */
            long best = -1;
            double bd = 0.25 * d * d;
            for (size_t k = a; k < b; k++) {
                double dx = ef_domain_min_image(s.d[k].x - q[0], period[0]), dy = ef_domain_min_image(s.d[k].y - q[1], period[1]);
                if (dx * dx + dy * dy < bd) bd = dx * dx + dy * dy, best = (long)k;
            }
            if (best >= 0 && !s.d[best].ok) {
                edge_excluded++;
                continue;
            }
            isolated++;
            if (best < 0 || claims[i] != 1) continue;
            found++;
            se_c += bd;
            double dth = remainder(s.d[best].theta - q[4], M_PI);
            se_th += dth * dth;
        }
        a = b;
    }
    /* tracks: each point's particle; a track's particle is its majority; a switch is a
     * point whose particle is not its predecessor's (a swap of two tracks makes two) */
    long points = 0, right = 0, ntracks = 0, theta_good = 0, switches = 0;
    if (!rc && trackpath) {
        FILE *fp = fopen(trackpath, "r");
        char buf[1024], *cols[16];
        if (!fp) rc = ef_err_set(err, EF_EIO, "%s: cannot open: %s", trackpath, strerror(errno));
        int nc = fp && fgets(buf, sizeof buf, fp) ? split(buf, cols, 16) : 0;
        int ct = col_of(cols, nc, "t"), ck = col_of(cols, nc, "track"), cx = col_of(cols, nc, "x"),
            cy = col_of(cols, nc, "y"), cth = col_of(cols, nc, "theta");
        if (!rc && (ct < 0 || ck < 0 || cx < 0 || cy < 0 || cth < 0))
            rc = ef_err_set(err, EF_EINPUT, "%s:1: expected the header t,track,x,y,theta", trackpath);
        long cur = -1, line = 1, prev = -1;
        long *votes = calloc(tr.n + 1, sizeof *votes);
        double offset = NAN;
        long tpoints = 0, tgood = 0;
        for (int more = 1; !rc && more;) {
            more = fgets(buf, sizeof buf, fp) != NULL;
            long k = -2;
            double t = 0, x = 0, y = 0, th = 0;
            if (more) {
                line++;
                if (split(buf, cols, 16) < nc) { rc = ef_err_set(err, EF_EINPUT, "%s:%ld: too few columns", trackpath, line); break; }
                t = atof(cols[ct]), k = atol(cols[ck]), x = atof(cols[cx]), y = atof(cols[cy]), th = atof(cols[cth]);
            }
            if (k != cur && cur >= 0) { /* a track ends */
                long best = 0;
                for (size_t i = 0; i < tr.n; i++) best = votes[i] > best ? votes[i] : best;
                right += best, ntracks++, theta_good += tgood;
                memset(votes, 0, (tr.n + 1) * sizeof *votes);
                offset = NAN, tpoints = 0, tgood = 0, prev = -1;
            }
            if (!more) break;
            cur = k;
            points++, tpoints++;
            long f = frame_at(&tr, t);
            if (f < 0) { rc = ef_err_set(err, EF_EINPUT, "%s:%ld: t = %.10g is no frame time of %s", trackpath, line, t, p); break; }
            long i = nearest(&tr, (size_t)f, x, y, 0.5 * d, period);
            if (i < 0) continue;
            votes[i]++;
            switches += prev >= 0 && i != prev; /* the track went over to another particle */
            prev = i;
            /* theta continuous: track and truth differ by one multiple of pi along the track */
            double diff = th - tr.y[((size_t)f * tr.n + (size_t)i) * 6 + 4];
            if (isnan(offset)) offset = M_PI * nearbyint(diff / M_PI);
            tgood += fabs(diff - offset) < 5 * M_PI / 180;
        }
        free(votes);
        if (fp) fclose(fp);
    }
    if (!rc && report) {
        fprintf(report, "[film-check]\nrun = %s\ndetections = %s\nframes = %ld\nisolated = %ld\nfound = %ld\n"
                "found_fraction = %.5f\nedge_excluded = %ld\nok = %ld\nok_false = %ld\nok_false_fraction = %.5f\n"
                "theta_rms_deg = %.5f\ncentre_rms_cm = %.6f\n", rundir, detpath, matched_frames, isolated, found,
                isolated ? (double)found / isolated : NAN, edge_excluded, ok_total, ok_false,
                ok_total ? (double)ok_false / ok_total : NAN, found ? sqrt(se_th / found) * 180 / M_PI : NAN,
                found ? sqrt(se_c / found) : NAN);
        if (trackpath)
            fprintf(report, "tracks = %s\ntrack_count = %ld\ntrack_points = %ld\nright_particle_fraction = %.5f\n"
                    "identity_switches = %ld\ntheta_continuous_fraction = %.5f\nmean_track_fraction_of_film = %.5f\n",
                    trackpath, ntracks, points, points ? (double)right / points : NAN, switches,
                    points ? (double)theta_good / points : NAN,
                    ntracks && matched_frames ? (double)points / ntracks / matched_frames : NAN);
    }
    free(claims), free(tr.y), free(tr.t), free(s.d), free(s.film);
    ef_domain_free(dom);
    ef_case_fini(&c);
    return rc;
}
