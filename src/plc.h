/* plc.h - drl plc, the virtual drill behind Modbus TCP (program side) */
#ifndef DRL_PLC_H
#define DRL_PLC_H

typedef struct {
    const char *bind;  /* 127.0.0.1 unless told otherwise */
    int port;
    double speed;      /* times real time */
    double duration;   /* plant seconds, then stop; 0: until a signal */
} plc_opts;

int plc_main(const plc_opts *o);

#endif
