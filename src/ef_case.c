/* ef_case — the parameter table and everything it drives: parsing, range
 * checks, --help, the echo in run.ini, the notes on keys without effect;
 * see ef_case.h. */
#include "ef_case.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ef_domain.h"
#include "ef_names.h"
#include "ef_output.h"
#include "ef_solver.h"

typedef enum { T_DOUBLE, T_INT, T_SEED, T_STRING, T_CHOICE, T_BOOL, T_LIST, T_STEP } ptype;

enum { LO_OPEN = 1, HI_OPEN = 2 };

typedef struct param {
    const char *section, *key;
    ptype type;
    size_t offset, size;
    const char *def;     /* default as text; "" = unset */
    double lo, hi;       /* allowed range of numbers */
    unsigned open;       /* LO_OPEN, HI_OPEN */
    ef_name_fn names;    /* T_CHOICE: the names allowed, from their family's table */
    const char *units;
    const char *doc;
} param;

/* Keys that only matter for some kinds of a family: a key set in the case
 * but without effect gets a note (it is not an error: a case may keep
 * values for kinds it is not using).  Each family's table says which keys
 * its kinds read; a key that no kind reads (viscosity) concerns them all. */
static int rotation_reads(const char *kind, const char *key)
{
    return !strcmp(key, "gammabar") && ef_system_rotation(kind) == EF_ROT_INERTIAL;
}

typedef struct family {
    const char *section, *on_key;                  /* the kind is [section] on_key */
    int (*reads)(const char *kind, const char *key);
    ef_name_fn names;
} family;

static const family families[] = {
    { "flow", "kind", ef_flow_kind_reads, ef_flow_kind_name },
    { "domain", "kind", ef_domain_kind_reads, ef_domain_kind_name },
    { "solver", "kind", ef_solver_kind_reads, ef_solver_kind_name },
    { "model", "rotation", rotation_reads, ef_system_rotation_name },
};

static const char *outside_name(int i) { return i == 0 ? "error" : i == 1 ? "zero" : NULL; }
/* the kinetic model's spaces and interactions built so far */
static const char *kin_space_name(int i) { return i == 0 ? "none" : i == 1 ? "grid" : NULL; }
static const char *kin_interactions_name(int i) { return i == 0 ? "no" : i == 1 ? "walls" : i == 2 ? "yes" : NULL; }
static const char *kin_steady_name(int i) { return i == 0 ? "lu" : i == 1 ? "path" : NULL; }
static const char *kin_flux_name(int i) { return i == 0 ? "sg" : i == 1 ? "limited" : NULL; }

/* 1 if some kind of family f reads key */
static int kind_specific(const family *f, const char *key)
{
    for (int i = 0; f->names(i); i++)
        if (f->reads(f->names(i), key)) return 1;
    return 0;
}

#define F(field) offsetof(ef_case, field), sizeof(((ef_case *)0)->field)
#define INF HUGE_VAL

