/* opt.c - NLopt behind one small layer: names, bounds, budgets, the best
 * point, interrupts and progress.  The search runs in the unit cube (each
 * variable mapped linearly or by its logarithm onto [0, 1]), so one step
 * size and one tolerance suit gains that span decades. */
#include <math.h>
#include <string.h>
#include <time.h>

#include <nlopt.h>

#include "tune/drl_tune.h"

void drl_opt_default(drl_opt_cfg *c)
{
    memset(c, 0, sizeof *c);
    strcpy(c->algorithm, "LN_SBPLX");
    c->max_evals = 200;
    c->global_evals = 200;
    c->step = 0.1;
    c->seed = 1;
}

static const char *strip(const char *name)
{
    return strncmp(name, "NLOPT_", 6) ? name : name + 6;
}

/* algorithms that need a sub-optimiser */
static int needs_local(nlopt_algorithm a)
{
    return a == NLOPT_AUGLAG || a == NLOPT_AUGLAG_EQ || a == NLOPT_LN_AUGLAG ||
           a == NLOPT_LN_AUGLAG_EQ || a == NLOPT_G_MLSL ||
           a == NLOPT_G_MLSL_LDS || a == NLOPT_GN_MLSL ||
           a == NLOPT_GN_MLSL_LDS;
}

/* algorithms that take inequality constraints themselves */
static int takes_constraints(nlopt_algorithm a)
{
    return a == NLOPT_LN_COBYLA || a == NLOPT_GN_ISRES ||
           a == NLOPT_GN_ORIG_DIRECT || a == NLOPT_GN_ORIG_DIRECT_L ||
           a == NLOPT_AUGLAG || a == NLOPT_LN_AUGLAG;
}

int drl_opt_takes_constraints(const char *name)
{
    return takes_constraints(nlopt_algorithm_from_string(strip(name)));
}

int drl_opt_uses_local(const char *name)
{
    return needs_local(nlopt_algorithm_from_string(strip(name)));
}

static int is_global(const char *s) { return s[0] == 'G'; }

drl_status drl_opt_algorithm_check(const char *name, int global, int ncon,
                                   drl_err *err)
{
    const char *s = strip(name);
    int a = (int)nlopt_algorithm_from_string(s);
    if (a < 0 || a >= NLOPT_NUM_ALGORITHMS)
        return drl_err_set(err, DRL_EINVAL,
                           "unknown NLopt algorithm '%s' (for example "
                           "LN_SBPLX, LN_NELDERMEAD, LN_BOBYQA, LN_COBYLA, "
                           "GN_DIRECT_L, GN_CRS2_LM, GN_ISRES)", name);
    if (!strncmp(s, "LD_", 3) || !strncmp(s, "GD_", 3))
        return drl_err_set(err, DRL_EINVAL,
                           "NLopt algorithm '%s' needs gradients, and a "
                           "simulated cost has none: use an LN_ or GN_ "
                           "algorithm", name);
    if (strstr(s, "_EQ"))
        return drl_err_set(err, DRL_EINVAL,
                           "NLopt algorithm '%s' is for equality constraints; "
                           "drl's limits are inequalities", name);
    if (global && !is_global(s))
        return drl_err_set(err, DRL_EINVAL,
                           "'%s' is a local algorithm; the global pass needs "
                           "a GN_ one (GN_DIRECT_L, GN_CRS2_LM, GN_ISRES, "
                           "GN_ESCH, ...)", name);
    if (ncon > 0 && needs_local((nlopt_algorithm)a) &&
        !takes_constraints((nlopt_algorithm)a))
        return drl_err_set(err, DRL_EINVAL,
                           "'%s' cannot run inside AUGLAG for NLopt "
                           "constraints (it needs a sub-optimiser of its own): "
                           "use AUGLAG, LN_COBYLA or GN_ISRES, or constraints "
                           "as penalties", name);
    return DRL_OK;
}

