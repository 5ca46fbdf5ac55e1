/* Steps the library's controller through a recorded flight with a yaw set-point
 * (quadctl_step_yaw) and prints every command's bits, for tests/c_abi.rs to compare with the
 * Rust API's Controller::step_with_yaw; also takes the yaw preview's error paths and prints
 * what they gave.
 *
 * Input (argv[1]), hex bit patterns of quadctl_real:
 *   "<steps> <points>", then <steps> lines of 12 (p, v, eta, omega), then <points> lines of
 *   4 (x, y, z of s_p(j), then psi_d(j)); the previews of step k start at point k.
 * Output lines:
 *   "K spec_id <header's> <library's>";
 *   "E <what> <status> <status name>"  an error path and the status it gave;
 *   "S <k> <words>"                    the command of step k, as flight.c prints it.
 * Exit status 0, or 1 with a message on stderr. */
#include <errno.h>
#include <inttypes.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "quadctl.h"

#if QUADCTL_REAL_IS_FLOAT
typedef uint32_t word_t;
#define WORD_FORMAT "%08" PRIx32
#else
typedef uint64_t word_t;
#define WORD_FORMAT "%016" PRIx64
#endif

static quadctl_real from_word(unsigned long long w) {
    word_t bits = (word_t)w;
    quadctl_real x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

static void put(quadctl_real x) {
    word_t bits;
    memcpy(&bits, &x, sizeof bits);
    printf(" " WORD_FORMAT, bits);
}

static void put_n(const quadctl_real *x, int n) {
    int i;
    for (i = 0; i < n; i++) {
        put(x[i]);
    }
}

static void put_subsystem(const quadctl_subsystem *s) {
    put_n(s->du, 3);
    put_n(s->u_mpc, 3);
    put_n(s->d_hat, 3);
    put_n(s->alpha1, 3);
    put_n(s->alpha2, 3);
    put_n(s->sigma, 3);
    printf(" %" PRIu32 " %u %u", s->solve_status, (unsigned)s->active, (unsigned)s->iterations);
}

static void put_command(const quadctl_command *c) {
    put_n(c->w_cmd, QUADCTL_ROTORS);
    put(c->thrust);
    put_n(c->moment, 3);
    put_n(c->eta_c, 3);
    put_n(c->force, 3);
    put_subsystem(&c->translation);
    put_subsystem(&c->rotation);
    printf(" %" PRIu32 " %" PRIu32 "\n", c->status, c->saturated);
}

static void error_line(const char *what, quadctl_status s) {
    printf("E %s %d %s\n", what, (int)s, quadctl_status_str(s));
}

static int fail(const char *message) {
    fprintf(stderr, "yaw: %s\n", message);
    return 1;
}

static int read_word(FILE *f, unsigned long long *w) {
    char text[32];
    char *end;
    if (fscanf(f, "%31s", text) != 1) {
        return 0;
    }
    errno = 0;
    *w = strtoull(text, &end, 16);
    return errno == 0 && *end == '\0';
}

int main(int argc, char **argv) {
    FILE *f;
    unsigned long long steps, points, w, k;
    quadctl_measurement *ms;
    quadctl_real (*sp)[3];
    quadctl_real *yaw;
    quadctl_handle h = QUADCTL_INVALID_HANDLE;
    quadctl_command cmd, untouched;
    const quadctl_real *misaligned;
    int i;

    if (argc != 2) {
        return fail("usage: yaw INPUT");
    }
    f = fopen(argv[1], "r");
    if (f == NULL) {
        return fail("cannot open the input");
    }
    if (fscanf(f, "%llu %llu", &steps, &points) != 2 || steps < 2 ||
        points < steps + QUADCTL_PREVIEW_LEN) {
        return fail("bad input header (too few set-points for the preview?)");
    }
    ms = calloc(steps, sizeof *ms);
    sp = calloc(points, sizeof *sp);
    /* One real more than the points: room for a yaw pointer one byte off. */
    yaw = calloc(points + 1, sizeof *yaw);
    if (ms == NULL || sp == NULL || yaw == NULL) {
        return fail("out of memory");
    }
    for (k = 0; k < steps; k++) {
        quadctl_real *row[4];
        row[0] = ms[k].p;
        row[1] = ms[k].v;
        row[2] = ms[k].eta;
        row[3] = ms[k].omega;
        for (i = 0; i < 12; i++) {
            if (!read_word(f, &w)) {
                return fail("bad measurement word");
            }
            row[i / 3][i % 3] = from_word(w);
        }
    }
    for (k = 0; k < points; k++) {
        for (i = 0; i < 4; i++) {
            if (!read_word(f, &w)) {
                return fail("bad set-point word");
            }
            if (i < 3) {
                sp[k][i] = from_word(w);
            } else {
                yaw[k] = from_word(w);
            }
        }
    }
    fclose(f);
    printf("K spec_id %016" PRIx64 " %016" PRIx64 "\n", (uint64_t)QUADCTL_SPEC_ID, quadctl_spec_id());

    if (quadctl_open(&h) != QUADCTL_OK) {
        return fail("open failed");
    }
    memset(&untouched, 0xa5, sizeof untouched);
    misaligned = (const quadctl_real *)(const void *)((const char *)yaw + 1);
    for (k = 0; k < steps; k++) {
        quadctl_status s;
        cmd = untouched;
        if (k == 1) {
            /* The yaw's own error paths: none may step the controller or write the command. */
            error_line("yaw_null", quadctl_step_yaw(h, &ms[k], sp[k], QUADCTL_PREVIEW_POINTS, NULL,
                                                    QUADCTL_PREVIEW_POINTS, &cmd));
            error_line("yaw_misaligned",
                       quadctl_step_yaw(h, &ms[k], sp[k], QUADCTL_PREVIEW_POINTS, misaligned,
                                        QUADCTL_PREVIEW_POINTS, &cmd));
            error_line("yaw_short", quadctl_step_yaw(h, &ms[k], sp[k], QUADCTL_PREVIEW_POINTS,
                                                     &yaw[k], QUADCTL_PREVIEW_POINTS - 1, &cmd));
            error_line("yaw_long", quadctl_step_yaw(h, &ms[k], sp[k], QUADCTL_PREVIEW_POINTS,
                                                    &yaw[k], QUADCTL_PREVIEW_POINTS + 1, &cmd));
            error_line("yaw_empty",
                       quadctl_step_yaw(h, &ms[k], sp[k], QUADCTL_PREVIEW_POINTS, &yaw[k], 0, &cmd));
            error_line("yaw_preview_short",
                       quadctl_step_yaw(h, &ms[k], sp[k], QUADCTL_PREVIEW_POINTS - 1, &yaw[k],
                                        QUADCTL_PREVIEW_POINTS, &cmd));
            error_line("yaw_null_measurement",
                       quadctl_step_yaw(h, NULL, sp[k], QUADCTL_PREVIEW_POINTS, &yaw[k],
                                        QUADCTL_PREVIEW_POINTS, &cmd));
            error_line("yaw_null_command",
                       quadctl_step_yaw(h, &ms[k], sp[k], QUADCTL_PREVIEW_POINTS, &yaw[k],
                                        QUADCTL_PREVIEW_POINTS, NULL));
            error_line("yaw_invalid_handle",
                       quadctl_step_yaw(QUADCTL_INVALID_HANDLE, &ms[k], sp[k],
                                        QUADCTL_PREVIEW_POINTS, &yaw[k], QUADCTL_PREVIEW_POINTS,
                                        &cmd));
            if (memcmp(&cmd, &untouched, sizeof cmd) != 0) {
                return fail("a failed step wrote the command");
            }
        }
        s = quadctl_step_yaw(h, &ms[k], sp[k], QUADCTL_PREVIEW_POINTS, &yaw[k],
                             QUADCTL_PREVIEW_POINTS, &cmd);
        if (s != QUADCTL_OK) {
            fprintf(stderr, "yaw: step %llu: %s\n", k, quadctl_status_str(s));
            return 1;
        }
        printf("S %llu", k);
        put_command(&cmd);
    }
    if (quadctl_close(h) != QUADCTL_OK) {
        return fail("close failed");
    }
    error_line("yaw_closed", quadctl_step_yaw(h, &ms[0], sp[0], QUADCTL_PREVIEW_POINTS, &yaw[0],
                                              QUADCTL_PREVIEW_POINTS, &cmd));
    free(ms);
    free(sp);
    free(yaw);
    return 0;
}
