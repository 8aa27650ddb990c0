/* ef_sweep — see ef_sweep.h.  A point is a task of ef_mpi_tasks: it builds
 * its case from the file, the --set list and its grid values (in that
 * order, so a grid key overrides a --set of it), and runs it with ef_run
 * on one thread.  Its status and reason travel to every rank; rank 0 reads
 * the observables from the points' folders (one file system, as MPI runs
 * that write outputs assume) and writes the summary. */
#include "ef_sweep.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ef_case.h"
#include "ef_h5frames.h"
#include "ef_mpi.h"
#include "ef_output.h"
#include "ef_run.h"

enum { REASON = 200, NOBS = 64 };
enum { NOT_RUN = 0, COMPLETE = 1, FAILED = 2 };

typedef struct axis {
    char key[256]; /* section.key */
    int n;
    char *v[EF_SWEEP_MAXVALUES];
    char *buf;
} axis;

typedef struct result {
    int status;
    char reason[REASON];
} result;

typedef struct sweep {
    const ef_sweep_opts *o;
    axis ax[EF_SWEEP_MAXAXES];
    int naxes;
    long npoints;
    char dir[EF_PATH_MAX + 16];
    result *res;
} sweep;

/* the value of axis a at point p (the last axis varies fastest) */
static const char *value_at(const sweep *s, long p, int a)
{
    long stride = 1;
    for (int b = s->naxes - 1; b > a; b--) stride *= s->ax[b].n;
    return s->ax[a].v[(p / stride) % s->ax[a].n];
}

static void point_dir(const sweep *s, long p, char *buf, size_t size)
{
    snprintf(buf, size, "%.1000s/point_%04ld", s->dir, p);
}

/* point p's case: the file, the --set list, then its grid values */
static int point_case(const sweep *s, long p, ef_case *c, ef_err *err)
{
    int rc = ef_case_init(c, err);
    if (!rc) rc = ef_case_read(c, s->o->case_path, err);
    for (int k = 0; k < s->o->nset && !rc; k++) rc = ef_case_set(c, s->o->sets[k], k + 1, err);
    for (int a = 0; a < s->naxes && !rc; a++) {
        char asg[600];
        snprintf(asg, sizeof asg, "%s=%s", s->ax[a].key, value_at(s, p, a));
        rc = ef_case_set(c, asg, s->o->nset + a + 1, err);
    }
    return rc;
}

/* point p's case as text (ef_case_write): what its folder's point.ini
 * holds, so that a later sweep knows which parameters the folder ran */
static char *point_text(const sweep *s, long p, ef_err *err)
{
    ef_case c;
    char *text = NULL;
    size_t len = 0;
    int rc = point_case(s, p, &c, err);
    FILE *fp = rc ? NULL : open_memstream(&text, &len);
    if (fp) {
        ef_case_write(&c, fp);
        if (fclose(fp) != 0) free(text), text = NULL;
    }
    if (!rc && !text) ef_err_set(err, EF_ENOMEM, "out of memory");
    ef_case_fini(&c);
    return text;
}

/* 1 if path holds exactly text */
static int holds(const char *path, const char *text)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return 0;
    size_t n = strlen(text), got = 0;
    char buf[4096];
    int same = 1;
    for (size_t k; same && (k = fread(buf, 1, sizeof buf, fp)) > 0; got += k)
        same = got + k <= n && !memcmp(buf, text + got, k);
    fclose(fp);
    return same && got == n;
}

/* Is point p done by an earlier sweep (a finished run)?  0: no; 1: yes,
 * with these parameters; -1 (an error): a run of other parameters. */
static int done_before(const sweep *s, long p, ef_err *err)
{
    char d[EF_PATH_MAX + 32], f[EF_PATH_MAX + 64];
    point_dir(s, p, d, sizeof d);
    snprintf(f, sizeof f, "%s/run.ini", d);
    int finished = access(f, F_OK) == 0;
    snprintf(f, sizeof f, "%s/run.failed.ini", d);
    finished |= access(f, F_OK) == 0;
    if (!finished) return 0;
    char *text = point_text(s, p, err);
    if (!text) return -1;
    snprintf(f, sizeof f, "%s/point.ini", d);
    int same = holds(f, text);
    free(text);
    if (same) return 1;
    ef_err_set(err, EF_EINPUT, "%s holds a finished run of other parameters than this sweep's point %ld (its point.ini "
               "differs or is missing): sweep into another --out, or remove the folder", d, p);
    return -1;
}

