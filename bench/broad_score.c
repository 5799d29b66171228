/* broad_score: scores an armtrack-dump CSV (CONTRACT §3; q_w..q_z in columns 9–12, the free
 * model's sensor position in columns 2–4, flags in 16) against a BROAD truth CSV
 * (t_s,q_w,q_x,q_y,q_z,pos_x_m,pos_y_m,pos_z_m,movement; empty cells = target lost).
 *
 * Orientation, with the dataset's own metric: e = q_imu ⊗ q_truth⁻¹,
 *   inclination = 2·acos(sqrt(e_w² + e_z²)), heading = 2·atan(|e_z / e_w|), total = 2·acos|e_w|,
 * RMSE in degrees over the movement == 1 samples matched by t_s. Both world frames have z up
 * (the estimate's W by CONTRACT §1, the truth's east-north-up), so they differ by a rotation
 * about z only and the inclination does not depend on it.
 *
 * Position (free model): for each rest → motion transition of the estimate (AT_FLAG_AT_REST
 * set for ≥ 1 s, then clear), the error |Δp_est − Rz(ψ)·Δp_truth| at 1, 2 and 5 s after it,
 * Δ taken from the transition (which aligns the start positions). ψ, the yaw between the two
 * world frames, is the circular mean over the first moving second of the heading part of e,
 * 2·atan2(e_z, e_w) (the twist of e about z).
 *
 * Usage: broad_score ESTIMATE.csv TRUTH.csv [--header]
 * Prints one line: n incl_deg head_deg total_deg pos1_m pos2_m pos5_m transitions head9_deg.
 * head9_deg: the heading RMSE after removing one constant heading offset per trial (the
 * circular mean of the heading part of e over the movement samples), as BROAD's 9D
 * evaluation does (Laidig et al. 2021): the optical frame's north is not magnetic north. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../tools/orient_err.h"

#define MAXCOL 32
#define BS_PI 3.14159265358979323846
#define FLAG_AT_REST 4u
#define FLAG_NOT_INIT 8u

typedef struct row {
    double t, q[4], p[3];
    int has_q, has_p, move;
    unsigned flags;
} row;

typedef struct table {
    row *r;
    size_t n, cap;
} table;

/* Splits a line at commas; an empty cell gives NAN. Returns the number of cells. */
static int split(char *line, double *v, int max)
{
    int n = 0;
    char *p = line;
    while (n < max) {
        char *end = strchr(p, ',');
        if (end)
            *end = '\0';
        char *nl = strpbrk(p, "\r\n");
        if (nl)
            *nl = '\0';
        char *e;
        double x = strtod(p, &e);
        v[n++] = (e == p) ? (double)NAN : x;
        if (!end)
            break;
        p = end + 1;
    }
    return n;
}

static int push(table *t, const row *r)
{
    if (t->n == t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 4096;
        row *nr = realloc(t->r, cap * sizeof *nr);
        if (!nr)
            return -1;
        t->r = nr;
        t->cap = cap;
    }
    t->r[t->n++] = *r;
    return 0;
}

