/* plc_model.h - the drill drl plc serves: the thesis plant, or a model a
 * script declares (drl plc FILE --model NAME), stepped in real time */
#ifndef DRL_PLC_MODEL_H
#define DRL_PLC_MODEL_H

#include "drl.h"

typedef struct plc_plant plc_plant;

/* file NULL: the P&H 120A on the Table 10 bench from 0.1 ft; else the
 * model NAME of the script file, its declarations evaluated (no runs).
 * NULL with the reason on stderr and *rc the exit code (64 no such
 * model, 65 a script error, 66 no such file, 70 internal) */
plc_plant *plc_plant_open(const char *file, const char *model,
                          const char *stdlib_dir, int *rc);
/* one plant step of dt s with the set-points; *seen: the signals as the
 * drill's sensors read them (the truth when the model has no sensor
 * effects) */
void plc_plant_step(plc_plant *p, double feed_set, double rpm_set, double dt,
                    drl_plantsig *seen);
/* the signals before the first step */
void plc_plant_start(const plc_plant *p, drl_plantsig *seen);
/* "P&H 120A on the Table 10 bench", "model truth of FILE, 2 effects" */
const char *plc_plant_what(const plc_plant *p);
void plc_plant_close(plc_plant *p);

#endif