drl_status drl_opt_check(const drl_opt_cfg *c, drl_err *err)
{
    if (c->n < 1 || c->n > DRL_OPT_MAXN)
        return drl_err_set(err, DRL_EINVAL,
                           "a search needs 1 to %d variables, got %d",
                           DRL_OPT_MAXN, c->n);
    for (int i = 0; i < c->n; i++) {
        if (!isfinite(c->lo[i]) || !isfinite(c->hi[i]) || !(c->lo[i] < c->hi[i]))
            return drl_err_set(err, DRL_EINVAL,
                               "variable %d: bounds %g .. %g are not an "
                               "increasing finite range", i + 1, c->lo[i],
                               c->hi[i]);
        if (c->logscale[i] && !(c->lo[i] > 0))
            return drl_err_set(err, DRL_EINVAL,
                               "variable %d: a log scale needs a positive "
                               "lower bound, got %g", i + 1, c->lo[i]);
        if (!isfinite(c->x0[i]))
            return drl_err_set(err, DRL_EINVAL,
                               "variable %d: start value is not finite",
                               i + 1);
    }
    drl_status st = drl_opt_algorithm_check(c->algorithm, 0, c->ncon, err);
    if (st) return st;
    if (c->global[0] &&
        (st = drl_opt_algorithm_check(c->global, 1, c->ncon, err)))
        return st;
    if (c->local[0] && (st = drl_opt_algorithm_check(c->local, 0, 0, err)))
        return st;
    if (c->local[0] && strncmp(strip(c->local), "LN", 2))
        return drl_err_set(err, DRL_EINVAL, "'%s' cannot be a sub-optimiser",
                           c->local);
    if (c->max_evals < 1 || (c->global[0] && c->global_evals < 1))
        return drl_err_set(err, DRL_EINVAL,
                           "the evaluation budget must be 1 or more");
    if (!(c->max_time >= 0) || !isfinite(c->max_time))
        return drl_err_set(err, DRL_EINVAL,
                           "the time limit must be zero (none) or positive");
    if (!(c->xtol_rel >= 0) || !(c->ftol_rel >= 0) || !isfinite(c->xtol_rel) ||
        !isfinite(c->ftol_rel))
        return drl_err_set(err, DRL_EINVAL, "tolerances must be zero or positive");
    if (!(c->step > 0 && c->step <= 1))
        return drl_err_set(err, DRL_EINVAL,
                           "the first step must be a fraction of the range in "
                           "(0, 1], got %g", c->step);
    if (c->ncon < 0 || c->ncon > 8)
        return drl_err_set(err, DRL_EINVAL, "0 to 8 constraints, got %d",
                           c->ncon);
    return DRL_OK;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
    const drl_opt_cfg *c;
    drl_opt_cost f;
    void *ctx;
    drl_opt_result *r;
    nlopt_opt opt;        /* the pass under way, to stop it */
    double t0, deadline;
    long pass_end;        /* evaluations at which this pass ends */
    int phase;
    int aborted, out_of_time, out_of_evals;
    double best_viol;
    int have_best;
    /* the last point, for constraint calls at the same x */
    double last_u[DRL_OPT_MAXN], last_f, last_con[8];
    int have_last;
    double x[DRL_OPT_MAXN], con[8];
} wrap;

static double clamp01(double u) { return u < 0 ? 0 : (u > 1 ? 1 : u); }

static double to_x(const drl_opt_cfg *c, int i, double u)
{
    u = clamp01(u);
    double x = c->logscale[i]
                   ? exp(log(c->lo[i]) + u * (log(c->hi[i]) - log(c->lo[i])))
                   : c->lo[i] + u * (c->hi[i] - c->lo[i]);
    /* rounding in exp/log can land a hair outside */
    return x < c->lo[i] ? c->lo[i] : (x > c->hi[i] ? c->hi[i] : x);
}

