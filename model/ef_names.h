/* ef_names — a family's names (flow kinds, domain kinds, solver kinds, ERK
 * tables) read from the family's own table, so that messages and --help
 * never keep a second, hand-written list. */
#ifndef EF_NAMES_H
#define EF_NAMES_H

#include <stddef.h>

/* The i-th name of a family (i = 0, 1, ...), NULL past the end. */
typedef const char *(*ef_name_fn)(int i);

/* The names joined by sep ("uniform|shear|..."), cut to fit buf; returns buf. */
const char *ef_names_join(ef_name_fn name, const char *sep, char *buf, size_t size);

/* 1 if s is one of the names. */
int ef_names_has(ef_name_fn name, const char *s);

/* 1 if the space-separated list (a table row's "ux uy") holds word. */
int ef_names_listed(const char *list, const char *word);

#endif
