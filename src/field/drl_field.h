/*
 * drl_field.h - the interlocks that stand between a controller and a real
 * drill: whatever the controller computes, the command written is inside
 * its hard limits and slew limits, and stale, missing or implausible
 * sensor data turns into the safe action until the data is good again and
 * the run is re-armed.
 *
 * Rules, as in drl.h: no globals, no printing; the guard is a plain
 * struct the caller owns, and its step never allocates or fails.
 */
#ifndef DRL_FIELD_H
#define DRL_FIELD_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "drl.h"
#include "meas/drl_meas.h"

/* a command's hard limits and slew limit (units per second; 0: none) */
typedef struct {
    double lo, hi;
    double rate;
} drl_cmd_limit;

/* a sensor's checks: its plausible range, its largest plausible rate of
 * change (0: none), and how long it may read the same value before it
 * counts as frozen (0: never) */
typedef struct {
    int signal;        /* a drl_row column: prot, rn, feed, rpm, ... */
    double lo, hi;
    double max_rate;   /* units per second */
    double frozen;     /* s */
} drl_sensor_check;

typedef enum {
    DRL_SAFE_RAMP,     /* feed down to zero at ramp_rate; rpm held (default) */
    DRL_SAFE_HOLD,     /* both commands held where they were */
    DRL_SAFE_RETRACT   /* feed to retract_feed at once (within its slew) */
} drl_safe_kind;

#define DRL_GUARD_MAXSENS 8
typedef struct {
    drl_cmd_limit feed, rpm;
    int nsens;
    drl_sensor_check sens[DRL_GUARD_MAXSENS];
    double watchdog;       /* s without fresh sensor data: the safe action */
    drl_safe_kind safe;
    double ramp_rate;      /* psi/s, for DRL_SAFE_RAMP */
    double retract_feed;   /* psi, for DRL_SAFE_RETRACT */
    /* drl_row columns (bit 1 << col) that must read a finite number
     * besides the listed sensors: a field run adds every signal its
     * controller and its rules read */
    unsigned finite;
} drl_guard_cfg;

typedef enum {
    DRL_EV_NONE = 0,
    DRL_EV_CLAMP = 1,      /* a command was clamped into its limits */
    DRL_EV_SLEW = 2,       /* a command was slew-limited */
    DRL_EV_WATCHDOG = 4,   /* no fresh data within the watchdog period */
    DRL_EV_NAN = 8,        /* a sensor read NaN or infinite */
    DRL_EV_RANGE = 16,     /* a sensor left its range */
    DRL_EV_FROZEN = 32,    /* a sensor stopped changing */
    DRL_EV_RATE = 64,      /* a sensor changed faster than it can */
    DRL_EV_SAFE = 128      /* the safe action took over (this step) */
} drl_guard_event;

typedef struct {
    drl_guard_cfg c;
    int primed;
    int safe;              /* the safe action is in force */
    int why;               /* the events that tripped it */
    int why_signal;        /* the drl_row column that tripped it, or -1 */
    double t_trip;
    double t_fresh;        /* when data was last fresh */
    double feed, rpm;      /* the commands last written */
    double t_last;         /* the last step's time */
    double last[DRL_GUARD_MAXSENS], t_changed[DRL_GUARD_MAXSENS];
    double t_prev_sens;
} drl_guard;

drl_status drl_guard_init(drl_guard *g, const drl_guard_cfg *c, drl_err *err);
/* One period at time t (s): the sensors (values by drl_row column, as a
 * drl_row's doubles), whether they are fresh, and the controller's
 * commands; writes the commands to send into *feed and *rpm and returns
 * the events of this step (a bit set of drl_guard_event). */
int drl_guard_step(drl_guard *g, double t, const double *sensors, int fresh,
                   double feed_cmd, double rpm_cmd, double *feed, double *rpm);
/* Back to control after a trip: only when the sensors are fresh and pass
 * every check now; returns 1 when re-armed.  (A field run passes fresh
 * only for data that is also alive: see DRL_FRESH_LIVE.) */
int drl_guard_rearm(drl_guard *g, double t, const double *sensors, int fresh);
/* whether drl_guard_rearm would re-arm now (nothing changes) */
int drl_guard_good(drl_guard *g, double t, const double *sensors, int fresh);
/* the safe action from now on, for a reason of the caller's (a rule, the
 * end of a run): why is a drl_guard_event bit set, or 0 */
void drl_guard_trip(drl_guard *g, double t, int why);
/* "watchdog", "sensor prot NaN", ... for the event log */
const char *drl_guard_event_name(int ev);

