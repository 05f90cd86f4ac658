/* rec.c - a run's record: rows, their envelopes, and a spill to disk */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "drl.h"

/* A long run's log outgrows memory: 160 bytes a row with its envelope,
 * 576 MB for 10 h at 10 ms.  Past mem_max the record moves to two
 * unlinked temporary files (rows, envelopes) written a chunk at a time
 * and, once finished, mapped read-only: every reader keeps its plain
 * array of rows (plots hand them to gnuplot with a stride), the pages
 * are clean page cache the kernel can drop, and queries give theirs back
 * as they go (drl_rec_release).  float32 rows were the other way: but t
 * and depth need their 15 digits over a 10 h run, and half the size
 * still grows without bound. */

static void ext_reset(drl_rec *r)
{
    for (int c = 0; c < DRL_NCOLS; c++) {
        r->lo[c] = INFINITY;
        r->hi[c] = -INFINITY;
    }
    r->has_ext = 0;
}

static void base_init(drl_rec *r)
{
    memset(r, 0, sizeof *r);
    ext_reset(r);
}

drl_status drl_rec_init(drl_rec *r, size_t cap, drl_err *err)
{
    base_init(r);
    if (cap == 0) return DRL_OK;
    if (cap > SIZE_MAX / sizeof *r->rows)
        return drl_err_set(err, DRL_ENOMEM,
                           "recorder: %zu rows do not fit in memory", cap);
    r->rows = malloc(cap * sizeof *r->rows);
    if (!r->rows)
        return drl_err_set(err, DRL_ENOMEM,
                           "recorder: cannot allocate %zu rows", cap);
    r->cap = cap;
    return DRL_OK;
}

void drl_rec_init_grow(drl_rec *r, size_t mem_max, const char *tmpdir)
{
    base_init(r);
    r->mem_max = mem_max ? mem_max : DRL_REC_MEM_MAX;
    r->tmpdir = tmpdir;
}

int drl_rec_spilled(const drl_rec *r) { return r->frows != NULL; }

static int mapped(const drl_rec *r) { return r->maplen_rows != 0; }

void drl_rec_free(drl_rec *r)
{
    if (mapped(r)) {
        munmap(r->rows, r->maplen_rows);
        if (r->env) munmap(r->env, r->maplen_env);
    } else {
        free(r->rows);
        free(r->env);
    }
    if (r->frows) fclose(r->frows);
    if (r->fenv) fclose(r->fenv);
    base_init(r);
}

static const char *tmp_dir(const drl_rec *r)
{
    const char *dir = r->tmpdir;
    if (!dir || !*dir) dir = getenv("TMPDIR");
    return dir && *dir ? dir : "/tmp";
}

static FILE *tmp_open(const drl_rec *r, drl_err *err)
{
    const char *dir = tmp_dir(r);
    char path[1024];
    if (snprintf(path, sizeof path, "%s/drl-log-XXXXXX", dir) >=
        (int)sizeof path) {
        drl_err_set(err, DRL_EIO, "run: the temporary folder '%s' has too "
                    "long a name", dir);
        return NULL;
    }
    int fd = mkstemp(path);
    if (fd < 0) {
        drl_err_set(err, DRL_EIO, "run: cannot make a temporary file in '%s' "
                    "for the log: %s", dir, strerror(errno));
        return NULL;
    }
    unlink(path); /* gone with the process, whatever happens */
    FILE *f = fdopen(fd, "w+b");
    if (!f) {
        drl_err_set(err, DRL_EIO, "run: cannot open a temporary file for the "
                    "log: %s", strerror(errno));
        close(fd);
    }
    return f;
}

static drl_status spill_err(const drl_rec *r, drl_err *err)
{
    return drl_err_set(err, DRL_EIO, "run: cannot write the log's temporary "
                       "file in '%s' (%zu rows kept): %s", tmp_dir(r),
                       r->nfile, errno ? strerror(errno) : "write failed");
}

/* the rows in memory ([nfile, n)) to the files */
static drl_status flush(drl_rec *r, drl_err *err)
{
    size_t k = r->n - r->nfile;
    errno = 0;
    if (k && (fwrite(r->rows, sizeof *r->rows, k, r->frows) != k ||
              fwrite(r->env, sizeof *r->env, k, r->fenv) != k))
        return spill_err(r, err);
    r->nfile = r->n;
    return DRL_OK;
}

