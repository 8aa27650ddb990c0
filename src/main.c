/* ellipflow — command line.  Each command reads as its story: read the
 * case, set up, run, report; errors come back as ef_err and are printed
 * here, in one place. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "ef_analyze.h"
#include "ef_camera.h"
#include "ef_case.h"
#include "ef_err.h"
#include "ef_film.h"
#include "ef_fit.h"
#include "ef_flowinfo.h"
#include "ef_output.h"
#include "ef_params.h"
#include "ef_kinetic.h"
#include "ef_pool.h"
#include "ef_mpi.h"
#include "ef_run.h"
#include "ef_sweep.h"
#include "ef_verify.h"
#include "ef_version.h"

enum { EXIT_INPUT = 2 };

static void usage(FILE *fp)
{
    fprintf(fp,
            "ellipflow %s: ellipsoidal particles carried by a fluid flow\n\n"
            "usage:\n"
            "  ellipflow run CASE.ini [--set section.key=value]... [--out DIR] [--threads N] [--quiet]\n"
            "  ellipflow resume DIR [--threads N] [--quiet]   (a run from its checkpoint)\n"
            "  ellipflow params CASE.ini [--set section.key=value]... [--quiet]\n"
            "  ellipflow kinetic CASE.ini [--set ...] [--out DIR] [--threads N] [--quiet]   (the many-particle limit)\n"
            "  ellipflow analyze DIR [--reference FILE] [--quiet]   (observables from DIR/frames.csv)\n"
            "  ellipflow fit CASE.ini --reference FILE [--set ...] [--out DIR] [--threads N] [--quiet]\n"
            "  ellipflow sweep CASE.ini --set-grid section.key=v1,v2,... [--set-grid ...] [--out DIR] [--threads N]\n"
            "  ellipflow flow-info CASE.ini [--sample FILE.csv [--spacing CM]] [--set ...] [--quiet]\n"
            "  ellipflow verify [NAME] [--quiet]   (NAME: one of the studies; none runs them all)\n"
            "  ellipflow render RUNDIR --camera CAMERA.ini [--out DIR] [--quiet]   (film a run)\n"
            "  ellipflow detect SOURCE --camera CAMERA.ini [--case CASE.ini] [--out DIR] [--quiet]\n"
            "  ellipflow track DETECTIONS.csv... [--max-speed CM_PER_S] [--memory FRAMES] [--out DIR] [--quiet]\n"
            "  ellipflow film-check RUNDIR --detections FILE [--tracks FILE]   (a film against its run)\n"
            "  ellipflow COMMAND --help     (run --help lists every case key)\n"
            "  ellipflow --version\n"
            "--quiet: nothing on stdout and no notes or warnings; errors still go to stderr, and\n"
            "the exit status says how it went (params --quiet checks a case; verify --quiet, the studies)\n",
            EF_VERSION);
}

static int fail(const ef_err *err)
{
    fprintf(stderr, "ellipflow: %s\n", err->msg);
    return err->code == EF_EINPUT ? EXIT_INPUT : EXIT_FAILURE;
}

/* Over ranks, a point every rank of a run passes with its outcome rc: 1
 * to go on.  Else 0 with *code the exit code: a failure every rank met
 * (the case, the folder) is reported by rank 0 alone, one rank's own by
 * that rank, and main then stops the job; the others return quietly. */
static int all_well(int rc, const ef_err *err, int *code)
{
    int report = 1;
    *code = 0;
    if (ef_mpi_all_well(rc, &report)) return 1;
    if (report) *code = fail(err);
    return 0;
}

/* 1 if the command asks for its help; over MPI ranks rank 0 prints it
 * (stdout closed on the others: their help goes nowhere) */
static int has_help(int argc, char **argv)
{
    for (int i = 2; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            if (ef_mpi_rank() != 0 && !freopen("/dev/null", "w", stdout)) return 1;
            return 1;
        }
    return 0;
}

/* Parse CASE.ini [--set ...] [--out DIR] [--quiet] [--reference F] [--threads N]
 * into c; --reference goes to *fo (fit only), --threads to *threads (the
 * commands that take it: NULL refuses it). */
