/* ef_params — see ef_params.h and MODEL.md ("The paper's channel case"):
 * the paper's m = 0.97 g and its friction table come out when the printed
 * radii are doubled (semi-axes 2l, 2d), with water's eta = 0.01 g/(cm s)
 * and the printed m and I; its "1.36" reads as 0.36. */
#include "ef_params.h"

#include "ef_shape.h"

typedef struct reading {
    const char *name;
    double L, D;   /* semi-axes, cm */
    int case_mass; /* 1: divide by the case's m and I; 0: by the geometric ones */
} reading;

void ef_params_print(const ef_case *c, FILE *fp)
{
    const double l = c->length, d = c->width, rho = c->density, eta = c->viscosity;
    fprintf(fp, "ellipflow params: %s\n\n", c->path);
    fprintf(fp, "case values\n  l = %g cm, d = %g cm, m = %g g, I = %g g cm^2\n"
                "  gamma = %g 1/s, gammabar = %g 1/s, A = %g, B = %g, eps0 = %g, wall eps = %g\n",
            l, d, c->mass, c->inertia, c->gamma, c->gammabar, c->A, c->B, c->eps0,
            c->eps0 * c->wall_factor);
    fprintf(fp, "  lambda = (l^2 - d^2)/(l^2 + d^2) = %.6f   (l/d = %.4g)\n\n",
            ef_shape_lambda(l, d), l / d);

    fprintf(fp, "mass and inertia of a prolate spheroid, m = rho 4/3 pi L D^2, I = m (L^2 + D^2)/5\n"
                "(density %g g/cm^3).  l and d are the ellipse's full axes (the potential's contact\n"
                "distances, and what the figures and VTK draw), so its semi-axes are L = l/2, D = d/2;\n"
                "a case that sets [particles] density and not mass (inertia) gets this first reading\n", rho);
    fprintf(fp, "  %-34s %-14s %10s %12s\n", "reading", "L, D (cm)", "m (g)", "I (g cm^2)");
    const double Ls[3] = { l / 2, l, 2 * l }, Ds[3] = { d / 2, d, 2 * d };
    const char *names[3] = { "full axes l, d (L=l/2, D=d/2)", "semi-axes as printed (L=l, D=d)",
                             "printed radii doubled (L=2l, D=2d)" };
    for (int k = 0; k < 3; k++) {
        double m = ef_shape_spheroid_mass(Ls[k], Ds[k], rho);
        fprintf(fp, "  %-34s %-6g %-7g %10.4f %12.5f\n", names[k], Ls[k], Ds[k], m,
                ef_shape_spheroid_inertia(m, Ls[k], Ds[k]));
    }
    fprintf(fp, "  %-34s %-14s %10g %12g\n", "the case uses", "", c->mass, c->inertia);

    fprintf(fp, "  paper prints m = 0.97 g, I = 0.25 g cm^2 (for l = 0.49, d = 0.25, rho = 0.95):\n"
                "  its m is the doubled reading; its I is about 7%% above m (L^2 + D^2)/5 of that reading\n");
    if (c->contact && c->contact[0]) {
        fprintf(fp, "\nthe stiffest contact (%s): omega = %.4g rad/s, with the 1/N and eps0 x wall_factor\n"
                    "  of the case; %s is stable there for h < %.4g s", c->contact, c->contact_omega, c->solver_kind,
                c->step_limit);
        if (c->step > 0 && c->step > c->step_limit)
            fprintf(fp, ": the case's step %g s is ABOVE it (a particle may be shot through a wall)", c->step);
        else if (c->step == EF_STEP_AUTO)
            fprintf(fp, "; step = auto takes %.6g s", c->step_used);
        fputc('\n', fp);
    }
    fputc('\n', fp);

    fprintf(fp, "Perrin friction rates (1/s), viscosity eta = %g g/(cm s):\n"
                "  gamma_t = T_t / m, gamma_r = T_r / I  (MODEL.md formulas, T_t^D with +2L)\n", eta);
    fprintf(fp, "  %-44s %9s %9s %9s %9s\n", "reading", "gamma_t^L", "gamma_t^D", "gamma_r^L",
            "gamma_r^D");
    fprintf(fp, "  %-44s %9s %9s %9s %9s\n", "paper prints (for its case)", "0.11", "0.12", "0.2",
            "1.36");
    const reading rs[4] = {
        { "L=2l, D=2d, case m and I  (MODEL.md reading)", 2 * l, 2 * d, 1 },
        { "L=2l, D=2d, geometric m and I", 2 * l, 2 * d, 0 },
        { "L=l, D=d, case m and I", l, d, 1 },
        { "L=l, D=d, geometric m and I", l, d, 0 },
    };
    double tl = 0, td = 0;
    for (int k = 0; k < 4; k++) {
        const reading *r = &rs[k];
        double m = r->case_mass ? c->mass : ef_shape_spheroid_mass(r->L, r->D, rho);
        double I = r->case_mass ? c->inertia : ef_shape_spheroid_inertia(m, r->L, r->D);
        ef_shape_perrin p = ef_shape_perrin_eval(r->L, r->D, eta);
        fprintf(fp, "  %-44s %9.3f %9.3f %9.3f %9.3f\n", r->name, p.Tt_L / m, p.Tt_D / m,
                p.Tr_L / I, p.Tr_D / I);
        if (k == 0) tl = p.Tt_L / m, td = p.Tt_D / m;
    }
    fprintf(fp, "\n  With the paper's l = 0.49, d = 0.25, m = 0.97, I = 0.25 the first reading gives\n"
                "  0.116, 0.133, 0.200, 0.364: the paper's 0.11, 0.12, 0.2 and its \"1.36\" read as 0.36\n"
                "  (the top of its gammabar grid). Its printed eta = 0.001 is a typo for water's 0.01.\n");
    fprintf(fp, "  gamma: mean of gamma_t^L and gamma_t^D in that reading = %.4f; the case uses %g\n"
                "  (the paper takes 0.115, the mean of its printed 0.11 and 0.12).\n", 0.5 * (tl + td),
            c->gamma);
}