static double to_u(const drl_opt_cfg *c, int i, double x)
{
    if (x <= c->lo[i]) return 0;
    if (x >= c->hi[i]) return 1;
    return c->logscale[i]
               ? (log(x) - log(c->lo[i])) / (log(c->hi[i]) - log(c->lo[i]))
               : (x - c->lo[i]) / (c->hi[i] - c->lo[i]);
}

/* x: the point itself when known exactly (the start: mapping it to the
 * cube and back could move it by a rounding) */
static double eval_at(wrap *w, const double *u, const double *x)
{
    const drl_opt_cfg *c = w->c;
    for (int i = 0; i < c->n; i++) {
        double xi = x ? x[i] : to_x(c, i, u[i]);
        w->x[i] = xi < c->lo[i] ? c->lo[i] : (xi > c->hi[i] ? c->hi[i] : xi);
    }
    for (int j = 0; j < c->ncon; j++) w->con[j] = 0;
    int abort = 0;
    double f = w->f(w->ctx, w->x, w->con, &abort);
    /* The stop rule: what ends a search on this process alone - its
     * signal flag (1), its clock past the deadline (2) - is rank 0's word
     * under ranks, one broadcast an evaluation, so every rank leaves the
     * search after the same evaluation and no rank waits in a collective
     * the others have left.  (abort, from the cost's map, is agreed
     * already: rank 0's stop flag is broadcast at each map.) */
    double t = now();
    int halt = 0;
    if (!abort) {
        halt = (c->interrupt && *c->interrupt) |
               (w->deadline > 0 && t >= w->deadline) << 1;
        drl_err e;
        if (drl_par_agree(c->par, &halt, &e)) halt = 1; /* a rank lost */
    }
    if (abort || (halt & 1)) {
        w->aborted = 1;
        nlopt_force_stop(w->opt);
        return w->have_best ? w->r->f : DRL_OPT_BAD;
    }
    if (!isfinite(f)) f = 10 * DRL_OPT_BAD;
    double viol = 0;
    for (int j = 0; j < c->ncon; j++) {
        if (!isfinite(w->con[j])) w->con[j] = DRL_OPT_BAD;
        if (w->con[j] > 0) viol += w->con[j];
    }
    drl_opt_result *r = w->r;
    r->evals++;
    if (r->evals == 1) r->f0 = f;
    /* feasible beats infeasible; then the lower cost */
    int better = !w->have_best ||
                 (viol <= 0 && w->best_viol > 0) ||
                 (viol <= 0 && w->best_viol <= 0 && f < r->f) ||
                 (viol > 0 && w->best_viol > 0 && viol < w->best_viol);
    if (better) {
        w->have_best = 1;
        r->f = f;
        w->best_viol = viol;
        for (int i = 0; i < c->n; i++) r->x[i] = w->x[i];
        r->feasible = viol <= 0;
    }
    memcpy(w->last_u, u, (size_t)c->n * sizeof *u);
    memcpy(w->last_con, w->con, sizeof w->con);
    w->last_f = f;
    w->have_last = 1;
    if (c->progress) {
        drl_opt_progress p = {r->evals,
                              c->max_evals + (c->global[0] ? c->global_evals : 0),
                              r->f, t - w->t0, w->phase};
        c->progress(c->progress_ctx, &p);
    }
    if (halt & 2) {
        w->out_of_time = 1;
        nlopt_force_stop(w->opt);
    }
    if (r->evals >= w->pass_end) {
        w->out_of_evals = 1;
        nlopt_force_stop(w->opt);
    }
    return f;
}

static double obj(unsigned n, const double *u, double *grad, void *data)
{
    (void)n;
    (void)grad;
    wrap *w = data;
    if (w->aborted) {
        nlopt_force_stop(w->opt);
        return w->have_best ? w->r->f : DRL_OPT_BAD;
    }
    return eval_at(w, u, NULL);
}