/* ------------------------------------------------------------ drivers */

/* A driver is the I/O a field run talks to, behind one table of
 * operations: the in-process plant (sim), a measured log played back
 * (replay), standard input and output (stdio), a Modbus TCP PLC
 * (modbus); a second bus goes behind the same table.
 *
 * read fills the sensors by drl_row column (NaN where the driver has no
 * such signal) and says whether they are fresh: 0 no new data,
 * DRL_FRESH_READ a reading that arrived, DRL_FRESH_LIVE one with proof
 * that the source is alive (a heartbeat that moved, a plant stepped);
 * after a trip, a reading without that proof re-arms only when its values
 * have moved since the trip.  It returns DRL_EIO when the connection is lost (the run
 * reconnects through open, with back-off), DRL_ESTOP when the source has
 * ended (a log or an input stream), DRL_EPARSE for a reading that cannot
 * be used (a bad line, a garbage register): the run logs it and treats
 * the period as stale.  write sends the commands; in_control is 0 while
 * the safe action is in force (for an enable output). */
enum { DRL_FRESH_READ = 1, DRL_FRESH_LIVE = 2 };
typedef struct drl_drv drl_drv;
typedef struct {
    const char *name;
    drl_status (*open)(drl_drv *d, drl_err *err);
    drl_status (*read)(drl_drv *d, double t, double *sens, int *fresh,
                       drl_err *err);
    drl_status (*write)(drl_drv *d, double t, double feed, double rpm,
                        int in_control, drl_err *err);
    void (*close)(drl_drv *d);
} drl_drv_ops;

struct drl_drv {
    const drl_drv_ops *ops;
    void *self;
    int realtime;   /* paced by the wall clock (a real or virtual PLC) */
    double period;  /* the driver's own read period, s (0: every period) */
    /* a monotonic time (drl_mono) by which a read must return, whatever
     * its own time-out (0: none): the field loop sets it to when the
     * watchdog would expire, so a slow answer cannot hold the safe action
     * back past it */
    double io_deadline;
    /* set by a failed read or write: it ended at io_deadline (a reply
     * still owed, or no time left to ask), the link kept: not a lost link */
    int io_cut;
    /* the driver has rop and rpm but no rn: the run derives it */
    int derive_rn;
    /* a drill for the logged mse (NULL: NaN) */
    const drl_plantcfg *plant;
};

/* sim: the plant in process, stepped by dt between reads */
typedef struct {
    drl_drill drill;
    const drl_strata *strata;
    drl_plantsig s;
    double dt, t, feed, rpm;
} drl_drv_sim;
drl_status drl_drv_sim_init(drl_drv *d, drl_drv_sim *s, const drl_drill *dr,
                            const drl_strata *st, double d0, double dt,
                            drl_err *err);

/* replay: a measured log's channels as the sensors, at the run's time
 * (by time index only); the commands go nowhere (the run logs them) */
typedef struct {
    const drl_meas *m;
    double t0;        /* the log's time at the run's t = 0 */
} drl_drv_replay;
drl_status drl_drv_replay_init(drl_drv *d, drl_drv_replay *r,
                               const drl_meas *m, double t0, drl_err *err);

/* stdio: one CSV line of sensors in a period (a header line first naming
 * drl_row columns), one line of commands out ("t,feed_cmd,rpm_cmd,safe"
 * after a header) */
#define DRL_STDIO_MAXCOL 16
typedef struct {
    FILE *in, *out;
    const char *in_name;   /* for messages: "<stdin>" or the path */
    long line;
    int ncol, col[DRL_STDIO_MAXCOL];  /* drl_row column of each field, -1 */
    int header_out;
    char buf[1024];
} drl_drv_stdio;
drl_status drl_drv_stdio_init(drl_drv *d, drl_drv_stdio *s, FILE *in,
                              const char *in_name, FILE *out, drl_err *err);

