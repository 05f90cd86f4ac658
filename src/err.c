/* err.c - errors as values */
#include <stdarg.h>
#include <stdio.h>

#include "drl.h"

drl_status drl_err_set(drl_err *err, drl_status code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->code = code;
    }
    return code;
}

const char *drl_status_name(drl_status s)
{
    switch (s) {
    case DRL_OK: return "ok";
    case DRL_EINVAL: return "invalid parameter";
    case DRL_EDIVERGE: return "diverged";
    case DRL_ENOMEM: return "out of memory";
    case DRL_EIO: return "i/o error";
    case DRL_EPARSE: return "parse error";
    case DRL_ESTOP: return "run ended early";
    }
    return "unknown";
}
