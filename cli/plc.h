/* plc.h - drl plc, the virtual drill behind Modbus TCP (program side) */
#ifndef DRL_PLC_H
#define DRL_PLC_H

typedef struct {
    /* the drill: the model NAME of script file (NULL: the thesis plant),
     * `use` looking in stdlib */
    const char *file, *model, *stdlib;
    const char *bind;  /* 127.0.0.1 unless told otherwise */
    int port;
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

#endif