/* modbus: a TCP client, one point per signal */
typedef enum { DRL_MB_INPUT, DRL_MB_HOLDING, DRL_MB_COIL, DRL_MB_DISCRETE } drl_mb_table;
typedef enum { DRL_MB_U16, DRL_MB_I16, DRL_MB_U32, DRL_MB_I32, DRL_MB_F32 } drl_mb_type;
typedef enum { DRL_MB_ABCD, DRL_MB_CDAB, DRL_MB_BADC, DRL_MB_DCBA } drl_mb_order;
/* what a point carries besides drl_row columns */
enum { DRL_MB_HEARTBEAT = 100, DRL_MB_READY, DRL_MB_ENABLE };
typedef struct {
    int signal;             /* a drl_row column, or DRL_MB_HEARTBEAT ... */
    drl_mb_table table;
    int addr;
    drl_mb_type type;
    drl_mb_order order;
    double scale, offset;   /* value = scale * raw + offset */
} drl_mb_point;
#define DRL_MB_MAXPT 16
typedef struct {
    char host[64];
    int port, unit;
    double timeout;         /* s: a response later than this is lost */
    int nread, nwrite;
    drl_mb_point read[DRL_MB_MAXPT], write[DRL_MB_MAXPT];
    int on_change;          /* write a command only when it changes ... */
    double keepalive;       /* ... or this long after the last write, s */
} drl_mb_cfg;
/* The Modbus TCP client under the driver (mbtcp.c): one transaction at a
 * time, each reply checked against its request (transaction, protocol
 * and unit id, function, lengths) and whole by one deadline (a monotonic
 * time, drl_mono()).  DRL_EIO: the connection is lost, and closed (a
 * time-out, a reset, a reply that does not match); DRL_EPARSE: the server
 * answered with an exception, or the caller's cut-off came first.
 *
 * The cut-off (cut, set by the caller; 0 none) is an earlier time than
 * the deadline at which a read stops waiting (a field run's watchdog
 * expiry): the request's reply is then owed, the link kept, and cut_off
 * set.  The next transaction first takes in exactly that reply (its
 * transaction id and function, whole by the owed request's own
 * deadline) and drops it; anything else, or nothing by then, closes the
 * link as any stray bytes do.  A write waits for an owed reply only
 * until the cut-off too, its own reply until its deadline. */
#define DRL_MBTCP_FRAME 260 /* MBAP (7) and the largest PDU (253) */
typedef struct {
    int fd;                 /* -1: closed */
    unsigned short tid;     /* the last transaction id sent */
    int unit;
    double cut;             /* the caller's cut-off (drl_mono()), or 0 */
    int cut_off;            /* the last call ended at the cut-off */
    int owed;               /* the reply to tid is owed */
    unsigned char owed_fc;
    double owed_until;      /* its own deadline */
    int nrx;                /* bytes of the reply in rx */
    unsigned char rx[DRL_MBTCP_FRAME];
} drl_mbtcp;
double drl_mono(void);      /* CLOCK_MONOTONIC, s */
void drl_mbtcp_init(drl_mbtcp *c);
drl_status drl_mbtcp_open(drl_mbtcp *c, const char *host, int port, int unit,
                          double timeout, drl_err *err);
void drl_mbtcp_close(drl_mbtcp *c);
/* fc 1, 2 (bits into bits[]) or 3, 4 (registers into regs[]) */
drl_status drl_mbtcp_read(drl_mbtcp *c, int fc, int addr, int count,
                          unsigned short *regs, unsigned char *bits,
                          double deadline, drl_err *err);
/* fc 5 (a coil: regs[0] != 0), 6 (one register), 16 (count registers) */
drl_status drl_mbtcp_write(drl_mbtcp *c, int fc, int addr, int count,
                           const unsigned short *regs, double deadline,
                           drl_err *err);

/* what a PLC's driver (Modbus, EtherNet/IP) keeps from period to period:
 * the heartbeat it last read, the commands it last wrote (drv_plc.c) */
#define DRL_PLC_MAXPT 16    /* at least DRL_MB_MAXPT, DRL_EIP_MAXPT */
typedef struct {
    unsigned heartbeat;
    int have_beat;
    double last_w[DRL_PLC_MAXPT], t_w;
    int wrote;
} drl_plc_state;

typedef struct {
    drl_mb_cfg c;
    drl_mbtcp mb;
    int connected;
    drl_plc_state ps;
} drl_drv_modbus;
drl_status drl_drv_modbus_init(drl_drv *d, drl_drv_modbus *m,
                               const drl_mb_cfg *c, drl_err *err);
/* raw registers <-> value, for a point: n registers (1 or 2) */
int drl_mb_nregs(drl_mb_type t);
double drl_mb_decode(const drl_mb_point *p, const unsigned short *r);
/* the raw registers for a value; 0, or -1 when it is not a finite value
 * the type holds (the registers then hold the nearest value that does;
 * a float32 holds NaN and the infinities as they are, an integer 0) */
int drl_mb_encode(const drl_mb_point *p, double v, unsigned short *r);

/* enip: EtherNet/IP explicit messaging to an Allen-Bradley PLC, one
 * point per signal: a Logix tag (CIP Read/Write Tag) or an SLC/MicroLogix
 * data file element (PCCC typed read/write) */
