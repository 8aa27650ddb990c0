/* ef_h5frames — see ef_h5frames.h.  HDF5 1.10's C API; the library's own
 * error stack is silenced and its innermost message is put into ours. */
#include "ef_h5frames.h"

#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { NSTATE = 6, NCOL = 8, CHUNK = 65536 };

static const char *const colname[NCOL] = { "x", "y", "vx", "vy", "theta", "omega", "image_x", "image_y" };

struct ef_h5frames {
    char path[1024];
    hid_t file, t, col[NCOL];
    size_t n;
    int ncol; /* 6, or 8 with the image arrays */
    long frames;
    double *buf; /* one column of a frame */
    long long *ibuf;
};

/* ---- errors ------------------------------------------------------------- */

static herr_t innermost(unsigned k, const H5E_error2_t *e, void *out)
{
    (void)k; /* walked downward, from the API call inward: the last entry is where it failed */
    if (e->desc && e->desc[0]) snprintf(out, 256, "%s", e->desc);
    return 0;
}

/* Our error for what HDF5 refused; the library's message appended. */
static int h5_fail(ef_err *err, const char *path, const char *what)
{
    char msg[256] = "";
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, innermost, msg);
    H5Eclear2(H5E_DEFAULT);
    return ef_err_set(err, EF_EIO, "%s: %s%s%s", path, what, msg[0] ? ": HDF5 says " : "", msg);
}

static void quiet(void) { H5Eset_auto2(H5E_DEFAULT, NULL, NULL); }

/* ---- writing ------------------------------------------------------------ */

static void free_h(ef_h5frames *h)
{
    for (int c = 0; c < NCOL; c++)
        if (h->col[c] > 0) H5Dclose(h->col[c]);
    if (h->t > 0) H5Dclose(h->t);
    if (h->file > 0) H5Fclose(h->file);
    free(h->buf);
    free(h->ibuf);
    free(h);
}

static int scalar_attr(hid_t obj, const char *name, hid_t type, const void *v)
{
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, name, type, s, H5P_DEFAULT, H5P_DEFAULT);
    herr_t w = a < 0 ? -1 : H5Awrite(a, type, v);
    if (a >= 0) H5Aclose(a);
    H5Sclose(s);
    return w < 0 ? -1 : 0;
}

static int string_attr(hid_t obj, const char *name, const char *v)
{
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8); /* h5py gives a str, not bytes */
    int rc = scalar_attr(obj, name, type, &v);
    H5Tclose(type);
    return rc;
}

