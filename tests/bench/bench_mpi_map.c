/* bench_mpi_map.c - what one drl_par_map costs between ranks beyond its
 * items: the broadcast of rank 0's stop and the allgather of the records,
 * through cli/mpi.c as drl uses it.  Empty items, so only the transport
 * is timed: a tune's evaluation (8 scenarios, records of drl_costval) and
 * an explain round (21 candidates, records of explain.c's candout).  Run
 * under mpirun; rank 0 prints.  (drl_par_map of the same maps on one
 * process, without the transport, is timed too: the floor.) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mpi.h"
#include "meas/drl_meas.h"
#include "tune/drl_tune.h"

/* the layout of explain.c's candout (private there) */
typedef struct {
    struct {
        drl_fx fx;
        double j, jho;
    } cd;
    long replays;
} candout_like;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static drl_status empty(void *ctx, int item, int worker, void *out, drl_err *err)
{
    (void)ctx;
    (void)worker;
    (void)err;
    *(int *)out = item;
    return DRL_OK;
}

/* us a map of n records of rec bytes, the best of 5 runs of reps maps */
static double per_map(const drl_par *p, int n, size_t rec, int reps)
{
    void *out = malloc((size_t)n * rec);
    double best = 1e30;
    drl_err e;
    for (int r = 0; r < 5 && out; r++) {
        double t0 = now();
        for (int k = 0; k < reps; k++)
            if (drl_par_map(p, n, rec, empty, NULL, out, NULL, NULL, &e)) {
                fprintf(stderr, "bench_mpi_map: %s\n", e.msg);
                free(out);
                return -1;
            }
        double dt = (now() - t0) / reps * 1e6;
        if (dt < best) best = dt;
    }
    free(out);
    return best;
}

int main(int argc, char **argv)
{
    int rc = cli_mpi_init(&argc, &argv);
    if (rc) return cli_mpi_finish(rc);
    drl_par net = {1, cli_mpi_net(), NULL}, alone = {1, NULL, NULL};
    int reps = argc > 1 ? atoi(argv[1]) : 2000;
    if (reps < 1) reps = 2000;
    size_t hdr = (sizeof(drl_err) + 15) / 16 * 16;
    size_t tune_rec = sizeof(drl_costval), ex_rec = sizeof(candout_like);
    struct { const char *what; int n; size_t rec; } maps[] = {
        {"tune evaluation (8 scenarios)", 8, tune_rec},
        {"explain round (21 candidates)", 21, ex_rec},
        {"a sweep of 1024 cases", 1024, tune_rec},
    };
    if (cli_mpi_rank() == 0)
        printf("ranks %d; a record is %zu bytes of drl_err (padded) + the result "
               "(drl_costval %zu, explain's candout %zu)\n", cli_mpi_size(), hdr,
               tune_rec, ex_rec);
    for (size_t i = 0; i < sizeof maps / sizeof maps[0]; i++) {
        double a = per_map(&net, maps[i].n, maps[i].rec, reps);
        double b = cli_mpi_rank() == 0 ? per_map(&alone, maps[i].n, maps[i].rec, reps) : 0;
        size_t stride = hdr + (maps[i].rec + 15) / 16 * 16;
        if (cli_mpi_rank() == 0)
            printf("  %-31s %5d x %4zu B = %7zu B gathered: %8.2f us a map "
                   "(%.2f us on one process, no transport)\n", maps[i].what,
                   maps[i].n, stride, (size_t)maps[i].n * stride, a, b);
    }
    fflush(stdout);
    return cli_mpi_finish(0);
}
