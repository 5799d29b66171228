/* tools/serial.c against the real libserialport: enumeration, and the failure causes of
 * an open as a user sees them (the sentence and armtrack-dump's exit status 1). A real
 * serial port is needed only for the "busy" case, and a non-root user for the permission
 * case: each is its own meson test, a skip without its condition. */
#define _POSIX_C_SOURCE 200809L

#include <check.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"

#if !AT_HAVE_SERIALPORT
int main(void)
{
    fprintf(stderr, "test_serialport: this build has no libserialport: skipped\n");
    return AT_TEST_SKIP;
}
#else

#include <sys/stat.h>
#include <unistd.h>

#include "../tools/live.h"
#include "../tools/transport.h"

static at_transport tp;

static void setup(void)
{
    ck_assert_int_eq(at_serial_transport(&tp), AT_TP_OK);
}

static void teardown(void)
{
    at_serial_transport_free(&tp);
}

START_TEST(test_enumeration)
{
    char *text = NULL, msg[256] = "";
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    int n = at_serial_list_ports(f, msg, sizeof msg);
    fclose(f);
    ck_assert_msg(n >= 0, "listing failed: %s", msg);
    /* one line a port, each "name<TAB>description<TAB>transport..." */
    unsigned long lines = 0;
    for (const char *p = text; *p; p++)
        lines += *p == '\n';
    ck_assert_uint_eq(lines, (unsigned long)n);
    for (char *line = text; line && *line;) {
        char *nl = strchr(line, '\n');
        *nl = '\0';
        ck_assert_msg(strstr(line, "\tUSB") || strstr(line, "\tBluetooth") || strstr(line, "\tnative"),
                      "no transport in '%s'", line);
        line = nl + 1;
    }
    fprintf(stderr, "%d ports:\n%s", n, text);
    free(text);
}
END_TEST

/* The errno → cause table (permission cannot be provoked when the tests run as root). */
START_TEST(test_classify)
{
    ck_assert_int_eq(at_serial_classify_errno(ENOENT), AT_TP_NO_PORT);
    ck_assert_int_eq(at_serial_classify_errno(ENODEV), AT_TP_NO_PORT);
    ck_assert_int_eq(at_serial_classify_errno(EACCES), AT_TP_PERMISSION);
    ck_assert_int_eq(at_serial_classify_errno(EPERM), AT_TP_PERMISSION);
    ck_assert_int_eq(at_serial_classify_errno(EBUSY), AT_TP_BUSY);
    ck_assert_int_eq(at_serial_classify_errno(ENOTTY), AT_TP_NOT_SERIAL);
    ck_assert_int_eq(at_serial_classify_errno(EIO), AT_TP_IO);
}
END_TEST

START_TEST(test_missing_port)
{
    int r = tp.open(&tp, "/dev/ttyNOSUCHPORT99");
    ck_assert_int_eq(r, AT_TP_NO_PORT);
    ck_assert_ptr_nonnull(strstr(tp.msg, "/dev/ttyNOSUCHPORT99"));
    ck_assert_ptr_nonnull(strstr(tp.msg, "no such port"));
}
END_TEST

START_TEST(test_dev_null)
{
    ck_assert_int_eq(tp.open(&tp, "/dev/null"), AT_TP_NOT_SERIAL);
    ck_assert_ptr_nonnull(strstr(tp.msg, "not a serial port"));
}
END_TEST

START_TEST(test_regular_file)
{
    char path[] = "/tmp/test_serialport_XXXXXX";
    int fd = mkstemp(path);
    ck_assert_int_ge(fd, 0);
    close(fd);
    ck_assert_int_eq(tp.open(&tp, path), AT_TP_NOT_SERIAL);
    ck_assert_ptr_nonnull(strstr(tp.msg, "not a serial port"));
    ck_assert_ptr_nonnull(strstr(tp.msg, "--file")); /* points at the right option */
    remove(path);
}
END_TEST

START_TEST(test_directory)
{
    ck_assert_int_eq(tp.open(&tp, "/tmp"), AT_TP_NOT_SERIAL);
    ck_assert_ptr_nonnull(strstr(tp.msg, "directory"));
}
END_TEST

/* Permission: a path inside a directory we may not search gives EACCES from stat() for a
 * non-root user. Its own meson test (test_serialport_permission): a skip as root, where
 * the mapping is only checked through test_classify. */
START_TEST(test_permission_message)
{
    ck_assert_int_ne(geteuid(), 0); /* main() runs this only for a non-root user */
    char dir[] = "/tmp/test_serialport_dir_XXXXXX";
    ck_assert_ptr_nonnull(mkdtemp(dir));
    char path[256];
    snprintf(path, sizeof path, "%s/ttyX", dir);
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fclose(f);
    ck_assert_int_eq(chmod(dir, 0), 0);
    int r = tp.open(&tp, path);
    chmod(dir, 0700);
    remove(path);
    rmdir(dir);
    ck_assert_int_eq(r, AT_TP_PERMISSION);
    ck_assert_ptr_nonnull(strstr(tp.msg, "dialout"));
}
END_TEST

