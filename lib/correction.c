/* Method 2, the paper's correction (eqs. (6)-(7)) as a search over the one-sensor
 * redundancy: every 0.125 s, the elbow filter's last 0.875 s of elbow flexion θ and forearm
 * rotation p is shifted as a whole by the (Δθ, Δp) that best explains the dead-reckoned
 * acceleration (energy.h), found by LM seeding (eq. 7) from the filter's own estimate, then
 * Penna's fast annealing from the seed over the family of elbows that fit the forearm's
 * orientation (θ alone with --pron fixed); the result is fed back into the filter when the
 * chain explains the window. Cost: one search per 12.5 samples at 100 Hz (the LM's few
 * iterations and ≤ 50 energy evaluations of 8 snapshots), nothing in between. */
#include "arm.h"
#include "arm_step.h"

#include <string.h>

#include "anneal.h"
#include "energy.h"
#include "seed.h"

/* Snapshot interval: the window spans (AT_ENERGY_K − 1)·0.125 s = 0.875 s, long enough for
 * an arm movement to turn the forearm (reaching, drinking: 0.5–1.5 s movements, Murphy
 * 2006), short enough that the double-integrated acceleration error beyond a constant
 * (projected out) stays small. Assumed. */
#define CORR_SNAP_S AT_R(0.125)
/* σ of a window residual: what the fixed-shoulder chain does not model over a second
 * (the shoulder centre moves a few cm over a full elevation, Braman 2009; skin and strap
 * motion) plus the accelerometer's white noise double-integrated over 0.875 s (MTx data
 * sheet 0.002 m/s²/√Hz: 1 mm). Assumed 5 mm. */
#define CORR_SIGMA_M AT_R(0.005)
/* The filter's estimate as a prior. Its elbow flexion is well observed (the kinematic
 * velocity sees θ whenever the upper arm turns), so the prior on Δθ is the filter's own
 * variance. Its forearm rotation is not (seen only through the elbow's motion across its
 * circle, README "Forearm rotation"), and there its covariance is over-confident (real
 * errors exceed 2σ in most rows): the prior on Δp has a floor, assumed 10°. Measured on
 * 60-s functional tasks (seeds 101-109, --pron estimate): a 10° floor on Δθ as well made
 * the elbow flexion worse (drink 8.1 → 9.5° RMS). */
#define CORR_PRIOR_FLOOR_RAD (AT_R(10.0) * AT_DEG)
/* A range-of-motion excess (arm.h's limits) costs one unit of energy per degree. */
#define CORR_SIGMA_LIM_RAD (AT_R(1.0) * AT_DEG)
/* With the forearm rotation held (--pron fixed) its offset is pinned. */
#define CORR_PINNED_RAD AT_R(1e-6)
/* The annealer's temperature at k = 0, energy units (one residual of 1σ). Assumed. */
#define CORR_ANNEAL_T0 AT_R(1.0)
/* A mode the annealer finds replaces the seed's only when clearly better: by 9 units of
 * energy (3σ of one residual). Assumed. */
#define CORR_JUMP_E AT_R(9.0)
/* A window the chain cannot explain (the shoulder moved, the arm model is off) corrects
 * nothing: the energy after the search must be within the χ² 99 % quantile of its degrees
 * of freedom, 3·8 window rows less 3·3 projected out and the 2 unknowns = 13: 27.7 (with
 * the assumed σ above; not tuned: a gate of 10 measured alike on the tasks, worse on some). */
#define CORR_FIT_E AT_R(27.7)
/* A correction is fed into the filter at a constant rate over this time, not as a step: a
 * step of a few cm in the pose every 0.125 s is a speed pulse that a movement analysis
 * (armtrack-report's repetitions, jerk) reads as motion. Assumed 1 s. */
#define CORR_FEED_S AT_R(1.0)

static at_real anneal_energy(const at_real *v, void *data)
{
    return at_energy_eval((const at_energy_params *)data, v, (at_real *)0);
}

