/* mpi.c - drl under mpirun (Open MPI, or any MPI): the transport the
 * core's maps use between ranks, and the rule that rank 0 alone writes.
 *
 * Every rank runs the same command on the same inputs; a map's records
 * travel by MPI_Allgatherv (in place: each rank's slice is already in the
 * buffer), a stop by MPI_Bcast from rank 0.  The collectives are made by
 * the thread that called drl_par_map, never by its workers, so
 * MPI_THREAD_FUNNELED is all that is asked of the library. */
#define _GNU_SOURCE /* mkdtemp */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "mpi.h"
#include "usage.h"

static int rank_, size_ = 1;

#ifdef DRL_MPI
#include <mpi.h>

static int live;            /* MPI_Init done, MPI_Finalize not yet */
static drl_par_net net;
static int *counts, *displs; /* size_ each, in records */
static MPI_Datatype rtype = MPI_DATATYPE_NULL; /* rec bytes, the last rec */
static size_t rtype_rec;
static char priv[PATH_MAX];  /* ranks > 0: the private folder, or "" */
static int err_fd = -1;      /* ranks > 0: the real stderr */

static int mpi_fail(int rc, const char *call, char *msg, size_t n)
{
    char s[MPI_MAX_ERROR_STRING];
    int l = 0;
    if (MPI_Error_string(rc, s, &l) != MPI_SUCCESS) snprintf(s, sizeof s, "error %d", rc);
    snprintf(msg, n, "rank %d: %s: %s", rank_, call, s);
    return -1;
}

static int gather(void *ctx, void *buf, int n, size_t rec, char *msg, size_t msglen)
{
    (void)ctx;
    /* counted in records of rec bytes, not in bytes: n items of any size
     * fit an int count */
    if (rec == 0 || rec > INT_MAX) {
        snprintf(msg, msglen, "rank %d: records of %zu bytes", rank_, rec);
        return -1;
    }
    int rc;
    if (rtype == MPI_DATATYPE_NULL || rtype_rec != rec) {
        if (rtype != MPI_DATATYPE_NULL) MPI_Type_free(&rtype);
        rtype = MPI_DATATYPE_NULL;
        if ((rc = MPI_Type_contiguous((int)rec, MPI_BYTE, &rtype)) != MPI_SUCCESS ||
            (rc = MPI_Type_commit(&rtype)) != MPI_SUCCESS)
            return mpi_fail(rc, "MPI_Type_contiguous", msg, msglen);
        rtype_rec = rec;
    }
    for (int k = 0; k < size_; k++) {
        int lo, hi;
        drl_par_slice(n, k, size_, &lo, &hi);
        counts[k] = hi - lo;
        displs[k] = lo;
    }
    rc = MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, buf, counts, displs,
                        rtype, MPI_COMM_WORLD);
    return rc == MPI_SUCCESS ? 0 : mpi_fail(rc, "MPI_Allgatherv", msg, msglen);
}

