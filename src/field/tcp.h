/* tcp.h - what the field clients (mbtcp.c, enip.c) share of a TCP link
 * with deadlines; inside src/field only.  Every time is drl_mono()'s. */
#ifndef DRL_FIELD_TCP_H
#define DRL_FIELD_TCP_H

#include "field/drl_field.h"

/* poll for ev on fd until deadline: 1 ready, 0 time-out, -1 error */
int drl_tcp_wait(int fd, short ev, double deadline);
/* a non-blocking TCP_NODELAY connection to host:port, within timeout of
 * when the name is found (that time in *deadline); errors are DRL_EIO
 * with who ("modbus", "enip") before the message */
drl_status drl_tcp_connect(const char *who, const char *host, int port,
                           double timeout, int *fd, double *deadline,
                           drl_err *err);
/* b[0..n) out by deadline: 0; 1 not in time; -1 send failed (errno) */
int drl_tcp_send(int fd, const unsigned char *b, int n, double deadline);
/* bytes into b until *got reaches n: 0; -1 (closed, reset, the deadline:
 * why in *why); 1 at the cut-off (0: none), when it comes before the
 * deadline.  truncated: a close after some of these bytes is said to cut
 * a frame short. */
int drl_tcp_take(int fd, unsigned char *b, int *got, int n, double deadline,
                 double cut, int truncated, const char **why);

#endif