ef_h5frames *ef_h5frames_create(const char *path, size_t n, int periodic, int level, ef_err *err)
{
    quiet();
    ef_h5frames *h = calloc(1, sizeof *h);
    if (!h || !(h->buf = malloc((n ? n : 1) * sizeof *h->buf))
        || (periodic && !(h->ibuf = malloc((n ? n : 1) * sizeof *h->ibuf)))) {
        if (h) free(h->buf), free(h);
        ef_err_set(err, EF_ENOMEM, "out of memory for the HDF5 frames");
        return NULL;
    }
    snprintf(h->path, sizeof h->path, "%s", path);
    h->n = n, h->ncol = periodic ? NCOL : NSTATE;
    hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_obj_track_times(fcpl, 0); /* the root group: no time stamp */
    h->file = H5Fcreate(path, H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
    H5Pclose(fcpl);
    if (h->file < 0) {
        h5_fail(err, path, "cannot create");
        free_h(h);
        return NULL;
    }
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(dcpl, 0);
    const hsize_t dims[2] = { 0, n }, maxd[2] = { H5S_UNLIMITED, n };
    /* a frame's row in equal chunks of at most CHUNK: the last one is not
     * mostly empty (HDF5 allocates whole chunks) */
    const size_t pieces = n ? (n + CHUNK - 1) / CHUNK : 1;
    const hsize_t chunk[2] = { 1, n ? (n + pieces - 1) / pieces : 1 };
    int bad = 0;
    /* t: one chunk of 1024 frames holds 8 KB */
    const hsize_t tchunk = 1024;
    hid_t tdcpl = H5Pcopy(dcpl);
    bad |= H5Pset_chunk(tdcpl, 1, &tchunk) < 0;
    hid_t ts = H5Screate_simple(1, dims, maxd);
    bad |= (h->t = H5Dcreate2(h->file, "t", H5T_IEEE_F64LE, ts, H5P_DEFAULT, tdcpl, H5P_DEFAULT)) < 0;
    H5Sclose(ts);
    H5Pclose(tdcpl);
    bad |= H5Pset_chunk(dcpl, 2, chunk) < 0;
    if (level > 0) bad |= H5Pset_shuffle(dcpl) < 0 || H5Pset_deflate(dcpl, (unsigned)level) < 0;
    hid_t s = H5Screate_simple(2, dims, maxd);
    for (int c = 0; c < h->ncol && !bad; c++)
        bad |= (h->col[c] = H5Dcreate2(h->file, colname[c], c < NSTATE ? H5T_IEEE_F64LE : H5T_STD_I64LE, s,
                                       H5P_DEFAULT, dcpl, H5P_DEFAULT)) < 0;
    H5Sclose(s);
    H5Pclose(dcpl);
    const unsigned long long np = n;
    bad = bad || string_attr(h->file, "format", "ellipflow frames 1")
          || scalar_attr(h->file, "particles", H5T_NATIVE_ULLONG, &np);
    if (bad) {
        h5_fail(err, path, "cannot lay out the frame arrays");
        free_h(h);
        return NULL;
    }
    return h;
}

/* Frame k of dataset d (rank 1: one number; rank 2: a row of n) written
 * from in, or read into out when in is NULL; mtype the numbers' type. */
static int row_io(hid_t d, int rank, hsize_t n, hsize_t k, hid_t mtype, const void *in, void *out)
{
    const hsize_t start[2] = { k, 0 }, count[2] = { 1, n };
    hid_t fs = H5Dget_space(d), ms = H5Screate_simple(1, rank == 1 ? count : count + 1, NULL);
    herr_t r = fs < 0 || ms < 0 || H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ? -1
               : in ? H5Dwrite(d, mtype, ms, fs, H5P_DEFAULT, in)
                    : H5Dread(d, mtype, ms, fs, H5P_DEFAULT, out);
    if (ms >= 0) H5Sclose(ms);
    if (fs >= 0) H5Sclose(fs);
    return r < 0 ? -1 : 0;
}

/* Write buf as frame k of d, extending d to k + 1 frames. */
static int put_row(hid_t d, int rank, hsize_t n, long k, hid_t mtype, const void *buf)
{
    const hsize_t ext[2] = { (hsize_t)k + 1, n };
    return H5Dset_extent(d, ext) < 0 ? -1 : row_io(d, rank, n, (hsize_t)k, mtype, buf, NULL);
}

int ef_h5frames_append(ef_h5frames *h, double t, const double *y, const double *omega, const long *image,
                       ef_err *err)
{
    const size_t n = h->n;
    int bad = put_row(h->t, 1, 1, h->frames, H5T_NATIVE_DOUBLE, &t);
    for (int c = 0; c < NSTATE && !bad; c++) {
        if (c == 5 && omega) memcpy(h->buf, omega, n * sizeof *h->buf);
        else
            for (size_t i = 0; i < n; i++) h->buf[i] = y[NSTATE * i + (size_t)c];
        bad = put_row(h->col[c], 2, n, h->frames, H5T_NATIVE_DOUBLE, h->buf);
    }
    for (int c = NSTATE; c < h->ncol && !bad; c++) {
        for (size_t i = 0; i < n; i++) h->ibuf[i] = image[2 * i + (size_t)(c - NSTATE)];
        bad = put_row(h->col[c], 2, n, h->frames, H5T_NATIVE_LLONG, h->ibuf);
    }
    if (bad) return h5_fail(err, h->path, "cannot write a frame");
    h->frames++;
    return 0;
}

long ef_h5frames_count(const ef_h5frames *h) { return h->frames; }

int ef_h5frames_flush(ef_h5frames *h, ef_err *err)
{
    if (H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) return h5_fail(err, h->path, "cannot flush");
    void *fd = NULL;
    if (H5Fget_vfd_handle(h->file, H5P_DEFAULT, &fd) < 0 || !fd || fsync(*(int *)fd) != 0)
        return ef_err_set(err, EF_EIO, "%s: cannot sync it to the disk: %s", h->path, strerror(errno));
    return 0;
}

/* Attribute name and value from "key = value ; comment" */
static int ini_pair(char *line, char **key, char **val)
{
    char *semi = strchr(line, ';');
    if (semi) *semi = 0;
    char *eq = strchr(line, '=');
    if (!eq) return 0;
    *eq = 0;
    char *k = line, *v = eq + 1, *e;
    while (*k == ' ' || *k == '\t') k++;
    for (e = eq; e > k && (e[-1] == ' ' || e[-1] == '\t'); e--) continue;
    *e = 0;
    while (*v == ' ' || *v == '\t') v++;
    for (e = v + strlen(v); e > v && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\n' || e[-1] == '\r'); e--)
        continue;
    *e = 0;
    *key = k, *val = v;
    return *k != 0;
}

int ef_h5frames_attrs(ef_h5frames *h, const char *ini, int (*whole)(const char *section, const char *key),
                      ef_err *err)
{
    int bad = string_attr(h->file, "case", ini);
    char section[128] = "", line[4096], name[300];
    for (const char *p = ini; *p && !bad;) {
        size_t len = strcspn(p, "\n");
        snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line ? len : sizeof line - 1), p);
        p += len + (p[len] == '\n');
        char *s = line, *key, *val;
        while (*s == ' ' || *s == '\t') s++;
        if (*s == '[') {
            char *close = strchr(s, ']');
            if (close) snprintf(section, sizeof section, "%.*s", (int)(close - s - 1), s + 1);
            if (!strcmp(section, "run")) break; /* what the run measured, not a parameter */
            continue;
        }
        if (*s == ';' || *s == '#' || !ini_pair(s, &key, &val)) continue;
        snprintf(name, sizeof name, "%.127s%s%.160s", section, section[0] ? "." : "", key);
        if (H5Aexists(h->file, name) > 0) H5Adelete(h->file, name); /* a key given twice: the last */
        char *end;
        errno = 0;
        if (whole && whole(section, key) && *val && strspn(val, "0123456789") == strlen(val)) {
            unsigned long long u = strtoull(val, &end, 10);
            if (!errno) {
                bad = scalar_attr(h->file, name, H5T_STD_U64LE, &u);
                continue;
            }
        }
        double x = strtod(val, &end);
        bad = (*val && !*end) ? scalar_attr(h->file, name, H5T_IEEE_F64LE, &x) : string_attr(h->file, name, val);
    }
    return bad ? h5_fail(err, h->path, "cannot write the run's parameters as attributes") : 0;
}

