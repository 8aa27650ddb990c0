/* ef_fit_report — the fit's results as files (fit.csv: every grid point;
 * fit.ini: the best point, runners-up, the consistent set, the refined
 * estimate, failures) and as the summary printed to the user. */
#ifndef EF_FIT_REPORT_H
#define EF_FIT_REPORT_H

#include <stdio.h>

#include "ef_case.h"
#include "ef_err.h"
#include "ef_fit.h"
#include "ef_reference.h"

int ef_fit_write(const char *dir, const ef_case *c, const ef_fit_result *res, const char *refpath,
                 ef_err *err);
/* truth: the case's [fit] truth (gammabar, B), or NULL */
void ef_fit_report(FILE *report, const ef_fit_result *res, int R, const char *refpath, const ef_reference *ref,
                   const double *truth, const char *outdir);

#endif
