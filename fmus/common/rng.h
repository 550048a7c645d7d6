/* Seeded pseudo-random numbers shared by every behaviour profile.
 *
 * xoshiro256** (Blackman & Vigna, 2018) seeded through splitmix64. The whole
 * generator is four integers inside the model data, so saving an FMU state
 * saves the stream position and a restored FMU replays the same draws.
 */
#ifndef TWIN_RNG_H
#define TWIN_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4];
} Rng;

void rng_seed(Rng *rng, uint64_t seed);
uint64_t rng_next(Rng *rng);
/* Uniform on [0, 1) with 53 random bits. */
double rng_uniform(Rng *rng);
/* 1 with probability p, else 0. */
int rng_bernoulli(Rng *rng, double p);
/* Standard normal draw (Box-Muller; one draw per call keeps the state small). */
double rng_normal(Rng *rng);
/* Index i in [0, n) with probability weights[i] / sum(weights). */
int rng_categorical(Rng *rng, const double *weights, int n);

#endif
