/* ef_reference — see ef_reference.h. */
#include "ef_reference.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rstat.h>

#include "ef_csv.h"

double ef_reference_hist_error(const double *h, const double *r)
{
    double sh = 0, sr = 0, e = 0;
    for (int b = 0; b < EF_NBINS; b++) sh += h[b], sr += r[b];
    if (!(sh > 0) || !(sr > 0)) return NAN;
    for (int b = 0; b < EF_NBINS; b++) e += fabs(h[b] / sh - r[b] / sr);
    return e; /* sum |r_i / sr| = 1 */
}

double ef_reference_sigma_error(double sigma, double sigma_ref)
{
    return fabs(sigma_ref - sigma) / fabs(sigma_ref);
}

/* A film's frame times, to measure how many seconds of film a detections
 * or tracks file holds. */
typedef struct film_time {
    int film;
    double t;
    double frame; /* -1: no frame column (tracks.csv) */
} film_time;

static int by_film_time(const void *a, const void *b)
{
    const film_time *p = a, *q = b;
    if (p->film != q->film) return p->film - q->film;
    return (p->t > q->t) - (p->t < q->t);
}

/* Seconds of film, summed over films.  With frame numbers (detections):
 * the frames from the first to the last times the frame interval (the
 * least time a frame between two rows), frames without a detection
 * included.  Without (tracks): the distinct times times the least gap. */
static double film_seconds(film_time *ft, size_t n)
{
    qsort(ft, n, sizeof *ft, by_film_time);
    double total = 0;
    for (size_t a = 0; a < n;) {
        size_t b = a, frames = 1;
        double dt = INFINITY, lo = ft[a].frame, hi = ft[a].frame;
        for (; b + 1 < n && ft[b + 1].film == ft[a].film; b++) {
            const film_time *p = &ft[b], *q = &ft[b + 1];
            lo = fmin(lo, q->frame), hi = fmax(hi, q->frame);
            if (!(q->t > p->t)) continue;
            frames++;
            dt = fmin(dt, p->frame >= 0 && q->frame > p->frame ? (q->t - p->t) / (q->frame - p->frame) : q->t - p->t);
        }
        /* the first to the last frame number, whatever order the times put them in (a file whose
         * numbers go down as its times go up made the span negative: fuzz_reference) */
        if (lo >= 0) frames = (size_t)(hi - lo) + 1;
        if (isfinite(dt)) total += (double)frames * dt;
        a = b + 1;
    }
    return total;
}

int ef_reference_read(const char *path, ef_reference *ref, ef_err *err)
{
    return ef_reference_read_in(path, NULL, ref, err);
}

