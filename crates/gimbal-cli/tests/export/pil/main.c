/* Processor-in-the-loop test program (this project's own): replays the golden vectors, compiled
 * into vectors_data.h as bit patterns, through the exported controller on the emulated
 * Cortex-M4F, compares every output and status bit for bit, measures the stack a step uses (the
 * free stack is painted with a pattern, the deepest overwritten word found after the replay), and
 * prints one line through semihosting. Built with -DREAL=double|float, -DBITS=uint64_t|uint32_t.
 * With -DPIL_RUST it replays the Rust crate's step too (pil_rust_step, a staticlib). */
#include "gimbal_controller.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "vectors_data.h"

#ifdef PIL_RUST
extern void pil_rust_reset(void);
extern unsigned char pil_rust_step(const REAL gyro[2], const REAL cmd[2], const REAL base[GIMBAL_CTRL_BASE_LEN],
                                   REAL torque[2]);
#endif

#define PAINT 0xC5C5C5C5u
#define PAINT_WORDS 4096

static REAL real_of(BITS b)
{
    REAL r;
    memcpy(&r, &b, sizeof r);
    return r;
}

static void inputs(int r, REAL g[2], REAL m[2], REAL b[GIMBAL_CTRL_BASE_LEN])
{
    int i;
    g[0] = real_of(IN[r][0]);
    g[1] = real_of(IN[r][1]);
    m[0] = real_of(IN[r][2]);
    m[1] = real_of(IN[r][3]);
    for (i = 0; i < GIMBAL_CTRL_BASE_LEN; ++i) {
        b[i] = real_of(IN[r][4 + i]);
    }
}

int main(void)
{
    gimbal_ctrl c;
    int r, a, i, bad = 0, bad_status = 0, rust_bad = 0;
    volatile uint32_t *sp;
    unsigned long depth;

    __asm volatile("mov %0, sp" : "=r"(sp));
    for (i = 8; i < PAINT_WORDS; ++i) {
        sp[-i] = PAINT;
    }
    gimbal_ctrl_init(&c);
    for (r = 0; r < ROWS; ++r) {
        REAL g[2], m[2], b[GIMBAL_CTRL_BASE_LEN], u[2];
        gimbal_ctrl_status st;
        inputs(r, g, m, b);
        if (RESET[r]) {
            gimbal_ctrl_init(&c);
        }
        st = gimbal_ctrl_step(&c, g, m, b, u);
        if ((int)st != STATUS[r]) {
            ++bad_status;
        }
        for (a = 0; a < 2; ++a) {
            if (memcmp(&u[a], &OUT[r][a], sizeof(REAL)) != 0) {
                ++bad;
            }
        }
    }
    for (i = PAINT_WORDS - 1; i >= 8; --i) {
        if (sp[-i] != PAINT) {
            break;
        }
    }
    depth = 4ul * (unsigned long)i;
#ifdef PIL_RUST
    pil_rust_reset();
    for (r = 0; r < ROWS; ++r) {
        REAL g[2], m[2], b[GIMBAL_CTRL_BASE_LEN], u[2];
        unsigned char st;
        inputs(r, g, m, b);
        if (RESET[r]) {
            pil_rust_reset();
        }
        st = pil_rust_step(g, m, b, u);
        if (st != STATUS[r] || memcmp(&u[0], &OUT[r][0], sizeof(REAL)) != 0 ||
            memcmp(&u[1], &OUT[r][1], sizeof(REAL)) != 0) {
            ++rust_bad;
        }
    }
    printf("pil rows %d mismatches %d status_mismatches %d stack_bytes %lu rust_mismatches %d\n", ROWS, bad,
           bad_status, depth, rust_bad);
#else
    printf("pil rows %d mismatches %d status_mismatches %d stack_bytes %lu\n", ROWS, bad, bad_status, depth);
#endif
    return bad != 0 || bad_status != 0 || rust_bad != 0;
}
