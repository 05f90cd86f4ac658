/* plc.h - drl plc, the virtual drill behind Modbus TCP and EtherNet/IP
 * (program side) */
#ifndef DRL_PLC_H
#define DRL_PLC_H

#include <stdint.h>

enum { PLC_MODBUS = 1, PLC_ENIP = 2 }; /* plc_opts.proto, bits */

typedef struct {
    /* the drill: the model NAME of script file (NULL: the thesis plant),
     * `use` looking in stdlib */
    const char *file, *model, *stdlib;
    const char *bind;  /* 127.0.0.1 unless told otherwise */
    int port;          /* Modbus TCP */
    int proto;         /* PLC_MODBUS, PLC_ENIP or both; 0: Modbus */
    int enip_port;     /* EtherNet/IP; 0: 44818 */
    double speed;      /* times real time */
    double duration;   /* plant seconds, then stop; 0: until a signal */
    /* injected faults, for commissioning the interlocks: from plant time
     * at, the signal's registers read NaN (nan), a value past any range
     * (range), their value at that time (freeze), or every input register
     * reads noise (garbage) */
    int nfault;
    struct { int kind; int sig; double at; } fault[8];
} plc_opts;

enum { PLC_NAN, PLC_RANGE, PLC_FREEZE, PLC_GARBAGE };
/* "nan:prot@5", "freeze:rn@2.5", "garbage@3": 0, or -1 when not one */
int plc_parse_fault(plc_opts *o, const char *s);

int plc_main(const plc_opts *o);

/* ---- EtherNet/IP (plc_enip.c; docs/enip.md has the maps and frames) */
#define PLC_ENIP_FRAME 1024 /* the longest encapsulation frame taken or sent */
#define PLC_ENIP_NCONN 4    /* connections (Forward Open) a session may hold */

/* the plant's image as EtherNet/IP serves it: the PCCC files, which the
 * Logix tags name too, remade every plant period from the Modbus
 * registers (so both protocols, and every --fault, read one image), and
 * the registers a write goes to */
typedef struct {
    float f8[16];
    int16_t n7[16];
    uint16_t b3[4];
    uint32_t beat;         /* the DINT heartbeat */
    uint32_t writes;       /* write requests, Modbus's and ours, wrapping */
    uint16_t writes_seen;  /* the count register when writes last took it */
    uint16_t *in, *hold;   /* Modbus input and holding registers */
    uint8_t *coil, *dinput;
    uint32_t ip;           /* the listener's, for ListIdentity */
    uint16_t port;
    uint64_t rng;          /* session and connection ids */
} plc_enip;

/* a connection a Forward Open made: its ids, ours and the originator's,
 * and the triple that names it */
typedef struct {
    uint32_t ot, to;
    uint16_t serial, vendor;
    uint32_t oserial;
    int used;
} plc_enip_conn;

/* a client's session: its handle (0: none yet) and its connections */
typedef struct {
    uint32_t session;
    int closing; /* closed once its replies are out */
    plc_enip_conn conn[PLC_ENIP_NCONN];
} plc_enip_sess;

/* the image's registers and the listener's address; 0 */
void plc_enip_init(plc_enip *e, uint16_t *in, uint16_t *hold, uint8_t *coil,
                   uint8_t *dinput, const char *bind, int port);
/* the image after a plant period: beat, the period count */
void plc_enip_publish(plc_enip *e, unsigned beat);
/* a listening socket on bind:port, non-blocking; -1 (errno) otherwise */
int plc_enip_listen(const char *addr, int port, int backlog);
/* answers the whole frames of in[0 .. *nin) while out (cap bytes, *nout
 * used) has room for the longest reply, taking them from in: 0; 1 when
 * the client is to be closed once its replies are out; -1 to close it now
 * (a frame past PLC_ENIP_FRAME) */
int plc_enip_serve(plc_enip *e, plc_enip_sess *s, uint8_t *in, int *nin, uint8_t *out,
                   int *nout, int cap);

#endif