int ef_h5frames_close(ef_h5frames *h, ef_err *err)
{
    int rc = 0;
    for (int c = 0; c < NCOL; c++)
        if (h->col[c] > 0 && H5Dclose(h->col[c]) < 0 && !rc) rc = h5_fail(err, h->path, "cannot close");
    if (h->t > 0 && H5Dclose(h->t) < 0 && !rc) rc = h5_fail(err, h->path, "cannot close");
    if (h->file > 0 && H5Fclose(h->file) < 0 && !rc) rc = h5_fail(err, h->path, "cannot close");
    memset(h->col, 0, sizeof h->col);
    h->t = h->file = 0;
    free_h(h);
    return rc;
}

/* ---- reading ------------------------------------------------------------ */

int ef_h5frames_threadsafe(void)
{
    hbool_t ts = 0;
    return H5is_library_threadsafe(&ts) >= 0 && ts;
}

int ef_h5frames_is_hdf5(const char *path)
{
    quiet();
    return H5Fis_hdf5(path) > 0;
}

typedef struct reader {
    const char *path;
    hid_t file, t, col[NSTATE];
    hsize_t frames, n;
} reader;

static void reader_close(reader *r)
{
    for (int c = 0; c < NSTATE; c++)
        if (r->col[c] > 0) H5Dclose(r->col[c]);
    if (r->t > 0) H5Dclose(r->t);
    if (r->file > 0) H5Fclose(r->file);
}