static int read_case_args_fit(int argc, char **argv, ef_case *c, const char **outdir, int *quiet,
                              ef_fit_opts *fo, int *threads, ef_err *err)
{
    const char *path = NULL;
    int nset = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        if ((fo && !strcmp(a, "--reference")) || (threads && !strcmp(a, "--threads"))) {
            if (i + 1 >= argc) return ef_err_set(err, EF_EINPUT, "%s needs a value", a);
            if (!strcmp(a, "--reference")) fo->reference = argv[++i];
            else if ((*threads = atoi(argv[++i])) < 1)
                return ef_err_set(err, EF_EINPUT, "--threads '%s': expected a whole number >= 1", argv[i]);
        } else if (!strcmp(a, "--set") || !strcmp(a, "--out")) {
            if (i + 1 >= argc) return ef_err_set(err, EF_EINPUT, "%s needs a value", a);
            if (!strcmp(a, "--out") && !outdir)
                return ef_err_set(err, EF_EINPUT, "--out is not an option of '%s'", argv[1]);
            i++;
            if (!strcmp(a, "--out")) *outdir = argv[i];
        } else if (!strcmp(a, "--quiet") && quiet) {
            *quiet = 1;
        } else if (a[0] == '-') {
            return ef_err_set(err, EF_EINPUT, "unknown option '%s' (see 'ellipflow %s --help')", a,
                              argv[1]);
        } else if (path) {
            return ef_err_set(err, EF_EINPUT, "only one case file, got '%s' and '%s'", path, a);
        } else {
            path = a;
        }
    }
    if (!path) return ef_err_set(err, EF_EINPUT, "'%s' needs a case file", argv[1]);
    int rc = ef_case_read(c, path, err);
    if (rc) return rc;
    for (int i = 2; i < argc; i++)
        if (!strcmp(argv[i], "--set")) {
            if ((rc = ef_case_set(c, argv[i + 1], ++nset, err))) return rc;
            i++;
        } else if (!strcmp(argv[i], "--out") || (fo && !strcmp(argv[i], "--reference"))
                   || (threads && !strcmp(argv[i], "--threads"))) {
            i++;
        }
    return 0;
}

static int read_case_args(int argc, char **argv, ef_case *c, const char **outdir, int *quiet,
                          ef_err *err)
{
    return read_case_args_fit(argc, argv, c, outdir, quiet, NULL, NULL, err);
}

static int cmd_fit(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow fit CASE.ini --reference FILE [--set section.key=value]...\n"
               "                     [--out DIR] [--threads N] [--quiet]\n\n"
               "Runs the case on the grid [fit] gammabar x B with [fit] replicas runs per point\n"
               "(replica r seeded from [particles] seed and r, the same r for every point), compares\n"
               "each orientation histogram with the reference (relative L1 error e), and writes\n"
               "DIR/fit.csv (gammabar,B,replicas,e_mean,e_sem,sigma,e_sigma,e_pooled,e_pooled_se,\n"
               "z_best: the replicas' mean error and its s.e., the error of their pooled histogram\n"
               "with a bootstrap s.e., which ranks the points, and the distance from the best in\n"
               "paired standard errors) and DIR/fit.ini (best point, runners-up, the points\n"
               "consistent with the best, a refined estimate from a quadratic surrogate of the\n"
               "histogram with bootstrap errors and a check run, failures).\n"
               "Lists: --set fit.B=\"0, 0.5, 1\".  [fit] reference_runs: the reference's data volume\n"
               "in runs of the case, for its share of the uncertainty (0: the file's, else estimated).\n\n"
               "Reference FILE: a CSV histogram of 18 bins of 10 degrees (a 'count' or 'frequency'\n"
               "column, optional bin_lo_deg) or a list of angles (header angle_deg or angle_rad);\n"
               "a comment line '# sigma = VALUE' gives the measured sigma (rad), '# runs = N' its data\n"
               "volume in runs of the case (as [fit] reference_runs).\n\n"
               "The motion fit (docs/fit.md): with a tracks reference (tracks.csv of 'ellipflow\n"
               "track', film,t,track,x,y,theta, or a run's frames.csv) the runs are also read as a\n"
               "camera reads the film (27 statistics a region of angular velocity, orientation memory,\n"
               "relaxation toward Jeffery's rate, slip: [fit] observables, regions, stride, and\n"
               "angle_error, position_error for the film's camera) and fitted by a\n"
               "synthetic likelihood: the [motion_fit] section of fit.ini, fit_motion.csv,\n"
               "motion_stats.csv.  Any of [fit] gammabar, B, gamma, A, eps0 given as a list is an\n"
               "axis (1 to 4 with two or more values; a single value fixes it); [fit]\n"
               "refine_replicas adds runs at the block around the best.  The reference should be\n"
               "K films of the case's duration (K = film seconds / duration).\n");
        return 0;
    }
    ef_case c;
    ef_err err = { 0 };
    ef_fit_opts fo = { 0 };
    ef_fit_result res = { 0 };
    if (ef_case_init(&c, &err)) return fail(&err);
    int rc = read_case_args_fit(argc, argv, &c, &fo.outdir, &fo.quiet, &fo, &fo.threads, &err);
    /* --quiet: the files only, no report */
    if (!rc) rc = ef_fit(&c, &fo, &res, fo.quiet ? NULL : stdout, &err);
    ef_fit_result_free(&res); /* also after a failed fit */
    ef_case_fini(&c);
    return rc ? fail(&err) : 0;
}

