/* mpi.h - drl under mpirun: the ranks' transport (drl_par_net) and what
 * only rank 0 may do.  The one place MPI appears; built without it (make
 * MPI=0, or no ompi-c.pc) every call says "one process". */
#ifndef CLI_MPI_H
#define CLI_MPI_H

#include "par/drl_par.h"

/* First thing in main: under mpirun, MPI_Init and, on ranks other than 0,
 * stdout to /dev/null and stderr kept aside (shown at the end only if
 * that rank's exit code is not rank 0's).  0, or an exit code. */
int cli_mpi_init(int *argc, char ***argv);
/* the transport when there is more than one rank, else NULL */
const drl_par_net *cli_mpi_net(void);
/* this process' rank and the number of them (0 and 1 without MPI) */
int cli_mpi_rank(void);
int cli_mpi_size(void);
/* a rank other than 0 writes its outputs here instead: a private folder
 * made on first use, removed by cli_mpi_finish; name is the file's (or
 * folder's) name in it.  NULL when it cannot be made. */
const char *cli_mpi_private(const char *name, char *buf, size_t n);
/* Last thing in main: every rank gets the same exit code (rank 0's,
 * else the first other rank's failure), the private folder goes, and
 * MPI_Finalize.  Returns the code to exit with. */
int cli_mpi_finish(int rc);

#endif
