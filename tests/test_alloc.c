/* The no-heap promise: from at_init()'s return on, feed/step/get over a whole recording
 * allocate and free nothing, for every model, method, input path and sensor count with
 * the built-in seeding. Every allocator is interposed for the whole process (alloc_count.h:
 * malloc, calloc, realloc, reallocarray, posix_memalign, aligned_alloc, memalign, valloc,
 * pvalloc, and free), so allocations inside shared libraries such as NLopt are seen too,
 * and counted only inside the window; no Check assertion runs inside it (each passing
 * assertion calls strdup).
 *
 * The NLopt seeding is the stated exception: nlopt_optimize() allocates. Its count is
 * measured and printed by `test_alloc nlopt` (its own meson test, test_alloc_nlopt, which
 * reports a skip in a build without NLopt). */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "armtrack/armtrack.h"
#include "armtrack/xbus.h"
#include "test_util.h"

#include "alloc_count.h"

static at_tracker trk;

enum input { BYTES, SAMPLES };

typedef struct alloc_case {
    const char *name;
    at_model model;
    at_method method;
    at_seeder seeder;
    enum input input;
    int two; /* the upper-arm sensor at bus position 2 (two_sensors.xbus) */
} alloc_case;

#define ARM(m, in, two) \
    {#m " " #in " " #two, AT_MODEL_ARM, AT_METHOD_##m, AT_SEEDER_BUILTIN, in, two}

static const alloc_case cases[] = {
    ARM(KINEMATIC, BYTES, 0), ARM(ANNEALED, BYTES, 0), ARM(CHAIN, BYTES, 0),
    ARM(KINEMATIC, SAMPLES, 0), ARM(ANNEALED, SAMPLES, 0), ARM(CHAIN, SAMPLES, 0),
#if AT_HAVE_TWO_SENSOR
    ARM(KINEMATIC, BYTES, 1), ARM(ANNEALED, BYTES, 1), ARM(CHAIN, BYTES, 1),
    ARM(KINEMATIC, SAMPLES, 1), ARM(ANNEALED, SAMPLES, 1), ARM(CHAIN, SAMPLES, 1),
#endif
    {"FREE BYTES 0", AT_MODEL_FREE, AT_METHOD_ANNEALED, AT_SEEDER_BUILTIN, BYTES, 0},
    {"FREE SAMPLES 0", AT_MODEL_FREE, AT_METHOD_ANNEALED, AT_SEEDER_BUILTIN, SAMPLES, 0},
};

/* A recording and, for the sample path, its samples decoded beforehand (outside the
 * window) with the period its Configuration states. */
typedef struct recording {
    uint8_t *bytes;
    size_t len;
    at_sample *samples;
    size_t n_samples;
    size_t forearm_samples; /* those of bus position 1: one pose each */
    double period_s;
} recording;

/* 0 when loaded; otherwise prints why (no Check assertion here: `test_alloc nlopt` runs
 * outside a Check test). */
static int load(recording *r, const char *fixture)
{
    static uint8_t pbuf[AT_XBUS_PARSER_BUF_SIZE(65535)];
    at_xbus_parser p;
    at_xbus_config cfg;
    int have_cfg = 0;
    size_t off = 0, cap = 0;

    memset(r, 0, sizeof *r);
    r->bytes = at_test_read_file(at_test_fixture_path(fixture), &r->len);
    if (r->bytes == NULL) {
        fprintf(stderr, "fixtures/%s is missing (AT_FIXTURES_DIR)\n", fixture);
        return 1;
    }
    at_xbus_parser_init(&p, pbuf, sizeof pbuf);
    while (off < r->len) {
        at_xbus_msg m;
        size_t used = 0, n = 0;
        at_status st = at_xbus_parser_feed(&p, r->bytes + off, r->len - off, &used, &m);
        off += used;
        if (st != AT_MSG_READY)
            continue;
        if (m.mid == AT_MID_CONFIGURATION && at_xbus_decode_config(&m, &cfg) == AT_OK) {
            r->period_s = cfg.period_ticks / 115200.0; /* legacy ticks of 1/115200 s */
            have_cfg = 1;
        } else if (m.mid == AT_MID_MTDATA && have_cfg) {
            if (r->n_samples + AT_MAX_SENSORS > cap) {
                at_sample *more;
                cap = cap ? 2 * cap : 4096;
                more = realloc(r->samples, cap * sizeof *r->samples);
                if (more == NULL)
                    return 1;
                r->samples = more;
            }
            if (at_xbus_decode_mtdata(&m, &cfg, r->samples + r->n_samples, AT_MAX_SENSORS,
                                      &n) == AT_OK)
                r->n_samples += n;
            for (size_t i = r->n_samples - n; i < r->n_samples; i++)
                r->forearm_samples += r->samples[i].device == 1;
        }
    }
    if (!have_cfg || r->forearm_samples < 500) {
        fprintf(stderr, "%s: %zu forearm samples decoded\n", fixture, r->forearm_samples);
        return 1;
    }
    return 0;
}

typedef struct run_result {
    at_status init;
    unsigned long allocs, frees, steps, rejected;
} run_result;

static run_result run(const alloc_case *k, const recording *rec)
{
    run_result r = {AT_OK, 0, 0, 0, 0};
    at_config c;
    at_stats st;
    at_config_default(&c);
    c.model = k->model;
    c.arm.method = k->method;
    c.arm.seeder = k->seeder;
    /* method 2's correction searches only where the forearm rotation is estimated */
    c.arm.estimate_pron = k->method == AT_METHOD_ANNEALED && !k->two;
    if (k->two)
        c.upper_arm_sensor = 2;
    if (k->input == SAMPLES)
        c.period_s = (at_real)rec->period_s; /* no Configuration reaches the tracker */
    r.init = at_init(&trk, &c);
    if (r.init != AT_OK)
        return r;
    at_alloc_count = 0;
    at_free_count = 0;
    at_alloc_counting = 1; /* ---- window: no assertions from here ---- */
    if (k->input == BYTES) {
        for (size_t off = 0; off < rec->len; off += 256) {
            size_t n = rec->len - off < 256 ? rec->len - off : 256;
            at_feed_bytes(&trk, rec->bytes + off, n, NULL);
            while (at_step(&trk) == AT_OK) {
                at_pose p;
                at_get_pose(&trk, &p);
                r.steps++;
            }
        }
        while (at_feed_end(&trk, NULL) == AT_IN_PROGRESS)
            while (at_step(&trk) == AT_OK)
                r.steps++;
    } else {
        for (size_t i = 0; i < rec->n_samples; i++) {
            at_feed_sample(&trk, &rec->samples[i]);
            while (at_step(&trk) == AT_OK) {
                at_pose p;
                at_pose_fixed pf;
                at_get_pose(&trk, &p);
                at_get_pose_fixed(&trk, &pf);
                r.steps++;
            }
        }
    }
    while (at_step(&trk) == AT_OK)
        r.steps++;
    at_get_stats(&trk, &st);
    at_alloc_counting = 0; /* ---- end of window ---- */
    r.allocs = at_alloc_count;
    r.frees = at_free_count;
    r.rejected = (unsigned long)st.samples_rejected;
    at_free(&trk);
    return r;
}

static void free_recording(recording *r)
{
    free(r->bytes);
    free(r->samples);
}

START_TEST(builtin_path_never_allocates)
{
    const alloc_case *k = &cases[_i];
    recording rec;
    run_result r;
    size_t want;
    ck_assert_int_eq(load(&rec, k->two ? "two_sensors.xbus" : "demo.xbus"), 0);
    want = rec.forearm_samples;
    r = run(k, &rec);
    free_recording(&rec);
    ck_assert_int_eq(r.init, AT_OK);
    /* every sample of the forearm sensor becomes a pose: the window saw the whole work */
    ck_assert_msg(r.steps == want, "%s: %lu poses for %zu forearm samples", k->name, r.steps,
                  want);
    ck_assert_uint_eq(r.rejected, 0);
    printf("alloc: %-22s %lu allocations, %lu frees in %lu steps\n", k->name, r.allocs,
           r.frees, r.steps);
    ck_assert_uint_eq(r.allocs, 0);
    ck_assert_uint_eq(r.frees, 0);
}
END_TEST

/* The counter itself: an allocation of each kind inside a window is seen. Without this a
 * broken interposition (a libc that bypasses the symbols) would make every case above
 * pass. */
START_TEST(every_allocator_is_counted)
{
    void *p[9];
    int rc;
    unsigned long got, freed;
    at_alloc_count = 0;
    at_free_count = 0;
    at_alloc_counting = 1;
    p[0] = malloc(16);
    p[1] = calloc(2, 8);
    p[2] = realloc(NULL, 16);
    p[3] = reallocarray(NULL, 2, 8);
    rc = posix_memalign(&p[4], 64, 16);
    p[5] = aligned_alloc(64, 64);
    p[6] = memalign(64, 16);
    p[7] = valloc(16);
    p[8] = pvalloc(16);
    for (int i = 0; i < 9; i++)
        free(p[i]);
    at_alloc_counting = 0;
    got = at_alloc_count;
    freed = at_free_count;
    ck_assert_int_eq(rc, 0);
    for (int i = 0; i < 9; i++)
        ck_assert_ptr_nonnull(p[i]);
    ck_assert_uint_eq(got, 9);
    ck_assert_uint_eq(freed, 9);
}
END_TEST

static Suite *alloc_suite(void)
{
    Suite *s = suite_create("alloc");
    TCase *tc = tcase_create("no heap after init");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, every_allocator_is_counted);
    tcase_add_loop_test(tc, builtin_path_never_allocates, 0,
                        (int)(sizeof cases / sizeof cases[0]));
    suite_add_tcase(s, tc);
    return s;
}