/* est: 1 = armtrack-dump CSV, 0 = BROAD truth CSV */
static int load(const char *path, table *t, int est)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "broad_score: cannot open %s\n", path);
        return -1;
    }
    char line[4096];
    double v[MAXCOL];
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return -1;
    }
    while (fgets(line, sizeof line, f)) {
        int n = split(line, v, MAXCOL);
        row r;
        memset(&r, 0, sizeof r);
        if (n < 1 || isnan(v[0]))
            continue;
        r.t = v[0];
        if (est) {
            if (n < 16)
                continue;
            for (int i = 0; i < 4; i++)
                r.q[i] = v[8 + i];
            for (int i = 0; i < 3; i++)
                r.p[i] = v[1 + i];
            r.flags = isnan(v[15]) ? 0u : (unsigned)v[15];
            r.move = 1;
        } else {
            if (n < 9)
                continue;
            for (int i = 0; i < 4; i++)
                r.q[i] = v[1 + i];
            for (int i = 0; i < 3; i++)
                r.p[i] = v[5 + i];
            r.move = !isnan(v[8]) && v[8] > 0.5;
        }
        r.has_q = !isnan(r.q[0]) && !isnan(r.q[1]) && !isnan(r.q[2]) && !isnan(r.q[3]);
        r.has_p = !isnan(r.p[0]) && !isnan(r.p[1]) && !isnan(r.p[2]);
        if (push(t, &r)) {
            fclose(f);
            return -1;
        }
    }
    fclose(f);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "--header") == 0) {
        printf("n incl_deg head_deg total_deg pos1_m pos2_m pos5_m transitions head9_deg\n");
        return 0;
    }
    if (argc != 3) {
        fprintf(stderr, "usage: broad_score ESTIMATE.csv TRUTH.csv | --header\n");
        return 2;
    }
    table est = {0}, tru = {0};
    if (load(argv[1], &est, 1) || load(argv[2], &tru, 0) || est.n == 0 || tru.n < 2) {
        fprintf(stderr, "broad_score: no usable rows\n");
        return 1;
    }
    /* match each estimate row to the truth row at the same time (within 40 % of a period) */
    double period = tru.r[1].t - tru.r[0].t, tol = 0.4 * period;
    long *match = malloc(est.n * sizeof *match);
    if (!match)
        return 1;
    size_t j = 0;
    for (size_t i = 0; i < est.n; i++) {
        while (j + 1 < tru.n && tru.r[j].t < est.r[i].t - tol)
            j++;
        match[i] = fabs(tru.r[j].t - est.r[i].t) <= tol ? (long)j : -1;
    }
    /* orientation; first the constant heading offset between the frames (the 9D heading
     * below), the circular mean of the heading part of e, 2·atan2(e_z, e_w) */
    double s_inc = 0, s_head = 0, s_tot = 0, s_head9 = 0, oc = 0, os = 0;
    size_t n = 0;
    double rad2deg = 180.0 / BS_PI;
    for (int pass = 0; pass < 2; pass++) {
        for (size_t i = 0; i < est.n; i++) {
            if (match[i] < 0 || !est.r[i].has_q)
                continue;
            const row *t = &tru.r[match[i]];
            if (!t->move || !t->has_q)
                continue;
            double e[4];
            orient_err_quat(est.r[i].q, t->q, e);
            double psi = orient_err_twist(e);
            if (pass == 0) {
                oc += cos(psi);
                os += sin(psi);
            } else {
                /* Rz(−ψ0) ⊗ e has the twist ψ − ψ0 */
                double hd = fabs(orient_err_wrap(psi - atan2(os, oc)));
                s_head9 += hd * hd;
                double inc = orient_err_inclination(e), tot = orient_err_total(e);
                s_inc += inc * inc;
                s_head += psi * psi;
                s_tot += tot * tot;
                n++;
            }
        }
    }
    /* position after rest → motion transitions */
    const double horizon[3] = {1.0, 2.0, 5.0};
    double perr[3] = {0, 0, 0};
    int pcount[3] = {0, 0, 0}, transitions = 0;
    double rest_since = -1.0;
    for (size_t i = 1; i < est.n; i++) {
        unsigned fl = est.r[i].flags, fp = est.r[i - 1].flags;
        if ((fl & FLAG_AT_REST) && !(fp & FLAG_AT_REST))
            rest_since = est.r[i].t;
        if (!(fp & FLAG_AT_REST) || (fl & FLAG_AT_REST) || (fl & FLAG_NOT_INIT) ||
            (fp & FLAG_NOT_INIT) || rest_since < 0 || est.r[i].t - rest_since < 1.0)
            continue;
        size_t i0 = i - 1;
        if (match[i0] < 0 || !tru.r[match[i0]].has_p || !est.r[i0].has_p)
            continue;
        /* yaw between the frames over the first moving second */
        double sc = 0, ss = 0;
        for (size_t k = i; k < est.n && est.r[k].t < est.r[i0].t + 1.0; k++) {
            if (match[k] < 0 || !est.r[k].has_q || !tru.r[match[k]].has_q)
                continue;
            double e[4];
            orient_err_quat(est.r[k].q, tru.r[match[k]].q, e);
            double psi = orient_err_twist(e);
            sc += cos(psi);
            ss += sin(psi);
        }
        if (sc == 0 && ss == 0)
            continue;
        double psi = atan2(ss, sc), cp = cos(psi), sp = sin(psi);
        transitions++;
        const row *e0 = &est.r[i0], *t0 = &tru.r[match[i0]];
        for (int h = 0; h < 3; h++) {
            size_t k = i0;
            while (k + 1 < est.n && est.r[k].t < e0->t + horizon[h] - 0.5 * period)
                k++;
            if (fabs(est.r[k].t - (e0->t + horizon[h])) > period || match[k] < 0 ||
                !est.r[k].has_p || !tru.r[match[k]].has_p)
                continue;
            const row *t1 = &tru.r[match[k]];
            double dt[3], de[3];
            for (int a = 0; a < 3; a++) {
                dt[a] = t1->p[a] - t0->p[a];
                de[a] = est.r[k].p[a] - e0->p[a];
            }
            double rx = cp * dt[0] - sp * dt[1], ry = sp * dt[0] + cp * dt[1], rz = dt[2];
            double ex = de[0] - rx, ey = de[1] - ry, ez = de[2] - rz;
            perr[h] += sqrt(ex * ex + ey * ey + ez * ez);
            pcount[h]++;
        }
    }
    if (n == 0) {
        fprintf(stderr, "broad_score: no matched movement samples\n");
        return 1;
    }
    printf("%zu %.3f %.3f %.3f", n, sqrt(s_inc / (double)n) * rad2deg,
           sqrt(s_head / (double)n) * rad2deg, sqrt(s_tot / (double)n) * rad2deg);
    for (int h = 0; h < 3; h++) {
        if (pcount[h])
            printf(" %.3f", perr[h] / pcount[h]);
        else
            printf(" nan");
    }
    printf(" %d %.3f\n", transitions, sqrt(s_head9 / (double)n) * rad2deg);
    free(match);
    free(est.r);
    free(tru.r);
    return 0;
}
