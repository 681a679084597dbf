/* Test driver of an exported controller: replays vectors.csv through gimbal_ctrl_step (calling
 * gimbal_ctrl_init first on rows with reset = 1) and checks every output bit for bit against the
 * torque_el/torque_az columns (rounded once to REAL, as the exported controller's outputs were
 * written) and every status against the status column. Checks bumpless transfer on one row. Then
 * times the step over the same inputs with clock() (CPU time). Build: gcc -std=c99 -Wall -Wextra
 * -Werror -O2 -DREAL=double|float driver.c gimbal_controller.c. Usage: driver vectors.csv
 * [repetitions]. Exit 0 iff all equal. */
#include "gimbal_controller.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_ROWS 400000
#define MAX_COLS 16

static int column(char names[MAX_COLS][32], int n, const char *name)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (strcmp(names[i], name) == 0) {
            return i;
        }
    }
    fprintf(stderr, "vectors.csv has no column %s\n", name);
    exit(2);
}

static REAL in_gyro[MAX_ROWS][2], in_cmd[MAX_ROWS][2], in_base[MAX_ROWS][GIMBAL_CTRL_BASE_LEN];
static REAL want[MAX_ROWS][2];
static int want_status[MAX_ROWS], reset[MAX_ROWS];

int main(int argc, char **argv)
{
    char line[1024], names[MAX_COLS][32];
    int ncol = 0, rows = 0, bad = 0, bad_status = 0, r, a, reps = argc > 2 ? atoi(argv[2]) : 100;
    int g0, g1, c0, c1, b[3], u0, u1, rs, st;
    gimbal_ctrl ctrl;
    FILE *f = argc > 1 ? fopen(argv[1], "r") : NULL;
    clock_t start;
    double ns, sink = 0.0, bumpless_dev = 0.0;

    if (f == NULL || fgets(line, sizeof line, f) == NULL) {
        fprintf(stderr, "cannot read %s\n", argc > 1 ? argv[1] : "(no file given)");
        return 2;
    }
    {
        char *tok = strtok(line, ",\n");
        while (tok != NULL && ncol < MAX_COLS) {
            strncpy(names[ncol], tok, 31);
            names[ncol][31] = '\0';
            ++ncol;
            tok = strtok(NULL, ",\n");
        }
    }
    g0 = column(names, ncol, "gyro_y");
    g1 = column(names, ncol, "gyro_z");
    c0 = column(names, ncol, "cmd_y");
    c1 = column(names, ncol, "cmd_z");
    b[0] = column(names, ncol, "base_ax");
    b[1] = column(names, ncol, "base_ay");
    b[2] = GIMBAL_CTRL_BASE_LEN == 3 ? column(names, ncol, "theta") : 0;
    u0 = column(names, ncol, "torque_el");
    u1 = column(names, ncol, "torque_az");
    rs = column(names, ncol, "reset");
    st = column(names, ncol, "status");
    while (rows < MAX_ROWS && fgets(line, sizeof line, f) != NULL) {
        double v[MAX_COLS];
        char *p = line;
        int i;
        for (i = 0; i < ncol; ++i) {
            v[i] = strtod(p, &p);
            if (*p == ',') {
                ++p;
            }
        }
        in_gyro[rows][0] = (REAL)v[g0];
        in_gyro[rows][1] = (REAL)v[g1];
        in_cmd[rows][0] = (REAL)v[c0];
        in_cmd[rows][1] = (REAL)v[c1];
        for (i = 0; i < GIMBAL_CTRL_BASE_LEN; ++i) {
            in_base[rows][i] = (REAL)v[b[i]];
        }
        want[rows][0] = (REAL)v[u0];
        want[rows][1] = (REAL)v[u1];
        want_status[rows] = (int)v[st];
        reset[rows] = v[rs] != 0.0;
        ++rows;
    }
    fclose(f);

    gimbal_ctrl_init(&ctrl);
    for (r = 0; r < rows; ++r) {
        REAL u[2];
        gimbal_ctrl_status s;
        if (reset[r]) {
            gimbal_ctrl_init(&ctrl);
        }
        s = gimbal_ctrl_step(&ctrl, in_gyro[r], in_cmd[r], in_base[r], u);
        if ((int)s != want_status[r]) {
            if (bad_status < 5) {
                printf("status mismatch row %d: %d instead of %d\n", r, (int)s, want_status[r]);
            }
            ++bad_status;
        }
        for (a = 0; a < 2; ++a) {
            if (memcmp(&u[a], &want[r][a], sizeof(REAL)) != 0) {
                if (bad < 5) {
                    printf("mismatch row %d output %d: %.17g instead of %.17g\n", r, a, (double)u[a],
                           (double)want[r][a]);
                }
                ++bad;
            }
        }
    }

    /* bumpless transfer on a row of the run: the next step outputs the requested torque */
    if (rows > 0) {
        const REAL target[2] = {(REAL)0.3, (REAL)-0.2};
        REAL u[2];
        r = rows / 3;
        gimbal_ctrl_init(&ctrl);
        if (gimbal_ctrl_bumpless(&ctrl, target, in_gyro[r], in_cmd[r], in_base[r]) != GIMBAL_CTRL_OK) {
            printf("bumpless refused at row %d\n", r);
            ++bad;
        }
        gimbal_ctrl_step(&ctrl, in_gyro[r], in_cmd[r], in_base[r], u);
        for (a = 0; a < 2; ++a) {
            double d = (double)u[a] - (double)target[a];
            d = d < 0 ? -d : d;
            bumpless_dev = d > bumpless_dev ? d : bumpless_dev;
        }
    }

    start = clock();
    for (a = 0; a < reps; ++a) {
        gimbal_ctrl_init(&ctrl);
        for (r = 0; r < rows; ++r) {
            REAL u[2];
            gimbal_ctrl_step(&ctrl, in_gyro[r], in_cmd[r], in_base[r], u);
            sink += (double)u[0];
        }
    }
    ns = 1e9 * (double)(clock() - start) / CLOCKS_PER_SEC / ((double)reps * rows);
    printf("rows %d mismatches %d status_mismatches %d bumpless_deviation %.3g ns_per_step %.2f (CPU time, %d x %d "
           "steps; checksum %g)\n",
           rows, bad, bad_status, bumpless_dev, ns, reps, rows, sink);
    return bad == 0 && bad_status == 0 && rows > 0 ? 0 : 1;
}
