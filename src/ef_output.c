/* ef_output — see ef_output.h.  VTK: one PolyData file (.vtp, ASCII) per
 * frame in vtk/, indexed by the ParaView collection particles.pvd.  Each
 * point carries its orientation n = (cos, sin, 0), the minor axis
 * p = (-sin, cos, 0) and the glyph scale (l, d, d), so a Glyph filter
 * oriented by `orientation` and scaled by `scale` draws the ellipses.
 * In a periodic domain frames.csv keeps the unwrapped positions (the
 * distance travelled) and adds each particle's image counts; the VTK
 * points are wrapped into the cell, where ParaView should draw them. */
#include "ef_output.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ef_h5frames.h"

static void clear_stale(ef_output *o);

enum { MAXFILES = 16 };

struct ef_output {
    char dir[1024];
    ef_output_def def;
    int periodic;
    FILE *frames;       /* frames.csv.part, or NULL */
    ef_h5frames *h5;    /* frames.h5.part, or NULL */
    long *image;        /* 2 n image counts for the HDF5 frame */
    long nframes;
    double *times;      /* frame times for the .pvd and .xmf */
    size_t times_cap;
    long *flushed;      /* the frames after which HDF5 was flushed (checkpoints) */
    size_t nflushed;
    size_t nfiles;
    char *files[MAXFILES]; /* committed names */
    FILE *fps[MAXFILES];
};

static const char *const formats[] = { "csv", "hdf5" };

const char *ef_output_format_name(int i)
{
    return i >= 0 && i < (int)(sizeof formats / sizeof formats[0]) ? formats[i] : NULL;
}

void ef_output_frames_path(const char *dir, const char *format, char *buf, size_t size)
{
    snprintf(buf, size, "%s/%s", dir, strcmp(format, "hdf5") ? "frames.csv" : "frames.h5");
}

/* Names this module ever leaves in a directory. */
static const char *const stale[] = {
    "frames.csv", "walls.csv", "walls.vtp", "run.ini", "particles.pvd",
    "frames.partial.csv", "particles.partial.pvd", "run.failed.ini",
    "histogram.csv", "residence.csv", "regions.csv", "profile.csv", "observables.ini",
    "checkpoint.bin", "checkpoint.bin.part",
    "frames.h5", "frames.partial.h5", "frames.h5.part", "frames.h5.resume", "particles.xmf",
    "particles.xmf.part", "particles.pvd.part",
};

static void path_of(const ef_output *o, const char *name, const char *suffix, char *buf,
                    size_t size)
{
    snprintf(buf, size, "%s/%s%s", o->dir, name, suffix);
}

int ef_output_mkdirs(const char *dir)
{
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s", dir);
    for (char *p = tmp + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -1;
        *p = '/';
    }
    if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -1;
    return 0;
}

void ef_output_clear(const char *dir)
{
    ef_output o;
    snprintf(o.dir, sizeof o.dir, "%s", dir);
    clear_stale(&o);
}

static void clear_stale(ef_output *o)
{
    char p[1200];
    for (size_t k = 0; k < sizeof stale / sizeof stale[0]; k++) {
        path_of(o, stale[k], "", p, sizeof p);
        unlink(p);
    }
    path_of(o, "vtk", "", p, sizeof p);
    DIR *d = opendir(p);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strncmp(e->d_name, "frame_", 6) != 0) continue;
        char q[1500];
        snprintf(q, sizeof q, "%s/%s", p, e->d_name);
        unlink(q);
    }
    closedir(d);
}