static const param table[] = {
    { "particles", "count", T_INT, F(count), "25", 1, 1e8, 0, NULL, "",
      "number of mobile particles N (set by the row count of an initial CSV)" },
    { "particles", "length", T_DOUBLE, F(length), "0.49", 0, INF, LO_OPEN, NULL, "cm",
      "particle length l (long axis), used in U and lambda" },
    { "particles", "width", T_DOUBLE, F(width), "0.25", 0, INF, LO_OPEN, NULL, "cm",
      "particle width d (short axis), d < l" },
    { "particles", "mass", T_DOUBLE, F(mass), "0.97", 0, INF, LO_OPEN, NULL, "g", "mass m" },
    { "particles", "inertia", T_DOUBLE, F(inertia), "0.25", 0, INF, LO_OPEN, NULL, "g cm^2",
      "moment of inertia I" },
    { "particles", "initial", T_STRING, F(initial), "random", 0, 0, 0, NULL, "",
      "'random' (uniform in the domain, no overlaps) or a CSV x,y,vx,vy,theta,omega" },
    { "particles", "density", T_DOUBLE, F(density), "0.95", 0, INF, LO_OPEN, NULL, "g/cm^3",
      "material density: set without mass (inertia), they are a solid spheroid's of full axes l, d" },
    { "particles", "seed", T_SEED, F(seed), "1", 0, 0, 0, NULL, "",
      "seed of every random stream of the run" },

    { "model", "gamma", T_DOUBLE, F(gamma), "0.115", 0, INF, 0, NULL, "1/s",
      "translational friction gamma" },
    { "model", "gammabar", T_DOUBLE, F(gammabar), "0.36", 0, INF, 0, NULL, "1/s",
      "rotational friction gammabar" },
    { "model", "A", T_DOUBLE, F(A), "0", 0, INF, 0, NULL, "cm/s^1.5",
      "translational noise amplitude (stochastic solvers only)" },
    { "model", "B", T_DOUBLE, F(B), "0", 0, INF, 0, NULL, "1/s^1.5",
      "rotational noise amplitude (stochastic solvers only)" },
    { "model", "eps0", T_DOUBLE, F(eps0), "1000", 0, INF, 0, NULL, "g cm^2/s^2",
      "pair potential strength" },
    { "model", "wall_factor", T_DOUBLE, F(wall_factor), "10", 0, INF, 0, NULL, "",
      "wall ghosts interact with eps0 * wall_factor" },
    { "model", "rotation", T_CHOICE, F(rotation), "inertial", 0, 0, 0, ef_system_rotation_name, "",
      "inertial: the omega equation; jeffery: theta' = g (gammabar -> infinity)" },
    { "model", "coupling", T_CHOICE, F(coupling), "mean-field", 0, 0, 0, ef_system_coupling_name, "",
      "mean-field: the paper's (1/N) sum U (contacts weaken as N grows); pairwise: every pair its full eps0, whatever N" },

    { "flow", "kind", T_CHOICE, F(flow_kind), "uniform", 0, 0, 0, ef_flow_kind_name, "",
      "fluid velocity field u(r)" },
    { "flow", "viscosity", T_DOUBLE, F(viscosity), "0.01", 0, INF, LO_OPEN, NULL, "g/(cm s)",
      "dynamic viscosity (used by 'params' only: Perrin friction)" },
    { "flow", "ux", T_DOUBLE, F(ux), "0", -INF, INF, 0, NULL, "cm/s", "uniform: u_x" },
    { "flow", "uy", T_DOUBLE, F(uy), "0", -INF, INF, 0, NULL, "cm/s", "uniform: u_y" },
    { "flow", "rate", T_DOUBLE, F(rate), "0", -INF, INF, 0, NULL, "1/s",
      "shear (G y, 0); extension (G x, -G y); rotation G (-y, x)" },
    { "flow", "umax", T_DOUBLE, F(umax), "0", -INF, INF, 0, NULL, "cm/s",
      "poiseuille: centre-line speed" },
    { "flow", "y0", T_DOUBLE, F(y0), "0", -INF, INF, 0, NULL, "cm", "poiseuille: lower wall" },
    { "flow", "height", T_DOUBLE, F(height), "1", 0, INF, LO_OPEN, NULL, "cm",
      "poiseuille: gap width" },
    { "flow", "file", T_STRING, F(flow_file), "", 0, 0, 0, NULL, "",
      "grid: VTK STRUCTURED_POINTS or text 'x y ux uy [solid]' file" },
    { "flow", "length_scale", T_DOUBLE, F(length_scale), "1", 0, INF, LO_OPEN, NULL, "cm",
      "grid: one file length unit in cm (0.1 for mm, 100 for m)" },
    { "flow", "velocity_scale", T_DOUBLE, F(velocity_scale), "1", 0, INF, LO_OPEN, NULL, "cm/s",
      "grid: one file velocity unit in cm/s (100 for m/s)" },
    { "flow", "outside", T_CHOICE, F(flow_outside), "error", 0, 0, 0, outside_name, "",
      "grid: a fluid domain reaching beyond the grid is an error, or (zero) has no flow there" },

    { "domain", "kind", T_CHOICE, F(domain_kind), "none", 0, 0, 0, ef_domain_kind_name, "",
      "fluid domain; box and channel are walled by ghost particles; periodic repeats the box in x "
      "and y, periodic-channel in x between walls at ymin and ymax" },
    { "domain", "xmin", T_DOUBLE, F(xmin), "", -INF, INF, 0, NULL, "cm", "box: left wall; periodic: the cell's left end" },
    { "domain", "xmax", T_DOUBLE, F(xmax), "", -INF, INF, 0, NULL, "cm", "box: right wall; periodic: the cell's right end" },
    { "domain", "ymin", T_DOUBLE, F(ymin), "", -INF, INF, 0, NULL, "cm", "box, periodic-channel: bottom wall; periodic: the cell's bottom" },
    { "domain", "ymax", T_DOUBLE, F(ymax), "", -INF, INF, 0, NULL, "cm", "box, periodic-channel: top wall; periodic: the cell's top" },

    { "time", "warmup", T_DOUBLE, F(warmup), "0", 0, INF, 0, NULL, "s",
      "simulated before the first recorded frame" },
    { "time", "duration", T_DOUBLE, F(duration), "1", 0, INF, 0, NULL, "s",
      "recorded time after the warm-up" },
    { "time", "fps", T_DOUBLE, F(fps), "25", 0, INF, LO_OPEN, NULL, "1/s",
      "frames per second; duration * fps must be whole" },

    { "solver", "kind", T_CHOICE, F(solver_kind), "erk", 0, 0, 0, ef_solver_kind_name, "",
      "integrator (see the list below)" },
    { "solver", "table", T_STRING, F(table), "ARKODE_DORMAND_PRINCE_7_4_5", 0, 0, 0, NULL, "",
      "ARKODE ERK Butcher table (see the list below)" },
    { "solver", "rtol", T_DOUBLE, F(rtol), "1e-6", 0, 1, LO_OPEN | HI_OPEN, NULL, "",
      "relative tolerance (adaptive kinds)" },
    { "solver", "atol", T_DOUBLE, F(atol), "1e-9", 0, INF, LO_OPEN, NULL, "",
      "absolute tolerance (adaptive kinds)" },
    { "solver", "step", T_STEP, F(step), "0", 0, INF, 0, NULL, "s",
      "fixed step; 0 = adaptive; auto (stochastic kinds) = 0.8 of the stiffest contact's stability limit" },
    { "solver", "max_step", T_DOUBLE, F(max_step), "0", 0, INF, 0, NULL, "s",
      "bound on adaptive steps; 0 = automatic, d/4 over the fastest speed" },
    { "solver", "max_steps", T_INT, F(max_steps), "1000000", 1, 2e9, 0, NULL, "",
      "most steps between two frames" },

    { "output", "vtk", T_BOOL, F(vtk), "yes", 0, 0, 0, NULL, "",
      "write a ParaView series particles.pvd (one .vtp per frame)" },
    { "output", "format", T_CHOICE, F(format), "csv", 0, 0, 0, ef_output_format_name, "",
      "the frames: csv (frames.csv, text) or hdf5 (frames.h5 and particles.xmf, for large runs)" },
    { "output", "compression", T_INT, F(compression), "0", 0, 9, 0, NULL, "",
      "format = hdf5: deflate level of the frames, 0 (none) to 9; a run's doubles compress poorly (level 1: "
      "8 to 35 % smaller, 1.6 to 1.8 x the run's time; bench/scale.md)" },
    { "output", "checkpoint_every", T_INT, F(checkpoint_every), "0", 0, 2e9, 0, NULL, "frames",
      "write DIR/checkpoint.bin every K frames (0: never); 'ellipflow resume DIR' continues from it" },

    { "fit", "gammabar", T_LIST, F(fit_gammabar), "0.2, 0.24, 0.28, 0.32, 0.36", 0, INF, 0, NULL,
      "1/s", "fit grid of gammabar (comma-separated, at most 32)" },
    { "fit", "B", T_LIST, F(fit_B), "0, 0.25, 0.5, 0.75, 1, 1.5, 2", 0, INF, 0, NULL, "1/s^1.5",
      "fit grid of B (comma-separated, at most 32)" },
    { "fit", "gamma", T_LIST, F(fit_gamma), "", 0, INF, 0, NULL, "1/s",
      "fit grid of gamma (unset: [model] gamma, fixed)" },
    { "fit", "A", T_LIST, F(fit_A), "", 0, INF, 0, NULL, "cm/s^1.5", "fit grid of A (unset: [model] A, fixed)" },
    { "fit", "eps0", T_LIST, F(fit_eps0), "", 0, INF, 0, NULL, "g cm^2/s^2",
      "fit grid of eps0 (unset: [model] eps0, fixed)" },
    { "fit", "observables", T_STRING, F(fit_observables), "all", 0, 0, 0, NULL, "",
      "the motion fit's statistics: all, or families from histogram, omega, omega_acf, orientation, "
      "relaxation, slip, slip_acf, translation (comma-separated)" },
    { "fit", "regions", T_STRING, F(fit_regions), "detection", 0, 0, 0, NULL, "",
      "the regions the motion statistics are taken over, each its own set (comma-separated): detection (Omega_H; "
      "elsewhere the domain), upper and lower (its halves: above and below the channel's divider, the domain's "
      "mid-height elsewhere), walls (within a particle length of a wall)" },
    { "fit", "stride", T_INT, F(fit_stride), "2", 1, 1000, 0, NULL, "frames",
      "frames a finite difference of the motion statistics spans (h = stride / film fps)" },
    { "fit", "refine_replicas", T_INT, F(fit_refine_replicas), "24", 0, EF_MAX_REPLICAS, 0, NULL, "",
      "the motion fit's second stage: this many more replicas at the points of the block around the best, "
      "whose surrogate the refinement fits (0: none; docs/fit.md)" },
    { "fit", "angle_error", T_DOUBLE, F(fit_angle_error), "0", 0, 90, 0, NULL, "degrees",
      "the motion fit: the film's angle measurement error (RMS), laid on the replicas' exact angles as "
      "independent Gaussian noise per frame so that both sides are read alike (0: the camera is exact)" },
    { "fit", "position_error", T_DOUBLE, F(fit_position_error), "0", 0, INF, 0, NULL, "cm",
      "the motion fit: the film's centre measurement error (RMS per axis), laid on the replicas' positions" },
    { "fit", "replicas", T_INT, F(replicas), "8", 1, EF_MAX_REPLICAS, 0, NULL, "",
      "independent runs per grid point (seeds derived from [particles] seed)" },
    { "fit", "reference", T_STRING, F(reference), "", 0, 0, 0, NULL, "",
      "measured histogram or angle list (see 'ellipflow fit --help')" },
    { "fit", "truth", T_LIST, F(fit_truth), "", 0, INF, 0, NULL, "",
      "the point a synthetic reference was made at, one value per fitted axis (gammabar, B, gamma, A, eps0 in this order, those with 2 or more values); fit.ini and fit.png set the fit against it" },
    { "fit", "reference_runs", T_DOUBLE, F(reference_runs), "0", 0, INF, 0, NULL, "",
      "the reference's data volume in runs of this case (films of [time] duration); 0 = its '# runs' line, else estimate" },

    { "kinetic", "space", T_CHOICE, F(kin_space), "none", 0, 0, 0, kin_space_name, "",
      "'ellipflow kinetic': none = the orientation density alone, in the case's linear flow (its gradient "
      "the same everywhere), a Fourier series; grid = the density in x, y and theta on the case's domain "
      "and flow, finite volumes (dx, angles)" },
    { "kinetic", "interactions", T_CHOICE, F(kin_interactions), "no", 0, 0, 0, kin_interactions_name, "",
      "space = grid: the interaction terms; no = free particles between no-flux walls; walls = also the ghosts' "
      "potential, the particle model's walls ([model] eps0, wall_factor, coupling), its force drifting at "
      "F / (m Gamma_t), its torque at T / (I Gamma); yes = the walls and the pairs' mean field, (N - 1) / N "
      "(pairwise: N - 1) times the density's convolution with U (FFTs over x, y)" },
    { "kinetic", "modes", T_INT, F(kin_modes), "64", 2, 4096, 0, NULL, "",
      "space = none: Fourier modes e^{2ik theta}, k = 1 .. modes, of the orientation density" },
    { "kinetic", "dx", T_DOUBLE, F(kin_dx), "0.1", 0, INF, LO_OPEN, NULL, "cm",
      "space = grid: the cell size in x and y; it must divide the domain's width and height" },
    { "kinetic", "angles", T_INT, F(kin_angles), "36", 3, 4096, 0, NULL, "",
      "space = grid: angle cells over [0, pi)" },
    { "kinetic", "flux", T_CHOICE, F(kin_flux), "sg", 0, 0, 0, kin_flux_name, "",
      "space = grid: sg = every face's Scharfetter-Gummel flux (upwind where the drift beats the diffusion over a "
      "cell: a numerical diffusion of |drift| dx / 2); limited = also the flow's share of that taken back through "
      "van Leer's limiter, second order where the density is smooth and still positive; for transients "
      "(t_end > 0 or frames = yes) only, the steady solvers need the linear sg" },
    { "kinetic", "lag", T_BOOL, F(kin_lag), "no", 0, 0, 0, NULL, "",
      "space = grid: no = the small-inertia limit, drifts (gamma / Gamma_t) u and (gammabar / Gamma) g; yes = also "
      "the particles' lag behind the flow to first order in 1 / Gamma: a_t u - (a_t^2 / Gamma_t) (u . grad) u and "
      "a_r g - (a_r / Gamma) (a_t (u . grad) g + a_r g dg/dtheta) (docs/kinetic.md)" },
    { "kinetic", "t_end", T_DOUBLE, F(kin_t_end), "0", 0, INF, 0, NULL, "s",
      "integrate from the uniform density to t_end; 0 = to the steady state" },
    { "kinetic", "frames", T_BOOL, F(kin_frames), "no", 0, 0, 0, NULL, "",
      "space = grid: yes = from the uniform density at t = 0, the density averaged over the case's recorded frames "
      "(t = warmup + k / fps, k = 0 .. duration fps), as a particle run's histogram and residence count them; "
      "t_end is then not used" },
    { "kinetic", "t_max", T_DOUBLE, F(kin_t_max), "1e5", 0, INF, LO_OPEN, NULL, "s",
      "t_end = 0: give up the steady state here (an error)" },
    { "kinetic", "steady_tol", T_DOUBLE, F(kin_steady_tol), "1e-11", 0, 1, LO_OPEN, NULL, "",
      "t_end = 0: the steady state is reached when no mode has more than this left to change" },
    { "kinetic", "steady_solver", T_CHOICE, F(kin_steady_solver), "lu", 0, 0, 0, kin_steady_name, "",
      "space = grid, to the steady state (t_end = 0, frames = no): lu = the sparse LU of the whole operator (UMFPACK) "
      "preconditions Newton on the steady equations, from the start; with interactions = yes, after a pseudo-transient "
      "continuation (implicit Euler steps of growing size) on the same LU, and CVODE's path if that fails; "
      "where D_t = 0, the fluid is in pieces (more than one steady state) or the LU's memory is not there, path; "
      "path = CVODE's steps toward the steady state first, then Newton preconditioned by the product of the x, y and "
      "angle solves" },
    { "kinetic", "rtol", T_DOUBLE, F(kin_rtol), "1e-10", 0, 1, LO_OPEN | HI_OPEN, NULL, "",
      "CVODE's relative tolerance (space = grid, to the steady state: the path there runs at 1e-4 or this if "
      "looser, the end point's accuracy is steady_tol; a steady state not reached by t_max is an error)" },
    { "kinetic", "atol", T_DOUBLE, F(kin_atol), "1e-14", 0, INF, LO_OPEN, NULL, "",
      "CVODE's absolute tolerance (on the Fourier coefficients; space = grid: on the density, 1/(cm^2 rad); "
      "to the steady state at least 1e-6 of the mean density)" },
};
enum { NPARAMS = sizeof table / sizeof table[0] };

