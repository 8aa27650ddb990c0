/* Fuzz the initial-state CSV reader (x,y,vx,vy,theta,omega). */
#include <stdlib.h>

#include "ef_domain.h"
#include "ef_init.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".csv");
    ef_err err = { 0 };
    ef_domain *dom = ef_domain_create(&(ef_domain_def){ "box", -1e3, 1e3, -1e3, 1e3 }, &err);
    double *y = NULL;
    size_t n = 0;
    if (path && dom && ef_init_read_csv(path, dom, &y, &n, &err) == 0) free(y);
    ef_domain_free(dom);
    return 0;
}
