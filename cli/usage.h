/* usage.h - each command's usage and options (drl CMD --help, drl help
 * CMD), the nearest of a list of words (did you mean), and mkdir -p */
#ifndef DRL_USAGE_H
#define DRL_USAGE_H

#include <stdio.h>

typedef struct {
    const char *name;
    const char *usage;        /* synopsis, options and exit codes */
    const char *const *opts;  /* "--out DIR": the option, and its value's
                                 name when it takes one; NULL ends */
} cli_cmd;

/* the command of this name, NULL when there is none */
const cli_cmd *cli_cmd_find(const char *name);
/* the i-th command (NULL past the end) */
const cli_cmd *cli_cmd_at(int i);
/* the option's entry in c->opts ("--out DIR"), NULL when unknown */
const char *cli_opt_find(const cli_cmd *c, const char *opt);
/* --help or -h among args, skipping the values of c's options */
int cli_wants_help(const cli_cmd *c, int argc, char **argv);
/* prints "drl: CMD: unknown option 'A' (did you mean '--x'?)" or, for an
 * option that wants a value and got none, says so; returns 64 */
int cli_bad_option(const cli_cmd *c, const char *opt);

/* the word of cands[0..n-1] nearest to w, if near enough to be a likely
 * slip; else NULL: the language's drl_lang_nearest, with an option's
 * leading dashes left out of the count */
const char *cli_nearest(const char *w, const char *const *cands, int n);

/* --jobs N: the threads a command's work spreads over.  cli_jobs reads
 * N (1 to 256) into *jobs or says what is wrong and returns 64;
 * cli_jobs_default is $DRL_JOBS when set (64 when it is not a count), else
 * the CPUs this process may use */
int cli_jobs(const char *cmd, const char *what, const char *arg, int *jobs);
int cli_jobs_default(const char *cmd, int *jobs);

/* creates dir and its parents as mkdir -p does; 0, or -1 with errno set
 * and *where the path that failed (a prefix of dir, in buf) */
int cli_mkdir_p(const char *dir, char *buf, size_t n, const char **where);
/* opt DIR (--out, --figures) made as mkdir -p would, and writable: 0,
 * or 74 with the reason on stderr ("drl: CMD: --out DIR: ...") */
int cli_out_dir_ready(const char *cmd, const char *opt, const char *dir);
/* removes dir and all in it, deepest first, as rm -r does (symbolic links
 * are removed, not followed); what cannot be removed stays */
void cli_rm_tree(const char *dir);

#endif