static const char *const sections = "particles, model, flow, domain, time, solver, output, fit";

static int find(const char *section, const char *key)
{
    for (int k = 0; k < NPARAMS; k++)
        if (strcmp(table[k].section, section) == 0 && strcmp(table[k].key, key) == 0)
            return k;
    return -1;
}

static int known_section(const char *section)
{
    for (int k = 0; k < NPARAMS; k++)
        if (strcmp(table[k].section, section) == 0) return 1;
    return 0;
}

static void keys_of(const char *section, char *out, size_t size)
{
    out[0] = 0;
    for (int k = 0; k < NPARAMS; k++) {
        if (strcmp(table[k].section, section) != 0) continue;
        if (out[0]) strncat(out, ", ", size - strlen(out) - 1);
        strncat(out, table[k].key, size - strlen(out) - 1);
    }
}

static void describe_range(const param *p, char *buf, size_t size)
{
    if (p->type == T_CHOICE) {
        char names[256];
        snprintf(buf, size, "one of %s", ef_names_join(p->names, "|", names, sizeof names));
        return;
    }
    if (p->type == T_BOOL) {
        snprintf(buf, size, "yes or no");
        return;
    }
    if (p->type == T_LIST) {
        snprintf(buf, size, "a comma-separated list of 1 to %d numbers >= %g", EF_LIST_MAX, p->lo);
        return;
    }
    if (p->type == T_STEP) {
        snprintf(buf, size, "a number >= 0 (s), or auto");
        return;
    }
    if (p->type == T_SEED) {
        snprintf(buf, size, "a whole number >= 0");
        return;
    }
    if (p->type == T_STRING) {
        snprintf(buf, size, "a non-empty value");
        return;
    }
    const char *what = p->type == T_INT ? "a whole number" : "a number";
    if (isinf(p->lo) && isinf(p->hi)) snprintf(buf, size, "%s", what);
    else if (isinf(p->hi))
        snprintf(buf, size, "%s %s %g", what, p->open & LO_OPEN ? ">" : ">=", p->lo);
    else
        snprintf(buf, size, "%s in %s%g, %g%s", what, p->open & LO_OPEN ? "(" : "[", p->lo,
                 p->hi, p->open & HI_OPEN ? ")" : "]");
}

