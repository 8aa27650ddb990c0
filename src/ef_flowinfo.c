/* ef_flowinfo — see ef_flowinfo.h.  Fluxes are integrals of u_x along a
 * vertical line, by GSL's adaptive Gauss-Kronrod (gsl_integration_qag) on
 * the flow's own interpolant. */
#include "ef_flowinfo.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include <gsl/gsl_integration.h>

#include "ef_domain.h"
#include "ef_flow.h"

typedef struct line_ctx {
    const ef_flow *flow;
    const ef_flowinfo_section *sec;
} line_ctx;

/* the normal velocity at s along the section */
static double un_at(double s, void *p)
{
    const line_ctx *l = p;
    ef_flow_sample fs;
    if (l->sec->axis == 'x') {
        ef_flow_eval(l->flow, l->sec->at, s, &fs);
        return fs.u[0];
    }
    ef_flow_eval(l->flow, s, l->sec->at, &fs);
    return fs.u[1];
}

static double flux(const ef_flow *flow, const ef_flowinfo_section *sec)
{
    line_ctx l = { flow, sec };
    gsl_function f = { un_at, &l };
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(1000);
    double r = NAN, abserr;
    /* a failed tolerance (a kink at a solid) still leaves the best estimate in r;
     * main() turns GSL's abort-on-error handler off */
    gsl_integration_qag(&f, sec->s0, sec->s1, 1e-9, 1e-7, 1000, GSL_INTEG_GAUSS21, w, &r, &abserr);
    gsl_integration_workspace_free(w);
    return r;
}

int ef_flowinfo_run(ef_case *c, ef_flowinfo *fi, const char *sample, double spacing, ef_err *err)
{
    memset(fi, 0, sizeof *fi);
    int rc = ef_case_validate(c, err);
    if (rc) return rc;
    ef_flow *flow = ef_case_flow(c, err);
    if (!flow) return err->code;
    fi->has_extent = ef_flow_extent(flow, fi->extent);
    ef_sim_def def;
    ef_case_sim_def(c, flow, &def);
    ef_domain *dom = ef_domain_create(&def.domain, err);
    double box[4];
    if (dom && !ef_domain_bounds(dom, box)) {
        rc = ef_err_set(err, EF_EINPUT, "%s: flow-info needs a bounded domain (box or channel)", c->path);
        goto done;
    }
    if (!dom) {
        rc = err->code;
        goto done;
    }
    FILE *fp = NULL;
    char part[EF_PATH_MAX + 8];
    if (sample) {
        snprintf(part, sizeof part, "%s.part", sample);
        if (!(fp = fopen(part, "w"))) {
            rc = ef_err_set(err, EF_EIO, "%s: cannot write: %s", part, strerror(errno));
            goto done;
        }
        fputs("x,y,ux,uy,speed\n", fp);
        /* the walls first, as comment lines "# wall x0 y0 x1 y1" for plots */
        const ef_domain_segment *ws;
        size_t nws = ef_domain_walls(dom, &ws);
        for (size_t k = 0; k < nws; k++)
            fprintf(fp, "# wall %g %g %g %g\n", ws[k].x0, ws[k].y0, ws[k].x1, ws[k].y1);
    }
    /* fluid samples on a fine grid (0.02 cm) for speed and divergence */
    const double h = 0.02;
    double sd2 = 0, sg2 = 0;
    long ns = 0;
    for (double y = box[2] + 0.5 * h; y < box[3]; y += h)
        for (double x = box[0] + 0.5 * h; x < box[1]; x += h) {
            if (!ef_domain_contains(dom, x, y)) continue;
            ef_flow_sample s;
            ef_flow_eval(flow, x, y, &s);
            double sp = hypot(s.u[0], s.u[1]), dv = s.J[0][0] + s.J[1][1];
            if (sp > fi->umax) fi->umax = sp, fi->umax_x = x, fi->umax_y = y;
            fi->div_max = fmax(fi->div_max, fabs(dv));
            sd2 += dv * dv;
            sg2 += s.J[0][0] * s.J[0][0] + s.J[0][1] * s.J[0][1] + s.J[1][0] * s.J[1][0]
                   + s.J[1][1] * s.J[1][1];
            ns++;
        }
    fi->div_rms = ns ? sqrt(sd2 / (double)ns) : 0;
    fi->grad_rms = ns ? sqrt(sg2 / (double)ns) : 0;
    if (fp) {
        /* a full grid (outside the fluid: nan), so that it plots as an image */
        for (double y = box[2] + 0.5 * spacing; y < box[3]; y += spacing)
            for (double x = box[0] + 0.5 * spacing; x < box[1]; x += spacing) {
                ef_flow_sample s;
                ef_flow_eval(flow, x, y, &s);
                if (ef_domain_contains(dom, x, y))
                    fprintf(fp, "%.6g,%.6g,%.6g,%.6g,%.6g\n", x, y, s.u[0], s.u[1], hypot(s.u[0], s.u[1]));
                else
                    fprintf(fp, "%.6g,%.6g,nan,nan,nan\n", x, y);
            }
        int bad = ferror(fp);
        if (fclose(fp) || bad || rename(part, sample)) {
            rc = ef_err_set(err, EF_EIO, "%s: write error", sample);
            goto done;
        }
    }
    /* the walls: speed sampled along every segment */
    const ef_domain_segment *w;
    size_t nw = ef_domain_walls(dom, &w);
    for (size_t k = 0; k < nw; k++)
        for (int i = 0; i <= 400; i++) {
            double t = i / 400.0;
            ef_flow_sample s;
            ef_flow_eval(flow, w[k].x0 + t * (w[k].x1 - w[k].x0), w[k].y0 + t * (w[k].y1 - w[k].y0), &s);
            fi->wall_umax = fmax(fi->wall_umax, hypot(s.u[0], s.u[1]));
        }
    /* cross-sections */
    if (!strcmp(c->domain_kind, "channel")) {
        /* MODEL.md's channel (ef_domain_channel): the upper and lower channel
         * at 1/6, 1/2 and 5/6 of the divider's length, the outlet, and the
         * right end above the divider's centre line; the inlet slot's grid
         * flux reads low (its end nodes are wall corners), so the balance
         * uses the outlet */
        const ef_domain_channel *g = ef_domain_channel_geometry();
        for (int k = 1; k <= 5; k += 2) {
            double x = g->div_x0 + (g->div_x1 - g->div_x0) * k / 6;
            fi->sec[fi->nsections++] = (ef_flowinfo_section){ "upper channel", 'x', x, g->div_y1, g->height, 0 };
            fi->sec[fi->nsections++] = (ef_flowinfo_section){ "lower channel", 'x', x, 0.0, g->div_y0, 0 };
        }
        fi->sec[fi->nsections++] = (ef_flowinfo_section){ "outlet", 'x', g->length, 0.0, g->outlet_y1, 0 };
        fi->sec[fi->nsections++] = (ef_flowinfo_section){ "riser (up)", 'y', 0.5 * (g->div_y0 + g->div_y1),
                                                          g->div_x1, g->length, 0 };
    } else {
        for (int k = 1; k <= 3; k++)
            fi->sec[fi->nsections++] = (ef_flowinfo_section){ "", 'x', box[0] + k * (box[1] - box[0]) / 4,
                                                              box[2], box[3], 0 };
    }
    for (int k = 0; k < fi->nsections; k++)
        fi->sec[k].flux = flux(flow, &fi->sec[k]);
done:
    ef_domain_free(dom);
    ef_flow_free(flow);
    return rc;
}