int ef_reference_read_in(const char *path, const ef_domain *dom, ef_reference *ref, ef_err *err)
{
    memset(ref, 0, sizeof *ref);
    ref->sigma = ref->runs = NAN;
    FILE *fp = fopen(path, "r");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open the reference: %s", path, strerror(errno));
    char buf[1024], header[1024] = "";
    long line = 0, hline = 0;
    int rc = 0, kind = 0, col = -1, lo = -1, cnt = -1, rows = 0; /* kind 1 counts, 2 freq, 3 deg, 4 rad */
    int newline = 1;
    double h[EF_NBINS] = { 0 }, counts[EF_NBINS] = { 0 };
    gsl_rstat_workspace *st = gsl_rstat_alloc();
    /* kind 5 detections, 6 tracks: columns t, x, y, theta, flag, film */
    int ct = -1, cx = -1, cy = -1, cth = -1, cflag = -1, cfilm = -1, cframe = -1, nfilms = 0;
    enum { MAX_FILMS = 1024 };
    char (*films)[64] = NULL;
    film_time *ft = NULL;
    size_t nft = 0, capft = 0;
    while (fgets(buf, sizeof buf, fp)) {
        line++;
        newline = strchr(buf, '\n') != NULL;
        char *s = ef_csv_trim(buf);
        if (!*s) continue;
        if (*s == '#') {
            /* '# sigma = VALUE' (rad) and '# runs = VALUE': numbers > 0 */
            static const char *const keys[2] = { "sigma", "runs" };
            double *dest[2] = { &ref->sigma, &ref->runs };
            char *q = s + 1;
            while (*q == ' ' || *q == '\t') q++;
            for (int k = 0; k < 2 && !rc; k++) {
                size_t len = strlen(keys[k]);
                if (strncmp(q, keys[k], len)) continue;
                char *e2 = q + len, *end = NULL;
                while (*e2 == ' ' || *e2 == '\t') e2++;
                double v = NAN;
                int good = *e2 == '=';
                if (good) {
                    v = strtod(e2 + 1, &end);
                    while (*end == ' ' || *end == '\t') end++;
                    good = end != e2 + 1 && !*end;
                }
                if (!good)
                    rc = ef_err_set(err, EF_EINPUT, "%s:%ld: expected '# %s = VALUE' (a number > 0%s)", path,
                                    line, keys[k], k ? "" : ", radians");
                else if (!(v > 0) || !isfinite(v))
                    rc = ef_err_set(err, EF_EINPUT, "%s:%ld: %s must be a number > 0%s", path, line, keys[k],
                                    k ? "" : " (radians)");
                else
                    *dest[k] = v;
            }
            if (rc) break;
            continue;
        }
        if (!kind) {
            snprintf(header, sizeof header, "%s", s);
            hline = line;
            if (ef_csv_column(s, "frame") >= 0 && ef_csv_column(s, "flag") >= 0) kind = 5;
            else if (ef_csv_column(s, "track") >= 0 || ef_csv_column(s, "id") >= 0) kind = 6; /* or a run's frames.csv */
            if (kind >= 5) {
                ct = ef_csv_column(s, "t"), cx = ef_csv_column(s, "x"), cy = ef_csv_column(s, "y"), cth = ef_csv_column(s, "theta");
                cflag = ef_csv_column(s, "flag"), cfilm = ef_csv_column(s, "film"), cframe = ef_csv_column(s, "frame");
                if (ct < 0 || cx < 0 || cy < 0 || cth < 0) {
                    rc = ef_err_set(err, EF_EINPUT, "%s:%ld: a %s file needs the columns t, x, y and theta", path,
                                    line, kind == 5 ? "detections" : "tracks");
                    break;
                }
                films = calloc(MAX_FILMS, sizeof *films);
                if (!films) { rc = ef_err_set(err, EF_ENOMEM, "out of memory"); break; }
                continue;
            }
            if ((col = ef_csv_column(s, "angle_deg")) >= 0) kind = 3;
            else if ((col = ef_csv_column(s, "angle_rad")) >= 0) kind = 4;
            else if ((col = ef_csv_column(s, "frequency")) >= 0) kind = 2;
            else if ((col = ef_csv_column(s, "count")) >= 0) kind = 1;
            else {
                rc = ef_err_set(err, EF_EINPUT,
                                "%s:%ld: expected a header with a 'count' or 'frequency' column "
                                "(18 bins) or 'angle_deg' / 'angle_rad' (a list of angles)", path, line);
                break;
            }
            lo = ef_csv_column(s, "bin_lo_deg");
            if (kind == 2) cnt = ef_csv_column(s, "count"); /* both given: they must agree */
            continue;
        }
        double v;
        if (kind >= 5) {
            double t, x, y, th;
            char flag[32] = "ok", film[64] = "";
            int bad = ef_csv_number(s, ct, &t) ? ct : ef_csv_number(s, cx, &x) ? cx : ef_csv_number(s, cy, &y) ? cy
                    : ef_csv_number(s, cth, &th) ? cth : -1;
            if (bad >= 0) {
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d: expected a finite number", path, line, bad + 1);
                break;
            }
            if (cflag >= 0 && ef_csv_text(s, cflag, flag, sizeof flag)) {
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: no flag column (column %d)", path, line, cflag + 1);
                break;
            }
            if (cfilm >= 0) ef_csv_text(s, cfilm, film, sizeof film);
            int f = 0;
            while (f < nfilms && strcmp(films[f], film)) f++;
            if (f == nfilms) {
                if (nfilms == MAX_FILMS) {
                    rc = ef_err_set(err, EF_EINPUT, "%s:%ld: more than %d films", path, line, MAX_FILMS);
                    break;
                }
                snprintf(films[nfilms++], sizeof films[0], "%s", film);
            }
            if (nft == capft) {
                film_time *more = realloc(ft, (capft = capft ? 2 * capft : 4096) * sizeof *more);
                if (!more) { rc = ef_err_set(err, EF_ENOMEM, "out of memory"); break; }
                ft = more;
            }
            double frame = -1;
            if (cframe >= 0 && (ef_csv_number(s, cframe, &frame) || frame < 0 || frame != floor(frame))) {
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d (frame): expected a whole number >= 0", path, line,
                                cframe + 1);
                break;
            }
            ft[nft++] = (film_time){ f, t, frame };
            if (strcmp(flag, "ok")) continue; /* merged, edge, small: not a particle measured */
            if (dom) {
                ef_domain_wrap(dom, &x, &y, NULL);
                if (!ef_domain_in_detection(dom, x, y)) continue;
            }
            h[ef_observe_angle_bin(th)] += 1;
            double tm = fmod(th, M_PI);
            gsl_rstat_add(tm < 0 ? tm + M_PI : tm, st);
            ref->samples++;
            continue;
        }
        if (ef_csv_number(s, col, &v)) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d: expected a finite number", path, line, col + 1);
            break;
        }
        if (kind >= 3) {
            double th = kind == 3 ? v * M_PI / 180.0 : v;
            h[ef_observe_angle_bin(th)] += 1;
            double t = fmod(th, M_PI);
            gsl_rstat_add(t < 0 ? t + M_PI : t, st);
            ref->samples++;
            continue;
        }
        if (rows == EF_NBINS) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: more than 18 bins (expected 18 rows of 10 degrees)", path, line);
            break;
        }
        if (v < 0) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: a bin value must be >= 0, got %g", path, line, v);
            break;
        }
        /* counts are whole numbers a double holds exactly (up to 2^53): so
         * they sum exactly and convert to a sample count */
        if (kind == 1 && (v != floor(v) || v > 0x1p53)) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: a count must be a whole number from 0 to 2^53, got %g", path,
                            line, v);
            break;
        }
        double b;
        if (lo >= 0 && (ef_csv_number(s, lo, &b) || fabs(b - 10.0 * rows) > 1e-9)) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: bin_lo_deg: expected %d", path, line, 10 * rows);
            break;
        }
        if (cnt >= 0 && (ef_csv_number(s, cnt, &counts[rows]) || counts[rows] < 0 || counts[rows] != floor(counts[rows])
                         || counts[rows] > 0x1p53)) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d (count): expected a whole number from 0 to 2^53",
                            path, line, cnt + 1);
            break;
        }
        h[rows++] = v;
        if (kind == 1) ref->samples += (size_t)v;
    }
    fclose(fp);
    /* a cut-off file ends inside its last line; every writer ends lines */
    if (!rc && !newline)
        rc = ef_err_set(err, EF_EINPUT, "%s:%ld: the last line has no newline: the file may be truncated "
                        "(end it with a newline if it is complete)", path, line);
    if (!rc && !kind) rc = ef_err_set(err, EF_EINPUT, "%s: empty reference (expected a header line)", path);
    if (!rc && kind <= 2 && rows != EF_NBINS)
        rc = ef_err_set(err, EF_EINPUT, "%s: %d bin rows after the header on line %ld; expected 18",
                        path, rows, hline);
    if (!rc && kind >= 3 && ref->samples < 2)
        rc = ef_err_set(err, EF_EINPUT, "%s: fewer than 2 angles%s", path,
                        kind >= 5 ? " (ok detections inside the detection region)" : "");
    if (!rc && kind >= 5) ref->seconds = film_seconds(ft, nft), ref->films = nfilms;
    free(ft), free(films);
    double sum = 0;
    for (int k = 0; k < EF_NBINS; k++) sum += h[k];
    if (!rc && !(sum > 0)) rc = ef_err_set(err, EF_EINPUT, "%s: the bins sum to 0", path);
    if (!rc && kind == 2 && fabs(sum - 1) > 5e-3)
        rc = ef_err_set(err, EF_EINPUT, "%s: the frequency column sums to %.6g, expected 1 (within 0.5 %%); "
                        "unnormalised values go in a 'count' column", path, sum);
    if (!rc && cnt >= 0) {
        double sc = 0;
        for (int k = 0; k < EF_NBINS; k++) sc += counts[k];
        for (int k = 0; k < EF_NBINS && !rc; k++)
            if (!(sc > 0) || fabs(counts[k] / sc - h[k] / sum) > 1e-6 + 1e-3 * h[k] / sum)
                rc = ef_err_set(err, EF_EINPUT, "%s: bin %d (%d-%d degrees): count %g of %g disagrees with "
                                "frequency %g", path, k + 1, 10 * k, 10 * k + 10, counts[k], sc, h[k]);
        if (!rc) ref->samples = (size_t)sc;
    }
    if (!rc) {
        for (int k = 0; k < EF_NBINS; k++) ref->freq[k] = h[k] / sum;
        if (kind >= 3 && isnan(ref->sigma)) ref->sigma = gsl_rstat_sd(st);
        snprintf(ref->format, sizeof ref->format, "%s",
                 kind == 1 ? "histogram counts" : kind == 2 ? "histogram frequencies"
                 : kind == 3 ? "angles (degrees)" : kind == 4 ? "angles (radians)"
                 : kind == 5 ? "camera detections" : "camera tracks");
    }
    gsl_rstat_free(st);
    return rc;
}
