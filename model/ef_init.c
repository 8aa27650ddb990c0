/* ef_init — see ef_init.h.  Random placement checks each candidate only
 * against its neighbours: ghosts and accepted particles are kept in a
 * uniform grid of cells at least one cutoff wide, as singly linked lists;
 * along a periodic direction the grid spans the period and wraps, and
 * separations take the minimum image. */
#include "ef_init.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "ef_potential.h"
#include "ef_rng.h"

enum { MAX_TRIES = 100000 };

typedef struct grid {
    double x0, y0, hx, hy;
    double L[2]; /* periods, 0 where not periodic */
    long nx, ny;
    long *head; /* first item of each cell, -1 if none */
    long *next; /* next item in the same cell */
    double *pts; /* (x, y, cos, sin) per item */
    size_t count;
} grid;

/* cell coordinate o of n: wrapped if periodic, else clamped (clamp) or -1 */
static long coord(long o, long n, int periodic, int clamp)
{
    if (o >= 0 && o < n) return o;
    if (periodic) return ((o % n) + n) % n;
    return clamp ? (o < 0 ? 0 : n - 1) : -1;
}

static long grid_cell(const grid *g, double x, double y)
{
    long ix = (long)floor((x - g->x0) / g->hx), iy = (long)floor((y - g->y0) / g->hy);
    return coord(iy, g->ny, g->L[1] > 0, 1) * g->nx + coord(ix, g->nx, g->L[0] > 0, 1);
}

static void grid_add(grid *g, double x, double y, double th)
{
    size_t k = g->count++;
    g->pts[4 * k] = x, g->pts[4 * k + 1] = y;
    g->pts[4 * k + 2] = cos(th), g->pts[4 * k + 3] = sin(th);
    long c = grid_cell(g, x, y);
    g->next[k] = g->head[c];
    g->head[c] = (long)k;
}

/* 1 if (x, y, th) has q < 1 with an item of the grid. */
static int grid_overlaps(const grid *g, const ef_bp_shape *s, double x, double y, double th)
{
    double c = cos(th), sn = sin(th);
    long cell = grid_cell(g, x, y), cx = cell % g->nx, cy = cell / g->nx;
    for (long dy = -1; dy <= 1; dy++)
        for (long dx = -1; dx <= 1; dx++) {
            long ox = coord(cx + dx, g->nx, g->L[0] > 0, 0), oy = coord(cy + dy, g->ny, g->L[1] > 0, 0);
            if (ox < 0 || oy < 0) continue;
            for (long k = g->head[oy * g->nx + ox]; k >= 0; k = g->next[k]) {
                const double *p = g->pts + 4 * k;
                ef_pair pr;
                if (ef_bp_pair(s, 1.0, ef_domain_min_image(p[0] - x, g->L[0]),
                               ef_domain_min_image(p[1] - y, g->L[1]), c, sn, p[2], p[3], &pr))
                    return 1;
            }
        }
    return 0;
}

int ef_init_random(const ef_model *m, const ef_domain *dom, unsigned long long seed,
                   double *y, ef_err *err)
{
    double box[4];
    if (!ef_domain_bounds(dom, box))
        return ef_err_set(err, EF_EINPUT,
                          "[particles] initial = random needs a bounded domain (box, channel or a periodic kind); "
                          "give an initial CSV for domain kind = none");
    ef_bp_shape shape = ef_bp_shape_make(m->l, m->d);
    double cut = ef_bp_cutoff(m->l);
    int rc = ef_domain_check_periods(dom, cut, m->l, err);
    if (rc) return rc;
    size_t nghost = ef_domain_ghosts(dom, ef_domain_ghost_spacing(m->l), NULL);
    grid g = { .x0 = box[0] - cut, .y0 = box[2] - cut, .hx = cut, .hy = cut };
    g.nx = (long)((box[1] - box[0] + 2 * cut) / cut) + 1;
    g.ny = (long)((box[3] - box[2] + 2 * cut) / cut) + 1;
    ef_domain_periods(dom, g.L);
    /* a periodic direction: the period in floor(L / cut) >= 3 cells */
    if (g.L[0] > 0) g.nx = (long)floor(g.L[0] / cut), g.x0 = box[0], g.hx = g.L[0] / (double)g.nx;
    if (g.L[1] > 0) g.ny = (long)floor(g.L[1] / cut), g.y0 = box[2], g.hy = g.L[1] / (double)g.ny;
    size_t cap = nghost + m->n;
    g.head = malloc((size_t)(g.nx * g.ny) * sizeof *g.head);
    g.next = malloc(cap * sizeof *g.next);
    g.pts = malloc(4 * cap * sizeof *g.pts);
    double *gh = malloc((3 * nghost + 1) * sizeof *gh);
    gsl_rng *r = ef_rng_stream(seed, EF_STREAM_PLACEMENT);
    if (!g.head || !g.next || !g.pts || !gh || !r) {
        rc = ef_err_set(err, EF_ENOMEM, "out of memory placing %zu particles", m->n);
        goto done;
    }
    for (long k = 0; k < g.nx * g.ny; k++) g.head[k] = -1;
    ef_domain_ghosts(dom, ef_domain_ghost_spacing(m->l), gh);
    for (size_t k = 0; k < nghost; k++) grid_add(&g, gh[3 * k], gh[3 * k + 1], gh[3 * k + 2]);

    for (size_t i = 0; i < m->n; i++) {
        int placed = 0;
        for (int t = 0; t < MAX_TRIES && !placed; t++) {
            double x = box[0] + (box[1] - box[0]) * gsl_rng_uniform(r);
            double yy = box[2] + (box[3] - box[2]) * gsl_rng_uniform(r);
            double th = 2.0 * M_PI * gsl_rng_uniform(r);
            if (!ef_domain_contains(dom, x, yy) || grid_overlaps(&g, &shape, x, yy, th)) continue;
            grid_add(&g, x, yy, th);
            double *p = y + EF_NSTATE * i;
            p[0] = x, p[1] = yy, p[2] = p[3] = 0.0, p[4] = th, p[5] = 0.0;
            placed = 1;
        }
        if (!placed) {
            double area = ef_domain_area(dom);
            rc = ef_err_set(err, EF_EINPUT,
                            "cannot place particle %zu of %zu without overlap after %d tries; "
                            "the domain is too crowded (area fraction of the particles so far "
                            "%.3f; the support of U, q < 1, covers about 8 ellipse areas, so "
                            "random placement jams near 0.15 to 0.2: give an initial CSV)",
                            i, m->n, MAX_TRIES, (double)i * M_PI * m->l * m->d / 4.0 / area);
            goto done;
        }
    }
done:
    gsl_rng_free(r);
    free(g.head);
    free(g.next);
    free(g.pts);
    free(gh);
    return rc;
}

