/* ef_case — a case file: every parameter of a run, read from INI (libinih)
 * and from --set overrides, validated, echoed into the run record, and
 * turned once into the definition of a simulation (ef_sim_def).
 *
 * One table (ef_case.c) lists every key with its type, default, range,
 * units and doc; it drives parsing, validation, --help and the echo, so a
 * new parameter is one table row and one struct field.  Errors name the
 * file and line (or the --set argument), the key, and what was expected.
 * ef_case_def.c checks the keys together, resolves the case (paths, the
 * initial state) and makes the definitions: the time loop never sees a
 * case. */
#ifndef EF_CASE_H
#define EF_CASE_H

#include <stdio.h>

#include "ef_err.h"
#include "ef_flow.h"
#include "ef_sim.h"

enum { EF_PATH_MAX = 1024, EF_NAME_MAX = 64, EF_LIST_MAX = 32 };

enum { EF_MAX_REPLICAS = 4096 }; /* [fit] replicas */

/* A list of numbers from a case file ("0.2, 0.24, 0.28"): [fit] axes. */
typedef struct ef_case_list {
    int n;
    double v[EF_LIST_MAX];
} ef_case_list;
typedef struct ef_case {
    /* [particles] */
    int count;
    double length, width, mass, inertia;
    char initial[EF_PATH_MAX];
    double density;
    unsigned long long seed;
    /* [model] */
    double gamma, gammabar, A, B, eps0, wall_factor;
    char rotation[EF_NAME_MAX];
    char coupling[EF_NAME_MAX];
    /* [flow] */
    char flow_kind[EF_NAME_MAX];
    double viscosity;
    double ux, uy, rate, umax, y0, height;
    char flow_file[EF_PATH_MAX];
    double length_scale, velocity_scale;
    char flow_outside[EF_NAME_MAX]; /* grid: "error" or "zero" beyond the grid */
    /* [domain] */
    char domain_kind[EF_NAME_MAX];
    double xmin, xmax, ymin, ymax;
    /* [time] */
    double warmup, duration, fps;
    /* [solver] */
    char solver_kind[EF_NAME_MAX];
    char table[EF_NAME_MAX];
    double rtol, atol, step, max_step;
    int max_steps;
    /* [output] */
    int vtk;
    char format[EF_NAME_MAX]; /* "csv" or "hdf5" */
    int compression;          /* HDF5 deflate level */
    int checkpoint_every; /* frames between checkpoints; 0: none */
    /* [fit] */
    ef_case_list fit_gammabar, fit_B, fit_gamma, fit_A, fit_eps0; /* n = 0: the [model] value */
    ef_case_list fit_truth; /* n = 0: unset; else one value per fitted axis */
    char fit_observables[256];
    char fit_regions[256];
    int fit_stride;
    int fit_refine_replicas;
    double fit_angle_error, fit_position_error; /* the replicas' simulated camera: degrees, cm */
    int replicas;
    char reference[EF_PATH_MAX];
    double reference_runs; /* 0: estimated by the fit */
    /* [kinetic] */
    char kin_space[EF_NAME_MAX], kin_interactions[EF_NAME_MAX], kin_steady_solver[EF_NAME_MAX], kin_flux[EF_NAME_MAX];
    int kin_modes, kin_angles, kin_frames, kin_lag;
    double kin_dx;
    double kin_t_end, kin_t_max, kin_steady_tol, kin_rtol, kin_atol;

    /* where the case came from */
    char path[EF_PATH_MAX]; /* case file as given */
    char dir[EF_PATH_MAX];  /* its directory: relative paths start here */
    char name[EF_NAME_MAX]; /* file name without directory and .ini */
    int *line;              /* per parameter: file line, 0 default, -k --set #k */
    /* set by ef_case_resolve */
    double *y_initial;      /* the initial CSV's state, 6 count numbers; NULL for random */
    double step_used;       /* the fixed step the run takes (s): [solver] step, or auto's choice */
    double step_limit;      /* stochastic kinds: the stability limit of the stiffest contact (s) */
    double contact_omega;   /* its frequency (rad/s), and which contact it is */
    const char *contact;
    char step_warning[400]; /* a fixed step above step_limit: what to tell the user, else "" */
} ef_case;