/* Parse text into the field of parameter p; returns 0 or -1 (bad value). */
static int parse_value(ef_case *c, const param *p, const char *text)
{
    char *base = (char *)c + p->offset, *end;
    while (*text == ' ' || *text == '\t') text++;
    if (!*text) return -1;
    errno = 0;
    switch (p->type) {
    case T_STEP:
        if (!strcmp(text, "auto")) {
            *(double *)base = EF_STEP_AUTO;
            return 0;
        }
        /* fall through */
    case T_DOUBLE: {
        double v = strtod(text, &end);
        if (end == text || *end || errno == ERANGE || !isfinite(v)) return -1;
        if (v < p->lo || v > p->hi) return -1;
        if ((p->open & LO_OPEN) && v == p->lo) return -1;
        if ((p->open & HI_OPEN) && v == p->hi) return -1;
        *(double *)base = v;
        return 0;
    }
    case T_INT: {
        long v = strtol(text, &end, 10);
        if (end == text || *end || errno == ERANGE) return -1;
        if ((double)v < p->lo || (double)v > p->hi) return -1;
        *(int *)base = (int)v;
        return 0;
    }
    case T_SEED: {
        if (*text == '-') return -1;
        unsigned long long v = strtoull(text, &end, 10);
        if (end == text || *end || errno == ERANGE) return -1;
        *(unsigned long long *)base = v;
        return 0;
    }
    case T_LIST: {
        ef_case_list *list = (ef_case_list *)base;
        double *v = list->v;
        int n = 0;
        const char *q = text;
        while (*q) {
            double x = strtod(q, &end);
            if (end == q || !isfinite(x) || x < p->lo || x > p->hi || n == EF_LIST_MAX) return -1;
            v[n++] = x;
            while (*end == ' ' || *end == '\t') end++;
            if (*end == ',') end++;
            else if (*end) return -1;
            while (*end == ' ' || *end == '\t') end++;
            q = end;
        }
        if (n == 0) return -1;
        list->n = n;
        return 0;
    }
    case T_BOOL:
        if (!strcmp(text, "yes") || !strcmp(text, "true") || !strcmp(text, "1")) *(int *)base = 1;
        else if (!strcmp(text, "no") || !strcmp(text, "false") || !strcmp(text, "0"))
            *(int *)base = 0;
        else return -1;
        return 0;
    case T_CHOICE:
        if (!ef_names_has(p->names, text)) return -1;
        /* fall through */
    case T_STRING:
        if (strlen(text) >= p->size) return -1;
        strcpy(base, text);
        return 0;
    }
    return -1;
}