/* Open path's arrays and check their shapes. */
static int reader_open(reader *r, const char *path, ef_err *err)
{
    quiet();
    memset(r, 0, sizeof *r);
    r->path = path;
    if ((r->file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT)) < 0) return h5_fail(err, path, "cannot open");
    if ((r->t = H5Dopen2(r->file, "t", H5P_DEFAULT)) < 0)
        return h5_fail(err, path, "no array /t: expected the frames of an ellipflow run");
    hid_t s = H5Dget_space(r->t);
    int rank = H5Sget_simple_extent_ndims(s);
    if (rank == 1) H5Sget_simple_extent_dims(s, &r->frames, NULL);
    H5Sclose(s);
    if (rank != 1) return ef_err_set(err, EF_EINPUT, "%s: /t has rank %d, expected 1 (one time a frame)", path, rank);
    for (int c = 0; c < NSTATE; c++) {
        char name[16];
        snprintf(name, sizeof name, "/%s", colname[c]);
        if ((r->col[c] = H5Dopen2(r->file, colname[c], H5P_DEFAULT)) < 0)
            return h5_fail(err, path, c == 0 ? "no array /x" : "an array of x, y, vx, vy, theta, omega is missing");
        hsize_t d[2] = { 0, 0 };
        s = H5Dget_space(r->col[c]);
        rank = H5Sget_simple_extent_ndims(s);
        if (rank == 2) H5Sget_simple_extent_dims(s, d, NULL);
        H5Sclose(s);
        if (c == 0) r->n = d[1];
        if (rank != 2 || d[0] != r->frames || d[1] != r->n)
            return ef_err_set(err, EF_EINPUT, "%s: %s is not %llu frames x %llu particles like /t and /x", path, name,
                              (unsigned long long)r->frames, (unsigned long long)r->n);
    }
    return 0;
}

static int get_row(hid_t d, hsize_t n, hsize_t k, hid_t mtype, void *buf)
{
    return row_io(d, 2, n, k, mtype, NULL, buf);
}

static int get_time(hid_t t, hsize_t k, double *v) { return row_io(t, 1, 1, k, H5T_NATIVE_DOUBLE, NULL, v); }

