/* Firmware for the qemu run (cross/qemu/run.sh): feeds a recording compiled into the image
 * (at_fw_input[], generated from an .xbus file) through at_feed_bytes() in small chunks, as
 * a UART would deliver it, and prints one CSV row per pose with the first 16 columns of
 * armtrack-dump (CONTRACT §3), so the two can be compared number by number.
 *
 * On the target the text goes out through Arm semihosting; built with -DAT_FW_HOST the same
 * program writes to stdout, which separates "the target computes differently" from "the
 * tools format differently". No printf on the target: a small fixed-point formatter. */
#include <armtrack/armtrack.h>

#ifdef AT_FW_HOST
#include <stdio.h>
static void out(const char *s)
{
    fputs(s, stdout);
}
#else
void at_semihost_write0(const char *s);
static void out(const char *s)
{
    at_semihost_write0(s);
}
#endif

int main(void);

extern const unsigned char at_fw_input[];
extern const unsigned int at_fw_input_len;

#ifndef AT_FW_CHUNK
#define AT_FW_CHUNK 48 /* bytes per feed: about one MTData2 frame, like a UART interrupt */
#endif

static at_tracker tracker;

static char *put_str(char *p, const char *s)
{
    while (*s)
        *p++ = *s++;
    return p;
}

static char *put_u64(char *p, uint64_t v, int min_digits)
{
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v || n < min_digits);
    while (n)
        *p++ = tmp[--n];
    return p;
}

/* v with dec decimals, rounded half away from zero ("%.*f" for the magnitudes here). */
static char *put_fixed(char *p, double v, int dec)
{
    if (v != v)
        return put_str(p, "nan");
    if (v < 0.0) {
        *p++ = '-';
        v = -v;
    }
    uint64_t scale = 1;
    for (int i = 0; i < dec; i++)
        scale *= 10u;
    if (v * (double)scale > 9.0e18)
        return put_str(p, "inf");
    uint64_t n = (uint64_t)(v * (double)scale + 0.5);
    p = put_u64(p, n / scale, 1);
    *p++ = '.';
    return put_u64(p, n % scale, dec);
}

static const double rad_to_deg = 57.29577951308232;

static void print_pose(const at_pose *ps)
{
    char line[320];
    char *p = line;
    p = put_fixed(p, ps->t_s, 4);
    for (int i = 0; i < 3; i++) {
        *p++ = ',';
        p = put_fixed(p, (double)ps->wrist_m[i], 6);
    }
    for (int i = 0; i < 3; i++) {
        *p++ = ',';
        p = put_fixed(p, (double)ps->elbow_m[i], 6);
    }
    *p++ = ',';
    p = put_fixed(p, (double)ps->elbow_flex_rad * rad_to_deg, 4);
    for (int i = 0; i < 4; i++) {
        *p++ = ',';
        p = put_fixed(p, (double)ps->q_ws[i], 6);
    }
    const at_real ang[3] = {ps->sh_flex_rad, ps->sh_abd_rad, ps->sh_rot_rad};
    for (int i = 0; i < 3; i++) {
        *p++ = ',';
        p = put_fixed(p, (double)ang[i] * rad_to_deg, 4);
    }
    *p++ = ',';
    p = put_u64(p, ps->flags, 1);
    *p++ = '\n';
    *p = '\0';
    out(line);
}

int main(void)
{
    at_config cfg;
    at_config_default(&cfg);
    cfg.arm.method = AT_METHOD_CHAIN; /* method 3: the one within 20k instructions a sample */
    at_status st = at_init(&tracker, &cfg);
    if (st != AT_OK) {
        out("at_init failed: ");
        out(at_status_str(st));
        out("\n");
        return 1;
    }
    out("t_s,wrist_x_m,wrist_y_m,wrist_z_m,elbow_x_m,elbow_y_m,elbow_z_m,elbow_flex_deg,"
        "q_w,q_x,q_y,q_z,sh_flex_deg,sh_abd_deg,sh_rot_deg,flags\n");
#ifndef AT_FW_HOST
    /* The stack the library's calls use, measured: the 4 KiB below main's frame is painted
     * before the run and the deepest overwritten word found after it (print_pose's frame
     * is beside the library's chain, and smaller). */
    uint32_t *sp0;
    __asm volatile("mov %0, sp" : "=r"(sp0));
    uint32_t *paint_lo = sp0 - 1024, *paint_hi = sp0 - 16;
    for (volatile uint32_t *w = paint_lo; w < paint_hi; w++)
        *w = 0xA5A5A5A5u;
#endif
    unsigned overflows = 0;
    for (unsigned off = 0; off < at_fw_input_len; off += AT_FW_CHUNK) {
        unsigned n = at_fw_input_len - off < AT_FW_CHUNK ? at_fw_input_len - off : AT_FW_CHUNK;
        st = at_feed_bytes(&tracker, at_fw_input + off, n, NULL);
        if (st == AT_ERR_QUEUE_FULL)
            overflows++;
        at_pose pose;
        while ((st = at_step(&tracker)) != AT_NO_SAMPLE) {
            if (st == AT_OK && at_get_pose(&tracker, &pose) == AT_OK)
                print_pose(&pose);
        }
    }
    at_stats stats;
    if (at_get_stats(&tracker, &stats) == AT_OK) {
        char line[160];
        char *p = put_str(line, "# processed ");
        p = put_u64(p, stats.samples_processed, 1);
        p = put_str(p, " rejected ");
        p = put_u64(p, stats.samples_rejected, 1);
        p = put_str(p, " overflows ");
        p = put_u64(p, stats.queue_overflows + overflows, 1);
        p = put_str(p, "\n");
        *p = '\0';
        out(line);
    }
#ifndef AT_FW_HOST
    const volatile uint32_t *w = paint_lo;
    while (w < paint_hi && *w == 0xA5A5A5A5u)
        w++;
    char sline[80];
    char *q = put_str(sline, "# stack below main: ");
    q = put_u64(q, (uint64_t)((const char *)sp0 - (const char *)w), 1);
    q = put_str(q, " bytes of 4096 painted\n");
    *q = '\0';
    out(sline);
#endif
    return 0;
}
