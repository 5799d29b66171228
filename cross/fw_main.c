/* The smallest realistic firmware around libarmtrack, for cross/link_check.sh: bytes from a
 * UART into at_feed_bytes(), at_step() until the queue is empty, the pose read back in
 * fixed point. It is linked, never run; the link shows what the core pulls in (it must not
 * pull in malloc, free or stdio) and what a firmware pays in flash and RAM.
 *
 * The UART is the Arm CMSDK APB UART0 of the MPS2 boards (the same memory map as the qemu
 * run in cross/qemu/): DATA at +0, STATE at +4 with bit 1 "receive buffer full". */
#include <armtrack/armtrack.h>

#define UART0_BASE 0x40004000u
#define UART_DATA (*(volatile uint32_t *)(UART0_BASE + 0x0u))
#define UART_STATE (*(volatile uint32_t *)(UART0_BASE + 0x4u))
#define UART_RX_FULL 0x2u

int main(void);

static at_tracker tracker;       /* the whole tracker state, in .bss */
volatile at_pose_fixed fw_pose;  /* where the application would read the pose */
volatile int32_t fw_error;

/* Once at start-up; its own (not inlined) frame, so the configuration's ~200 bytes are off
 * the stack while the loop runs (the worst-case stack is main's frame plus its deepest
 * call; cross/link_check.sh measures it). */
static __attribute__((noinline)) at_status fw_init(void)
{
    at_config cfg;
    at_config_default(&cfg);
    cfg.arm.method = AT_METHOD_CHAIN; /* method 3: the one within 20k instructions a sample */
    return at_init(&tracker, &cfg);
}

/* Reads the pose back after a step (not inlined either: its at_pose_fixed is on the stack
 * beside at_step's chain, not beneath it). */
static __attribute__((noinline)) void fw_publish(void)
{
    at_pose_fixed p;
    if (at_get_pose_fixed(&tracker, &p) == AT_OK) {
        for (int i = 0; i < 3; i++)
            fw_pose.wrist_um[i] = p.wrist_um[i];
        fw_pose.elbow_flex_mdeg = p.elbow_flex_mdeg;
        fw_pose.flags = p.flags;
    }
}

int main(void)
{
    at_status st = fw_init();
    if (st != AT_OK) {
        fw_error = st;
        for (;;) {
        }
    }
    for (;;) {
        uint8_t rx[32];
        size_t n = 0;
        while (n < sizeof rx && (UART_STATE & UART_RX_FULL))
            rx[n++] = (uint8_t)UART_DATA;
        size_t queued = 0;
        st = at_feed_bytes(&tracker, rx, n, &queued);
        if (st != AT_OK)
            fw_error = st;
        while ((st = at_step(&tracker)) == AT_OK)
            fw_publish();
        if (st != AT_NO_SAMPLE)
            fw_error = st;
    }
}
