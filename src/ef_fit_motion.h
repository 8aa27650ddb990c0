/* ef_fit_motion — the motion fit's results as files (the [motion_fit]
 * section of fit.ini, fit_motion.csv: every grid point; motion_stats.csv:
 * each statistic, the reference's value and the best point's) and as the
 * summary printed to the user. */
#ifndef EF_FIT_MOTION_H
#define EF_FIT_MOTION_H

#include <stdio.h>

#include "ef_case.h"
#include "ef_err.h"
#include "ef_fit.h"

/* The [motion_fit] section of fit.ini, written to fp. */
void ef_fit_motion_ini(FILE *fp, const ef_fit_result *res, const ef_case *c);

/* fit_motion.csv and motion_stats.csv in dir (as NAME.part, renamed once
 * complete); nothing if the motion fit did not run. */
int ef_fit_motion_write(const char *dir, const ef_fit_result *res, int R, ef_err *err);

void ef_fit_motion_report(FILE *fp, const ef_fit_result *res, const ef_case *c, int R, const char *outdir);

#endif
