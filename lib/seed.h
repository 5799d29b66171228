/* Seeding of the correction (eq. 7): a local minimisation of the energy of energy.h from the
 * dead-reckoned state, by the built-in fixed-size Levenberg–Marquardt (no heap) or, in
 * builds with NLopt, by NLopt's L-BFGS with the same analytic gradient. */
#ifndef AT_SEED_H
#define AT_SEED_H

#include "armtrack/armtrack.h"
#include "energy.h"

/* Result of one seeding. */
typedef struct at_seed_result {
    at_real energy;       /* E at the returned state */
    unsigned iterations;  /* LM iterations, or NLopt objective evaluations */
    at_status status;     /* AT_OK, AT_ERR_SOLVER (NLopt failure: v left as given) */
} at_seed_result;

/* Built-in LM: at most max_iter iterations (each one 2×2 Cholesky solve, up to 4 damping
 * retries); v is the start on entry and the minimiser on return. */
at_seed_result at_seed_lm(const at_energy_params *p, at_real v[AT_ENERGY_NX],
                          unsigned max_iter);

/* Creates the solver state the seeder needs: nothing for AT_SEEDER_BUILTIN (*opt = NULL),
 * an nlopt_opt for AT_SEEDER_NLOPT (AT_ERR_NO_MEMORY, or AT_ERR_UNSUPPORTED without
 * NLopt). The only allocation of the arm model. */
at_status at_seed_create(at_seeder kind, void **opt);
void at_seed_destroy(at_seeder kind, void *opt);
/* Runs the configured seeder (opt from at_seed_create). */
at_seed_result at_seed_run(at_seeder kind, void *opt, const at_energy_params *p,
                           at_real v[AT_ENERGY_NX], unsigned max_iter);

#if AT_HAVE_NLOPT
/* seed_nlopt.c */
at_status at_seed_nlopt_create(void **opt);
void at_seed_nlopt_destroy(void *opt);
at_seed_result at_seed_nlopt(void *opt, const at_energy_params *p, at_real v[AT_ENERGY_NX],
                             unsigned max_eval);
#endif

#endif
