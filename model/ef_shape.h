/* ef_shape — what a particle's geometry implies: Jeffery's shape factor,
 * spheroid mass and inertia, and the Perrin-type friction coefficients of a
 * prolate spheroid (MODEL.md, "The paper's channel case").  Pure functions. */
#ifndef EF_SHAPE_H
#define EF_SHAPE_H

/* lambda = (l^2 - d^2)/(l^2 + d^2), the Jeffery shape factor (l, d in cm). */
double ef_shape_lambda(double l, double d);

/* Prolate spheroid of semi-axes L > D (cm) and density rho (g/cm^3):
 * m = rho (4/3) pi L D^2 (g) and the paper's I = m (L^2 + D^2)/5 (g cm^2). */
double ef_shape_spheroid_mass(double L, double D, double rho);
double ef_shape_spheroid_inertia(double m, double L, double D);

/* Friction coefficients (g/s for translation, g cm^2/s for rotation) of a
 * prolate spheroid with semi-axes L > D (cm) in a fluid of dynamic
 * viscosity eta (g/(cm s)).  Along (L) and across (D) the long axis. */
typedef struct ef_shape_perrin {
    double S;            /* shape integral, 1/cm */
    double Tt_L, Tt_D;   /* translation */
    double Tr_L, Tr_D;   /* rotation */
} ef_shape_perrin;

ef_shape_perrin ef_shape_perrin_eval(double L, double D, double eta);

#endif