int ef_case_init(ef_case *c, ef_err *err)
{
    memset(c, 0, sizeof *c);
    c->line = calloc(NPARAMS, sizeof *c->line);
    if (!c->line) return ef_err_set(err, EF_ENOMEM, "out of memory for the case's %d keys", NPARAMS);
    for (int k = 0; k < NPARAMS; k++) {
        const param *p = &table[k];
        if (p->def[0]) {
            if (parse_value(c, p, p->def) != 0) abort(); /* a bad table row */
        } else if (p->type == T_DOUBLE) {
            *(double *)((char *)c + p->offset) = NAN;
        }
    }
    strcpy(c->name, "case");
    strcpy(c->dir, ".");
    return 0;
}

void ef_case_drop_initial(ef_case *c)
{
    free(c->y_initial);
    c->y_initial = NULL;
}

void ef_case_fini(ef_case *c)
{
    free(c->line);
    free(c->y_initial);
    c->line = NULL;
    c->y_initial = NULL;
}

/* The case's name: its file name without directory and extension. */
static void set_name(ef_case *c, const char *path)
{
    const char *slash = strrchr(path, '/');
    snprintf(c->name, sizeof c->name, "%s", slash ? slash + 1 : path);
    char *dot = strrchr(c->name, '.');
    if (dot && dot != c->name) *dot = 0;
}

