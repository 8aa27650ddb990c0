/* ef_tracks — see ef_tracks.h.  The rows are read whole, sorted by film,
 * track and time, and laid out a track at a time on each film's frame
 * grid. */
#include "ef_tracks.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ef_csv.h"
#include "ef_h5frames.h"

typedef struct row {
    int film;
    double track, t, x, y, theta;
    long line, frame;
} row;

static int by_film_time(const void *a, const void *b)
{
    const row *p = a, *q = b;
    if (p->film != q->film) return p->film - q->film;
    return (p->t > q->t) - (p->t < q->t);
}

static int by_track(const void *a, const void *b)
{
    const row *p = a, *q = b;
    if (p->film != q->film) return p->film - q->film;
    if (p->track != q->track) return (p->track > q->track) - (p->track < q->track);
    return (p->frame > q->frame) - (p->frame < q->frame);
}

void ef_tracks_free(ef_tracks *tr)
{
    free(tr->track), free(tr->data);
    memset(tr, 0, sizeof *tr);
}

/* Frame numbers from times: per film, the least gap between distinct
 * times is the frame interval; every film must agree on it. */
static int frame_grid(row *r, size_t n, const char *path, ef_tracks *tr, ef_err *err)
{
    qsort(r, n, sizeof *r, by_film_time);
    double dt = INFINITY;
    for (size_t k = 1; k < n; k++)
        if (r[k].film == r[k - 1].film && r[k].t > r[k - 1].t) dt = fmin(dt, r[k].t - r[k - 1].t);
    if (!isfinite(dt))
        return ef_err_set(err, EF_EINPUT, "%s: every row of a film has the same time: no frame interval", path);
    tr->dt = dt;
    for (size_t a = 0, b; a < n; a = b) {
        for (b = a; b < n && r[b].film == r[a].film; b++) {
            double u = (r[b].t - r[a].t) / dt;
            r[b].frame = lround(u);
            if (fabs(u - (double)r[b].frame) > 1e-3)
                return ef_err_set(err, EF_EINPUT, "%s:%ld: t = %.9g is not on the frame grid %.9g + k * %.9g s "
                                  "(the least time between two frames)", path, r[b].line, r[b].t, r[a].t, dt);
        }
        tr->seconds += (double)(r[b - 1].frame + 1) * dt;
    }
    return 0;
}

/* Tracks laid out from rows sorted by film, track, frame. */
static int layout(row *r, size_t n, const char *path, ef_tracks *tr, ef_err *err)
{
    size_t nt = 0, cells = 0;
    for (size_t a = 0, b; a < n; a = b) {
        for (b = a + 1; b < n && r[b].film == r[a].film && r[b].track == r[a].track; b++) {
            if (r[b].frame == r[b - 1].frame)
                return ef_err_set(err, EF_EINPUT, "%s:%ld: track %.0f has a second point at t = %.9g (line %ld): "
                                  "a track holds one point a frame", path, r[b].line, r[b].track, r[b].t, r[b - 1].line);
            if (fabs(r[b].theta - r[b - 1].theta) > M_PI / 2)
                return ef_err_set(err, EF_EINPUT, "%s:%ld: track %.0f: theta jumps by %.3g rad from line %ld; "
                                  "expected theta continuous along a track (jumps below pi/2)", path, r[b].line,
                                  r[b].track, r[b].theta - r[b - 1].theta, r[b - 1].line);
        }
        if (b - a < 2)
            return ef_err_set(err, EF_EINPUT, "%s:%ld: track %.0f has one point: a track needs two or more",
                              path, r[a].line, r[a].track);
        nt++;
        cells += (size_t)(r[b - 1].frame - r[a].frame + 1);
    }
    tr->track = calloc(nt, sizeof *tr->track);
    tr->data = malloc(3 * cells * sizeof *tr->data);
    if (!tr->track || !tr->data) return ef_err_set(err, EF_ENOMEM, "out of memory for %zu track points", cells);
    double *d = tr->data;
    for (size_t k = 0; k < 3 * cells; k++) d[k] = NAN;
    for (size_t a = 0, b, t = 0; a < n; a = b, t++) {
        for (b = a + 1; b < n && r[b].film == r[a].film && r[b].track == r[a].track; b++) continue;
        ef_tracks_track *k = &tr->track[t];
        k->film = r[a].film, k->first = r[a].frame, k->n = r[b - 1].frame - r[a].frame + 1;
        k->x = d, k->y = d + k->n, k->theta = d + 2 * k->n;
        d += 3 * k->n;
        for (size_t q = a; q < b; q++) {
            long f = r[q].frame - k->first;
            k->x[f] = r[q].x, k->y[f] = r[q].y, k->theta[f] = r[q].theta;
        }
    }
    tr->ntracks = nt, tr->points = n;
    return 0;
}

