/* A fluid solver in C drives tumble through its C ABI (include/tumble.h): a glass sphere
 * settling in a viscous fluid under Stokes drag and buoyancy, the loads computed once per
 * coupling step of 50 DEM steps. It must reach the Stokes terminal velocity
 * v_t = (rho_p - rho_f) g d^2 / (18 mu) within 0.5%.
 *
 *   cargo build --release -p tumble-c
 *   cc -std=c99 -Wall -Wextra -Werror -Iinclude examples/c/coupled.c \
 *      -Ltarget/release -ltumble_c -lm -o coupled
 *   LD_LIBRARY_PATH=target/release ./coupled [checkpoint file, default tumble-coupled.tck]
 *
 * tests/c_example.rs (in capi/) builds and runs it. Exit status 0 when every check passes. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "tumble.h"

static const char *CASE_TEXT =
    "[simulation]\n"
    "dt = 1e-6\n"
    "duration = 1.0\n"
    "integrator = \"symplectic_euler\"\n"
    "gravity = [0, -9.81, 0]\n"
    "[model]\n"
    "normal = \"ttin\"\n"
    "tangential = \"ddt\"\n"
    "[[material]]\n"
    "name = \"glass\"\n"
    "youngs_modulus = 5e8\n"
    "poisson = 0.25\n"
    "density = 2500\n"
    "[[pair]]\n"
    "materials = [\"glass\", \"glass\"]\n"
    "friction = 0.0\n"
    "restitution = 0.9\n"
    "[[particles]]\n"
    "material = \"glass\"\n"
    "radius = 0.0005\n"
    "positions = [[0, 0, 0]]\n";

static int failures = 0;

static void check(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "FAILED: %s\n", what);
        failures++;
    }
}

int main(int argc, char **argv) {
    const char *checkpoint = argc > 1 ? argv[1] : "tumble-coupled.tck";
    const double g = 9.81, d = 1e-3, rho_p = 2500.0, rho_f = 1000.0, mu = 1.0;
    const double pi = 3.14159265358979323846;
    TumbleSimulation *sim = NULL;
    if (tumble_create_from_string(CASE_TEXT, "coupled.toml", &sim) != TUMBLE_STATUS_OK) {
        fprintf(stderr, "cannot create the simulation: %s\n", tumble_last_error());
        return 1;
    }
    size_t n = tumble_particle_count(sim);
    check(n == 1, "one particle");
    check(tumble_wall_count(sim) == 0, "no walls");
    double dt = tumble_dem_dt(sim);
    double dt_c = 50.0 * dt;

    /* Loads from the particle state, once per coupling step. */
    double velocity[3], volume[1], force[3];
    double v_t = (rho_p - rho_f) * g * d * d / (18.0 * mu);
    double tau = rho_p * d * d / (18.0 * mu);
    int steps = (int)ceil(40.0 * tau / dt_c);
    uint64_t substeps = 0;
    for (int k = 0; k < steps; k++) {
        if (tumble_get(sim, TUMBLE_FIELD_VELOCITY, velocity, 3 * n) != TUMBLE_STATUS_OK ||
            tumble_get(sim, TUMBLE_FIELD_VOLUME, volume, n) != TUMBLE_STATUS_OK) {
            fprintf(stderr, "cannot read the state: %s\n", tumble_last_error());
            return 1;
        }
        for (int a = 0; a < 3; a++) {
            force[a] = -3.0 * pi * mu * d * velocity[a];
        }
        force[1] += rho_f * volume[0] * g;
        if (tumble_step(sim, force, NULL, n, dt_c, &substeps) != TUMBLE_STATUS_OK) {
            fprintf(stderr, "step %d failed: %s\n", k, tumble_last_error());
            return 1;
        }
    }
    check(substeps == 50, "50 DEM steps per coupling step");
    tumble_get(sim, TUMBLE_FIELD_VELOCITY, velocity, 3 * n);
    double v = -velocity[1];
    printf("settling at %.6e m/s after %.4f s; Stokes: %.6e m/s (error %+.2e)\n", v,
           tumble_time(sim), v_t, v / v_t - 1.0);
    check(fabs(v - v_t) < 5e-3 * v_t, "terminal velocity within 0.5%");

    /* A checkpoint: ten more coupling steps from it give the same state, bit for bit. */
    double after[6], again[6];
    check(tumble_write_checkpoint(sim, checkpoint) == TUMBLE_STATUS_OK, "checkpoint written");
    for (int k = 0; k < 10; k++) {
        tumble_step(sim, force, NULL, n, dt_c, NULL);
    }
    tumble_get(sim, TUMBLE_FIELD_VELOCITY, after, 3 * n);
    tumble_get(sim, TUMBLE_FIELD_POSITION, after + 3, 3 * n);
    double t_after = tumble_time(sim);
    check(tumble_restore_checkpoint(sim, checkpoint) == TUMBLE_STATUS_OK, "checkpoint restored");
    for (int k = 0; k < 10; k++) {
        tumble_step(sim, force, NULL, n, dt_c, NULL);
    }
    tumble_get(sim, TUMBLE_FIELD_VELOCITY, again, 3 * n);
    tumble_get(sim, TUMBLE_FIELD_POSITION, again + 3, 3 * n);
    check(memcmp(after, again, sizeof after) == 0 && tumble_time(sim) == t_after,
          "the restored run repeats the original bit for bit");
    remove(checkpoint);
    check(tumble_restore_checkpoint(sim, checkpoint) == TUMBLE_STATUS_IO,
          "a missing checkpoint is an I/O error");

    /* Errors are codes with a message, and change nothing. */
    double before = tumble_time(sim);
    check(tumble_step(sim, force, NULL, n, 1.5 * dt, NULL) == TUMBLE_STATUS_INVALID_ARGUMENT,
          "a coupling step that is not a multiple of dt is refused");
    printf("refused as expected: %s\n", tumble_last_error());
    check(tumble_step(sim, force, NULL, n + 1, dt_c, NULL) == TUMBLE_STATUS_INVALID_ARGUMENT,
          "a wrong particle count is refused");
    check(tumble_get(sim, 42, velocity, 3) == TUMBLE_STATUS_INVALID_ARGUMENT,
          "an unknown field is refused");
    check(tumble_step(NULL, force, NULL, n, dt_c, NULL) == TUMBLE_STATUS_INVALID_ARGUMENT,
          "a NULL simulation is refused");
    check(tumble_time(sim) == before, "refused calls do not move the simulation");
    TumbleSimulation *bad = NULL;
    check(tumble_create_from_string("[simulation]\ndt = -1\n", "bad.toml", &bad) ==
              TUMBLE_STATUS_CASE && bad == NULL,
          "a bad case is refused");
    printf("bad case refused as expected: %.60s...\n", tumble_last_error());

    tumble_free(sim);
    if (failures == 0) {
        printf("all checks passed\n");
    }
    return failures == 0 ? 0 : 1;
}
