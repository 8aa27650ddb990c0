/* ef_err — the one error convention and the one place that formats messages.
 *
 * Codes follow SUNDIALS' RHS convention: 0 ok, > 0 recoverable (a solver may
 * retry with a smaller step), < 0 fatal.  Every fatal error carries a message
 * that names where (file:line, key, particle) and what was expected; callers
 * add context by prefixing, never by printing. */
#ifndef EF_ERR_H
#define EF_ERR_H

enum {
    EF_OK = 0,
    EF_EINPUT = -1,   /* bad case file, command line or data file */
    EF_EIO = -2,      /* a file could not be read or written */
    EF_ESOLVER = -3,  /* the integrator failed */
    EF_EDOMAIN = -4,  /* a particle left the fluid domain */
    EF_ENOMEM = -5
};

typedef struct ef_err {
    int code;
    char msg[1024];
} ef_err;

/* Record an error (printf-style) and return its code; a NULL err is allowed. */
int ef_err_set(ef_err *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Put "context: " in front of the message already held. */
int ef_err_prefix(ef_err *err, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

#endif