/* A run's frames.h5 as rows: track = particle id, one film; a row's
 * "line" (in messages) is its frame number. */
typedef struct h5rows {
    row *r;
    size_t n;
    long frame;
} h5rows;

static int h5_row(void *ctx, double t, const double *y, size_t n, ef_err *err)
{
    h5rows *h = ctx;
    row *more = realloc(h->r, (h->n + n) * sizeof *more);
    if (!more) return ef_err_set(err, EF_ENOMEM, "out of memory for the tracks");
    h->r = more;
    h->frame++;
    for (size_t i = 0; i < n; i++)
        h->r[h->n++] = (row){ 0, (double)i, t, y[6 * i], y[6 * i + 1], y[6 * i + 4], h->frame, 0 };
    return 0;
}

static int read_rows(const char *path, ef_tracks *tr, row **rows, size_t *nrows, ef_err *err);

int ef_tracks_read(const char *path, ef_tracks *tr, ef_err *err)
{
    memset(tr, 0, sizeof *tr);
    row *r = NULL;
    size_t n = 0;
    int rc;
    if (ef_h5frames_is_hdf5(path)) {
        h5rows h = { 0 };
        rc = ef_h5frames_read(path, 0, h5_row, &h, NULL, NULL, err);
        r = h.r, n = h.n, tr->films = 1;
    } else {
        rc = read_rows(path, tr, &r, &n, err);
    }
    if (!rc && n < 2) rc = ef_err_set(err, EF_EINPUT, "%s: fewer than two track points", path);
    if (!rc) rc = frame_grid(r, n, path, tr, err);
    if (!rc) {
        qsort(r, n, sizeof *r, by_track);
        rc = layout(r, n, path, tr, err);
    }
    free(r);
    if (rc) ef_tracks_free(tr);
    return rc;
}

/* tracks.csv or frames.csv as rows (tr->films counts the films). */
static int read_rows(const char *path, ef_tracks *tr, row **rows, size_t *nrows, ef_err *err)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open the tracks: %s", path, strerror(errno));
    char buf[1024];
    long line = 0;
    int rc = 0, ct = -1, cid = -1, cx = -1, cy = -1, cth = -1, cfilm = -1, header = 0, newline = 1;
    enum { MAX_FILMS = 1024 };
    char films[MAX_FILMS][64];
    row *r = NULL;
    size_t n = 0, cap = 0;
    while (!rc && fgets(buf, sizeof buf, fp)) {
        line++;
        newline = strchr(buf, '\n') != NULL;
        char *s = ef_csv_trim(buf);
        if (!*s || *s == '#') continue;
        if (!header) {
            header = 1;
            ct = ef_csv_column(s, "t"), cx = ef_csv_column(s, "x"), cy = ef_csv_column(s, "y");
            cth = ef_csv_column(s, "theta"), cfilm = ef_csv_column(s, "film");
            if ((cid = ef_csv_column(s, "track")) < 0) cid = ef_csv_column(s, "id");
            if (ct < 0 || cid < 0 || cx < 0 || cy < 0 || cth < 0)
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: expected the columns t, track (or id), x, y and theta "
                                "(tracks.csv of 'ellipflow track', or a run's frames.csv)", path, line);
            continue;
        }
        row w = { .line = line };
        const int cols[5] = { ct, cid, cx, cy, cth };
        double *dst[5] = { &w.t, &w.track, &w.x, &w.y, &w.theta };
        for (int q = 0; q < 5 && !rc; q++)
            if (ef_csv_number(s, cols[q], dst[q]))
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d: expected a finite number", path, line, cols[q] + 1);
        if (rc) break;
        char film[64] = "";
        if (cfilm >= 0) ef_csv_text(s, cfilm, film, sizeof film);
        while (w.film < tr->films && strcmp(films[w.film], film)) w.film++;
        if (w.film == tr->films) {
            if (tr->films == MAX_FILMS) {
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: more than %d films", path, line, MAX_FILMS);
                break;
            }
            snprintf(films[tr->films++], sizeof films[0], "%s", film);
        }
        if (n == cap) {
            row *more = realloc(r, (cap = cap ? 2 * cap : 4096) * sizeof *r);
            if (!more) { rc = ef_err_set(err, EF_ENOMEM, "out of memory"); break; }
            r = more;
        }
        r[n++] = w;
    }
    fclose(fp);
    if (!rc && !newline)
        rc = ef_err_set(err, EF_EINPUT, "%s:%ld: the last line has no newline: the file may be cut off", path, line);
    *rows = r, *nrows = n;
    return rc;
}
