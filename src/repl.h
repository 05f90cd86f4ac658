/* repl.h - the program's interactive prompt */
#ifndef DRL_REPL_H
#define DRL_REPL_H

#include <stddef.h>

/* FILE (or NULL) is loaded first; interactive: prompts, banner, history */
int repl_main(const char *file, int interactive);
/* where `use "thesis"` finds the stdlib (main.c) */
const char *repl_stdlib(char *buf, size_t n);

#endif
