/*
 * drl_par.h - independent work spread over threads, and through a
 * transport the program supplies (MPI ranks) over processes.
 *
 * One primitive: a map of n items whose results come back in item order.
 * Whatever reduces them afterwards (a mean over scenarios, the best of a
 * round's candidates) runs in a fixed order on a full array, so the
 * numbers are the same for any number of threads or ranks.
 *
 * Rules, as in drl.h: no globals, no printing, no exit().  The threads are
 * started for a map and joined before it returns (POSIX threads); an item
 * may use only its ctx read-only, its own out slot, and scratch indexed by
 * the worker number it is given.
 *
 * Ranks: every rank runs the same program on the same inputs (SPMD); a map
 * computes this rank's share of the items, dealt round robin (rank k of
 * size: items k, k + size, ...: a map whose costliest items come first,
 * as explain's, stays balanced), and the transport's allgather hands
 * every rank all of them, so every rank goes
 * on with the same numbers and the same control flow.  A stop (an
 * interrupt, a time limit) is rank 0's decision, broadcast at the start of
 * each map, so the ranks never disagree about where the work ended.
 */
#ifndef DRL_PAR_H
#define DRL_PAR_H

#include <signal.h>
#include <stddef.h>

#include "drl.h"

/* The program's transport between processes (cli/mpi.c: MPI).  Each
 * call is collective: every rank makes it, in the same order.  They
 * return 0, or non-zero with a message in msg (a rank lost). */
typedef struct {
    int rank, size;
    /* buf holds n records of rec bytes; this rank has filled those of its
     * block (drl_par_slice: its share of the items, in order, side by
     * side); on return every rank has all n */
    int (*allgather)(void *ctx, void *buf, int n, size_t rec, char *msg,
                     size_t msglen);
    /* *v becomes rank 0's value on every rank */
    int (*bcast_int)(void *ctx, int *v, char *msg, size_t msglen);
    void *ctx;
} drl_par_net;

/* the most threads a map starts (more jobs are as many) */
#define DRL_PAR_MAX 256

typedef struct {
    int jobs;                /* threads in this process; <= 1: the caller's
                                thread alone */
    const drl_par_net *net;  /* NULL: this process alone */
    /* set non-zero (a signal handler): maps stop handing out items and
     * return DRL_ESTOP; with ranks, rank 0's flag rules */
    volatile sig_atomic_t *stop;
} drl_par;

/* one item: fill out (the map's rec bytes, zeroed before the call); a
 * failure returns its status with a message in err */
typedef drl_status (*drl_par_fn)(void *ctx, int item, int worker, void *out,
                                 drl_err *err);
/* called after each item this process finished, under the map's lock
 * (a progress bar): done of this process' total */
typedef void (*drl_par_tick)(void *ctx, int done, int total);

/* the records [*lo, *hi) of rank of size in the transport's buffer:
 * contiguous blocks, the first n % size one longer (as many as the items
 * dealt to that rank) */
void drl_par_slice(int n, int rank, int size, int *lo, int *hi);
/* the workers a map of n items uses here: the bound of its worker numbers
 * (1 .. jobs); p NULL: 1 */
int drl_par_workers(const drl_par *p, int n);
/* the threads this machine offers the process (its CPU affinity), >= 1 */
int drl_par_cpus(void);

/* *v becomes rank 0's value on every rank (without ranks it stays): a
 * decision that rests on this process alone - its clock, its signal
 * flag - taken once for all, so that no rank leaves a loop the others go
 * on in.  Collective like a map: the caller's thread, never an item. */
drl_status drl_par_agree(const drl_par *p, int *v, drl_err *err);

/* Runs fn on every item, rec bytes of result each into out[item] (out
 * must hold n; an item's slot is zeroed before it runs).  Alone (no net)
 * a map allocates nothing, so a tuner's evaluation allocates nothing;
 * with ranks it allocates the records that travel.  On
 * failure the error of the lowest item that failed, whatever the number
 * of threads (fn names the item in its message; with ranks the rank that
 * ran it is prefixed); DRL_ESTOP when stopped.  The items are handed out in
 * order, so every item below a failed one was run.  p NULL: serial. */
drl_status drl_par_map(const drl_par *p, int n, size_t rec, drl_par_fn fn,
                       void *ctx, void *out, drl_par_tick tick,
                       void *tick_ctx, drl_err *err);

#endif