/* Assign section.key = value from `where` (file:line or --set). */
static int assign(ef_case *c, const char *section, const char *key, const char *value,
                  int line, const char *where, ef_err *err)
{
    char keys[512];
    if (!strcmp(section, "run")) { /* run record, written by us: ignored, */
        if (!strcmp(key, "case")) set_name(c, value); /* but a rerun keeps the case's name */
        return 0;
    }
    if (!section[0])
        return ef_err_set(err, EF_EINPUT, "%s: key '%s' is outside any section (expected a "
                          "[section] line first: %s)", where, key, sections);
    if (!known_section(section))
        return ef_err_set(err, EF_EINPUT, "%s: unknown section [%s] (expected one of: %s)",
                          where, section, sections);
    int k = find(section, key);
    if (k < 0) {
        keys_of(section, keys, sizeof keys);
        return ef_err_set(err, EF_EINPUT, "%s: unknown key '%s' in [%s] (expected one of: %s)",
                          where, key, section, keys);
    }
    if (line > 0 && c->line[k] > 0)
        return ef_err_set(err, EF_EINPUT, "%s: [%s] %s is set twice (first on line %d)",
                          where, section, key, c->line[k]);
    if (parse_value(c, &table[k], value) != 0) {
        describe_range(&table[k], keys, sizeof keys);
        return ef_err_set(err, EF_EINPUT, "%s: [%s] %s = '%s': expected %s%s%s", where,
                          section, key, value, keys, table[k].units[0] ? ", in " : "",
                          table[k].units);
    }
    c->line[k] = line;
    return 0;
}

typedef struct reader {
    FILE *fp;
    const char *path;
    int line;
    int too_long;
    ef_case *c;
    ef_err *err;
    int failed; /* the line of the first refused key, 0 if none */
} reader;

/* An ini_reader that counts lines, so the handler knows where it is. */
static char *read_line(char *str, int num, void *stream)
{
    reader *r = stream;
    if (!fgets(str, num, r->fp)) return NULL;
    size_t n = strlen(str);
    if (n + 1 == (size_t)num && str[n - 1] != '\n' && !feof(r->fp)) r->too_long = 1;
    r->line++;
    return str;
}

