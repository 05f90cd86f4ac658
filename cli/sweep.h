/* sweep.h - drl sweep (a script once per case of varied lets, over
 * threads, in shards) and drl merge (shards into the unsharded result) */
#ifndef DRL_SWEEP_H
#define DRL_SWEEP_H

#include "lang.h"

/* args: the words after the command; stdlib: where `use` looks; the
 * command's exit status */
int cli_sweep(int argc, char **argv, const char *stdlib);
int cli_merge(int argc, char **argv);
/* drl explain FILE --data LOG --data LOG ...: the script once per log,
 * over par's threads, each log's outputs into OUT/<log name>/, a row a
 * log into OUT/explain-batch.csv; base: the command's options */
int cli_explain_batch(const char *file, const char *const *logs, int nlogs,
                      const drl_script_opts *base, const drl_par *par);

#endif
