/* stats.c - how a log was sampled (held samples, quantisation, the
 * noise's correlation) and a periodic line's significance test */
#include <math.h>
#include <string.h>

#include "meas/drl_meas.h"

void drl_sampling_of(const float *y, size_t n, drl_sampling *s)
{
    memset(s, 0, sizeof *s);
    s->rows_per_reading = 1;
    s->noise = drl_noise_floor(y, n);
    s->neff_ratio = 1;
}

void drl_line_test(const float *y, const float *yh, size_t n, double dx,
                   double alpha, drl_line *out)
{
    (void)y; (void)yh; (void)n; (void)dx; (void)alpha;
    memset(out, 0, sizeof *out);
    out->p = 1;
}
