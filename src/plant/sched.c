/* sched.c - piecewise-constant step schedules by time or by depth */
#include <math.h>

#include "drl.h"

drl_status drl_sched_init(drl_sched *s, int by_depth, const double *x,
                          const double *v, int n, drl_err *err)
{
    const char *what = by_depth ? "depth" : "time";
    if (n < 1)
        return drl_err_set(err, DRL_EINVAL, "schedule: no steps");
    if (n > DRL_SCHED_MAX)
        return drl_err_set(err, DRL_EINVAL,
                           "schedule: %d steps, at most %d", n, DRL_SCHED_MAX);
    for (int i = 0; i < n; i++) {
        if (!isfinite(x[i]) || !isfinite(v[i]))
            return drl_err_set(err, DRL_EINVAL,
                               "schedule: step %d: %s and value must be finite",
                               i + 1, what);
        if (i > 0 && !(x[i] > x[i - 1]))
            return drl_err_set(err, DRL_EINVAL,
                               "schedule: step %d: %s %g is not after the "
                               "previous step's %g", i + 1, what, x[i],
                               x[i - 1]);
        s->x[i] = x[i];
        s->v[i] = v[i];
    }
    s->n = n;
    s->by_depth = by_depth;
    return DRL_OK;
}

/* before the first step the first value holds (Table 9 starts at 0 s) */
double drl_sched_at(const drl_sched *s, double x, int *hint)
{
    int i = (hint && *hint >= 0 && *hint < s->n) ? *hint : 0;
    while (i + 1 < s->n && x >= s->x[i + 1]) i++;
    while (i > 0 && x < s->x[i]) i--;
    if (hint) *hint = i;
    return s->v[i];
}
