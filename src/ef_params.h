/* ef_params — `ellipflow params`: the quantities a case's geometry implies
 * (lambda, mass, inertia, Perrin friction rates) beside the values the case
 * uses and the paper's printed numbers, with the reading that gives each. */
#ifndef EF_PARAMS_H
#define EF_PARAMS_H

#include <stdio.h>

#include "ef_case.h"

void ef_params_print(const ef_case *c, FILE *fp);

#endif