static drl_status grow(drl_rec *r, drl_err *err)
{
    if (r->frows) return flush(r, err); /* the chunk is reused */
    const size_t per = sizeof *r->rows + sizeof *r->env;
    size_t first = r->mem_max / per;
    if (first > 4096) first = 4096;
    if (first < 16) first = 16;
    size_t cap = r->cap ? 2 * r->cap : first;
    if (r->cap && (cap > SIZE_MAX / per || cap * per > r->mem_max)) {
        /* spill: what is in memory goes to the files, the buffer stays */
        if (!(r->frows = tmp_open(r, err))) return err ? err->code : DRL_EIO;
        if (!(r->fenv = tmp_open(r, err))) return err ? err->code : DRL_EIO;
        return flush(r, err);
    }
    if (cap > SIZE_MAX / per)
        return drl_err_set(err, DRL_ENOMEM, "run: the log does not fit");
    drl_row *nr = realloc(r->rows, cap * sizeof *nr);
    if (!nr)
        return drl_err_set(err, DRL_ENOMEM, "run: out of memory for the log "
                           "(%zu rows)", r->n);
    r->rows = nr;
    drl_env *ne = realloc(r->env, cap * sizeof *ne);
    if (!ne)
        return drl_err_set(err, DRL_ENOMEM, "run: out of memory for the log "
                           "(%zu rows)", r->n);
    r->env = ne;
    r->cap = cap;
    return DRL_OK;
}

/* outward: a float that is not below lo, not above hi */
static float down(double x)
{
    float f = (float)x;
    return (double)f > x ? nextafterf(f, -INFINITY) : f;
}
static float up(double x)
{
    float f = (float)x;
    return (double)f < x ? nextafterf(f, INFINITY) : f;
}

drl_status drl_rec_push(drl_rec *r, const drl_row *row, const double *lo,
                        const double *hi, drl_err *err)
{
    if (mapped(r))
        return drl_err_set(err, DRL_EINVAL, "run: the record is finished");
    if (r->n - r->nfile >= r->cap) {
        if (!r->mem_max)
            return drl_err_set(err, DRL_ENOMEM, "run: recorder full at t = "
                               "%.4f s (%zu rows)", row->t, r->cap);
        drl_status st = grow(r, err);
        if (st) return st;
    }
    size_t i = r->n - r->nfile;
    r->rows[i] = *row;
    for (int c = 0; c < DRL_NCOLS; c++) {
        double v = drl_row_col(row, drl_col_offset[c]);
        double l = v, h = v;
        if (c >= DRL_ENV_COL0 && lo) {
            if (lo[c - DRL_ENV_COL0] < l) l = lo[c - DRL_ENV_COL0];
            if (hi[c - DRL_ENV_COL0] > h) h = hi[c - DRL_ENV_COL0];
        }
        if (r->env && c >= DRL_ENV_COL0) {
            r->env[i].lo[c - DRL_ENV_COL0] = down(l);
            r->env[i].hi[c - DRL_ENV_COL0] = up(h);
        }
        if (!r->has_ext || l < r->lo[c]) r->lo[c] = l;
        if (!r->has_ext || h > r->hi[c]) r->hi[c] = h;
    }
    r->has_ext = 1;
    r->n++;
    return DRL_OK;
}

static void *map_file(FILE *f, size_t len, drl_err *err)
{
    void *p = mmap(NULL, len, PROT_READ, MAP_PRIVATE, fileno(f), 0);
    if (p == MAP_FAILED) {
        drl_err_set(err, DRL_EIO, "run: cannot map the log's temporary file "
                    "(%zu bytes): %s", len, strerror(errno));
        return NULL;
    }
    return p;
}

drl_status drl_rec_finish(drl_rec *r, drl_err *err)
{
    if (!r->frows || mapped(r)) return DRL_OK;
    drl_status st = flush(r, err);
    if (st) return st;
    errno = 0;
    if (fflush(r->frows) || fflush(r->fenv)) return spill_err(r, err);
    size_t lr = r->n * sizeof *r->rows, le = r->n * sizeof *r->env;
    void *pr = map_file(r->frows, lr, err);
    if (!pr) return DRL_EIO;
    void *pe = map_file(r->fenv, le, err);
    if (!pe) {
        munmap(pr, lr);
        return DRL_EIO;
    }
    free(r->rows);
    free(r->env);
    r->rows = pr;
    r->env = pe;
    r->maplen_rows = lr;
    r->maplen_env = le;
    r->cap = r->n;
    return DRL_OK;
}

static void release(const void *base, size_t size, size_t i0, size_t i1)
{
    long pg = sysconf(_SC_PAGESIZE);
    if (pg <= 0) return;
    uintptr_t a = (uintptr_t)base + i0 * size, b = (uintptr_t)base + i1 * size;
    a = (a + (uintptr_t)pg - 1) / (uintptr_t)pg * (uintptr_t)pg;
    b = b / (uintptr_t)pg * (uintptr_t)pg;
    if (b > a) madvise((void *)a, b - a, MADV_DONTNEED);
}

void drl_rec_release(const drl_rec *r, size_t i0, size_t i1)
{
    if (!mapped(r) || i1 <= i0) return;
    release(r->rows, sizeof *r->rows, i0, i1);
    if (r->env) release(r->env, sizeof *r->env, i0, i1);
}
