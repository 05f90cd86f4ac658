/* repl.h - the interactive prompt over a REPL session (lang.h) */
#ifndef DRL_REPL_H
#define DRL_REPL_H

#include "lang.h"

/* FILE (or NULL) is loaded first; interactive: prompts, banner, history.
 * opts is what the caller's scripts run with (the stdlib, and where output
 * and a tune's progress go); the prompt adds its own Ctrl-C flag.  Returns
 * the program's exit status. */
int repl_main(const char *file, int interactive, const drl_script_opts *opts);

#endif
