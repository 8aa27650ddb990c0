/* ef_kingrid — the kinetic model in space: the density f(x, y, theta, t) of
 * the reduced model's particles (docs/kinetic.md) in a potential phi,
 *
 *   df/dt + div_x((a_t u - mu_t grad_x phi) f) + d_theta((a_r g(theta, grad u) - mu_r phi_theta) f)
 *         = D_t lap_x f + D_r f_theta_theta,
 *
 * a_t = gamma / Gamma_t and a_r = gammabar / Gamma the drift factors, by
 * finite volumes: cells of dx x dy over the domain's bounding box, a cell
 * in the fluid when its centre is (ef_domain_contains), and nth equal angle
 * cells of [0, pi), periodic.  Every face between two fluid cells (and the
 * seam of a periodic direction) carries the Scharfetter-Gummel flux
 *
 *   F = (D/h) (B(-Pe) f_L - B(Pe) f_R),   Pe = a h / D,   B(z) = z / (e^z - 1),
 *
 * a the drift at the face's centre: exact for a steady 1D drift-diffusion
 * with constant a, upwind as D -> 0, and with coefficients B(+-Pe) >= 0, so
 * the semi-discrete system keeps f >= 0.  A face onto a solid cell or the
 * box's edge carries nothing: walls leak nothing.  Every flux leaves one
 * cell and enters the other, so the mass sum f dV is conserved to rounding.
 *
 * Limited (def->limited): at high Peclet numbers the flux above is upwind,
 * and its numerical diffusion |a| h / 2 swamps D (the channel: up to
 * 0.6 cm^2/s against D_t = 0.005 at 0.25 cm).  Each face then takes back the share e
 * of its diffusion beyond D/h that the flow's drift causes, limited:
 *
 *   F += e phi(r) (f_R - f_L),   phi = van Leer's, r the upwind cell's difference over the face's,
 *
 * (no correction where the upwind cell is a wall).  This is the standard
 * TVD flux in the upwind limit, second order where f is smooth, and the
 * semi-discrete system still keeps f >= 0 and the mass.  A potential's
 * own drift keeps Scharfetter-Gummel's exponential fitting (e is at most
 * the flow's share): in a still fluid the operator is sg's, and the
 * discrete Boltzmann density stays its exact steady state.
 *
 * The unknowns: f[c nth + k], c a fluid cell (in grid order, x fastest),
 * k the angle cell [k pi / nth, (k + 1) pi / nth): a density per cm^2 rad.
 * Units: cm, s, rad. */
#ifndef EF_KINGRID_H
#define EF_KINGRID_H

#include <stddef.h>
#include <stdint.h>

#include "ef_domain.h"
#include "ef_err.h"
#include "ef_flow.h"

typedef struct ef_kingrid_def {
    const ef_domain *dom; /* borrowed for the create only */
    const ef_flow *flow;  /* likewise */
    double box[4];        /* xmin, xmax, ymin, ymax, cm */
    int nx, ny, nth;      /* cells in x, y and angle */
    double a_t, D_t;      /* translation: drift factor, diffusion cm^2/s */
    double a_r, D_r;      /* rotation: drift factor, diffusion rad^2/s */
    double lambda;        /* Jeffery's shape factor */
    int threads;          /* the most threads an operation may use */
    double mu_t, mu_r;    /* mobilities: a force's drift (cm/s per g cm/s^2), a torque's (rad/s per g cm^2/s^2) */
    int limited;          /* 1: every face's flux limited toward second order (below); the operator is then nonlinear */
    /* the particles' lag behind the flow, to first order in 1/Gamma (0:
     * the small-inertia limit): the drifts become
     *   a_t u - lag_t (u . grad) u,                       lag_t = a_t^2 / Gamma_t (s),
     *   a_r g - lag_r (a_t (u . grad) g + a_r g dg/dtheta), lag_r = a_r / Gamma (s) */
    double lag_t, lag_r;
} ef_kingrid_def;