static int cmd_run(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow run CASE.ini [--set section.key=value]... [--out DIR] [--threads N]\n"
               "                     [--quiet]\n\n"
               "Runs the case; writes frames.csv, walls.csv, run.ini, histogram.csv, residence.csv,\n"
               "regions.csv, profile.csv (with walls), observables.ini and (vtk = yes) particles.pvd with vtk/ into DIR\n"
               "(default out/<case name>; see README.md).  --threads N: OpenMP threads inside the run\n"
               "(default: one per online core, fewer while the machine is busy); every output but\n"
               "run.ini's timings is the same bytes whatever the count.  Over MPI ranks, mpirun -np K\n"
               "bin/ellipflow-mpi run CASE.ini: one run, its domain cut into K slabs along x, each\n"
               "rank stepping its own ([solver] kind = baoab; the other kinds integrate the whole\n"
               "state on every rank and share the drift), the same bytes as one process; rank 0\n"
               "writes (docs/scaling.md).  Case file keys:\n");
        ef_case_help(stdout);
        return 0;
    }
    ef_case c;
    ef_err err = { 0 };
    ef_run_opts opts = { NULL, 0, 0, 1 };
    if (ef_case_init(&c, &err)) return fail(&err);
    int rc = read_case_args_fit(argc, argv, &c, &opts.outdir, &opts.quiet, NULL, &opts.threads, &err), code;
    if (!all_well(rc, &err, &code)) {
        /* a refused case must not leave an earlier result looking like its own */
        char dir[EF_PATH_MAX + 8];
        ef_case_outdir(&c, opts.outdir, dir, sizeof dir);
        if (rc && (opts.outdir || c.path[0]) && ef_mpi_rank() == 0) ef_output_clear(dir);
        ef_case_fini(&c);
        return code;
    }
    if (!opts.quiet && ef_mpi_rank() == 0) ef_case_notes(&c, stderr);
    rc = ef_run(&c, &opts, &err);
    ef_case_fini(&c);
    if (rc) return fail(&err);
    return 0;
}

static int cmd_resume(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow resume DIR [--threads N] [--quiet]\n\n"
               "Continues the run whose output folder is DIR from its last checkpoint,\n"
               "DIR/checkpoint.bin (written every [output] checkpoint_every frames), and finishes\n"
               "it with the outputs an uninterrupted run writes, byte for byte (run.ini aside:\n"
               "wall_time_s and threads are this process's, resumed_at_frame says where it took\n"
               "over, the work counters and force_time_s go on from the checkpoint's).  The case comes\n"
               "from the checkpoint.  Refused: a folder whose run completed or failed, or without a\n"
               "checkpoint, a checkpoint from another program version or machine, or a corrupt one.\n"
               "A checkpoint resumes on any number of MPI ranks, whatever number wrote it.\n");
        return 0;
    }
    ef_err err = { 0 };
    ef_run_opts opts = { NULL, 0, 0, 1 };
    const char *dir = NULL;
    int rc = 0, code;
    for (int i = 2; i < argc && !rc; i++) {
        if (!strcmp(argv[i], "--quiet")) opts.quiet = 1;
        else if (!strcmp(argv[i], "--threads")) {
            if (i + 1 >= argc || (opts.threads = atoi(argv[i + 1])) < 1)
                rc = ef_err_set(&err, EF_EINPUT, "--threads '%s': expected a whole number >= 1",
                                i + 1 < argc ? argv[i + 1] : "");
            i++;
        } else if (argv[i][0] == '-') {
            rc = ef_err_set(&err, EF_EINPUT, "unknown option '%s' (see 'ellipflow resume --help')", argv[i]);
        } else if (dir) {
            rc = ef_err_set(&err, EF_EINPUT, "only one folder, got '%s' and '%s'", dir, argv[i]);
        } else dir = argv[i];
    }
    if (!rc && !dir) rc = ef_err_set(&err, EF_EINPUT, "'resume' needs the run's output folder");
    if (!all_well(rc, &err, &code)) return code;
    return ef_run_resume(dir, &opts, &err) ? fail(&err) : 0;
}

