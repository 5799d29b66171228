/* The energy of method 2's correction and its analytic Jacobian; see energy.h for the terms. */
#include "energy.h"

#include "math3.h"

#define K AT_ENERGY_K

void at_energy_prepare(at_energy_params *p)
{
    unsigned n = p->n > K ? K : p->n;
    at_real tn = n ? p->snap[n - 1].t : AT_R(0.0);
    for (unsigned k = 0; k < n; k++) {
        const at_energy_snap *sn = &p->snap[k];
        at_v3_cross(p->y + 3 * k, sn->z, sn->x);
        p->cs[4 * k] = at_cos(sn->theta);
        p->cs[4 * k + 1] = at_sin(sn->theta);
        p->cs[4 * k + 2] = at_cos(sn->pron);
        p->cs[4 * k + 3] = at_sin(sn->pron);
    }
    for (unsigned k = 0; k < n; k++) {
        at_real tau = p->snap[k].t - tn;
        at_real col[3] = {AT_R(1.0), tau, tau * tau};
        for (int j = 0; j < 3; j++)
            p->Q[k * 3 + j] = col[j];
    }
    /* modified Gram–Schmidt over the n rows; a column that vanishes (too few distinct
     * times) is left zero, so it projects nothing out */
    for (int j = 0; j < 3; j++) {
        for (int i = 0; i < j; i++) {
            at_real d = AT_R(0.0);
            for (unsigned k = 0; k < n; k++)
                d += p->Q[k * 3 + i] * p->Q[k * 3 + j];
            for (unsigned k = 0; k < n; k++)
                p->Q[k * 3 + j] -= d * p->Q[k * 3 + i];
        }
        at_real nn = AT_R(0.0);
        for (unsigned k = 0; k < n; k++)
            nn += p->Q[k * 3 + j] * p->Q[k * 3 + j];
        at_real inv = nn > AT_R(1e-12) ? AT_R(1.0) / at_sqrt(nn) : AT_R(0.0);
        for (unsigned k = 0; k < n; k++)
            p->Q[k * 3 + j] *= inv;
    }
}

/* The elbow's hinge-frame quantities of snapshot k at v, whose cos/sin are c[0..3]: the
 * sensor s, ∂s/∂Δθ and ∂s/∂Δp (the angle sums by the addition theorems). */
static void snap_sensor(const at_energy_params *p, unsigned k, const at_real c[4], at_real s[3],
                        at_real ds_dth[3], at_real ds_dp[3])
{
    const at_energy_snap *sn = &p->snap[k];
    const at_real *a = p->cs + 4 * k, *y = p->y + 3 * k;
    at_real ct = a[0] * c[0] - a[1] * c[1], st = a[1] * c[0] + a[0] * c[1];
    at_real cp = a[2] * c[2] - a[3] * c[3], sp = a[3] * c[2] + a[2] * c[3];
    for (int i = 0; i < 3; i++) {
        at_real zh = -sp * y[i] + cp * sn->z[i];
        at_real yh = cp * y[i] + sp * sn->z[i];
        s[i] = p->L1 * (ct * sn->x[i] + st * zh) + p->ls * sn->x[i];
        ds_dth[i] = p->L1 * (-st * sn->x[i] + ct * zh);
        ds_dp[i] = -p->L1 * st * yh; /* ∂z_h/∂p = −y_h */
    }
}

void at_energy_sensor(const at_energy_params *p, unsigned k, const at_real v[AT_ENERGY_NX],
                      at_real s[3])
{
    at_real a[3], b[3], c[4] = {at_cos(v[0]), at_sin(v[0]), at_cos(v[1]), at_sin(v[1])};
    snap_sensor(p, k, c, s, a, b);
}

/* Projects the n×3 block y (row k, axis i at y[k*3+i]) off span Q, per axis. */
static void project(const at_energy_params *p, unsigned n, at_real y[K * 3])
{
    for (int i = 0; i < 3; i++) {
        at_real c[3] = {AT_R(0.0), AT_R(0.0), AT_R(0.0)};
        for (unsigned k = 0; k < n; k++)
            for (int j = 0; j < 3; j++)
                c[j] += p->Q[k * 3 + j] * y[k * 3 + i];
        for (unsigned k = 0; k < n; k++)
            y[k * 3 + i] -= c[0] * p->Q[k * 3] + c[1] * p->Q[k * 3 + 1] + c[2] * p->Q[k * 3 + 2];
    }
}

