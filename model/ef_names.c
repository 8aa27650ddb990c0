/* ef_names — see ef_names.h. */
#include "ef_names.h"

#include <string.h>

const char *ef_names_join(ef_name_fn name, const char *sep, char *buf, size_t size)
{
    size_t used = 0;
    if (size) buf[0] = 0;
    for (int i = 0; name(i) && used + 1 < size; i++) {
        const char *parts[2] = { i ? sep : "", name(i) };
        for (int k = 0; k < 2; k++) {
            size_t n = strlen(parts[k]);
            if (n > size - 1 - used) n = size - 1 - used;
            memcpy(buf + used, parts[k], n);
            used += n;
        }
        buf[used] = 0;
    }
    return buf;
}

int ef_names_has(ef_name_fn name, const char *s)
{
    for (int i = 0; s && name(i); i++)
        if (!strcmp(name(i), s)) return 1;
    return 0;
}

int ef_names_listed(const char *list, const char *word)
{
    size_t n = strlen(word);
    if (!n) return 0;
    for (const char *p = list; (p = strstr(p, word)); p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || !p[n])) return 1;
    return 0;
}