/* Trim spaces and a trailing CR/LF in place. */
static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    size_t n = strlen(s);
    while (n && (s[n - 1] == '\n' || s[n - 1] == '\r' || s[n - 1] == ' ' || s[n - 1] == '\t'))
        s[--n] = 0;
    return s;
}

int ef_init_read_csv(const char *path, const ef_domain *dom, double **yout, size_t *nout,
                     ef_err *err)
{
    static const char *const cols[EF_NSTATE] = { "x", "y", "vx", "vy", "theta", "omega" };
    FILE *fp = fopen(path, "r");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open initial state: %s", path, strerror(errno));
    char buf[4096];
    int rc = 0;
    size_t n = 0, cap = 64;
    double *y = malloc(cap * EF_NSTATE * sizeof *y);
    long line = 1;
    if (!y) {
        rc = ef_err_set(err, EF_ENOMEM, "out of memory");
        goto done;
    }
    if (!fgets(buf, sizeof buf, fp)) {
        rc = ef_err_set(err, EF_EINPUT, "%s: empty file (expected the header x,y,vx,vy,theta,omega)", path);
        goto done;
    }
    {
        char *h = trim(buf), *tok, *save = NULL;
        int k = 0;
        for (tok = strtok_r(h, ",", &save); tok; tok = strtok_r(NULL, ",", &save), k++)
            if (k >= EF_NSTATE || strcmp(trim(tok), cols[k]) != 0) break;
        if (k != EF_NSTATE || tok) {
            rc = ef_err_set(err, EF_EINPUT, "%s:1: expected the header x,y,vx,vy,theta,omega", path);
            goto done;
        }
    }
    while (fgets(buf, sizeof buf, fp)) {
        line++;
        char *s = trim(buf);
        if (!*s) continue;
        if (n == cap) {
            double *t = realloc(y, 2 * cap * EF_NSTATE * sizeof *y);
            if (!t) {
                rc = ef_err_set(err, EF_ENOMEM, "out of memory");
                goto done;
            }
            y = t, cap *= 2;
        }
        char *p = s;
        for (int k = 0; k < EF_NSTATE; k++) {
            char *end;
            errno = 0;
            double v = strtod(p, &end);
            while (*end == ' ' || *end == '\t') end++;
            int sep_ok = (k < EF_NSTATE - 1) ? *end == ',' : *end == 0;
            if (end != p && k < EF_NSTATE - 1 && *end == 0) {
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: the row has %d of 6 columns (x,y,vx,vy,theta,omega)",
                                path, line, k + 1);
                goto done;
            }
            if (end == p || errno == ERANGE || !isfinite(v) || !sep_ok) {
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d (%s): expected a finite number%s", path, line,
                                k + 1, cols[k], k < EF_NSTATE - 1 ? " followed by ','" : " ending the row (6 columns)");
                goto done;
            }
            y[EF_NSTATE * n + k] = v;
            p = end + 1;
        }
        if (!ef_domain_contains(dom, y[EF_NSTATE * n], y[EF_NSTATE * n + 1])) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: particle at (%g, %g) lies outside the %s domain",
                            path, line, y[EF_NSTATE * n], y[EF_NSTATE * n + 1], ef_domain_kind(dom));
            goto done;
        }
        n++;
    }
    if (ferror(fp)) rc = ef_err_set(err, EF_EIO, "%s: read error", path);
    else if (n == 0) rc = ef_err_set(err, EF_EINPUT, "%s: no particle rows after the header", path);
done:
    fclose(fp);
    if (rc) {
        free(y);
        return rc;
    }
    double *fit = realloc(y, n * EF_NSTATE * sizeof *y); /* the doubling's slack back */
    *yout = fit ? fit : y;
    *nout = n;
    return 0;
}