/* A one-sided range-of-motion residual and its slope. */
static at_real limit_row(at_real q, at_real lo, at_real hi, at_real sig, at_real *slope)
{
    if (q > hi) {
        *slope = AT_R(1.0) / sig;
        return (q - hi) / sig;
    }
    if (q < lo) {
        *slope = AT_R(1.0) / sig;
        return (q - lo) / sig;
    }
    *slope = AT_R(0.0);
    return AT_R(0.0);
}

void at_energy_residuals(const at_energy_params *p, const at_real v[AT_ENERGY_NX],
                         at_real r[AT_ENERGY_NRES], at_real *J)
{
    unsigned n = p->n > K ? K : p->n;
    if (n < 4)
        n = 0; /* too few snapshots for three projected-out columns: the prior alone */
    at_real y[K * 3], ja[K * 3], jb[K * 3];
    at_real c[4] = {at_cos(v[0]), at_sin(v[0]), at_cos(v[1]), at_sin(v[1])};
    for (unsigned k = 0; k < n; k++) {
        at_real s[3];
        snap_sensor(p, k, c, s, ja + k * 3, jb + k * 3);
        for (int i = 0; i < 3; i++)
            y[k * 3 + i] = s[i] - p->snap[k].D[i];
    }
    project(p, n, y);
    at_real is = AT_R(1.0) / p->sigma_m;
    for (unsigned k = 0; k < 3 * K; k++)
        r[k] = k < 3 * n ? y[k] * is : AT_R(0.0);
    r[3 * K] = v[0] / p->sigma_theta_rad;
    r[3 * K + 1] = v[1] / p->sigma_pron_rad;
    at_real gt = AT_R(0.0), gp = AT_R(0.0);
    at_real th = n ? p->snap[n - 1].theta : (p->n ? p->snap[p->n - 1].theta : AT_R(0.0));
    at_real pr = n ? p->snap[n - 1].pron : (p->n ? p->snap[p->n - 1].pron : AT_R(0.0));
    r[3 * K + 2] = limit_row(th + v[0], p->elbow_min_rad, p->elbow_max_rad, p->sigma_lim_rad,
                             &gt);
    r[3 * K + 3] = limit_row(pr + v[1], p->pron_min_rad, p->pron_max_rad, p->sigma_lim_rad,
                             &gp);
    if (!J)
        return;
    project(p, n, ja);
    project(p, n, jb);
    for (unsigned k = 0; k < 3 * K; k++) {
        J[k * 2] = k < 3 * n ? ja[k] * is : AT_R(0.0);
        J[k * 2 + 1] = k < 3 * n ? jb[k] * is : AT_R(0.0);
    }
    J[3 * K * 2] = AT_R(1.0) / p->sigma_theta_rad;
    J[3 * K * 2 + 1] = AT_R(0.0);
    J[(3 * K + 1) * 2] = AT_R(0.0);
    J[(3 * K + 1) * 2 + 1] = AT_R(1.0) / p->sigma_pron_rad;
    J[(3 * K + 2) * 2] = gt;
    J[(3 * K + 2) * 2 + 1] = AT_R(0.0);
    J[(3 * K + 3) * 2] = AT_R(0.0);
    J[(3 * K + 3) * 2 + 1] = gp;
}

at_real at_energy_eval(const at_energy_params *p, const at_real v[AT_ENERGY_NX],
                       at_real *grad)
{
    at_real r[AT_ENERGY_NRES], J[AT_ENERGY_NRES * AT_ENERGY_NX];
    at_energy_residuals(p, v, r, grad ? J : (at_real *)0);
    at_real E = AT_R(0.0);
    for (int i = 0; i < AT_ENERGY_NRES; i++)
        E += r[i] * r[i];
    if (grad) {
        for (int j = 0; j < AT_ENERGY_NX; j++) {
            at_real g = AT_R(0.0);
            for (int i = 0; i < AT_ENERGY_NRES; i++)
                g += J[i * AT_ENERGY_NX + j] * r[i];
            grad[j] = AT_R(2.0) * g;
        }
    }
    return E;
}