typedef struct ef_kingrid ef_kingrid;

ef_kingrid *ef_kingrid_create(const ef_kingrid_def *def, ef_err *err);
void ef_kingrid_free(ef_kingrid *g);

/* Fluid cells; unknowns (cells x nth); the volume dx dy dtheta of one. */
size_t ef_kingrid_cells(const ef_kingrid *g);
size_t ef_kingrid_size(const ef_kingrid *g);
double ef_kingrid_volume(const ef_kingrid *g);
int ef_kingrid_angles(const ef_kingrid *g);

/* The centre of fluid cell c, cm. */
void ef_kingrid_centre(const ef_kingrid *g, size_t c, double *x, double *y);

/* The box's cells (nx, ny, of dx x dy cm), the periods (0 where a
 * direction is not periodic), and fluid cell c's place i + j nx in it. */
void ef_kingrid_layout(const ef_kingrid *g, int *nx, int *ny, double *dx, double *dy, double period[2]);
size_t ef_kingrid_place(const ef_kingrid *g, size_t c);

/* The uniform density of unit mass over the fluid and every angle. */
void ef_kingrid_uniform(const ef_kingrid *g, double *f);

/* The mass sum f dV, a compensated sum in index order (the same bits on
 * any thread count, and good to rounding of the result). */
double ef_kingrid_mass(const ef_kingrid *g, const double *f);

/* The operator's parts: df = A f (A = A_x + A_y + A_theta, linear unless
 * limited), or one
 * part alone (EF_KG_X, EF_KG_Y, EF_KG_THETA).  df is written, not added to. */
enum { EF_KG_X, EF_KG_Y, EF_KG_THETA, EF_KG_ALL };
void ef_kingrid_apply(const ef_kingrid *g, int part, const double *f, double *df);

/* 1 when the faces are limited: A f is then not linear in f (the
 * preconditioner and ef_kingrid_triplets still give the unlimited A). */
int ef_kingrid_limited(const ef_kingrid *g);

/* df = A(phi) f, the whole operator in the potential phi (as
 * ef_kingrid_set_potential would make it, to the bit), its coefficients
 * computed on the way and the grid's own left as they are: the
 * right-hand side of a potential that depends on f. */
void ef_kingrid_apply_in(const ef_kingrid *g, const double *phi, const double *f, double *df);

/* The largest rate at which a part moves density out of a cell, max |A_ii|
 * (1/s): the part's stiffness. */
double ef_kingrid_rate(const ef_kingrid *g, int part);

/* z = (I - s A_part)^-1 z in place (part EF_KG_X, EF_KG_Y or
 * EF_KG_THETA): (cyclic) tridiagonal solves along the part's lines, every
 * angle of a line sharing one factorisation, each solve backward stable. */
void ef_kingrid_solve(const ef_kingrid *g, int part, double s, double *z);

/* A potential phi[c nth + k] (energy, g cm^2/s^2, at cell c's centre and
 * angle cell k's centre angle) adds its force's and torque's drifts to
 * every face's: -mu_t dphi/dx across an x face, -mu_r dphi/dtheta across
 * an angle face (differences of phi between the face's two cells).  x, y
 * transport then depends on the angle: a factorisation per angle (the
 * banded one per angle while they fit its limit), and no shortcut for the
 * steady spatial density.  NULL takes the potential away.  The operator
 * stays linear, conservative and positive.  0, or an error (memory). */
int ef_kingrid_set_potential(ef_kingrid *g, const double *phi, ef_err *err);

/* phi += the ghosts' potential (MODEL.md, "Walls"): the sum over ghosts
 * (x, y, theta triples) of the pair potential of a particle of length l,
 * width d with the ghost, strength eps, across a periodic seam the
 * nearest image.  sub = 1: at every cell and angle centre.  sub > 1 (and
 * kT > 0): the cell's free energy -kT log <exp(-phi / kT)> over sub^3
 * points of the cell and its angle cell (sub above 8 counts as 8), so
 * that a cell half inside the excluded layer holds the Boltzmann weight it
 * covers: the layer rises from 0 to 2,700 kT across one 0.25 cm cell, and
 * centre values make a staircase of it.  0, or -1 out of memory (phi
 * unchanged). */