static int cmd_kinetic(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow kinetic CASE.ini [--set section.key=value]... [--out DIR] [--threads N] [--quiet]\n\n"
               "The case's many-particle limit: the density of particles of the reduced model (fast\n"
               "relaxation: theta drifts at (gammabar / Gamma) g(theta, grad u) and diffuses at\n"
               "B^2 / (2 Gamma^2), Gamma = gammabar + B^2 / 2; x, y drift at (gamma / Gamma_t) u and diffuse\n"
               "at A^2 / (2 Gamma_t^2), Gamma_t = gamma + A^2 / 2; docs/kinetic.md), integrated by CVODE's\n"
               "BDF with GMRES from the uniform density to [kinetic] t_end or to the steady state.\n"
               "[kinetic] space = none: the orientation density alone, a Fourier series, in the case's\n"
               "linear flow (uniform, shear, extension, rotation).  space = grid: the density in x, y and\n"
               "theta on the case's domain and flow (walls carry no flux; periodic domains wrap), finite\n"
               "volumes of [kinetic] dx and angles; [kinetic] interactions = walls adds the ghosts' potential\n"
               "(a force drifts at F / (m Gamma_t), a torque at T / (I Gamma)), = yes also the pairs' mean\n"
               "field (the density's convolution with U, FFTs over x, y).  Writes\n"
               "kinetic_histogram.csv (the 18 bins of histogram.csv; grid: over the detection region),\n"
               "kinetic_orientation.csv (theta_deg,density), for space = grid kinetic_density.csv (on\n"
               "residence.csv's cells, its 6th column the mass share) and kinetic_density.vtk (ParaView:\n"
               "density, order, director), and kinetic.ini (the case, the reduced model, the solver's\n"
               "statistics, the mass error; none: exact_l1, the L1 distance from the exact steady\n"
               "density) into DIR (default out/<case name>).  --threads N: the grid's threads (default:\n"
               "every core).  The [kinetic] keys are listed by 'ellipflow run --help'.\n");
        return 0;
    }
    ef_case c;
    ef_err err = { 0 };
    const char *outdir = NULL;
    int quiet = 0, threads = 0;
    if (ef_case_init(&c, &err)) return fail(&err);
    int rc = read_case_args_fit(argc, argv, &c, &outdir, &quiet, NULL, &threads, &err);
    if (!rc) rc = ef_kinetic(&c, outdir, threads ? threads : ef_pool_cores(), quiet, &err);
    ef_case_fini(&c);
    return rc ? fail(&err) : 0;
}

