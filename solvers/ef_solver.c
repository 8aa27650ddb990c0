/* ef_solver — the integrator table and the dispatch; see ef_solver.h. */
#include "ef_solver.h"

#include <stdlib.h>
#include <string.h>

#include "ef_names.h"

struct ef_solver {
    const ef_solver_ops *ops;
    void *impl;
};

static const ef_solver_ops *const kinds[] = {
    &ef_solver_cvode_bdf, &ef_solver_cvode_adams, &ef_solver_erk,
    &ef_solver_lie, &ef_solver_strang, &ef_solver_baoab, &ef_solver_em,
};
enum { NKINDS = sizeof kinds / sizeof kinds[0] };

static const ef_solver_ops *find(const char *name)
{
    for (int k = 0; k < NKINDS; k++)
        if (name && strcmp(name, kinds[k]->name) == 0) return kinds[k];
    return NULL;
}

const char *ef_solver_kind_name(int i) { return i >= 0 && i < NKINDS ? kinds[i]->name : NULL; }

int ef_solver_kind_reads(const char *kind, const char *key)
{
    const ef_solver_ops *ops = find(kind);
    return ops && ef_names_listed(ops->keys, key);
}

int ef_solver_kind_info(const char *kind, int *stochastic, int *needs_step)
{
    const ef_solver_ops *ops = find(kind);
    if (!ops) return 0;
    if (stochastic) *stochastic = ops->stochastic;
    if (needs_step) *needs_step = ops->needs_step;
    return 1;
}

ef_solver *ef_solver_create(const ef_solver_def *def, ef_system *sys,
                            double t0, const double *y0, ef_err *err)
{
    const ef_solver_ops *ops = find(def->kind);
    if (!ops) {
        char names[128];
        ef_err_set(err, EF_EINPUT, "unknown solver kind '%s' (expected %s)", def->kind ? def->kind : "",
                   ef_names_join(ef_solver_kind_name, "|", names, sizeof names));
        return NULL;
    }
    ef_solver *s = malloc(sizeof *s);
    if (!s) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    s->ops = ops;
    s->impl = ops->create(def, sys, t0, y0, err);
    if (!s->impl) {
        free(s);
        return NULL;
    }
    return s;
}

void ef_solver_free(ef_solver *s)
{
    if (!s) return;
    s->ops->free(s->impl);
    free(s);
}

int ef_solver_advance(ef_solver *s, double tout, double *y, ef_err *err)
{
    return s->ops->advance(s->impl, tout, y, err);
}

void ef_solver_set_max_step(ef_solver *s, double hmax)
{
    if (s->ops->set_max_step) s->ops->set_max_step(s->impl, hmax);
}

void ef_solver_get_stats(const ef_solver *s, ef_solver_stats *st)
{
    memset(st, 0, sizeof *st);
    s->ops->stats(s->impl, st);
}

int ef_solver_saves(const ef_solver *s) { return s->ops->save != NULL; }

void ef_solver_put_kind(ef_pack *b, const char *kind)
{
    const size_t len = strlen(kind);
    ef_pack_put_size(b, len);
    ef_pack_put(b, kind, len);
}

int ef_solver_expect_kind(ef_pack *b, const char *kind)
{
    const size_t len = strlen(kind);
    char name[64] = { 0 };
    if (!ef_pack_expect_size(b, len) || len >= sizeof name) return b->bad = 1;
    ef_pack_get(b, name, len);
    if (strcmp(name, kind)) b->bad = 1;
    return b->bad;
}

void ef_solver_save(const ef_solver *s, ef_pack *b)
{
    ef_solver_put_kind(b, s->ops->name);
    if (s->ops->save) s->ops->save(s->impl, b);
}

int ef_solver_load(ef_solver *s, ef_pack *b)
{
    if (ef_solver_expect_kind(b, s->ops->name)) return 1;
    if (s->ops->load) s->ops->load(s->impl, b);
    return b->bad;
}