/* [solver] step = auto: the stochastic kinds take 0.8 of the stability
 * limit of the stiffest contact the case can make, rounded down to divide
 * the frame interval (ef_case_resolve). */
#define EF_STEP_AUTO (-1.0)
#define EF_STEP_SAFETY 0.8

/* ef_case.c: the table */

/* Fill every field with its default (the paper's values where it has one). */
int ef_case_init(ef_case *c, ef_err *err);
void ef_case_fini(ef_case *c);

/* Read a case file over the current values. */
int ef_case_read(ef_case *c, const char *path, ef_err *err);
/* The same for a case held in memory (a checkpoint's), read as if it were
 * the file at path: its directory, its name, its messages. */
int ef_case_read_text(ef_case *c, const char *text, size_t len, const char *path, ef_err *err);

/* Apply one "section.key=value" override (the k-th --set). */
int ef_case_set(ef_case *c, const char *assignment, int k, ef_err *err);

/* 1 if [section] key holds a whole number (an int or a seed), 0 otherwise. */
int ef_case_key_whole(const char *section, const char *key);

/* 1 if [section] key was set by the case file or a --set (not a default). */
int ef_case_is_set(const ef_case *c, const char *section, const char *key);

/* "file:line: [s] k", "--set #k s.k" or "file: [s] k (default)" (for messages). */
const char *ef_case_where(const ef_case *c, const char *section, const char *key,
                          char *buf, size_t size);

/* Notes on fp for keys set in the case that have no effect with the kinds
 * chosen (umax with a shear flow, ...); returns their number. */
int ef_case_notes(const ef_case *c, FILE *fp);

/* Write every parameter, defaults included, as INI sections. */
void ef_case_write(const ef_case *c, FILE *fp);

/* Print the parameter table (section, key, default, range, units, doc). */
void ef_case_help(FILE *fp);

/* ef_case_def.c: the case as a whole, and the definitions made from it */

/* Cross-field checks (l > d, whole frame count, solver needs...). */
int ef_case_validate(const ef_case *c, ef_err *err);

/* Validate, make the case's file paths absolute (so the run record reruns
 * from anywhere), read an initial CSV into c->y_initial, its row count into
 * [particles] count (which must agree if it was set), and for the
 * stochastic kinds find the stiffest contact's stability limit: the step of
 * step = auto, or a warning for a fixed step above it.  Once per case. */
int ef_case_resolve(ef_case *c, ef_err *err);

/* What `params` needs, and nothing of the solver's or the output's
 * settings: mass and inertia from [particles] density when they are not
 * set, the shape check (l > d), the stiffest contact's stability limit. */
int ef_case_resolve_model(ef_case *c, ef_err *err);

/* The simulation the case defines, with `flow` as its shared flow (NULL:
 * ef_sim builds it from the flow definition); call ef_case_resolve first,
 * whose paths and initial state it borrows. */
void ef_case_sim_def(const ef_case *c, const ef_flow *flow, ef_sim_def *def);

/* Free c->y_initial once a simulation holds its copy (ef_sim_create copies
 * def->y0); a later ef_case_resolve reads the CSV again. */
void ef_case_drop_initial(ef_case *c);

/* The case's flow; a failure names the case and, for a grid, its [flow] file. */
ef_flow *ef_case_flow(const ef_case *c, ef_err *err);

/* The case's fluid domain. */
ef_domain *ef_case_domain(const ef_case *c, ef_err *err);

/* Resolve a path from the case against the case file's directory. */
void ef_case_path(const ef_case *c, const char *rel, char *out, size_t size);

/* The output directory: `given` (--out) if not NULL, else out/<case name>. */
void ef_case_outdir(const ef_case *c, const char *given, char *out, size_t size);

#endif