static int cmd_sweep(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow sweep CASE.ini --set-grid section.key=v1,v2,... [--set-grid ...]\n"
               "                       [--set section.key=value]... [--out DIR] [--threads N] [--quiet]\n\n"
               "Runs the case at every combination of the --set-grid values (1 to %d keys; the last\n"
               "varies fastest), each point a whole run in DIR/point_NNNN (default DIR:\n"
               "out/<case name>_sweep), N points at a time (each on one thread; 0 or unset: one per\n"
               "core), over MPI ranks with mpirun -np K bin/ellipflow-mpi sweep.  Writes DIR/sweep.csv\n"
               "(point, the grid keys, status complete or failed, the point's observables.ini values,\n"
               "and a failed point's reason) and DIR/sweep.ini.  A failed point is recorded and the\n"
               "rest go on; run again with the same arguments, a sweep skips the points already done\n"
               "(a folder with run.ini or run.failed.ini), so a killed sweep resumes.\n", EF_SWEEP_MAXAXES);
        return 0;
    }
    ef_err err = { 0 };
    char *sets[256], *grids[EF_SWEEP_MAXAXES];
    ef_sweep_opts o = { .sets = sets, .grids = grids };
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--set") || !strcmp(a, "--set-grid") || !strcmp(a, "--out") || !strcmp(a, "--threads")) {
            if (i + 1 >= argc) {
                ef_err_set(&err, EF_EINPUT, "%s needs a value", a);
                return fail(&err);
            }
            char *v = argv[++i];
            if (!strcmp(a, "--out")) o.outdir = v;
            else if (!strcmp(a, "--threads") && (o.threads = atoi(v)) < 1) {
                ef_err_set(&err, EF_EINPUT, "--threads '%s': expected a whole number >= 1", v);
                return fail(&err);
            } else if (!strcmp(a, "--set")) {
                if (o.nset == 256) {
                    ef_err_set(&err, EF_EINPUT, "more than 256 --set options");
                    return fail(&err);
                }
                sets[o.nset++] = v;
            } else if (!strcmp(a, "--set-grid")) {
                if (o.naxes == EF_SWEEP_MAXAXES) {
                    ef_err_set(&err, EF_EINPUT, "more than %d --set-grid keys", EF_SWEEP_MAXAXES);
                    return fail(&err);
                }
                grids[o.naxes++] = v;
            }
        } else if (!strcmp(a, "--quiet")) {
            o.quiet = 1;
        } else if (a[0] == '-') {
            ef_err_set(&err, EF_EINPUT, "unknown option '%s' (see 'ellipflow sweep --help')", a);
            return fail(&err);
        } else if (o.case_path) {
            ef_err_set(&err, EF_EINPUT, "only one case file, got '%s' and '%s'", o.case_path, a);
            return fail(&err);
        } else {
            o.case_path = a;
        }
    }
    if (!o.case_path) {
        ef_err_set(&err, EF_EINPUT, "'sweep' needs a case file");
        return fail(&err);
    }
    return ef_sweep(&o, &err) ? fail(&err) : 0;
}

static int cmd_params(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow params CASE.ini [--set section.key=value]... [--quiet]\n\n"
               "Prints lambda, mass, inertia and the Perrin friction rates that the case's geometry\n"
               "implies, beside the values the case uses and the paper's printed numbers, and the\n"
               "stiffest contact's stability limit.  --quiet prints nothing: the exit status says\n"
               "whether the case's model is valid.\n");
        return 0;
    }
    ef_case c;
    ef_err err = { 0 };
    int quiet = 0;
    if (ef_case_init(&c, &err)) return fail(&err);
    int rc = read_case_args(argc, argv, &c, NULL, &quiet, &err);
    if (!rc) rc = ef_case_resolve_model(&c, &err); /* not the solver's settings: params does not run */
    if (!rc && !quiet) ef_params_print(&c, stdout);
    ef_case_fini(&c);
    return rc ? fail(&err) : 0;
}

static int cmd_analyze(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow analyze DIR [--reference FILE] [--quiet]\n\n"
               "Recomputes the observables (histogram.csv, residence.csv, regions.csv, profile.csv,\n"
               "observables.ini) from DIR/frames.csv and DIR/run.ini; with a reference histogram\n"
               "or angle list, prints the relative L1 error e and e_sigma (--quiet: the files only).\n");
        return 0;
    }
    const char *dir = NULL, *ref = NULL;
    int quiet = 0;
    ef_err err = { 0 };
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--reference") && i + 1 < argc) ref = argv[++i];
        else if (!strcmp(argv[i], "--quiet")) quiet = 1;
        else if (argv[i][0] == '-' || dir) {
            ef_err_set(&err, EF_EINPUT, "unexpected argument '%s' (see 'ellipflow analyze --help')", argv[i]);
            return fail(&err);
        } else dir = argv[i];
    }
    if (!dir) {
        ef_err_set(&err, EF_EINPUT, "'analyze' needs a run directory");
        return fail(&err);
    }
    return ef_analyze(dir, ref, quiet ? NULL : stdout, &err) ? fail(&err) : 0;
}