static void mcon(unsigned m, double *res, unsigned n, const double *u,
                 double *grad, void *data)
{
    (void)grad;
    wrap *w = data;
    if (!w->have_last || memcmp(u, w->last_u, n * sizeof *u)) {
        if (!w->aborted) eval_at(w, u, NULL);
    }
    for (unsigned j = 0; j < m; j++) res[j] = w->last_con[j];
}

static nlopt_algorithm alg_of(const char *name)
{
    return nlopt_algorithm_from_string(strip(name));
}

/* one pass of algorithm name from u (in/out) */
static drl_status pass(wrap *w, const char *name, long budget, double *u,
                       drl_err *err)
{
    const drl_opt_cfg *c = w->c;
    if (budget < 1) return DRL_OK; /* NLopt reads a budget of 0 as none */
    nlopt_algorithm a = alg_of(name);
    int wrapped = c->ncon > 0 && !takes_constraints(a);
    nlopt_opt o = nlopt_create(wrapped ? NLOPT_AUGLAG : a, (unsigned)c->n);
    nlopt_opt sub = NULL;
    if (!o) return drl_err_set(err, DRL_ENOMEM, "NLopt: cannot create '%s'", name);
    double lo[DRL_OPT_MAXN], hi[DRL_OPT_MAXN], dx[DRL_OPT_MAXN];
    for (int i = 0; i < c->n; i++) {
        lo[i] = 0;
        hi[i] = 1;
        dx[i] = c->step;
    }
    int bad = nlopt_set_lower_bounds(o, lo) < 0 || nlopt_set_upper_bounds(o, hi) < 0 ||
              nlopt_set_min_objective(o, obj, w) < 0;
    if (!bad && (wrapped || needs_local(a))) {
        /* AUGLAG around an unconstrained method, or MLSL's local searches */
        nlopt_algorithm la = wrapped ? a
                             : c->local[0] ? alg_of(c->local) : NLOPT_LN_SBPLX;
        sub = nlopt_create(la, (unsigned)c->n);
        bad = !sub || nlopt_set_xtol_rel(sub, c->xtol_rel > 0 ? c->xtol_rel : 1e-4) < 0 ||
              nlopt_set_ftol_rel(sub, c->ftol_rel > 0 ? c->ftol_rel : 1e-6) < 0 ||
              nlopt_set_initial_step(sub, dx) < 0 ||
              nlopt_set_local_optimizer(o, sub) < 0;
    }
    if (!bad && c->ncon > 0) {
        double tol[8] = {0};
        bad = nlopt_add_inequality_mconstraint(o, (unsigned)c->ncon, mcon, w,
                                               tol) < 0;
    }
    if (!bad) {
        nlopt_set_maxeval(o, (int)(budget > 2000000000L ? 2000000000L : budget));
        if (c->xtol_rel > 0) nlopt_set_xtol_rel(o, c->xtol_rel);
        if (c->ftol_rel > 0) nlopt_set_ftol_rel(o, c->ftol_rel);
        if (!is_global(strip(name))) nlopt_set_initial_step(o, dx);
        /* NLopt's own clock only without ranks: with them the limit is
         * rank 0's, after each evaluation (eval_at) */
        if (w->deadline > 0 && !(c->par && c->par->net)) {
            double left = w->deadline - now();
            nlopt_set_maxtime(o, left > 1e-3 ? left : 1e-3);
        }
    }
    if (bad) {
        const char *m = nlopt_get_errmsg(o);
        drl_err_set(err, DRL_EINVAL, "NLopt refused the settings of '%s'%s%s",
                    name, m ? ": " : "", m ? m : "");
        nlopt_destroy(sub);
        nlopt_destroy(o);
        return DRL_EINVAL;
    }
    w->opt = o;
    w->pass_end = w->r->evals + budget;
    w->out_of_evals = 0;
    double fmin = 0;
    nlopt_srand(c->seed);
    nlopt_result res = nlopt_optimize(o, u, &fmin);
    w->r->result = (int)res;
    w->opt = NULL;
    char errmsg[160] = "";
    const char *em = nlopt_get_errmsg(o);
    if (em) snprintf(errmsg, sizeof errmsg, "%s", em);
    nlopt_destroy(sub);
    nlopt_destroy(o);
    /* the next pass starts from the best point found so far */
    if (w->have_best)
        for (int i = 0; i < c->n; i++) u[i] = to_u(c, i, w->r->x[i]);
    if (res < 0 && res != NLOPT_FORCED_STOP && res != NLOPT_ROUNDOFF_LIMITED)
        return drl_err_set(err, res == NLOPT_OUT_OF_MEMORY ? DRL_ENOMEM
                                                           : DRL_EINVAL,
                           "NLopt %s failed (%s)%s%s", name,
                           nlopt_result_to_string(res), errmsg[0] ? ": " : "",
                           errmsg);
    return DRL_OK;
}

