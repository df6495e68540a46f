/* Inflow and outflow from C (include/tumble.h): a coupled code adds particles where its fluid
 * brings them in, removes those that leave, reads the solid fraction on its own grid, and
 * writes tumble's state and a snapshot. Checks, against what the program itself put in and
 * the volume of a sphere:
 * - added particles get new ids and read back at the positions and velocities given;
 * - the solid fraction times the cell volume adds up to the spheres' volume;
 * - a removal keeps the other particles; removing an unknown id is refused with a message;
 * - the state file and the snapshot are written; the thread count is set;
 * - a time series written while stepping has one row per call, each with the simulation's
 *   time and the kinetic energy 1/2 sum m v^2 of the velocities read back.
 *
 *   cargo build --release -p tumble-c
 *   cc -std=c99 -Wall -Wextra -Werror -Iinclude examples/c/inflow.c \
 *      -Ltarget/release -ltumble_c -lm -o inflow
 *   LD_LIBRARY_PATH=target/release ./inflow [output prefix, default tumble-inflow]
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
    "gravity = [0, 0, 0]\n"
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

static int exists(const char *path) {
    FILE *f = fopen(path, "rb");
    if (f) fclose(f);
    return f != NULL;
}

int main(int argc, char **argv) {
    const char *prefix = argc > 1 ? argv[1] : "tumble-inflow";
    const double pi = 3.14159265358979323846;
    TumbleSimulation *sim = NULL;
    if (tumble_create_from_string(CASE_TEXT, "inflow.toml", &sim) != TUMBLE_STATUS_OK) {
        fprintf(stderr, "cannot create the simulation: %s\n", tumble_last_error());
        return 1;
    }
    check(tumble_set_threads(sim, 2) == TUMBLE_STATUS_OK, "two threads");
    check(tumble_set_threads(sim, 0) == TUMBLE_STATUS_INVALID_ARGUMENT, "zero threads refused");

    /* Inflow: three spheres, apart from each other and from the first. */
    const double x[9] = {0.003, 0.0, 0.0, 0.0, 0.003, 0.0, 0.0, 0.0, 0.003};
    const double v[9] = {1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0};
    const double r[3] = {0.0005, 0.0004, 0.0003};
    uint64_t ids[3] = {0, 0, 0};
    check(tumble_add_particles(sim, 3, x, r, v, NULL, 0, 7, ids) == TUMBLE_STATUS_OK, "add");
    check(ids[0] == 1 && ids[1] == 2 && ids[2] == 3, "new ids above the first");
    size_t n = tumble_particle_count(sim);
    check(n == 4, "four particles");
    double pos[12], vel[12];
    tumble_get(sim, TUMBLE_FIELD_POSITION, pos, 12);
    tumble_get(sim, TUMBLE_FIELD_VELOCITY, vel, 12);
    check(memcmp(pos + 3, x, sizeof x) == 0, "positions read back in id order");
    check(memcmp(vel + 3, v, sizeof v) == 0, "velocities read back in id order");

    /* The solid fraction on a 4 x 4 x 4 grid of 2.5 mm cells holding every sphere. */
    const double origin[3] = {-0.004, -0.004, -0.004}, cell[3] = {0.0025, 0.0025, 0.0025};
    const size_t dims[3] = {4, 4, 4};
    double phi[64];
    check(tumble_solid_fraction(sim, origin, cell, dims, phi, 64) == TUMBLE_STATUS_OK, "grid");
    double deposited = 0.0;
    for (int k = 0; k < 64; k++) deposited += phi[k] * cell[0] * cell[1] * cell[2];
    double volume = 4.0 / 3.0 * pi *
                    (pow(0.0005, 3) + pow(0.0005, 3) + pow(0.0004, 3) + pow(0.0003, 3));
    check(fabs(deposited / volume - 1.0) < 1e-12, "the grid holds the spheres' volume");
    check(tumble_solid_fraction(sim, origin, cell, dims, phi, 63) ==
              TUMBLE_STATUS_INVALID_ARGUMENT,
          "a grid array of the wrong size is refused");

    /* Outflow: the second added sphere leaves. */
    check(tumble_remove_particles(sim, &ids[1], 1) == TUMBLE_STATUS_OK, "remove");
    check(tumble_particle_count(sim) == 3, "three left");
    uint64_t left[3];
    tumble_ids(sim, left, 3);
    check(left[0] == 0 && left[1] == 1 && left[2] == 3, "the others keep their ids");
    const uint64_t unknown = 42;
    check(tumble_remove_particles(sim, &unknown, 1) == TUMBLE_STATUS_INVALID_ARGUMENT,
          "an unknown id is refused");
    check(strstr(tumble_last_error(), "42") != NULL, "the message names the id");

    /* A time series next to the other outputs: a row after each of three coupling steps. */
    char dir[512];
    snprintf(dir, sizeof dir, "%s", prefix);
    char *slash = strrchr(dir, '/');
    if (slash) *slash = '\0'; else snprintf(dir, sizeof dir, ".");
    check(tumble_write_timeseries(sim) == TUMBLE_STATUS_INVALID_ARGUMENT,
          "a row before the series is opened is refused");
    check(tumble_open_timeseries(sim, dir) == TUMBLE_STATUS_OK, "series opened");
    const double none[9] = {0};
    double times[3], energies[3];
    for (int k = 0; k < 3; k++) {
        check(tumble_step(sim, none, NULL, 3, 10 * tumble_dem_dt(sim), NULL) == TUMBLE_STATUS_OK,
              "coupling step");
        check(tumble_write_timeseries(sim) == TUMBLE_STATUS_OK, "row written");
        double m[3], w[9];
        tumble_get(sim, TUMBLE_FIELD_MASS, m, 3);
        tumble_get(sim, TUMBLE_FIELD_VELOCITY, w, 9);
        energies[k] = 0.0;
        for (int i = 0; i < 3; i++)
            energies[k] += 0.5 * m[i] * (w[3 * i] * w[3 * i] + w[3 * i + 1] * w[3 * i + 1] +
                                         w[3 * i + 2] * w[3 * i + 2]);
        times[k] = tumble_time(sim);
    }
    char series[600];
    snprintf(series, sizeof series, "%s/timeseries.csv", dir);
    FILE *f = fopen(series, "r");
    check(f != NULL, "timeseries.csv exists");
    if (f) {
        char line[4096];
        int rows = 0;
        check(fgets(line, sizeof line, f) && strncmp(line, "t,revolutions,", 14) == 0, "its header");
        while (fgets(line, sizeof line, f) && rows < 4) {
            double col[10];
            char *at = line;
            for (int c = 0; c < 10; c++) {
                col[c] = strtod(at, &at);
                if (*at == ',') at++;
            }
            if (rows < 3) {
                check(col[0] == times[rows], "a row's time is the simulation's");
                check(fabs(col[9] / energies[rows] - 1.0) < 1e-12,
                      "a row's kinetic energy is 1/2 sum m v^2");
            }
            rows++;
        }
        check(rows == 3, "one row per call");
        fclose(f);
    }
    remove(series);
    snprintf(series, sizeof series, "%s/timeseries_columns.csv", dir);
    remove(series);

    char state[512], snapshot[512];
    snprintf(state, sizeof state, "%s-state.csv", prefix);
    snprintf(snapshot, sizeof snapshot, "%s.vtp", prefix);
    check(tumble_write_state(sim, state) == TUMBLE_STATUS_OK && exists(state), "state written");
    check(tumble_write_vtp(sim, snapshot) == TUMBLE_STATUS_OK && exists(snapshot),
          "snapshot written");
    check(tumble_write_state(sim, "/no/such/folder/state.csv") == TUMBLE_STATUS_IO,
          "an unwritable path is an I/O error");
    remove(state);
    remove(snapshot);
    tumble_free(sim);
    if (failures) return 1;
    printf("all checks passed\n");
    return 0;
}