static int handler(void *user, const char *section, const char *key, const char *value)
{
    reader *r = user;
    char where[EF_PATH_MAX + 32];
    if (r->failed) return 0;
    snprintf(where, sizeof where, "%s:%d", r->path, r->line);
    if (assign(r->c, section, key, value, r->line, where, r->err) != 0) {
        r->failed = r->line;
        return 0;
    }
    return 1;
}

static void split_path(ef_case *c, const char *path)
{
    snprintf(c->path, sizeof c->path, "%s", path);
    const char *slash = strrchr(path, '/');
    if (slash) snprintf(c->dir, sizeof c->dir, "%.*s", (int)(slash - path), path);
    else strcpy(c->dir, ".");
    if (slash && slash == path) strcpy(c->dir, "/");
    set_name(c, path);
}

static int read_stream(ef_case *c, FILE *fp, const char *path, ef_err *err);

int ef_case_read(ef_case *c, const char *path, ef_err *err)
{
    FILE *fp = fopen(path, "r");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open case file: %s", path, strerror(errno));
    return read_stream(c, fp, path, err);
}

int ef_case_read_text(ef_case *c, const char *text, size_t len, const char *path, ef_err *err)
{
    FILE *fp = fmemopen((void *)(uintptr_t)text, len, "r");
    if (!fp) return ef_err_set(err, EF_ENOMEM, "%s: cannot read the case text: %s", path, strerror(errno));
    return read_stream(c, fp, path, err);
}

/* fp (closed here) as the case file at path */
static int read_stream(ef_case *c, FILE *fp, const char *path, ef_err *err)
{
    reader r = { fp, path, 0, 0, c, err, 0 };
    split_path(c, path);
    int rc = ini_parse_stream(read_line, &r, handler, &r);
    fclose(r.fp);
    if (r.too_long)
        return ef_err_set(err, EF_EINPUT, "%s: a line is longer than %d characters", path,
                          ini_max_line - 3);
    /* inih returns the first error's line, a refused key's included, and
     * goes on past a malformed line; one before the first refused key makes
     * the keys after it look misplaced, so it is the one to name */
    if (r.failed && !(rc > 0 && rc < r.failed)) return EF_EINPUT;
    if (rc > 0)
        return ef_err_set(err, EF_EINPUT,
                          "%s:%d: cannot parse this line (expected '[section]', "
                          "'key = value' or a comment)", path, rc);
    if (rc < 0) return ef_err_set(err, EF_EIO, "%s: cannot read the file", path);
    return 0;
}

int ef_case_set(ef_case *c, const char *assignment, int k, ef_err *err)
{
    char where[600], section[EF_NAME_MAX], key[EF_NAME_MAX];
    snprintf(where, sizeof where, "--set %s", assignment);
    const char *dot = strchr(assignment, '.'), *eq = strchr(assignment, '=');
    if (!dot || !eq || dot > eq || dot == assignment || eq == dot + 1
        || (size_t)(dot - assignment) >= sizeof section || (size_t)(eq - dot - 1) >= sizeof key)
        return ef_err_set(err, EF_EINPUT, "%s: expected section.key=value", where);
    snprintf(section, sizeof section, "%.*s", (int)(dot - assignment), assignment);
    snprintf(key, sizeof key, "%.*s", (int)(eq - dot - 1), dot + 1);
    return assign(c, section, key, eq + 1, -k, where, err);
}

int ef_case_key_whole(const char *section, const char *key)
{
    int k = find(section, key);
    return k >= 0 && (table[k].type == T_INT || table[k].type == T_SEED);
}

int ef_case_is_set(const ef_case *c, const char *section, const char *key)
{
    int k = find(section, key);
    return k >= 0 && c->line[k] != 0;
}

const char *ef_case_where(const ef_case *c, const char *section, const char *key, char *buf,
                          size_t size)
{
    int k = find(section, key);
    int line = k >= 0 ? c->line[k] : 0;
    if (line > 0) snprintf(buf, size, "%s:%d: [%s] %s", c->path, line, section, key);
    else if (line < 0) snprintf(buf, size, "--set #%d %s.%s", -line, section, key);
    else snprintf(buf, size, "%s: [%s] %s (default)", c->path[0] ? c->path : "case", section, key);
    return buf;
}

/* The shortest of %.15g, %.16g, %.17g that reads back exactly. */
static int format_double(char *buf, size_t size, double v)
{
    int n = 0;
    for (int prec = 15; prec <= 17; prec++) {
        n = snprintf(buf, size, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) break;
    }
    return n;
}