/* The first listed port that opens, into name; 0 when none does. */
static int openable_port(char *name, size_t cap)
{
    char *text = NULL, msg[256];
    size_t len = 0;
    at_transport t;
    int found = 0;
    FILE *f = open_memstream(&text, &len);
    if (f == NULL)
        return 0;
    int n = at_serial_list_ports(f, msg, sizeof msg);
    fclose(f);
    if (at_serial_transport(&t) != AT_TP_OK) {
        free(text);
        return 0;
    }
    for (char *line = text; n > 0 && line && *line && !found;) {
        char *nl = strchr(line, '\n'), *tab = strchr(line, '\t');
        if (nl == NULL)
            break;
        *nl = '\0';
        if (tab)
            *tab = '\0';
        if (t.open(&t, line) == AT_TP_OK) {
            t.close(&t);
            snprintf(name, cap, "%s", line);
            found = 1;
        }
        line = nl + 1;
    }
    at_serial_transport_free(&t);
    free(text);
    return found;
}

/* A real port (its own meson test, test_serialport_busy: a skip when no port opens here):
 * a second open is "busy". */
START_TEST(test_busy)
{
    char name[512];
    ck_assert(openable_port(name, sizeof name)); /* main() runs this only when one does */
    ck_assert_int_eq(tp.open(&tp, name), AT_TP_OK);
    at_transport other;
    ck_assert_int_eq(at_serial_transport(&other), AT_TP_OK);
    int r = other.open(&other, name);
    ck_assert_int_eq(r, AT_TP_BUSY);
    ck_assert_ptr_nonnull(strstr(other.msg, "busy"));
    at_serial_transport_free(&other);
    at_tp_line l = {115200, 2, 1, 1};
    ck_assert_int_eq(tp.configure(&tp, &l), AT_TP_OK);
    uint8_t b[16];
    ck_assert_int_ge(tp.read(&tp, b, sizeof b, 20), 0);
    tp.close(&tp);
}
END_TEST

/* armtrack-dump's --port path end to end: one line on stderr, exit status 1. */
static int live_main_status(const char *port, char *err, size_t errlen)
{
    fflush(stderr);
    char path[] = "/tmp/test_serialport_err_XXXXXX";
    int fd = mkstemp(path);
    ck_assert_int_ge(fd, 0);
    int saved = dup(2);
    dup2(fd, 2);
    at_live_options o;
    at_live_options_default(&o);
    o.port = port;
    at_config cfg;
    at_config_default(&cfg);
    int rc = at_live_main(&o, "/dev/null", &cfg);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    lseek(fd, 0, SEEK_SET);
    ssize_t n = read(fd, err, errlen - 1);
    err[n > 0 ? n : 0] = '\0';
    close(fd);
    remove(path);
    return rc;
}

static unsigned long count_nl(const char *s)
{
    unsigned long n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

START_TEST(test_live_main_missing)
{
    char err[1024];
    ck_assert_int_eq(live_main_status("/dev/ttyNOSUCHPORT99", err, sizeof err), 1);
    ck_assert_ptr_nonnull(strstr(err, "no such port"));
    ck_assert_uint_eq(count_nl(err), 1);
}
END_TEST

START_TEST(test_live_main_not_serial)
{
    char err[1024];
    ck_assert_int_eq(live_main_status("/dev/null", err, sizeof err), 1);
    ck_assert_ptr_nonnull(strstr(err, "/dev/null: not a serial port"));
    ck_assert_uint_eq(count_nl(err), 1);
}
END_TEST

static Suite *serialport_suite(void)
{
    Suite *s = suite_create("serialport");
    TCase *tc = tcase_create("enumeration");
    tcase_add_test(tc, test_enumeration);
    suite_add_tcase(s, tc);
    tc = tcase_create("classify");
    tcase_add_test(tc, test_classify);
    suite_add_tcase(s, tc);
    tc = tcase_create("open_failures");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_add_test(tc, test_missing_port);
    tcase_add_test(tc, test_dev_null);
    tcase_add_test(tc, test_regular_file);
    tcase_add_test(tc, test_directory);
    suite_add_tcase(s, tc);
    tc = tcase_create("exit_status");
    tcase_add_test(tc, test_live_main_missing);
    tcase_add_test(tc, test_live_main_not_serial);
    suite_add_tcase(s, tc);
    return s;
}

/* One case as its own suite (the cases that need a condition this machine may lack). */
static Suite *one_case_suite(const char *name, const TTest *t)
{
    Suite *s = suite_create(name);
    TCase *tc = tcase_create(name);
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_add_test(tc, t);
    suite_add_tcase(s, tc);
    return s;
}

int main(int argc, char **argv)
{
    char name[512];
    if (argc == 2 && strcmp(argv[1], "permission") == 0) {
        if (geteuid() == 0) {
            fprintf(stderr, "test_serialport permission: running as root, permission denied "
                            "cannot be provoked (the errno mapping is checked in classify): "
                            "skipped\n");
            return AT_TEST_SKIP;
        }
        return at_test_run(one_case_suite("permission", test_permission_message));
    }
    if (argc == 2 && strcmp(argv[1], "busy") == 0) {
        if (!openable_port(name, sizeof name)) {
            fprintf(stderr, "test_serialport busy: no serial port opens on this machine: "
                            "skipped\n");
            return AT_TEST_SKIP;
        }
        return at_test_run(one_case_suite("busy", test_busy));
    }
    return at_test_run(serialport_suite());
}
#endif
