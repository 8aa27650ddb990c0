/* ef_shape — see ef_shape.h.  The Perrin formulas are MODEL.md's, with the
 * paper's sign typo in T_t^D corrected (+2L): only then do all four reach the
 * sphere limits 6 pi eta L and 8 pi eta L^3 as D -> L. */
#include "ef_shape.h"

#include <math.h>

double ef_shape_lambda(double l, double d)
{
    return (l * l - d * d) / (l * l + d * d);
}

double ef_shape_spheroid_mass(double L, double D, double rho)
{
    return rho * 4.0 / 3.0 * M_PI * L * D * D;
}

double ef_shape_spheroid_inertia(double m, double L, double D)
{
    return m * (L * L + D * D) / 5.0;
}

ef_shape_perrin ef_shape_perrin_eval(double L, double D, double eta)
{
    double e2 = L * L - D * D;
    double e = sqrt(e2);
    ef_shape_perrin p;
    p.S = 2.0 / e * log((L + e) / D);
    p.Tt_L = 16.0 * M_PI * eta * e2 / ((2.0 * L * L - D * D) * p.S - 2.0 * L);
    p.Tt_D = 32.0 * M_PI * eta * e2 / ((2.0 * L * L - 3.0 * D * D) * p.S + 2.0 * L);
    p.Tr_L = 32.0 / 3.0 * M_PI * eta * e2 * D * D / (2.0 * L - D * D * p.S);
    p.Tr_D = 32.0 / 3.0 * M_PI * eta * (L * L * L * L - D * D * D * D)
             / ((2.0 * L * L - D * D) * p.S - 2.0 * L);
    return p;
}