typedef enum { DRL_EIP_REAL, DRL_EIP_DINT, DRL_EIP_INT, DRL_EIP_SINT,
               DRL_EIP_BOOL } drl_eip_type;
#define DRL_EIP_TAGLEN 64   /* a tag's name, its terminating NUL included */
typedef struct {
    int signal;             /* a drl_row column, or DRL_MB_HEARTBEAT ... */
    drl_eip_type type;      /* a tag's declared type; a file's from its letter */
    char tag[DRL_EIP_TAGLEN]; /* a Logix tag ("Feed", "Program:P.Feed") */
    char file;              /* a PCCC file point: 'N', 'F' or 'B'; 0 a tag */
    int fnum, elem, bit;    /* N7:3 is 7, 3, -1; B3:0/1 is 3, 0, 1 */
    double scale, offset;   /* value = scale * raw + offset */
} drl_eip_point;
#define DRL_EIP_MAXPT 16
typedef struct {
    char host[64];
    int port;
    int slot;               /* Unconnected Send to port 1 slot N; -1: direct */
    double timeout;         /* s: a period's answers later than this are lost */
    int pccc;               /* the points are files, not tags */
    int nread, nwrite;
    drl_eip_point read[DRL_EIP_MAXPT], write[DRL_EIP_MAXPT];
    int on_change;          /* as drl_mb_cfg */
    double keepalive;
} drl_eip_cfg;
/* The EtherNet/IP client under the driver (enip.c): one request at a
 * time on a registered session, each reply checked against its request
 * (command, length, session handle, sender context, status, CPF items,
 * reply service, status, type code; PCCC: requestor, TNS, STS) and whole
 * by one deadline (drl_mono()).  DRL_EIO: the connection is lost, and
 * closed; DRL_EPARSE: an error reply (a CIP status, a PCCC STS) that
 * leaves the link usable, or a read cut off as drl_mbtcp's (cut,
 * cut_off: the owed reply is matched by its sender context, command
 * and session, and dropped). */
typedef struct {
    int fd;                 /* -1: closed */
    uint32_t session;       /* 0: none registered */
    uint64_t ctx;           /* the last sender context sent */
    double cut;             /* the caller's cut-off for reads, or 0 */
    int cut_off;            /* the last call ended at the cut-off */
    int owed;               /* the reply to ctx is owed */
    unsigned owed_cmd;
    double owed_until;
    int nrx;                /* bytes of the owed frame taken in */
    unsigned char rx[24];   /* its encapsulation header */
    uint16_t tns;           /* the last PCCC transaction number */
    int slot;               /* -1: no Unconnected Send */
    double timeout;         /* s: the Unconnected Send's time-out */
    uint16_t vendor;        /* the PCCC requestor id */
    uint32_t serial;
} drl_enip;
/* a frame, any way: the encapsulation header (24 bytes) and its data */
#define DRL_ENIP_FRAME 600
void drl_enip_init(drl_enip *c);
/* connect and register a session */
drl_status drl_enip_open(drl_enip *c, const char *host, int port, int slot,
                         double timeout, drl_err *err);
/* RegisterSession on the connected c->fd */
drl_status drl_enip_register(drl_enip *c, double deadline, drl_err *err);
/* UnRegisterSession when a session is registered, then close */
void drl_enip_close(drl_enip *c);
/* n tags into raw[], in as few Multiple Service Packets as the 504-byte
 * limit of an unconnected message allows (a lone tag: a plain Read Tag):
 * a type code other than the declared one is a lost link, a tag's error
 * status DRL_EPARSE (its raw NaN, the others read) */
drl_status drl_enip_read_tags(drl_enip *c, int n, const char *const *names,
                              const drl_eip_type *types, double *raw,
                              double deadline, drl_err *err);
drl_status drl_enip_write_tag(drl_enip *c, const char *name, drl_eip_type type,
                              double raw, double deadline, drl_err *err);
/* PCCC typed read of count elements from element elem of file fnum
 * ('N', 'F' or 'B' for its type), into raw[] (B: the 16-bit words) */
drl_status drl_enip_pccc_read(drl_enip *c, char file, int fnum, int elem,
                              int count, double *raw, double deadline,
                              drl_err *err);
/* one element ('N' or 'F'); a bit of a B file: masked write */
drl_status drl_enip_pccc_write(drl_enip *c, char file, int fnum, int elem,
                               double raw, double deadline, drl_err *err);