static void stop_words(const wrap *w, char *buf, size_t n)
{
    const char *s;
    if (w->aborted) s = "interrupted; the best point so far is kept";
    else if (w->out_of_time) s = "time limit reached";
    else if (w->out_of_evals) s = "evaluation budget spent";
    else switch ((nlopt_result)w->r->result) {
    case NLOPT_SUCCESS: s = "converged"; break;
    case NLOPT_STOPVAL_REACHED: s = "target cost reached"; break;
    case NLOPT_FTOL_REACHED: s = "cost tolerance reached"; break;
    case NLOPT_XTOL_REACHED: s = "parameter tolerance reached"; break;
    case NLOPT_MAXEVAL_REACHED: s = "evaluation budget spent"; break;
    case NLOPT_MAXTIME_REACHED: s = "time limit reached"; break;
    case NLOPT_ROUNDOFF_LIMITED: s = "limited by round-off"; break;
    default: s = nlopt_result_to_string((nlopt_result)w->r->result); break;
    }
    snprintf(buf, n, "%s", s ? s : "stopped");
}

drl_status drl_opt_run(const drl_opt_cfg *c, drl_opt_cost f, void *ctx,
                       drl_opt_result *r, drl_err *err)
{
    memset(r, 0, sizeof *r);
    r->f = r->f0 = NAN;
    drl_status st = drl_opt_check(c, err);
    if (st) return st;
    wrap w;
    memset(&w, 0, sizeof w);
    w.c = c;
    w.f = f;
    w.ctx = ctx;
    w.r = r;
    w.t0 = now();
    w.deadline = c->max_time > 0 ? w.t0 + c->max_time : 0;
    double u[DRL_OPT_MAXN];
    for (int i = 0; i < c->n; i++) u[i] = to_u(c, i, c->x0[i]);
    /* the start is always the first evaluation: the "before" cost, and
     * the best point should every pass fail */
    w.phase = c->global[0] ? 1 : 0;
    w.pass_end = 1;
    w.opt = NULL;
    {
        nlopt_opt dummy = nlopt_create(NLOPT_LN_SBPLX, (unsigned)c->n);
        w.opt = dummy;
        eval_at(&w, u, c->x0);
        w.opt = NULL;
        nlopt_destroy(dummy);
    }
    if (!w.aborted && c->global[0]) {
        st = pass(&w, c->global, c->global_evals - 1, u, err);
        w.phase = 0;
    }
    if (!st && !w.aborted && !w.out_of_time) {
        long budget = c->global[0] ? c->max_evals : c->max_evals - 1;
        w.out_of_evals = budget < 1; /* the start was the whole budget */
        st = pass(&w, c->algorithm, budget, u, err);
    }
    r->interrupted = w.aborted;
    r->seconds = now() - w.t0;
    stop_words(&w, r->stop, sizeof r->stop);
    if (!w.have_best && !st) { /* interrupted during the first evaluation */
        for (int i = 0; i < c->n; i++) r->x[i] = c->x0[i];
        r->f = r->f0 = NAN;
    }
    return st;
}