/* `test_alloc nlopt`: the NLopt seeding's allocations, measured and stated (not bounded:
 * NLopt allocates inside nlopt_optimize()). A build without NLopt reports a skip. */
static int nlopt_main(void)
{
#if AT_HAVE_NLOPT
    static const alloc_case k = {"ANNEALED NLOPT", AT_MODEL_ARM, AT_METHOD_ANNEALED,
                                 AT_SEEDER_NLOPT, BYTES, 0};
    recording rec;
    run_result r;
    if (load(&rec, "demo.xbus") != 0)
        return 1;
    r = run(&k, &rec);
    free_recording(&rec);
    if (r.init != AT_OK || r.steps < 1000) {
        fprintf(stderr, "test_alloc nlopt: init %d, %lu steps\n", (int)r.init, r.steps);
        return 1;
    }
    printf("alloc: method annealed, NLopt seeding: %lu allocations, %lu frees in %lu steps "
           "(%.2f allocations per step)\n",
           r.allocs, r.frees, r.steps, (double)r.allocs / (double)r.steps);
    /* the exception must be real: were it zero, the seeding would not be NLopt's */
    return r.allocs > 0 ? 0 : 1;
#else
    fprintf(stderr, "test_alloc nlopt: built without NLopt: skipped\n");
    return AT_TEST_SKIP;
#endif
}

int main(int argc, char **argv)
{
    if (!at_alloc_count_available("test_alloc"))
        return AT_TEST_SKIP;
    if (argc == 2 && strcmp(argv[1], "nlopt") == 0)
        return nlopt_main();
    return at_test_run(alloc_suite());
}
