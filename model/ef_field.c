/* ef_field — see ef_field.h: the field's storage, for the readers. */
#include "ef_field.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void ef_field_clear(ef_field *f)
{
    free(f->ux);
    free(f->uy);
    free(f->solid);
    memset(f, 0, sizeof *f);
}

/* nx*ny, or 0 if the product overflows what we could allocate. */
size_t ef_field_nodes(size_t nx, size_t ny)
{
    if (nx && ny > SIZE_MAX / (3 * sizeof(double)) / nx) return 0;
    return nx * ny;
}

int ef_field_alloc(ef_field *f, int with_solid, ef_err *err)
{
    size_t n = ef_field_nodes(f->nx, f->ny);
    f->ux = n ? malloc(n * sizeof *f->ux) : NULL;
    f->uy = n ? malloc(n * sizeof *f->uy) : NULL;
    f->solid = with_solid && n ? calloc(n, 1) : NULL;
    if (!f->ux || !f->uy || (with_solid && !f->solid)) {
        ef_field_clear(f);
        return ef_err_set(err, EF_ENOMEM, "out of memory for a %zu x %zu flow grid", f->nx, f->ny);
    }
    return 0;
}
