/* ef_verify_order — the integrators' orders against exact answers: every
 * ERK table at fixed steps, CVODE against its tolerance, and the energy
 * drift of colliding particles at the integrator's order (conservation). */
#ifndef EF_VERIFY_ORDER_H
#define EF_VERIFY_ORDER_H

#include "ef_conv.h"
#include "ef_err.h"

/* Fixed-step global error of an ERK table on the exact shear + Jeffery
 * problem (one particle, G = 1.3, l/d = 1.96, gamma = 0.83, T = 4 s; its
 * error is that of the linear translation: the stability polynomial's
 * order), over 4+ steps; *order gets the table's order. */
int ef_verify_erk_order(const char *table, ef_conv *c, int *order, ef_err *err);
/* The same on the exact nonlinear problem (the particle launched across a
 * plane Poiseuille flow): the order conditions that a linear problem
 * leaves out.  A table must reach its order here; it may exceed it, where
 * this problem's leading error term is small (Fehlberg 13(7)8: local
 * slopes 9 to 9.7 down to rounding). */
int ef_verify_erk_order_nonlinear(const char *table, ef_conv *c, int *order, ef_err *err);
/* Whether the order problem tests the nonlinear order conditions: at the
 * step h, the errors of the two 3-stage third-order tables (Knoth-Wolke,
 * Bogacki-Shampine's third-order solution) on it (*kw, *bs) and on the
 * linear shear problem (*kw_lin, *bs_lin), where one stability polynomial
 * makes them equal. */
int ef_verify_order_separation(double h, double *kw, double *bs, double *kw_lin, double *bs_lin, ef_err *err);
/* CVODE: error against rtol (h = rtol in the table) on the exact shear +
 * Jeffery problem (G = 1.3). */
int ef_verify_cvode_tol(const char *kind, ef_conv *c, ef_err *err);

/* Conservation with walls, no friction, noise or flow: energy drift of 5
 * colliding particles against the fixed step (the table's order); baoab at
 * A = B = 0 (velocity Verlet, order 2); momentum and angular momentum
 * drift without walls (ERK adaptive, tight tolerance). */
int ef_verify_energy(const char *table, ef_conv *c, int *order, ef_err *err);
int ef_verify_energy_baoab(ef_conv *c, ef_err *err);
int ef_verify_momentum(double *dp_rel, double *dL_rel, double *dE_rel, ef_err *err);

#endif