drl_status drl_enip_pccc_bit(drl_enip *c, int fnum, int elem, int bit, int on,
                             double deadline, drl_err *err);

typedef struct {
    drl_eip_cfg c;
    drl_enip ep;
    int connected;
    drl_plc_state ps;
} drl_drv_enip;
drl_status drl_drv_enip_init(drl_drv *d, drl_drv_enip *m, const drl_eip_cfg *c,
                             drl_err *err);
/* raw <-> value for a point; encode gives the raw value to write, 0, or
 * -1 when v is not a finite value the type holds (raw then the nearest
 * that is: NaN 0, an infinity the type's end) */
double drl_eip_decode(const drl_eip_point *p, double raw);
int drl_eip_encode(const drl_eip_point *p, double v, double *raw);

/* ---------------------------------------------------------- field runs */

/* a supervisory rule: a condition on the live signals, held for a time,
 * and what it does */
typedef enum {
    DRL_RC_CONST, DRL_RC_SIG, DRL_RC_ADD, DRL_RC_SUB, DRL_RC_MUL, DRL_RC_DIV,
    DRL_RC_NEG, DRL_RC_ABS, DRL_RC_MIN, DRL_RC_MAX, DRL_RC_LT, DRL_RC_LE,
    DRL_RC_GT, DRL_RC_GE, DRL_RC_EQ, DRL_RC_NE, DRL_RC_AND, DRL_RC_OR,
    DRL_RC_NOT
} drl_rc_op;
#define DRL_RULE_MAX 48
typedef struct {
    int n;
    unsigned char op[DRL_RULE_MAX];
    double k[DRL_RULE_MAX];  /* CONST: the number; SIG: the drl_row column */
} drl_cond;
drl_status drl_cond_check(const drl_cond *c, drl_err *err);
double drl_cond_eval(const drl_cond *c, const double *sig);

typedef enum { DRL_RULE_WARN, DRL_RULE_SAFE, DRL_RULE_STOP } drl_rule_act;
typedef struct {
    drl_cond cond;
    double hold;            /* s the condition must hold */
    drl_rule_act act;
    char text[96];          /* the rule as written, for the event log */
} drl_rule;

typedef enum {
    DRL_END_GOAL,           /* its depth or time was reached */
    DRL_END_SOURCE,         /* the driver's source ended (log, input) */
    DRL_END_OPERATOR,       /* operator stop (SIGINT, SIGTERM) */
    DRL_END_INTERLOCK,      /* a rule or a trip that stops the run */
    DRL_END_FAULT           /* the connection could not be restored */
} drl_field_end;

#define DRL_FIELD_MAXRULES 16
typedef struct {
    double t_max, depth_stop;
    double rpm_set;              /* rpm, when rpm_sched is NULL */
    const drl_sched *rpm_sched;
    int nrules;
    drl_rule rules[DRL_FIELD_MAXRULES];
    int stop_on_trip;            /* an interlock trip ends the run */
    double rearm_after;          /* s of good, fresh data before control
                                    resumes after a trip */
    double backoff_min, backoff_max; /* reconnection back-off, s */
    double give_up;              /* s without a connection: a fault stop */
    double speed;                /* wall clock = run time / speed */
    double finish;               /* s of the safe action at the end */
    FILE *log, *events;          /* the run and event logs, or NULL */
    volatile sig_atomic_t *stop; /* set from a signal handler */
    drl_sink_fn sink;            /* each logged row, as drl_sim_run */
    void *sink_ctx;
    /* each event as it is logged (a console echo), or NULL */
    void (*on_event)(void *ctx, double t, const char *kind, const char *detail);
    void *event_ctx;
    double *late;                /* lateness of each period, s, or NULL */
    size_t late_cap;
} drl_field_cfg;
void drl_field_cfg_default(drl_field_cfg *c);

typedef struct {
    drl_field_end end;
    char why[320];
    double t_end, depth_end;
    long periods, missed;        /* periods run, and lost to overruns */
    size_t nlate;
    int trips, reconnects, lost, switches, events, rules_fired;
} drl_field_result;

/* The run: each controller period, read, check, control, guard, write,
 * log; until the goal, the source's end, an operator stop, a stopping
 * interlock, or a lost connection or no fresh data past give_up; then the
 * safe action for cfg->finish seconds (while the driver answers).  Errors
 * are for what stops the run from starting (the logs cannot be written; a
 * driver that cannot open at all is not one: it is retried). */
drl_status drl_field_run(const drl_field_cfg *c, drl_drv *d, drl_ctl *ctl,
                         drl_guard *g, drl_field_result *r, drl_err *err);

#endif