static void format_value(const ef_case *c, const param *p, char *buf, size_t size)
{
    const char *base = (const char *)c + p->offset;
    switch (p->type) {
    case T_STEP:
    case T_DOUBLE: {
        double v = *(const double *)base;
        if (isnan(v)) snprintf(buf, size, "%s", "");
        else if (p->type == T_STEP && v == EF_STEP_AUTO) snprintf(buf, size, "auto");
        else format_double(buf, size, v);
        return;
    }
    case T_INT: snprintf(buf, size, "%d", *(const int *)base); return;
    case T_SEED: snprintf(buf, size, "%llu", *(const unsigned long long *)base); return;
    case T_BOOL: snprintf(buf, size, "%s", *(const int *)base ? "yes" : "no"); return;
    case T_LIST: {
        const ef_case_list *list = (const ef_case_list *)base;
        const double *v = list->v;
        int n = list->n;
        size_t used = 0;
        buf[0] = 0;
        for (int k = 0; k < n && used + 32 < size; k++) {
            if (k) used += (size_t)snprintf(buf + used, size - used, ", ");
            used += (size_t)format_double(buf + used, size - used, v[k]);
        }
        return;
    }
    case T_CHOICE:
    case T_STRING: snprintf(buf, size, "%s", base); return;
    }
}

void ef_case_write(const ef_case *c, FILE *fp)
{
    const char *sec = "";
    char v[EF_PATH_MAX + 32];
    for (int k = 0; k < NPARAMS; k++) {
        const param *p = &table[k];
        if (strcmp(sec, p->section)) {
            fprintf(fp, "%s[%s]\n", k ? "\n" : "", p->section);
            sec = p->section;
        }
        format_value(c, p, v, sizeof v);
        if (v[0]) fprintf(fp, "%s = %s\n", p->key, v);
        else fprintf(fp, "; %s is unset\n", p->key);
    }
}

void ef_case_help(FILE *fp)
{
    const char *sec = "";
    char range[256];
    for (int k = 0; k < NPARAMS; k++) {
        const param *p = &table[k];
        if (strcmp(sec, p->section)) {
            fprintf(fp, "\n  [%s]\n", p->section);
            sec = p->section;
        }
        describe_range(p, range, sizeof range);
        fprintf(fp, "    %-14s %s%s%s%s\n", p->key, p->doc, p->units[0] ? " [" : "",
                p->units, p->units[0] ? "]" : "");
        fprintf(fp, "%-19s default %s; %s\n", "", p->def[0] ? p->def : "(unset)", range);
    }
    char kinds[256];
    fprintf(fp, "\n  [solver] kind: %s\n  [solver] table:",
            ef_names_join(ef_solver_kind_name, "|", kinds, sizeof kinds));
    for (int i = 0; ef_solver_erk_table_name(i); i++) {
        int q, pe;
        ef_solver_erk_table_info(ef_solver_erk_table_name(i), &q, &pe, NULL);
        fprintf(fp, "%s %s (order %d%s)", i % 2 ? "" : "\n   ", ef_solver_erk_table_name(i), q,
                pe > 0 ? "" : ", fixed step only");
    }
    fputc('\n', fp);
}

static const char *value_text(const ef_case *c, const char *section, const char *key, char *buf,
                              size_t size)
{
    int k = find(section, key);
    buf[0] = 0;
    if (k >= 0) format_value(c, &table[k], buf, size);
    return buf;
}

int ef_case_notes(const ef_case *c, FILE *fp)
{
    int n = 0;
    char v[EF_PATH_MAX + 32], dv[EF_PATH_MAX + 32], kind[EF_NAME_MAX + 32], where[EF_PATH_MAX + 64];
    /* the defaults, to stay quiet about keys set to them (a run.ini sets every key) */
    ef_case *d = malloc(sizeof *d);
    if (!d || ef_case_init(d, NULL)) {
        free(d);
        return 0;
    }
    for (size_t f = 0; f < sizeof families / sizeof families[0]; f++) {
        const family *fam = &families[f];
        value_text(c, fam->section, fam->on_key, kind, sizeof kind);
        for (int i = 0; i < NPARAMS; i++) {
            const param *p = &table[i];
            if (strcmp(p->section, fam->section) || !strcmp(p->key, fam->on_key)) continue;
            if (c->line[i] == 0 || !kind_specific(fam, p->key)) continue; /* default, or for every kind */
            format_value(c, p, v, sizeof v);
            format_value(d, p, dv, sizeof dv);
            if (!strcmp(v, dv) || fam->reads(kind, p->key)) continue;
            fprintf(fp, "ellipflow: note: %s has no effect with [%s] %s = %s\n",
                    ef_case_where(c, p->section, p->key, where, sizeof where), fam->section, fam->on_key, kind);
            n++;
        }
    }
    ef_case_fini(d);
    free(d);
    return n;
}