void ef_flowinfo_print(const ef_case *c, const ef_flowinfo *fi, FILE *fp)
{
    fprintf(fp, "flow-info: %s (flow %s, domain %s)\n", c->path, c->flow_kind, c->domain_kind);
    if (fi->has_extent)
        fprintf(fp, "  grid extent         x in [%g, %g], y in [%g, %g] cm (no flow beyond)\n", fi->extent[0],
                fi->extent[1], fi->extent[2], fi->extent[3]);
    fprintf(fp, "  largest speed       %.5g cm/s at (%.3g, %.3g) cm\n", fi->umax, fi->umax_x, fi->umax_y);
    fprintf(fp, "  divergence          max %.3g 1/s, rms %.3g 1/s (rms |grad u| %.3g 1/s: ratio %.2g;\n"
                "                      a sampled field is divergence-free only to its interpolation error,\n"
                "                      largest at corners and jets)\n",
            fi->div_max, fi->div_rms, fi->grad_rms, fi->grad_rms > 0 ? fi->div_rms / fi->grad_rms : 0.0);
    fprintf(fp, "  speed on the walls  max %.3g cm/s (no slip: 0; openings such as an inlet or outlet,\n"
                "                      closed by ghosts in the particle model, show their speed)\n",
            fi->wall_umax);
    fprintf(fp, "  volume flux per unit depth (cm^2/s), integral of the normal velocity:\n");
    for (int k = 0; k < fi->nsections; k++) {
        const ef_flowinfo_section *q = &fi->sec[k];
        char other = q->axis == 'x' ? 'y' : 'x';
        fprintf(fp, "    %c = %-5g %c in [%g, %g]: %+.7g  %s\n", q->axis, q->at, other, q->s0, q->s1, q->flux,
                q->label);
    }
    if (!strcmp(c->domain_kind, "channel"))
        fprintf(fp, "  (the inflow, the paper's 66.24 l/h over the 2.5 cm depth, is 7.36 cm^2/s.  The left\n"
                    "   end is closed, so the upper (leftward) and lower (rightward) fluxes balance; the right\n"
                    "   end joins the channels, so lower = outlet + riser: the loop carries the inflow plus\n"
                    "   what the jet drags back up the right end.  Grid fluxes at the openings read a few\n"
                    "   per cent low: their end nodes are wall corners)\n");
}