int ef_kingrid_add_ghosts(const ef_kingrid *g, double l, double d, double eps, const double *ghosts, size_t nghost,
                          double kT, int sub, double *phi);

/* The preconditioner's x, y factor for s: M_xy = I - s (A_x + A_y), the
 * same for every angle (with a potential, one per angle), over the whole
 * grid ordered y fastest (bandwidth ny), factored by GSL's banded LU.  The faces across a periodic x seam
 * lie outside the band and are left out (GMRES makes up for them).  A
 * grid whose band would take more than 1 GiB has none: then the x and y
 * line solves stand in.  0, or an error if the LU fails. */
int ef_kingrid_factor(ef_kingrid *g, double s, ef_err *err);

/* The steady spatial density rho = sum_k f_k dtheta: x, y transport does
 * not depend on theta, and the angle part keeps each cell's mass, so rho
 * obeys d rho/dt = A_xy rho alone, and its steady state is A_xy's null
 * vector, found by inverse iteration on the banded factor.  f gets it
 * spread evenly over the angles, with unit mass; *change: the last
 * iteration's mean relative change (INFINITY without a band, or with a
 * potential, which makes x, y transport depend on theta: f unset).
 * Exact where the band holds every face (a domain periodic in both x and
 * y leaves the x seam out: then a start, not the answer). */
int ef_kingrid_steady_density(ef_kingrid *g, double *f, double *change, ef_err *err);

/* The operator A (its coefficients as they are: with a potential, the
 * potential's) as triplets: entry e is A(row[e], col[e]) += val[e],
 * duplicates adding, every face of every direction (the periodic seams
 * too) as 4 entries.  ef_kingrid_triplets_max bounds the count; returns
 * the count written.  For a direct solve of A's systems. */
size_t ef_kingrid_triplets_max(const ef_kingrid *g);
size_t ef_kingrid_triplets(const ef_kingrid *g, int64_t *row, int64_t *col, double *val);

/* The fluid cells' connected pieces (neighbours along x and y, across
 * periodic seams): with D_t > 0 and D_r > 0 and one piece the operator is
 * irreducible, and its steady state is unique (one null vector). */
int ef_kingrid_pieces(const ef_kingrid *g);

/* 1 if the grid has the banded factor (else line solves). */
int ef_kingrid_banded(const ef_kingrid *g);

/* The preconditioner: z = M_xy^-1 (I - s A_theta)^-1 r, with M_xy the
 * banded factor if ef_kingrid_factor(g, s) made it, else the product of
 * line solves (I - s A_y)^-1 (I - s A_x)^-1; z may be r.  Every factor has
 * unit column sums, as A's are zero, so z has r's sum: it keeps the mass
 * (the banded one up to the seam faces it leaves out, which move none). */
void ef_kingrid_precond(const ef_kingrid *g, double s, const double *r, double *z);

/* The density per cell, rho_c = sum_k f dtheta (1/cm^2), and the order
 * <cos 2 theta>, <sin 2 theta> there (0 where rho_c = 0), integrated
 * exactly over each angle cell; any of the outputs may be NULL. */
void ef_kingrid_moments(const ef_kingrid *g, const double *f, double *rho, double *c2, double *s2);

/* The share of the mass in each of nbins equal bins of [0, pi) among the
 * cells where in_region[c] is nonzero (NULL: all), angle cells split
 * between bins by their overlap; returns the region's mass. */
double ef_kingrid_histogram(const ef_kingrid *g, const double *f, const unsigned char *in_region, int nbins,
                            double *freq);

#endif