/* "reason = ..." of a failed run's record */
static void failed_reason(const char *path, char *reason)
{
    FILE *fp = fopen(path, "r");
    char line[4096];
    snprintf(reason, REASON, "(no reason recorded)");
    while (fp && fgets(line, sizeof line, fp))
        if (!strncmp(line, "reason = ", 9)) {
            line[strcspn(line, "\n")] = 0;
            snprintf(reason, REASON, "%.199s", line + 9);
        }
    if (fp) fclose(fp);
}

/* paths under the sweep's folder made relative to it, so that sweep.csv
 * does not depend on where the sweep ran */
static void relative(const sweep *s, char *reason)
{
    const size_t n = strlen(s->dir);
    for (char *at; (at = strstr(reason, s->dir)) && at[n] == '/';) memmove(at, at + n + 1, strlen(at + n + 1) + 1);
}

static void run_point(void *ctx, int t)
{
    sweep *s = ctx;
    result *r = &s->res[t];
    char d[EF_PATH_MAX + 32], f[EF_PATH_MAX + 64];
    point_dir(s, t, d, sizeof d);
    ef_err err = { 0 };
    if (done_before(s, t, &err) == 1) { /* (a mismatch was refused before any point ran) */
        snprintf(f, sizeof f, "%s/run.ini", d);
        r->status = access(f, F_OK) == 0 ? COMPLETE : FAILED;
        snprintf(f, sizeof f, "%s/run.failed.ini", d);
        if (r->status == FAILED) failed_reason(f, r->reason), relative(s, r->reason);
        return;
    }
    snprintf(f, sizeof f, "%s/run.failed.ini", d);
    /* the parameters first, so that a later sweep can tell this folder's */
    char *text = point_text(s, t, &err), p[EF_PATH_MAX + 64];
    snprintf(p, sizeof p, "%s/point.ini", d);
    FILE *fp = text && ef_output_mkdirs(d) == 0 ? fopen(p, "w") : NULL;
    int rc = !fp || fputs(text, fp) < 0;
    if (fp && fclose(fp) != 0) rc = 1;
    free(text);
    if (rc && !err.msg[0]) ef_err_set(&err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
    ef_case c;
    if (!rc) rc = point_case(s, t, &c, &err);
    else ef_case_init(&c, &(ef_err){ 0 });
    if (!rc) {
        const ef_run_opts ro = { d, 1, 1, 0 };
        rc = ef_run(&c, &ro, &err);
    }
    ef_case_fini(&c);
    r->status = rc ? FAILED : COMPLETE;
    if (!rc) return;
    /* the reason as a later sweep will read it back: the run's record's */
    if (access(f, F_OK) == 0) failed_reason(f, r->reason);
    else snprintf(r->reason, REASON, "%.199s", err.msg);
    relative(s, r->reason);
}

static void put_result(void *ctx, int t, void *bytes) { memcpy(bytes, &((sweep *)ctx)->res[t], sizeof(result)); }
static void get_result(void *ctx, int t, const void *bytes) { memcpy(&((sweep *)ctx)->res[t], bytes, sizeof(result)); }

/* "key = value" lines of path's [observables] section */
static int observables(const char *path, char keys[NOBS][64], char vals[NOBS][64])
{
    FILE *fp = fopen(path, "r");
    char line[1024];
    int n = 0;
    while (fp && fgets(line, sizeof line, fp) && n < NOBS) {
        char k[64], v[64];
        if (line[0] == ';' || line[0] == '[' || sscanf(line, "%63s = %63s", k, v) != 2) continue;
        snprintf(keys[n], 64, "%s", k), snprintf(vals[n], 64, "%s", v);
        n++;
    }
    if (fp) fclose(fp);
    return n;
}

static void csv_text(FILE *fp, const char *s)
{
    fputc('"', fp);
    for (; *s; s++) fputc(*s == '"' ? '\'' : *s, fp);
    fputc('"', fp);
}

static int write_summary(const sweep *s, long *complete, long *failed, ef_err *err)
{
    char p[EF_PATH_MAX + 64], q[EF_PATH_MAX + 64], d[EF_PATH_MAX + 32];
    char hkeys[NOBS][64], keys[NOBS][64], vals[NOBS][64];
    int nh = 0;
    *complete = *failed = 0;
    for (long t = 0; t < s->npoints && !nh; t++)
        if (s->res[t].status == COMPLETE) {
            point_dir(s, t, d, sizeof d);
            snprintf(p, sizeof p, "%s/observables.ini", d);
            nh = observables(p, hkeys, vals);
        }
    snprintf(p, sizeof p, "%s/sweep.csv.part", s->dir);
    FILE *fp = fopen(p, "w");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
    fputs("point", fp);
    for (int a = 0; a < s->naxes; a++) fprintf(fp, ",%s", s->ax[a].key);
    fputs(",status", fp);
    for (int k = 0; k < nh; k++) fprintf(fp, ",%s", hkeys[k]);
    fputs(",reason\n", fp);
    for (long t = 0; t < s->npoints; t++) {
        const result *r = &s->res[t];
        fprintf(fp, "%ld", t);
        for (int a = 0; a < s->naxes; a++) fprintf(fp, ",%s", value_at(s, t, a));
        fprintf(fp, ",%s", r->status == COMPLETE ? "complete" : "failed");
        int n = 0;
        if (r->status == COMPLETE) {
            point_dir(s, t, d, sizeof d);
            snprintf(q, sizeof q, "%s/observables.ini", d);
            n = observables(q, keys, vals);
        }
        for (int k = 0; k < nh; k++) { /* by name: a missing key is an empty field */
            int j = 0;
            while (j < n && strcmp(keys[j], hkeys[k])) j++;
            fprintf(fp, ",%s", j < n ? vals[j] : "");
        }
        fputc(',', fp);
        if (r->status != COMPLETE) csv_text(fp, r->reason);
        fputc('\n', fp);
        *complete += r->status == COMPLETE, *failed += r->status != COMPLETE;
    }
    int bad = ferror(fp);
    if ((fclose(fp) != 0) | bad) return ef_err_set(err, EF_EIO, "%s: write error", p);
    snprintf(q, sizeof q, "%s/sweep.ini.part", s->dir);
    if (!(fp = fopen(q, "w"))) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", q, strerror(errno));
    fprintf(fp, "; ellipflow sweep record: the case at every combination of the grid's values\n[sweep]\n"
                "case = %s\n", s->o->case_path);
    for (int k = 0; k < s->o->nset; k++) fprintf(fp, "set = %s\n", s->o->sets[k]);
    for (int a = 0; a < s->naxes; a++) fprintf(fp, "grid = %s\n", s->o->grids[a]);
    fprintf(fp, "points = %ld\ncomplete = %ld\nfailed = %ld\n; the points were shared by this many MPI ranks\n"
                "mpi_ranks = %d\n", s->npoints, *complete, *failed, ef_mpi_size());
    bad = ferror(fp);
    if ((fclose(fp) != 0) | bad) return ef_err_set(err, EF_EIO, "%s: write error", q);
    char to[EF_PATH_MAX + 64];
    snprintf(to, sizeof to, "%s/sweep.csv", s->dir);
    if (rename(p, to) != 0) return ef_err_set(err, EF_EIO, "%s: cannot rename: %s", p, strerror(errno));
    snprintf(to, sizeof to, "%s/sweep.ini", s->dir);
    if (rename(q, to) != 0) return ef_err_set(err, EF_EIO, "%s: cannot rename: %s", q, strerror(errno));
    return 0;
}

/* "section.key=v1,v2,..." into an axis */
static int parse_axis(const char *g, axis *a, ef_err *err)
{
    const char *eq = strchr(g, '=');
    if (!eq || eq == g || !eq[1])
        return ef_err_set(err, EF_EINPUT, "--set-grid '%s': expected section.key=v1,v2,...", g);
    snprintf(a->key, sizeof a->key, "%.*s", (int)(eq - g), g);
    if (!(a->buf = strdup(eq + 1))) return ef_err_set(err, EF_ENOMEM, "out of memory");
    a->n = 0;
    for (char *save = NULL, *v = strtok_r(a->buf, ",", &save); v; v = strtok_r(NULL, ",", &save)) {
        while (*v == ' ') v++;
        if (!*v) continue;
        if (a->n == EF_SWEEP_MAXVALUES)
            return ef_err_set(err, EF_EINPUT, "--set-grid %s: more than %d values", a->key, EF_SWEEP_MAXVALUES);
        a->v[a->n++] = v;
    }
    return a->n ? 0 : ef_err_set(err, EF_EINPUT, "--set-grid %s: no values", a->key);
}

int ef_sweep(const ef_sweep_opts *o, ef_err *err)
{
    sweep s = { .o = o, .naxes = o->naxes, .npoints = 1 };
    int rc = 0;
    if (o->naxes < 1 || o->naxes > EF_SWEEP_MAXAXES)
        return ef_err_set(err, EF_EINPUT, "sweep needs 1 to %d --set-grid section.key=v1,v2,... (got %d)",
                          EF_SWEEP_MAXAXES, o->naxes);
    for (int a = 0; a < o->naxes && !rc; a++) {
        rc = parse_axis(o->grids[a], &s.ax[a], err);
        for (int b = 0; b < a && !rc; b++)
            if (!strcmp(s.ax[a].key, s.ax[b].key)) rc = ef_err_set(err, EF_EINPUT, "--set-grid %s is given twice", s.ax[a].key);
        if (!rc && (s.npoints *= s.ax[a].n) > 1000000) rc = ef_err_set(err, EF_EINPUT, "the grid has over a million points");
    }
    /* every value of every key checked before anything runs: a bad one names
     * its --set-grid, not a failed point */
    ef_case c;
    int threads = o->threads;
    for (int a = 0; a < s.naxes && !rc; a++)
        for (int k = 0; k < s.ax[a].n && !rc; k++) {
            rc = ef_case_init(&c, err);
            if (!rc) rc = ef_case_read(&c, o->case_path, err);
            for (int j = 0; j < o->nset && !rc; j++) rc = ef_case_set(&c, o->sets[j], j + 1, err);
            if (!rc) {
                char asg[600];
                snprintf(asg, sizeof asg, "%s=%s", s.ax[a].key, s.ax[a].v[k]);
                if ((rc = ef_case_set(&c, asg, o->nset + 1, err)))
                    ef_err_prefix(err, "--set-grid %s (value %d of %d)", s.ax[a].key, k + 1, s.ax[a].n);
                /* an HDF5 library that is not thread-safe: such points one at a time */
                if (!strcmp(c.format, "hdf5") && !ef_h5frames_threadsafe() && threads != 1) {
                    if (!o->quiet) fprintf(stderr, "ellipflow: note: this HDF5 library is not thread-safe: the "
                                                   "points of format = hdf5 run one at a time\n");
                    threads = 1;
                }
                if (a == 0 && k == 0) ef_case_outdir(&c, NULL, s.dir, sizeof s.dir);
            }
            ef_case_fini(&c);
        }
    if (!rc && o->outdir) snprintf(s.dir, sizeof s.dir, "%s", o->outdir);
    else if (!rc) strncat(s.dir, "_sweep", sizeof s.dir - strlen(s.dir) - 1);
    if (!rc && ef_output_mkdirs(s.dir) != 0)
        rc = ef_err_set(err, EF_EIO, "%s: cannot create the sweep's directory: %s", s.dir, strerror(errno));
    if (!rc && !(s.res = calloc((size_t)s.npoints, sizeof *s.res))) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    /* an earlier summary must not pass for this sweep's; an earlier point
     * is reused only if it ran these parameters */
    for (long p = 0; p < s.npoints && !rc; p++)
        if (done_before(&s, p, err) < 0) rc = err->code;
    char old[EF_PATH_MAX + 64];
    for (int k = 0; k < 2 && !rc; k++) {
        snprintf(old, sizeof old, "%s/sweep.%s", s.dir, k ? "ini" : "csv");
        unlink(old);
    }
    if (!rc) {
        const ef_mpi_job job = { (int)s.npoints, threads, run_point, sizeof(result), put_result, get_result, &s, NULL };
        char why[256] = "";
        if (ef_mpi_tasks(&job, why, sizeof why)) rc = ef_err_set(err, EF_ESOLVER, "sweep: %s", why);
    }
    long complete = 0, failed = 0;
    if (!rc && ef_mpi_rank() == 0) {
        rc = write_summary(&s, &complete, &failed, err);
        if (!rc && !o->quiet)
            printf("sweep: %ld points, %ld complete, %ld failed; wrote %s/sweep.csv\n", s.npoints, complete, failed,
                   s.dir);
    }
    free(s.res);
    for (int a = 0; a < s.naxes; a++) free(s.ax[a].buf);
    return rc;
}