static int cmd_flowinfo(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow flow-info CASE.ini [--sample FILE.csv [--spacing CM]] [--set ...] [--quiet]\n\n"
               "Checks the case's flow in its domain: largest speed, divergence, speed on the walls,\n"
               "volume flux through cross-sections (for the channel: upper and lower channel, outlet\n"
               "and riser, which balance when the field conserves mass).\n"
               "--sample writes x,y,ux,uy,speed on a grid (default spacing 0.5 cm) for plotting;\n"
               "--quiet prints nothing (the sample file is still written).\n");
        return 0;
    }
    const char *sample = NULL;
    double spacing = 0.5;
    char **rest = malloc((size_t)argc * sizeof *rest);
    int nrest = 0;
    ef_err err = { 0 };
    for (int i = 0; i < argc; i++) {
        if (i >= 2 && !strcmp(argv[i], "--sample") && i + 1 < argc) sample = argv[++i];
        else if (i >= 2 && !strcmp(argv[i], "--spacing") && i + 1 < argc) {
            spacing = atof(argv[++i]);
            if (!(spacing > 0)) {
                free(rest);
                ef_err_set(&err, EF_EINPUT, "--spacing '%s': expected a number > 0 (cm)", argv[i]);
                return fail(&err);
            }
        } else rest[nrest++] = argv[i];
    }
    ef_case c;
    ef_flowinfo fi;
    if (ef_case_init(&c, &err)) {
        free(rest);
        return fail(&err);
    }
    int quiet = 0;
    int rc = read_case_args(nrest, rest, &c, NULL, &quiet, &err);
    if (!rc) rc = ef_flowinfo_run(&c, &fi, sample, spacing, &err);
    if (!rc && !quiet) ef_flowinfo_print(&c, &fi, stdout);
    ef_case_fini(&c);
    free(rest);
    return rc ? fail(&err) : 0;
}

static int cmd_verify(int argc, char **argv)
{
    const char *name = NULL;
    int quiet = 0, bad = 0;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--quiet")) quiet = 1;
        else if (argv[i][0] != '-' && !name) name = argv[i];
        else if (strcmp(argv[i], "--help") && strcmp(argv[i], "-h")) bad = 1;
    }
    if (has_help(argc, argv) || bad) {
        printf("usage: ellipflow verify [NAME] [--quiet]\n\n--quiet prints no table: the exit status says "
               "whether every study passed.\nstudies:\n");
        ef_verify_list(stdout);
        return bad ? EXIT_INPUT : 0;
    }
    ef_err err = { 0 };
    int failed = 0;
    FILE *out = quiet ? fopen("/dev/null", "w") : stdout;
    if (!out) out = stdout;
    int rc = ef_verify_run(name, out, &failed, &err);
    if (out != stdout) fclose(out);
    if (rc) return fail(&err);
    return failed ? EXIT_FAILURE : 0;
}

/* The camera commands' options: each takes a value except --quiet. */
typedef struct film_args {
    const char *pos[64];
    int npos;
    const char *camera, *casefile, *out, *detections, *tracks;
    double max_speed;
    int memory, quiet;
} film_args;

static int film_parse(int argc, char **argv, const char *allowed, film_args *a, ef_err *err)
{
    *a = (film_args){ .max_speed = 0, .memory = 2 };
    for (int i = 2; i < argc; i++) {
        const char *o = argv[i];
        if (o[0] != '-') {
            if (a->npos == 64) return ef_err_set(err, EF_EINPUT, "too many files (at most 64)");
            a->pos[a->npos++] = o;
            continue;
        }
        char word[40];
        snprintf(word, sizeof word, " %s ", o);
        if (!strstr(allowed, word))
            return ef_err_set(err, EF_EINPUT, "unknown option '%s' (see 'ellipflow %s --help')", o, argv[1]);
        if (!strcmp(o, "--quiet")) { a->quiet = 1; continue; }
        if (i + 1 >= argc) return ef_err_set(err, EF_EINPUT, "%s needs a value", o);
        const char *v = argv[++i];
        char *end;
        if (!strcmp(o, "--camera")) a->camera = v;
        else if (!strcmp(o, "--case")) a->casefile = v;
        else if (!strcmp(o, "--out")) a->out = v;
        else if (!strcmp(o, "--detections")) a->detections = v;
        else if (!strcmp(o, "--tracks")) a->tracks = v;
        else if (!strcmp(o, "--max-speed")) {
            a->max_speed = strtod(v, &end);
            if (*end || !(a->max_speed > 0) || !isfinite(a->max_speed))
                return ef_err_set(err, EF_EINPUT, "--max-speed '%s': expected a number > 0 (cm/s)", v);
        } else if (!strcmp(o, "--memory")) {
            long m = strtol(v, &end, 10);
            if (*end || m < 0 || m > 1000) return ef_err_set(err, EF_EINPUT, "--memory '%s': expected 0..1000 frames", v);
            a->memory = (int)m;
        }
    }
    return 0;
}

