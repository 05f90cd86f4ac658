/* libs.c - the libraries an interpreter is made with, in the order their
 * builtins are registered (and listed by drl help); a field run's 'run'
 * comes before the plain one, since the first statement that fits wins */
#include "libs.h"

const ev_lib *const drl_libs[] = {&lp_lib, &lq_lib, &lm_lib, &ms_lib, &fl_lib, &pl_lib,
                                  &lo_lib, &tn_lib, &ft_lib, &run_lib, NULL};
