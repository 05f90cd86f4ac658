/* rng.h - the tests' seeded noise: splitmix64 and Box-Muller, so a test's
 * log repeats by its seed.  Header-only, for the unit tests and the
 * benchmarks that write logs of their own. */
#ifndef DRL_TEST_RNG_H
#define DRL_TEST_RNG_H

#include <math.h>

static unsigned long long rng_state;

static inline double urand(void)
{
    unsigned long long z = (rng_state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return (double)((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
}

static inline double nrand(void)
{
    double a = urand(), b = urand();
    return sqrt(-2 * log(a + 1e-300)) * cos(2 * M_PI * b);
}

#endif
