/* Steps the library's controller through a recorded flight from C and prints every command's
 * bits, for tests/c_abi.rs to compare with the Rust API's; also exercises every error path
 * and prints what it got.
 *
 * Input (argv[1]), hex bit patterns of quadctl_real:
 *   "<steps> <points>", then <steps> lines of 12 (p, v, eta, omega), then <points> lines of
 *   3 (the set-points s_p(j)); the preview of step k is s_p(k), ..., s_p(k + H_p).
 * Output lines:
 *   "K <name> <value>"                 a constant or what a query function returned;
 *   "E <what> <status> <status name>"  an error path and the status it gave;
 *   "SAFE <words>"                     the safe command;
 *   "S <run> <k> <words>"              the command of step k of run <run> (the spec's observer,
 *                                      then none, SMDO, STSMDO, ASTSMDO);
 *   "X <words>"                        after a reset, the step of sample 0 rolling at
 *                                      ROLL_RATE rad/s: rotors saturate.
 * Exit status 0, or 1 with a message on stderr. */
#include <errno.h>
#include <inttypes.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "quadctl.h"

/* The roll rate of the saturating step: far more than the rotors can stop in a sample. */
#define ROLL_RATE 30.0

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
    fprintf(stderr, "flight: %s\n", message);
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
    unsigned long long steps, points, w;
    quadctl_measurement *ms;
    quadctl_real (*sp)[3];
    quadctl_handle h = QUADCTL_INVALID_HANDLE, extra[QUADCTL_POOL_SIZE + 1];
    quadctl_command cmd, untouched;
    quadctl_measurement m;
    /* Storage for misaligned pointers: one byte into an aligned block. */
    union {
        quadctl_real align;
        unsigned char bytes[sizeof(quadctl_command) + sizeof(quadctl_real)];
    } raw;
    unsigned long long k;
    int i, run, opened;

    if (argc != 2) {
        return fail("usage: flight INPUT");
    }
    f = fopen(argv[1], "r");
    if (f == NULL) {
        return fail("cannot open the input");
    }
    if (fscanf(f, "%llu %llu", &steps, &points) != 2 || steps == 0 ||
        points < steps + QUADCTL_PREVIEW_LEN) {
        return fail("bad input header (too few set-points for the preview?)");
    }
    ms = calloc(steps, sizeof *ms);
    sp = calloc(points, sizeof *sp);
    if (ms == NULL || sp == NULL) {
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
        for (i = 0; i < 3; i++) {
            if (!read_word(f, &w)) {
                return fail("bad set-point word");
            }
            sp[k][i] = from_word(w);
        }
    }
    fclose(f);

    /* The header's constants against the library's. */
    printf("K abi_version %u %u\n", (unsigned)QUADCTL_ABI_VERSION, (unsigned)quadctl_abi_version());
    printf("K spec_id %016" PRIx64 " %016" PRIx64 "\n", (uint64_t)QUADCTL_SPEC_ID, quadctl_spec_id());
    printf("K preview_len %d %u\n", QUADCTL_PREVIEW_LEN, (unsigned)quadctl_preview_len());
    printf("K preview_points %d\n", QUADCTL_PREVIEW_POINTS);
    printf("K pool_size %d %u\n", QUADCTL_POOL_SIZE, (unsigned)quadctl_pool_size());
    printf("K rotors %d %u %u\n", QUADCTL_ROTORS, (unsigned)quadctl_rotors(),
           (unsigned)(sizeof cmd.w_cmd / sizeof cmd.w_cmd[0]));
    printf("K sample_time %.17g %.17g\n", (double)QUADCTL_SAMPLE_TIME, quadctl_sample_time());
    printf("K real_size %u\n", (unsigned)sizeof(quadctl_real));
    printf("K sizeof %u %u %u\n", (unsigned)sizeof(quadctl_measurement),
           (unsigned)sizeof(quadctl_subsystem), (unsigned)sizeof(quadctl_command));
    printf("K offsets %u %u %u %u %u %u %u %u %u %u %u\n",
           (unsigned)offsetof(quadctl_measurement, omega),
           (unsigned)offsetof(quadctl_subsystem, sigma),
           (unsigned)offsetof(quadctl_subsystem, solve_status),
           (unsigned)offsetof(quadctl_subsystem, active),
           (unsigned)offsetof(quadctl_subsystem, iterations),
           (unsigned)offsetof(quadctl_command, thrust),
           (unsigned)offsetof(quadctl_command, force),
           (unsigned)offsetof(quadctl_command, translation),
           (unsigned)offsetof(quadctl_command, rotation),
           (unsigned)offsetof(quadctl_command, status),
           (unsigned)offsetof(quadctl_command, saturated));
    printf("K statuses %d %d %d %d %d %d %d %d\n", QUADCTL_OK, QUADCTL_ERR_NULL,
           QUADCTL_ERR_MISALIGNED, QUADCTL_ERR_PREVIEW_LENGTH, QUADCTL_ERR_BAD_HANDLE,
           QUADCTL_ERR_BUSY, QUADCTL_ERR_POOL_EXHAUSTED, QUADCTL_ERR_INVALID_ARGUMENT);
    printf("K observers %d %d %d %d\n", QUADCTL_OBSERVER_NONE, QUADCTL_OBSERVER_SMDO,
           QUADCTL_OBSERVER_STSMDO, QUADCTL_OBSERVER_ASTSMDO);
    printf("K solves %d %d %d %d %d %d\n", QUADCTL_SOLVE_UNCONSTRAINED, QUADCTL_SOLVE_OPTIMAL,
           QUADCTL_SOLVE_ITERATION_LIMIT, QUADCTL_SOLVE_INFEASIBLE, QUADCTL_SOLVE_SOLVER_FAILED,
           QUADCTL_SOLVE_INVALID_INPUT);
    printf("K commands %d %d\n", QUADCTL_COMMAND_OK, QUADCTL_COMMAND_INVALID_MEASUREMENT);
    printf("K unknown_status %s\n", quadctl_status_str(42));

    /* Opening: null and misaligned places for the handle, then the whole pool, then one more. */
    error_line("open_null", quadctl_open(NULL));
    error_line("open_misaligned", quadctl_open((quadctl_handle *)(void *)(raw.bytes + 1)));
    opened = 0;
    for (i = 0; i < QUADCTL_POOL_SIZE + 1; i++) {
        extra[i] = QUADCTL_INVALID_HANDLE;
        if (quadctl_open(&extra[i]) == QUADCTL_OK) {
            opened++;
        }
    }
    printf("K opened %d\n", opened);
    error_line("open_exhausted", quadctl_open(&h));
    for (i = 0; i < opened; i++) {
        if (quadctl_close(extra[i]) != QUADCTL_OK) {
            return fail("close of an open controller failed");
        }
    }
    error_line("close_closed", quadctl_close(extra[0]));
    if (quadctl_open(&h) != QUADCTL_OK) {
        return fail("open after close failed");
    }
    printf("K handle_reused %d\n", h == extra[0]);
    error_line("step_stale_handle", quadctl_step(extra[0], &ms[0], sp[0], QUADCTL_PREVIEW_POINTS, &cmd));
    error_line("step_invalid_handle",
               quadctl_step(QUADCTL_INVALID_HANDLE, &ms[0], sp[0], QUADCTL_PREVIEW_POINTS, &cmd));
    error_line("step_index_out_of_range",
               quadctl_step((h & ~0xffu) | 0xffu, &ms[0], sp[0], QUADCTL_PREVIEW_POINTS, &cmd));
    error_line("set_observer_out_of_range", quadctl_set_observer(h, 4));
    error_line("reset_invalid_handle", quadctl_reset(QUADCTL_INVALID_HANDLE));
    error_line("safe_null", quadctl_safe_command(h, NULL));

    if (quadctl_safe_command(h, &cmd) != QUADCTL_OK) {
        return fail("safe command failed");
    }
    printf("SAFE");
    put_command(&cmd);

    /* The flight, once per observer. Before each real step: calls that must fail and leave the
     * controller as it is (the Rust side never makes them, so any effect shows in the bits). */
    memset(&untouched, 0xa5, sizeof untouched);
    for (run = 0; run < 5; run++) {
        if (run > 0) {
            if (quadctl_set_observer(h, (uint32_t)(run - 1)) != QUADCTL_OK ||
                quadctl_reset(h) != QUADCTL_OK) {
                return fail("set_observer or reset failed");
            }
        }
        for (k = 0; k < steps; k++) {
            const quadctl_real *preview = sp[k];
            quadctl_status s;
            cmd = untouched;
            if (k == 1) {
                error_line("step_null_measurement",
                           quadctl_step(h, NULL, preview, QUADCTL_PREVIEW_POINTS, &cmd));
                error_line("step_null_preview",
                           quadctl_step(h, &ms[k], NULL, QUADCTL_PREVIEW_POINTS, &cmd));
                error_line("step_null_command",
                           quadctl_step(h, &ms[k], preview, QUADCTL_PREVIEW_POINTS, NULL));
                memcpy(raw.bytes + 1, &ms[k], sizeof ms[k]);
                error_line("step_misaligned_measurement",
                           quadctl_step(h, (const quadctl_measurement *)(const void *)(raw.bytes + 1),
                                        preview, QUADCTL_PREVIEW_POINTS, &cmd));
                error_line("step_misaligned_preview",
                           quadctl_step(h, &ms[k],
                                        (const quadctl_real *)(const void *)((const char *)preview + 1),
                                        QUADCTL_PREVIEW_POINTS, &cmd));
                error_line("step_misaligned_command",
                           quadctl_step(h, &ms[k], preview, QUADCTL_PREVIEW_POINTS,
                                        (quadctl_command *)(void *)(raw.bytes + 1)));
                error_line("step_preview_short",
                           quadctl_step(h, &ms[k], preview, QUADCTL_PREVIEW_POINTS - 1, &cmd));
                error_line("step_preview_long",
                           quadctl_step(h, &ms[k], preview, QUADCTL_PREVIEW_POINTS + 1, &cmd));
                error_line("step_preview_empty", quadctl_step(h, &ms[k], preview, 0, &cmd));
                if (memcmp(&cmd, &untouched, sizeof cmd) != 0) {
                    return fail("a failed step wrote the command");
                }
            } else {
                /* Every step: a short preview is refused and does not step the controller. */
                if (quadctl_step(h, &ms[k], preview, QUADCTL_PREVIEW_POINTS - 1, &cmd) !=
                    QUADCTL_ERR_PREVIEW_LENGTH) {
                    return fail("a short preview was not refused");
                }
            }
            m = ms[k];
            s = quadctl_step(h, &m, preview, QUADCTL_PREVIEW_POINTS, &cmd);
            if (s != QUADCTL_OK) {
                fprintf(stderr, "flight: step %llu of run %d: %s\n", k, run, quadctl_status_str(s));
                return 1;
            }
            printf("S %d %llu", run, k);
            put_command(&cmd);
        }
    }
    /* Saturated rotors, after a reset (the last run's observer kept). */
    m = ms[0];
    m.omega[0] = (quadctl_real)ROLL_RATE;
    if (quadctl_reset(h) != QUADCTL_OK ||
        quadctl_step(h, &m, sp[0], QUADCTL_PREVIEW_POINTS, &cmd) != QUADCTL_OK) {
        return fail("the saturating step failed");
    }
    printf("X");
    put_command(&cmd);
    if (quadctl_close(h) != QUADCTL_OK) {
        return fail("close failed");
    }
    error_line("step_closed", quadctl_step(h, &ms[0], sp[0], QUADCTL_PREVIEW_POINTS, &cmd));
    free(ms);
    free(sp);
    return 0;
}
