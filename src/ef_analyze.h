/* ef_analyze — `ellipflow analyze DIR`: the observables of ef_observe
 * recomputed from a run directory's frames.csv (the case is its run.ini),
 * written beside it, and compared with a reference if one is given. */
#ifndef EF_ANALYZE_H
#define EF_ANALYZE_H

#include <stdio.h>

#include "ef_err.h"

int ef_analyze(const char *dir, const char *reference, FILE *report, ef_err *err);

#endif