void at_correction_reset(at_arm *a)
{
    a->win_n = 0u;
    a->win_t = AT_R(0.0);
    at_v3_set(a->win_u, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    at_v3_set(a->win_D, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    a->corr_pending[0] = a->corr_pending[1] = AT_R(0.0);
}

/* Appends a snapshot of the filter's state; the integrals' origin moves to it (the stored
 * positions change by a function of time in span{1, τ}, which the energy projects out). */
static void push_snapshot(at_arm *a, const arm_in *in)
{
    if (a->win_n == AT_ENERGY_K) {
        for (unsigned k = 1; k < AT_ENERGY_K; k++)
            a->win[k - 1] = a->win[k];
        a->win_n--;
    }
    for (unsigned k = 0; k < a->win_n; k++) {
        at_energy_snap *sn = &a->win[k];
        sn->t -= a->win_t;
        for (int i = 0; i < 3; i++)
            sn->D[i] -= a->win_D[i] + a->win_u[i] * sn->t;
    }
    at_energy_snap *sn = &a->win[a->win_n++];
    at_v3_copy(sn->x, in->x);
    at_m3_column(sn->z, in->R_wf, 2);
    sn->theta = a->theta_rad + a->corr_pending[0]; /* the estimate as it will be */
    sn->pron = a->pron_rad + a->corr_pending[1];
    at_v3_set(sn->D, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    sn->t = AT_R(0.0);
    at_v3_set(a->win_u, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    at_v3_set(a->win_D, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    a->win_t = AT_R(0.0);
}

/* The pose of the filter's (θ, p) for this sample's forearm frame. */
static void pose_of(const at_arm *a, const arm_in *in, arm_out *out)
{
    const at_arm_settings *s = &a->set;
    at_real ls = s->forearm_m - s->sensor_from_wrist_m;
    at_real y[3], z[3];
    at_m3_column(z, in->R_wf, 2);
    at_v3_copy(y, in->y);
    at_real ct = at_cos(a->theta_rad), st = at_sin(a->theta_rad);
    at_real cp = at_cos(a->pron_rad), sp = at_sin(a->pron_rad);
    for (int i = 0; i < 3; i++) {
        at_real zh = -sp * y[i] + cp * z[i];
        out->elbow[i] = s->upper_arm_m * (ct * in->x[i] + st * zh);
        out->sensor[i] = out->elbow[i] + ls * in->x[i];
        out->wrist[i] = out->sensor[i] + s->sensor_from_wrist_m * in->x[i];
    }
    at_arm_hinge_frame(in->R_wf, a->pron_rad, out->R_wf);
    out->pron = a->pron_rad;
}

void at_correction_step(at_arm *a, const arm_in *in, int resting, at_real dt, arm_out *out)
{
    const at_arm_settings *s = &a->set;
    at_elbow_filter_step(a, in, resting, dt, out);
    /* With the forearm rotation held (--pron fixed) only θ could move, which the filter
     * already observes well: measured on the functional tasks (bench/tasks.sh, 120 s) the
     * θ-only search changed no task by more than 0.03 cm but shelf (26.95 → 28.42 cm), and
     * its 0.125-s steps broke armtrack-report's repetition segmentation there
     * (tests/report_sim.sh). So it searches only where p is estimated. */
    if (!s->estimate_pron)
        return;
    /* feed the corrections in (see CORR_FEED_S) */
    if (a->corr_pending[0] != AT_R(0.0) || a->corr_pending[1] != AT_R(0.0)) {
        at_real k = dt >= CORR_FEED_S ? AT_R(1.0) : dt / CORR_FEED_S;
        int hit = 0;
        at_real d0 = k * a->corr_pending[0], d1 = k * a->corr_pending[1];
        a->theta_rad = at_elbow_limit_clamp(a->theta_rad + d0, &hit);
        a->pron_rad += d1;
        a->corr_pending[0] -= d0;
        a->corr_pending[1] -= d1;
        pose_of(a, in, out);
        out->at_limit = out->at_limit || hit;
    }
    /* eq. (1): the gravity-free acceleration less the filter's estimate of its error,
     * integrated twice since the newest snapshot */
    for (int i = 0; i < 3; i++) {
        at_real acc = in->acc[i] - a->acc_bias[i];
        a->win_D[i] += a->win_u[i] * dt + AT_R(0.5) * acc * dt * dt;
        a->win_u[i] += acc * dt;
    }
    a->win_t += dt;
    if (a->win_n > 0u && a->win_t < CORR_SNAP_S)
        return;
    push_snapshot(a, in);
    if (a->win_n < AT_ENERGY_K)
        return;

    at_energy_params p;
    memset(&p, 0, sizeof p); /* every field, the arrays at_energy_prepare fills too */
    p.L1 = s->upper_arm_m;
    p.ls = s->forearm_m - s->sensor_from_wrist_m;
    p.snap = a->win;
    p.n = a->win_n;
    at_energy_prepare(&p);
    p.sigma_m = CORR_SIGMA_M;
    p.sigma_theta_rad = at_sqrt(a->P[0]);
    p.sigma_pron_rad = s->estimate_pron ? at_sqrt(a->P[8 * AT_ARM_NX + 8] +
                                                  CORR_PRIOR_FLOOR_RAD * CORR_PRIOR_FLOOR_RAD)
                                        : CORR_PINNED_RAD;
    p.sigma_lim_rad = CORR_SIGMA_LIM_RAD;
    p.elbow_min_rad = AT_ARM_ELBOW_MIN_RAD;
    p.elbow_max_rad = AT_ARM_ELBOW_MAX_RAD;
    /* a held forearm rotation is the start posture's, inside its range: no limit row */
    p.pron_min_rad = s->estimate_pron ? AT_ARM_PRON_MIN_RAD : -AT_PI;
    p.pron_max_rad = s->estimate_pron ? AT_ARM_PRON_MAX_RAD : AT_PI;

    /* eq. (7): the local minimum next to the filter's estimate (seed_iterations 0: the
     * search starts at the filter's estimate itself) */
    at_real v[2] = {AT_R(0.0), AT_R(0.0)};
    at_seed_result sr = {anneal_energy(v, &p), 0u, AT_OK};
    if (s->seed_iterations)
        sr = at_seed_run(s->seeder, a->nlopt, &p, v, s->seed_iterations);
    /* the global search: fast annealing from the seed over elbow arcs of step_min..step_max
     * (metres of elbow travel, so radians ×1/L1), both unknowns or θ alone */
    at_anneal_params ap;
    ap.max_iter = s->anneal_iterations;
    ap.step_min_m = s->anneal_step_min_m;
    ap.step_max_m = s->anneal_step_max_m;
    ap.t0 = CORR_ANNEAL_T0;
    ap.patience = 0u;
    at_real va[2] = {v[0], v[1]};
    at_anneal_result ar = {sr.energy, 0u, 0u};
    if (ap.max_iter) {
        const at_real scale[2] = {AT_R(1.0) / p.L1, AT_R(1.0) / p.L1};
        ar = at_anneal_run(&ap, anneal_energy, &p, s->estimate_pron ? 2u : 1u, va, scale,
                           sr.energy, &a->rng);
    }
    at_real E = sr.energy;
    if (ar.energy < sr.energy - CORR_JUMP_E) {
        v[0] = va[0];
        v[1] = va[1];
        E = ar.energy;
    }
    out->iterations = sr.iterations + ar.iterations;
    out->energy = E;

    /* feedback: the whole window moves with the filter, so the next search starts at 0 */
    if (!s->estimate_pron)
        v[1] = AT_R(0.0);
    if (!(E <= CORR_FIT_E))
        v[0] = v[1] = AT_R(0.0);
    a->corr_pending[0] += v[0];
    a->corr_pending[1] += v[1];
    for (unsigned k = 0; k < a->win_n; k++) {
        a->win[k].theta += v[0];
        a->win[k].pron += v[1];
    }
}