FILE *ef_output_file(ef_output *o, const char *name, ef_err *err)
{
    char p[1200];
    if (o->nfiles == MAXFILES) {
        ef_err_set(err, EF_EIO, "too many output files");
        return NULL;
    }
    path_of(o, name, ".part", p, sizeof p);
    FILE *fp = fopen(p, "w+"); /* w+: a checkpoint reads frames.csv back */
    if (!fp) {
        ef_err_set(err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
        return NULL;
    }
    o->files[o->nfiles] = strdup(name);
    o->fps[o->nfiles++] = fp;
    return fp;
}

/* The HDF5 frames' working name, and the old one a resume copies from. */
static void h5_paths(const ef_output *o, char *part, char *old, size_t size)
{
    path_of(o, "frames.h5", ".part", part, size);
    path_of(o, "frames.h5", ".resume", old, size);
}

/* o with its directory and definition, nothing opened. */
static ef_output *output_new(const char *dir, const ef_output_def *def, ef_err *err)
{
    ef_output *o = calloc(1, sizeof *o);
    if (o) o->def = *def, o->periodic = def->dom && ef_domain_periods(def->dom, NULL);
    if (o && def->hdf5 && o->periodic && !(o->image = malloc(2 * (def->n ? def->n : 1) * sizeof *o->image)))
        free(o), o = NULL;
    if (!o) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    snprintf(o->dir, sizeof o->dir, "%s", dir);
    return o;
}

static void output_free(ef_output *o)
{
    for (size_t k = 0; k < o->nfiles; k++) free(o->files[k]);
    free(o->times);
    free(o->flushed);
    free(o->image);
    free(o);
}

ef_output *ef_output_open(const char *dir, const ef_output_def *def, ef_err *err)
{
    ef_output *o = output_new(dir, def, err);
    if (!o) return NULL;
    if (ef_output_mkdirs(dir) != 0) {
        ef_err_set(err, EF_EIO, "%s: cannot create the output directory: %s", dir, strerror(errno));
        output_free(o);
        return NULL;
    }
    clear_stale(o);
    if (def->vtk) {
        char p[1200];
        path_of(o, "vtk", "", p, sizeof p);
        if (mkdir(p, 0777) != 0 && errno != EEXIST) {
            ef_err_set(err, EF_EIO, "%s: cannot create: %s", p, strerror(errno));
            output_free(o);
            return NULL;
        }
    }
    if (def->hdf5) {
        char part[1200], old[1200];
        h5_paths(o, part, old, sizeof part);
        o->h5 = ef_h5frames_create(part, def->n, o->periodic, def->level, err);
        if (o->h5 && def->params && ef_h5frames_attrs(o->h5, def->params, def->whole, err))
            ef_h5frames_close(o->h5, &(ef_err){ 0 }), o->h5 = NULL;
    } else if ((o->frames = ef_output_file(o, "frames.csv", err))) {
        fputs(o->periodic ? "t,id,x,y,vx,vy,theta,omega,image_x,image_y\n" : "t,id,x,y,vx,vy,theta,omega\n",
              o->frames);
    }
    if (!o->frames && !o->h5) {
        output_free(o);
        return NULL;
    }
    return o;
}

const char *ef_output_dir(const ef_output *o) { return o->dir; }

static void vtp_points(FILE *fp, size_t n, const double *xyt, size_t stride, size_t th_off,
                       double l, double d, const double *y, const double *omega, const ef_domain *wrap)
{
    fprintf(fp, "<?xml version=\"1.0\"?>\n"
                "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                "<PolyData>\n<Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"%zu\">\n"
                "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
            n, n);
    for (size_t i = 0; i < n; i++) {
        double x = xyt[stride * i], yy = xyt[stride * i + 1];
        if (wrap) ef_domain_wrap(wrap, &x, &yy, NULL);
        fprintf(fp, "%.9g %.9g 0\n", x, yy);
    }
    fputs("</DataArray>\n</Points>\n<Verts>\n"
          "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n", fp);
    for (size_t i = 0; i < n; i++) fprintf(fp, "%zu\n", i);
    fputs("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n", fp);
    for (size_t i = 0; i < n; i++) fprintf(fp, "%zu\n", i + 1);
    fputs("</DataArray>\n</Verts>\n<PointData Vectors=\"orientation\">\n", fp);
    fputs("<DataArray type=\"Float64\" Name=\"orientation\" NumberOfComponents=\"3\" format=\"ascii\">\n", fp);
    for (size_t i = 0; i < n; i++) {
        double th = xyt[stride * i + th_off];
        fprintf(fp, "%.9g %.9g 0\n", cos(th), sin(th));
    }
    fputs("</DataArray>\n<DataArray type=\"Float64\" Name=\"minor_axis\" NumberOfComponents=\"3\" format=\"ascii\">\n", fp);
    for (size_t i = 0; i < n; i++) {
        double th = xyt[stride * i + th_off];
        fprintf(fp, "%.9g %.9g 0\n", -sin(th), cos(th));
    }
    fputs("</DataArray>\n<DataArray type=\"Float64\" Name=\"scale\" NumberOfComponents=\"3\" format=\"ascii\">\n", fp);
    for (size_t i = 0; i < n; i++) fprintf(fp, "%.9g %.9g %.9g\n", l, d, d);
    fputs("</DataArray>\n<DataArray type=\"Float64\" Name=\"theta\" format=\"ascii\">\n", fp);
    for (size_t i = 0; i < n; i++) fprintf(fp, "%.9g\n", xyt[stride * i + th_off]);
    fputs("</DataArray>\n", fp);
    if (y) {
        fputs("<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n", fp);
        for (size_t i = 0; i < n; i++) fprintf(fp, "%zu\n", i);
        fputs("</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n", fp);
        for (size_t i = 0; i < n; i++)
            fprintf(fp, "%.9g %.9g 0\n", y[EF_NSTATE * i + 2], y[EF_NSTATE * i + 3]);
        fputs("</DataArray>\n<DataArray type=\"Float64\" Name=\"omega\" format=\"ascii\">\n", fp);
        for (size_t i = 0; i < n; i++)
            fprintf(fp, "%.9g\n", omega ? omega[i] : y[EF_NSTATE * i + 5]);
        fputs("</DataArray>\n", fp);
    }
    fputs("</PointData>\n</Piece>\n</PolyData>\n</VTKFile>\n", fp);
}

int ef_output_walls(ef_output *o, const double *g, size_t n, double l, double d, ef_err *err)
{
    FILE *fp = ef_output_file(o, "walls.csv", err);
    if (!fp) return err ? err->code : EF_EIO;
    fputs("x,y,theta\n", fp);
    for (size_t k = 0; k < n; k++) fprintf(fp, "%.12g,%.12g,%.12g\n", g[3 * k], g[3 * k + 1], g[3 * k + 2]);
    if (!o->def.vtk) return 0;
    fp = ef_output_file(o, "walls.vtp", err);
    if (!fp) return err ? err->code : EF_EIO;
    vtp_points(fp, n, g, 3, 2, l, d, NULL, NULL, o->periodic ? o->def.dom : NULL);
    return 0;
}

static int csv_frame(ef_output *o, double t, const double *y, const double *omega, size_t n, ef_err *err)
{
    for (size_t i = 0; i < n; i++) {
        const double *p = y + EF_NSTATE * i;
        fprintf(o->frames, "%.12g,%zu,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g", t, i, p[0], p[1],
                p[2], p[3], p[4], omega ? omega[i] : p[5]);
        if (o->periodic) {
            double x = p[0], yy = p[1];
            long image[2];
            ef_domain_wrap(o->def.dom, &x, &yy, image);
            fprintf(o->frames, ",%ld,%ld", image[0], image[1]);
        }
        fputc('\n', o->frames);
    }
    if (ferror(o->frames))
        return ef_err_set(err, EF_EIO, "%s/frames.csv.part: write error", o->dir);
    return 0;
}

static int h5_frame(ef_output *o, double t, const double *y, const double *omega, size_t n, ef_err *err)
{
    if (o->periodic)
        for (size_t i = 0; i < n; i++) {
            double x = y[EF_NSTATE * i], yy = y[EF_NSTATE * i + 1];
            ef_domain_wrap(o->def.dom, &x, &yy, o->image + 2 * i);
        }
    return ef_h5frames_append(o->h5, t, y, omega, o->image, err);
}

int ef_output_frame(ef_output *o, double t, const double *y, const double *omega, size_t n,
                    double l, double d, ef_err *err)
{
    if (n != o->def.n) return ef_err_set(err, EF_EINPUT, "a frame of %zu particles in a run of %zu", n, o->def.n);
    int rc = o->h5 ? h5_frame(o, t, y, omega, n, err) : csv_frame(o, t, y, omega, n, err);
    if (rc) return rc;
    if ((size_t)o->nframes == o->times_cap) {
        size_t cap = o->times_cap ? 2 * o->times_cap : 256;
        double *tt = realloc(o->times, cap * sizeof *tt);
        if (!tt) return ef_err_set(err, EF_ENOMEM, "out of memory");
        o->times = tt, o->times_cap = cap;
    }
    o->times[o->nframes] = t;
    if (o->def.vtk) {
        char p[1200];
        snprintf(p, sizeof p, "%s/vtk/frame_%06ld.vtp", o->dir, o->nframes);
        FILE *fp = fopen(p, "w");
        if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
        vtp_points(fp, n, y, EF_NSTATE, 4, l, d, y, omega, o->periodic ? o->def.dom : NULL);
        int bad = ferror(fp);
        if (fclose(fp) != 0 || bad) return ef_err_set(err, EF_EIO, "%s: write error", p);
    }
    o->nframes++;
    return 0;
}

/* ---- checkpoints -------------------------------------------------------- */

enum { TAIL = 4096 }; /* bytes of frames.csv hashed at a checkpoint */

/* the hash of bytes [len - TAIL, len) of fp (or all of them) */
static int tail_hash(FILE *fp, long len, unsigned long long *h)
{
    unsigned char buf[TAIL];
    long from = len > TAIL ? len - TAIL : 0;
    if (fseek(fp, from, SEEK_SET) != 0) return -1;
    size_t n = (size_t)(len - from);
    if (fread(buf, 1, n, fp) != n) return -1;
    *h = ef_pack_hash(buf, n, EF_PACK_HASH0);
    return 0;
}

int ef_output_save(ef_output *o, ef_pack *b, ef_err *err)
{
    unsigned long long h = 0;
    long len = 0;
    if (o->h5) {
        long *f = realloc(o->flushed, (o->nflushed + 1) * sizeof *f);
        if (!f) return ef_err_set(err, EF_ENOMEM, "out of memory");
        o->flushed = f;
        o->flushed[o->nflushed++] = o->nframes;
        if (ef_h5frames_flush(o->h5, err)) return err->code;
    } else if (fflush(o->frames) != 0 || fsync(fileno(o->frames)) != 0 || (len = ftell(o->frames)) < 0
               || tail_hash(o->frames, len, &h) != 0 || fseek(o->frames, 0, SEEK_END) != 0) {
        return ef_err_set(err, EF_EIO, "%s/frames.csv.part: cannot flush it for a checkpoint: %s", o->dir,
                          strerror(errno));
    }
    ef_pack_put(b, &len, sizeof len);
    ef_pack_put(b, &h, sizeof h);
    ef_pack_put(b, &o->nframes, sizeof o->nframes);
    ef_pack_put(b, o->times, (size_t)o->nframes * sizeof *o->times);
    ef_pack_put_size(b, o->nflushed);
    ef_pack_put(b, o->flushed, o->nflushed * sizeof *o->flushed);
    return 0;
}

/* frames.csv.part reopened and cut back to len bytes whose tail hashes to h */
static int csv_resume(ef_output *o, long len, unsigned long long h, ef_err *err)
{
    char p[1200];
    unsigned long long got;
    path_of(o, "frames.csv", ".part", p, sizeof p);
    FILE *fp = fopen(p, "r+");
    const char *why = NULL;
    if (!fp) why = strerror(errno);
    else if (fseek(fp, 0, SEEK_END) != 0 || ftell(fp) < len) why = "it is shorter than at the checkpoint";
    else if (tail_hash(fp, len, &got) != 0 || got != h) why = "its bytes are not those the checkpoint saw";
    else if (fflush(fp) != 0 || ftruncate(fileno(fp), len) != 0 || fseek(fp, len, SEEK_SET) != 0)
        why = strerror(errno);
    if (why) {
        if (fp) fclose(fp);
        return ef_err_set(err, EF_EINPUT, "%s: cannot resume from it: %s", p, why);
    }
    o->files[0] = strdup("frames.csv");
    o->fps[0] = o->frames = fp;
    o->nfiles = 1;
    return 0;
}

/* frames.h5.part set aside and copied into a new one up to the checkpoint.
 * A resume killed while copying finds the old file already set aside. */
static int h5_resume(ef_output *o, ef_err *err)
{
    char part[1200], old[1200];
    h5_paths(o, part, old, sizeof part);
    if (access(old, F_OK) != 0 && rename(part, old) != 0)
        return ef_err_set(err, EF_EINPUT, "%s: cannot resume from it: %s", part, strerror(errno));
    o->h5 = ef_h5frames_create(part, o->def.n, o->periodic, o->def.level, err);
    if (!o->h5) return err->code;
    int rc = o->def.params ? ef_h5frames_attrs(o->h5, o->def.params, o->def.whole, err) : 0;
    if (!rc) rc = ef_h5frames_copy(o->h5, old, o->nframes, o->times, o->flushed, o->nflushed, err);
    if (rc) {
        ef_h5frames_close(o->h5, &(ef_err){ 0 });
        o->h5 = NULL;
        unlink(part);
        rename(old, part); /* as it was found */
        return rc;
    }
    unlink(old);
    return 0;
}

ef_output *ef_output_resume(const char *dir, const ef_output_def *def, ef_pack *b, ef_err *err)
{
    long len, nframes;
    unsigned long long h;
    ef_pack_get(b, &len, sizeof len);
    ef_pack_get(b, &h, sizeof h);
    ef_pack_get(b, &nframes, sizeof nframes);
    if (b->bad || len < 0 || nframes < 0 || (size_t)nframes > (b->len - b->pos) / sizeof(double)) {
        ef_err_set(err, EF_EINPUT, "%s/checkpoint.bin: the output state does not fit this case", dir);
        return NULL;
    }
    ef_output *o = output_new(dir, def, err);
    if (!o) return NULL;
    o->times = malloc((nframes ? (size_t)nframes : 1) * sizeof *o->times);
    size_t nflushed = 0;
    if (o->times) {
        ef_pack_get(b, o->times, (size_t)nframes * sizeof *o->times);
        ef_pack_get(b, &nflushed, sizeof nflushed);
    }
    if (o->times && !b->bad && nflushed <= (size_t)nframes)
        o->flushed = malloc((nflushed ? nflushed : 1) * sizeof *o->flushed);
    if (!o->flushed) {
        output_free(o);
        ef_err_set(err, b->bad ? EF_EINPUT : EF_ENOMEM, b->bad ? "%s/checkpoint.bin: the output state does not "
                   "fit this case" : "out of memory", dir);
        return NULL;
    }
    ef_pack_get(b, o->flushed, nflushed * sizeof *o->flushed);
    o->nframes = nframes, o->times_cap = (size_t)nframes, o->nflushed = nflushed;
    if (b->bad || (def->hdf5 ? h5_resume(o, err) : csv_resume(o, len, h, err))) {
        if (b->bad) ef_err_set(err, EF_EINPUT, "%s/checkpoint.bin: the output state does not fit this case", dir);
        output_free(o);
        return NULL;
    }
    return o;
}

/* particles.xmf: each frame a Polyvertex grid on hyperslabs of frames.h5,
 * in an XDMF temporal collection (ParaView's Xdmf readers).  Positions are
 * the unwrapped x, y of the frames; z = 0 from a function of x. */
static int write_xmf(ef_output *o, const char *name, ef_err *err)
{
    char p[1200];
    path_of(o, name, "", p, sizeof p);
    FILE *fp = fopen(p, "w");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
    const size_t n = o->def.n;
    const long nf = o->nframes;
    fputs("<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
          "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n", fp);
    static const char *const attr[] = { "vx", "vy", "theta", "omega" };
    for (long k = 0; k < nf; k++) {
        /* frame k of an [nf][n] array: start k 0, stride 1 1, count 1 n */
#define SLAB(name)                                                                                           \
    fprintf(fp, "<DataItem ItemType=\"HyperSlab\" Dimensions=\"%zu\" Type=\"HyperSlab\">\n"                     \
                "<DataItem Dimensions=\"3 2\" Format=\"XML\">%ld 0 1 1 1 %zu</DataItem>\n"                      \
                "<DataItem Dimensions=\"%ld %zu\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"          \
                "frames.h5:/%s</DataItem>\n</DataItem>\n",                                                      \
            n, k, n, nf, n, name)
        fprintf(fp, "<Grid Name=\"frame_%06ld\" GridType=\"Uniform\">\n<Time Value=\"%.17g\"/>\n"
                    "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\" NodesPerElement=\"1\"/>\n"
                    "<Geometry GeometryType=\"X_Y_Z\">\n", k, o->times[k], n);
        SLAB("x");
        SLAB("y");
        fprintf(fp, "<DataItem ItemType=\"Function\" Function=\"0 * $0\" Dimensions=\"%zu\">\n", n);
        SLAB("x");
        fputs("</DataItem>\n</Geometry>\n", fp);
        for (size_t a = 0; a < sizeof attr / sizeof attr[0]; a++) {
            fprintf(fp, "<Attribute Name=\"%s\" AttributeType=\"Scalar\" Center=\"Node\">\n", attr[a]);
            SLAB(attr[a]);
            fputs("</Attribute>\n", fp);
        }
#undef SLAB
        fputs("</Grid>\n", fp);
    }
    fputs("</Grid>\n</Domain>\n</Xdmf>\n", fp);
    int bad = ferror(fp);
    return fclose(fp) == 0 && !bad ? 0 : ef_err_set(err, EF_EIO, "%s: write error", p);
}

static int write_pvd(ef_output *o, const char *name, ef_err *err)
{
    char p[1200];
    path_of(o, name, "", p, sizeof p);
    FILE *fp = fopen(p, "w");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
    fputs("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n", fp);
    for (long k = 0; k < o->nframes; k++)
        fprintf(fp, "<DataSet timestep=\"%.12g\" part=\"0\" file=\"vtk/frame_%06ld.vtp\"/>\n",
                o->times[k], k);
    fputs("</Collection>\n</VTKFile>\n", fp);
    return fclose(fp) == 0 ? 0 : ef_err_set(err, EF_EIO, "%s: write error", p);
}

/* The run's record (run.ini). */
static char *record_text(int ok, const char *reason, void (*record)(FILE *, void *), void *ctx)
{
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    if (!mem) return NULL;
    if (!ok) fprintf(mem, "; THIS RUN FAILED: %s\n", reason ? reason : "unknown reason");
    if (record) record(mem, ctx);
    if (!ok) fprintf(mem, "status = failed\nreason = %s\n", reason ? reason : "");
    else fputs("status = complete\n", mem);
    if (fclose(mem) == 0) return text;
    free(text);
    return NULL;
}

/* from -> to in o's directory (names), rc kept if set */
static int rename_in(ef_output *o, const char *from_name, const char *to_name, int rc, ef_err *err)
{
    char from[1200], to[1200];
    path_of(o, from_name, "", from, sizeof from);
    path_of(o, to_name, "", to, sizeof to);
    if (rename(from, to) != 0 && !rc) rc = ef_err_set(err, EF_EIO, "%s: cannot rename: %s", from, strerror(errno));
    return rc;
}

int ef_output_close(ef_output *o, int ok, const char *reason, void (*record)(FILE *, void *),
                    void *ctx, ef_err *err)
{
    int rc = 0;
    char from[1200], to[1200];
    for (size_t k = 0; k < o->nfiles; k++)
        if (fclose(o->fps[k]) != 0 && !rc)
            rc = ef_err_set(err, EF_EIO, "%s/%s.part: write error", o->dir, o->files[k]);
    if (o->h5) {
        ef_err herr = { 0 };
        if (ef_h5frames_close(o->h5, &herr) && !rc) rc = ef_err_set(err, herr.code, "%s", herr.msg);
    }
    /* the series' indexes, still under .part: whether the run is complete
     * is decided only when everything it leaves is written */
    if (ok && !rc && o->def.vtk) rc = write_pvd(o, "particles.pvd.part", err);
    if (ok && !rc && o->def.hdf5) rc = write_xmf(o, "particles.xmf.part", err);
    if (ok && rc) ok = 0, reason = err->msg;
    /* every other file first, the frames last: a rename that fails leaves
     * the frames under their partial name */
    for (size_t k = 0; k < o->nfiles; k++) {
        if (!strcmp(o->files[k], "frames.csv")) continue;
        snprintf(from, sizeof from, "%s.part", o->files[k]);
        rc = rename_in(o, from, o->files[k], rc, err);
    }
    if (ok && o->def.vtk) rc = rename_in(o, "particles.pvd.part", "particles.pvd", rc, err);
    if (ok && o->def.hdf5) rc = rename_in(o, "particles.xmf.part", "particles.xmf", rc, err);
    if (ok && rc) ok = 0, reason = err->msg;
    if (!ok && o->def.vtk) { /* (a final one is this run's: open cleared earlier ones) */
        path_of(o, "particles.pvd", ".part", from, sizeof from);
        unlink(from);
        path_of(o, "particles.pvd", "", from, sizeof from);
        unlink(from);
        int prc = write_pvd(o, "particles.partial.pvd", err);
        if (!rc) rc = prc;
    }
    if (!ok) { /* an index of a run that did not complete must not stand */
        path_of(o, "particles.xmf", ".part", from, sizeof from);
        unlink(from);
    }
    if (o->frames) rc = rename_in(o, "frames.csv.part", ok ? "frames.csv" : "frames.partial.csv", rc, err);
    if (o->h5) rc = rename_in(o, "frames.h5.part", ok ? "frames.h5" : "frames.partial.h5", rc, err);
    if (ok && rc) ok = 0, reason = err->msg; /* (the frames' own rename failed: they are still .part) */
    char *text = record_text(ok, reason, record, ctx);
    path_of(o, ok ? "run.ini" : "run.failed.ini", ".part", from, sizeof from);
    path_of(o, ok ? "run.ini" : "run.failed.ini", "", to, sizeof to);
    int recorded = 0;
    FILE *fp = text ? fopen(from, "w") : NULL;
    if (fp) {
        fputs(text, fp);
        int bad = ferror(fp);
        recorded = fclose(fp) == 0 && !bad && rename(from, to) == 0;
    }
    if (!recorded && !rc) rc = ef_err_set(err, EF_EIO, "%s: cannot write the run record", to);
    free(text);
    output_free(o);
    return rc;
}