static int cmd_render(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow render RUNDIR --camera CAMERA.ini [--out DIR] [--quiet]\n\n"
               "Films a run as the camera would: every ellipse of RUNDIR/frames.csv at the camera's\n"
               "times t0 + k / fps rasterised by its exact pixel coverage, the walls (the pixels outside\n"
               "the fluid) opaque, then [render] lighting, blur, exposure and noise. Writes\n"
               "DIR/frames/frame_NNNNN.png, mask.png, camera.ini (ready for detect) and render.ini\n"
               "(default DIR: RUNDIR/film).\n\nThe camera file:\n");
        ef_camera_help(stdout);
        return 0;
    }
    film_args a;
    ef_err err = { 0 };
    char out[4200];
    if (film_parse(argc, argv, " --camera --out --quiet ", &a, &err)) return fail(&err);
    if (a.npos != 1 || !a.camera) {
        ef_err_set(&err, EF_EINPUT, "'render' needs a run directory and --camera CAMERA.ini");
        return fail(&err);
    }
    snprintf(out, sizeof out, "%s/film", a.pos[0]);
    return ef_film_render(a.pos[0], a.camera, a.out ? a.out : out, a.quiet ? NULL : stdout, &err) ? fail(&err) : 0;
}

static int cmd_detect(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow detect SOURCE --camera CAMERA.ini [--case CASE.ini] [--out DIR] [--quiet]\n\n"
               "Finds the particles in a film: SOURCE is a folder of PNG or TIFF frames (8 or 16 bit,\n"
               "grey or colour, in name order) or a video FFmpeg decodes. The background is the\n"
               "per-pixel median over the film (or [camera] background); the signal |I - B| / B is\n"
               "thresholded (Otsu's, or [detect] threshold), and each blob's ellipse is the one of its\n"
               "intensity-weighted second moments, blur taken out. Writes DIR/detections.csv\n"
               "(frame,t,x,y,theta,major,minor,area_px,flag in cm, s, rad; flag ok, merged (touching\n"
               "particles), edge (the frame's border or the mask), small (noise)) and detect.ini\n"
               "(default DIR: the current folder). --case gives l and d for the typical particle and a\n"
               "domain the frame must cover.\n\nThe camera file:\n");
        ef_camera_help(stdout);
        return 0;
    }
    film_args a;
    ef_err err = { 0 };
    if (film_parse(argc, argv, " --camera --case --out --quiet ", &a, &err)) return fail(&err);
    if (a.npos != 1 || !a.camera) {
        ef_err_set(&err, EF_EINPUT, "'detect' needs one film (a folder or a video) and --camera CAMERA.ini");
        return fail(&err);
    }
    return ef_film_detect(a.pos[0], a.camera, a.casefile, a.out ? a.out : ".", a.quiet ? NULL : stdout, &err)
               ? fail(&err) : 0;
}

static int cmd_track(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow track DETECTIONS.csv... [--max-speed CM_PER_S] [--memory FRAMES] [--out DIR] [--quiet]\n\n"
               "Links the ok detections frame to frame by the least total cost (a global assignment):\n"
               "each track predicts its centre from its velocity and may take a detection within\n"
               "max-speed / fps of its last centre (default: one median major axis a frame); a track\n"
               "bridges up to --memory missed frames (default 2); theta is made continuous (the\n"
               "branch theta + k pi nearest the prediction). Several files (or a 'film' column) are\n"
               "separate films. Writes DIR/tracks.csv ([film,]t,track,x,y,theta) and tracks.ini.\n");
        return 0;
    }
    film_args a;
    ef_err err = { 0 };
    if (film_parse(argc, argv, " --max-speed --memory --out --quiet ", &a, &err)) return fail(&err);
    if (a.npos < 1) {
        ef_err_set(&err, EF_EINPUT, "'track' needs at least one detections.csv");
        return fail(&err);
    }
    return ef_film_track(a.npos, a.pos, a.max_speed, a.memory, a.out ? a.out : ".",
                         a.quiet ? NULL : stdout, &err) ? fail(&err) : 0;
}

