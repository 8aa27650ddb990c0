/* ef_verify_model — the model's terms against exact answers: the
 * potential's derivatives, Jeffery orbits, inertial rotation, translation,
 * the Perrin limits.  Each function runs one study and returns what it
 * measured; ef_verify.h judges it. */
#ifndef EF_VERIFY_MODEL_H
#define EF_VERIFY_MODEL_H

#include "ef_conv.h"
#include "ef_err.h"

/* Potential: force and torques against central differences of U over 40
 * random pairs inside the support.  force/torque: max error against the FD
 * step; *sym: max |U_ij - U_ji| + |F_i + F_j| relative; *outside: max |U|
 * over 10,000 random pairs at (1 + 1e-9) times the cut-off (must be 0). */
int ef_verify_potential(ef_conv *force, ef_conv *torque, double *sym, double *outside);

/* Jeffery orbit in shear (rotation = jeffery): max |theta - exact| over
 * `periods` periods with ERK adaptive at rtol; measured period vs exact. */
int ef_verify_jeffery(double G, double r, double periods, double rtol, double *max_err,
                      double *period, double *period_exact, ef_err *err);

/* Inertial rotation in shear: period T(gammabar) for each gammabar[k];
 * the prediction T_J - 2 pi kappa (r-1)^2/gammabar^2. */
int ef_verify_inertial(double G, double r, const double *gammabar, int n, double *T,
                       double *T_pred, double *T_J, ef_err *err);

/* Translation in uniform and in shear flow against the exact solutions:
 * max state error over [0, 8 s] with `kind` at rtol (adaptive). */
int ef_verify_translation(const char *kind, double rtol, double *err_uniform,
                          double *err_shear, ef_err *err);

/* Perrin sphere limits: relative distance of the four coefficients
 * from 6 pi eta L, 8 pi eta L^3 at D = L (1 - delta[k]). */
void ef_verify_perrin(const double *delta, int n, double (*rel)[4]);

#endif