static int bcast(void *ctx, int *v, char *msg, size_t msglen)
{
    (void)ctx;
    int rc = MPI_Bcast(v, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return rc == MPI_SUCCESS ? 0 : mpi_fail(rc, "MPI_Bcast", msg, msglen);
}

/* launched by mpirun (Open MPI, MPICH's hydra, PMIx) */
static int under_launcher(void)
{
    return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMI_SIZE") ||
           getenv("PMIX_RANK");
}

int cli_mpi_init(int *argc, char ***argv)
{
    if (!under_launcher()) return 0;
    int provided = 0;
    int rc = MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    if (rc != MPI_SUCCESS) {
        fprintf(stderr, "drl: MPI_Init_thread failed (error %d)\n", rc);
        return 70;
    }
    live = 1;
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    if (size_ < 2) return 0;
    /* every rank must agree to go on, or all stop: one that could not
     * would leave the others waiting in a collective */
    int ok = provided >= MPI_THREAD_FUNNELED;
    if (!ok)
        fprintf(stderr, "drl: rank %d: the MPI library offers no "
                "MPI_THREAD_FUNNELED\n", rank_);
    counts = malloc((size_t)size_ * sizeof *counts);
    displs = malloc((size_t)size_ * sizeof *displs);
    if (ok && (!counts || !displs)) {
        fprintf(stderr, "drl: rank %d: out of memory\n", rank_);
        ok = 0;
    }
    if (ok && rank_ > 0) {
        const char *tmp = getenv("TMPDIR");
        snprintf(priv, sizeof priv, "%s/drl-rank%d-XXXXXX",
                 tmp && *tmp ? tmp : "/tmp", rank_);
        if (!mkdtemp(priv)) {
            fprintf(stderr, "drl: rank %d: cannot make a private folder "
                    "'%s': %s\n", rank_, priv, strerror(errno));
            priv[0] = 0;
            ok = 0;
        }
    }
    /* ranks > 0: nothing on stdout; stderr into the private folder, shown
     * by cli_mpi_finish if this rank ends otherwise than rank 0 */
    if (ok && rank_ > 0) {
        char path[PATH_MAX + 16];
        snprintf(path, sizeof path, "%s/stderr", priv);
        fflush(stdout);
        fflush(stderr);
        int nul = open("/dev/null", O_WRONLY);
        int f = open(path, O_RDWR | O_CREAT | O_TRUNC, 0600);
        unlink(path); /* nothing left behind should the rank be killed */
        err_fd = dup(2);
        if (nul < 0 || f < 0 || err_fd < 0 || dup2(nul, 1) < 0 || dup2(f, 2) < 0) {
            fprintf(stderr, "drl: rank %d: cannot set its output aside: %s\n",
                    rank_, strerror(errno));
            ok = 0;
        }
        if (nul >= 0) close(nul);
        if (f >= 0) close(f);
    }
    int all = ok;
    rc = MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (rc != MPI_SUCCESS || !all) {
        char m[200];
        if (rc != MPI_SUCCESS) {
            mpi_fail(rc, "MPI_Allreduce", m, sizeof m);
            fprintf(stderr, "drl: %s\n", m);
        } else if (ok && rank_ == 0)
            fprintf(stderr, "drl: another rank could not start (its message "
                    "above)\n");
        return 70;
    }
    net.rank = rank_;
    net.size = size_;
    net.allgather = gather;
    net.bcast_int = bcast;
    net.ctx = NULL;
    return 0;
}

const drl_par_net *cli_mpi_net(void) { return live && size_ > 1 ? &net : NULL; }

const char *cli_mpi_private(const char *name, char *buf, size_t n)
{
    if (!priv[0]) return NULL;
    if (snprintf(buf, n, "%s/%s", priv, name) >= (int)n) return NULL;
    return buf;
}

/* this rank's set-aside messages, onto the real stderr */
static void show_aside(int rc, int rc0)
{
    if (err_fd < 0) return;
    fflush(stderr);
    char line[1024];
    int fd = dup(2); /* the set-aside file, read from its start */
    FILE *f = fd >= 0 && lseek(fd, 0, SEEK_SET) == 0 ? fdopen(fd, "r") : NULL;
    if (!f && fd >= 0) close(fd);
    FILE *e = fdopen(dup(err_fd), "w");
    if (e) {
        fprintf(e, "drl: rank %d exits %d, rank 0 %d; its messages:\n", rank_,
                rc, rc0);
        while (f && fgets(line, sizeof line, f))
            fprintf(e, "drl: rank %d: %s", rank_, line);
        fclose(e);
    }
    if (f) fclose(f);
}

int cli_mpi_finish(int rc)
{
    if (!live) return rc;
    if (size_ > 1) {
        int *all = malloc((size_t)size_ * sizeof *all);
        if (all && MPI_Allgather(&rc, 1, MPI_INT, all, 1, MPI_INT,
                                 MPI_COMM_WORLD) == MPI_SUCCESS) {
            int agreed = all[0];
            for (int k = 1; k < size_ && agreed == 0; k++) agreed = all[k];
            if (rc != all[0]) show_aside(rc, all[0]);
            rc = agreed;
        }
        free(all);
    }
    if (rtype != MPI_DATATYPE_NULL) MPI_Type_free(&rtype);
    fflush(stdout);
    fflush(stderr);
    if (err_fd >= 0) { /* stderr back, so nothing is written into priv */
        dup2(err_fd, 2);
        close(err_fd);
        err_fd = -1;
    }
    if (priv[0]) cli_rm_tree(priv);
    free(counts);
    free(displs);
    MPI_Finalize();
    live = 0;
    return rc;
}

#else /* built without MPI: one process */

/* several processes started by mpirun would each run it all, and write
 * the same files: refused */
int cli_mpi_init(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    const char *n = getenv("OMPI_COMM_WORLD_SIZE");
    if (!n) n = getenv("PMI_SIZE");
    if (n && atoi(n) > 1) {
        fprintf(stderr, "drl: started as one of %s MPI processes, but built "
                "without MPI (install libopenmpi-dev and build again)\n", n);
        return 64;
    }
    return 0;
}

const drl_par_net *cli_mpi_net(void) { return NULL; }

const char *cli_mpi_private(const char *name, char *buf, size_t n)
{
    (void)name;
    (void)buf;
    (void)n;
    return NULL;
}

int cli_mpi_finish(int rc) { return rc; }

#endif

int cli_mpi_rank(void) { return rank_; }
int cli_mpi_size(void) { return size_; }