int ef_h5frames_read(const char *path, size_t n, ef_frames_fn fn, void *ctx, long *frames, size_t *np,
                     ef_err *err)
{
    reader r;
    int rc = reader_open(&r, path, err);
    if (!rc && n && r.n != n)
        rc = ef_err_set(err, EF_EINPUT, "%s: %llu particles a frame, expected %zu (run.ini count)", path,
                        (unsigned long long)r.n, n);
    if (np) *np = (size_t)r.n;
    n = (size_t)r.n;
    double *y = rc ? NULL : malloc(NSTATE * (n ? n : 1) * sizeof *y);
    double *col = rc ? NULL : malloc((n ? n : 1) * sizeof *col);
    if (!rc && (!y || !col)) rc = ef_err_set(err, EF_ENOMEM, "out of memory for %zu particles", n);
    long k = 0;
    for (double tprev = -INFINITY; !rc && (hsize_t)k < r.frames; k++) {
        double t;
        if (get_time(r.t, (hsize_t)k, &t)) {
            rc = h5_fail(err, path, "cannot read /t");
            break;
        }
        if (!isfinite(t) || !(t > tprev)) {
            rc = ef_err_set(err, EF_EINPUT, "%s: /t[%ld] = %g: expected finite times that increase", path, k, t);
            break;
        }
        tprev = t;
        for (int c = 0; c < NSTATE && !rc; c++) {
            if (get_row(r.col[c], n, (hsize_t)k, H5T_NATIVE_DOUBLE, col)) {
                rc = h5_fail(err, path, "cannot read a frame");
                break;
            }
            for (size_t i = 0; i < n && !rc; i++) {
                if (!isfinite(col[i]))
                    rc = ef_err_set(err, EF_EINPUT, "%s: /%s[%ld][%zu] is not a finite number", path, colname[c], k, i);
                y[NSTATE * i + (size_t)c] = col[i];
            }
        }
        if (!rc) rc = fn(ctx, t, y, n, err);
    }
    if (frames) *frames = rc ? k : (long)r.frames;
    free(y);
    free(col);
    reader_close(&r);
    return rc;
}

int ef_h5frames_copy(ef_h5frames *h, const char *from, long nframes, const double *times, const long *flushed,
                     size_t nflushed, ef_err *err)
{
    reader r;
    int rc = reader_open(&r, from, err);
    if (!rc && (r.n != h->n || r.frames < (hsize_t)nframes))
        rc = ef_err_set(err, EF_EINPUT, "%s: %llu frames of %llu particles, expected %ld or more of %zu (the "
                        "checkpoint's)", from, (unsigned long long)r.frames, (unsigned long long)r.n, nframes, h->n);
    hid_t img[2] = { -1, -1 };
    for (int c = 0; c < h->ncol - NSTATE && !rc; c++)
        if ((img[c] = H5Dopen2(r.file, colname[NSTATE + c], H5P_DEFAULT)) < 0)
            rc = h5_fail(err, from, "no image arrays: the run's domain is periodic");
    double *y = rc ? NULL : malloc(NSTATE * (h->n ? h->n : 1) * sizeof *y);
    long *image = rc || !h->ibuf ? NULL : malloc(2 * h->n * sizeof *image);
    if (!rc && (!y || (h->ibuf && !image))) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    size_t f = 0;
    for (long k = 0; k < nframes && !rc; k++) {
        double t;
        int bad = get_time(r.t, (hsize_t)k, &t);
        for (int c = 0; c < NSTATE && !bad; c++) {
            bad = get_row(r.col[c], h->n, (hsize_t)k, H5T_NATIVE_DOUBLE, h->buf);
            for (size_t i = 0; i < h->n; i++) y[NSTATE * i + (size_t)c] = h->buf[i];
        }
        for (int c = 0; c < h->ncol - NSTATE && !bad; c++) {
            bad = get_row(img[c], h->n, (hsize_t)k, H5T_NATIVE_LLONG, h->ibuf);
            for (size_t i = 0; i < h->n; i++) image[2 * i + (size_t)c] = (long)h->ibuf[i];
        }
        if (bad) {
            rc = h5_fail(err, from, "cannot read the frames before the checkpoint back");
            break;
        }
        if (memcmp(&t, &times[k], sizeof t)) {
            rc = ef_err_set(err, EF_EINPUT, "%s: frame %ld is at t = %.17g s, the checkpoint's at %.17g s: these are "
                            "not the frames the checkpoint saw", from, k, t, times[k]);
            break;
        }
        rc = ef_h5frames_append(h, t, y, NULL, image, err);
        while (!rc && f < nflushed && flushed[f] == k + 1) f++, rc = ef_h5frames_flush(h, err);
    }
    for (int c = 0; c < 2; c++)
        if (img[c] >= 0) H5Dclose(img[c]);
    free(y);
    free(image);
    reader_close(&r);
    return rc;
}