static int cmd_film_check(int argc, char **argv)
{
    if (has_help(argc, argv)) {
        printf("usage: ellipflow film-check RUNDIR --detections FILE [--tracks FILE]\n\n"
               "Measures a film of RUNDIR (rendered, then detected and tracked) against its truth,\n"
               "RUNDIR/frames.csv: the isolated particles (no other centre within 1.2 l, clear of the\n"
               "walls) found, the ok detections that are no particle or two, the RMS angle and centre\n"
               "errors; with tracks, the points on their track's particle, theta continuous along a\n"
               "track, and the mean track length as a fraction of the film. Prints key = value lines.\n");
        return 0;
    }
    film_args a;
    ef_err err = { 0 };
    if (film_parse(argc, argv, " --detections --tracks ", &a, &err)) return fail(&err);
    if (a.npos != 1 || !a.detections) {
        ef_err_set(&err, EF_EINPUT, "'film-check' needs a run directory and --detections FILE");
        return fail(&err);
    }
    return ef_film_check(a.pos[0], a.detections, a.tracks, stdout, &err) ? fail(&err) : 0;
}

static int dispatch(int argc, char **argv);

int main(int argc, char **argv)
{
    int init = ef_mpi_init(&argc, &argv);
    if (init != 0) {
        if (init == -1) fprintf(stderr, "ellipflow: MPI did not start (MPI_Init_thread with MPI_THREAD_SERIALIZED)\n");
        return EXIT_FAILURE;
    }
    int rc = dispatch(argc, argv);
    if (rc) ef_mpi_abort(rc); /* a rank that fails alone would leave the others waiting */
    ef_mpi_finalize();
    return rc;
}

static int dispatch(int argc, char **argv)
{
    /* GSL reports through return codes here; its default handler aborts */
    gsl_set_error_handler_off();
    if (argc < 2) {
        usage(stderr);
        return EXIT_INPUT;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--version")) {
        printf("ellipflow %s\n", EF_VERSION);
        return 0;
    }
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        usage(stdout);
        return 0;
    }
    if (ef_mpi_size() > 1 && strcmp(cmd, "fit") && strcmp(cmd, "sweep") && strcmp(cmd, "run") && strcmp(cmd, "resume")) {
        ef_mpi_failed_together(); /* every rank refuses it */
        if (ef_mpi_rank() == 0)
            fprintf(stderr, "ellipflow: '%s' does not run over MPI ranks (%d here; fit, sweep, run and resume do): run it "
                            "as one process (without mpirun, or mpirun -np 1)\n", cmd, ef_mpi_size());
        return EXIT_INPUT;
    }
    if (!strcmp(cmd, "run")) return cmd_run(argc, argv);
    if (!strcmp(cmd, "resume")) return cmd_resume(argc, argv);
    if (!strcmp(cmd, "params")) return cmd_params(argc, argv);
    if (!strcmp(cmd, "kinetic")) return cmd_kinetic(argc, argv);
    if (!strcmp(cmd, "verify")) return cmd_verify(argc, argv);
    if (!strcmp(cmd, "analyze")) return cmd_analyze(argc, argv);
    if (!strcmp(cmd, "fit")) return cmd_fit(argc, argv);
    if (!strcmp(cmd, "sweep")) return cmd_sweep(argc, argv);
    if (!strcmp(cmd, "flow-info")) return cmd_flowinfo(argc, argv);
    if (!strcmp(cmd, "render")) return cmd_render(argc, argv);
    if (!strcmp(cmd, "detect")) return cmd_detect(argc, argv);
    if (!strcmp(cmd, "track")) return cmd_track(argc, argv);
    if (!strcmp(cmd, "film-check")) return cmd_film_check(argc, argv);
    fprintf(stderr, "ellipflow: unknown command '%s'\n", cmd);
    usage(stderr);
    return EXIT_INPUT;
}
