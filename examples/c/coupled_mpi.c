/* A fluid solver decomposed in its own way drives tumble split across MPI ranks (issue 26,
 * item 5; docs/coupling.md, "On several ranks"). Beads in a drum are dragged by a fluid that
 * turns about the drum's axis at OMEGA, each bead's load F = m (u(x) - v) / TAU with
 * u = OMEGA z x x. tumble splits the beads into slabs; the fluid splits the drum into
 * angular sectors, one per rank. At each coupling step every rank sends the beads it owns
 * to all ranks, each fluid rank computes the loads of the beads in its sector, and the loads
 * go back to the ranks that own the beads.
 *
 *   cargo build --release -p tumble-c --features mpi --target-dir target/mpi
 *   mpicc -std=c99 -DTUMBLE_MPI -Iinclude examples/c/coupled_mpi.c \
 *      -Ltarget/mpi/release -ltumble_c -lm -o coupled_mpi
 *   LD_LIBRARY_PATH=target/mpi/release mpirun -np 2 ./coupled_mpi final.tck
 *
 * It writes the final state as a checkpoint (gathered by rank 0): the file is the same bytes
 * for any number of ranks, which .ci/mpi checks on 1, 2 and 3. It also checks that the beads
 * end up turning with the fluid. Exit status 0 when every check passes. */

#include <math.h>
#include <mpi.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "tumble.h"

static const char *CASE_TEXT =
    "[simulation]\n"
    "dt = 1e-5\n"
    "duration = 1.0\n"
    "integrator = \"velocity_verlet\"\n"
    "gravity = [0, 0, 0]\n"
    "seed = 3\n"
    "[model]\n"
    "normal = \"ttin\"\n"
    "tangential = \"ddt\"\n"
    "[[material]]\n"
    "name = \"beads\"\n"
    "youngs_modulus = 5e7\n"
    "poisson = 0.25\n"
    "density = 2500\n"
    "[[material]]\n"
    "name = \"liner\"\n"
    "youngs_modulus = 2e8\n"
    "poisson = 0.3\n"
    "[[pair]]\n"
    "materials = [\"beads\", \"beads\"]\n"
    "friction = 0.3\n"
    "restitution = 0.8\n"
    "[[pair]]\n"
    "materials = [\"beads\", \"liner\"]\n"
    "friction = 0.6\n"
    "restitution = 0.7\n"
    "[[wall]]\n"
    "name = \"shell\"\n"
    "kind = \"cylinder\"\n"
    "material = \"liner\"\n"
    "centre = [0, 0, 0]\n"
    "axis = [0, 0, 1]\n"
    "radius = 0.08\n"
    "length = 0.04\n"
    "[[wall]]\n"
    "name = \"back\"\n"
    "kind = \"disc\"\n"
    "material = \"liner\"\n"
    "centre = [0, 0, -0.02]\n"
    "normal = [0, 0, 1]\n"
    "radius = 0.08\n"
    "[[wall]]\n"
    "name = \"front\"\n"
    "kind = \"disc\"\n"
    "material = \"liner\"\n"
    "centre = [0, 0, 0.02]\n"
    "normal = [0, 0, -1]\n"
    "radius = 0.08\n"
    "[[particles]]\n"
    "material = \"beads\"\n"
    "count = 200\n"
    "radius = 0.004\n"
    "region = { kind = \"inside_wall\", wall = \"shell\" }\n";

static const double OMEGA = 5.0; /* rad/s */
static const double TAU = 0.01;  /* s: the beads' drag response time */
static const double PI = 3.14159265358979323846;

/* What a rank sends the fluid of one bead: id, position, velocity, mass. */
typedef struct {
    double id, x[3], v[3], m;
} Bead;

/* A load coming back: id and force. */
typedef struct {
    double id, f[3];
} Load;

static int failures = 0;

static void check(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "FAILED: %s\n", what);
        failures++;
    }
}

static void die(const char *what) {
    fprintf(stderr, "%s: %s\n", what, tumble_last_error());
    MPI_Abort(MPI_COMM_WORLD, 1);
}

/* Everyone's `count` items of `size` bytes, gathered to every rank; returns the total. */
static int allgather(const void *mine, int count, int size, void **all, int ranks) {
    int *counts = malloc(sizeof(int) * ranks), *at = malloc(sizeof(int) * ranks);
    int bytes = count * size, total = 0;
    MPI_Allgather(&bytes, 1, MPI_INT, counts, 1, MPI_INT, MPI_COMM_WORLD);
    for (int r = 0; r < ranks; r++) {
        at[r] = total;
        total += counts[r];
    }
    *all = malloc(total > 0 ? (size_t)total : 1);
    MPI_Allgatherv(mine, bytes, MPI_BYTE, *all, counts, at, MPI_BYTE, MPI_COMM_WORLD);
    free(counts);
    free(at);
    return total / size;
}

/* The fluid rank that owns the point x: its angular sector. */
static int sector(const double *x, int ranks) {
    double angle = atan2(x[1], x[0]) + PI; /* 0 .. 2 pi */
    int s = (int)(angle / (2.0 * PI) * ranks);
    return s < ranks ? s : ranks - 1;
}

static int by_id(const void *a, const void *b) {
    double x = ((const Load *)a)->id, y = ((const Load *)b)->id;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    int provided, rank, ranks;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    const char *checkpoint = argc > 1 ? argv[1] : "coupled-mpi.tck";

    TumbleSimulation *sim = NULL;
    if (tumble_create_from_string_mpi(CASE_TEXT, "coupled_mpi.toml", MPI_Comm_c2f(MPI_COMM_WORLD),
                                      &sim) != TUMBLE_STATUS_OK) {
        die("cannot create the simulation");
    }
    const double dt_c = 20.0 * tumble_dem_dt(sim);
    const int steps = (int)lround(10.0 * TAU / dt_c); /* ten response times */
    size_t total_owned = 0;
    for (int k = 0; k < steps; k++) {
        /* The DEM side: this rank's beads, in ascending id. */
        size_t n = tumble_particle_count(sim);
        uint64_t *ids = malloc(sizeof(uint64_t) * (n + 1));
        double *x = malloc(sizeof(double) * (3 * n + 1)), *v = malloc(sizeof(double) * (3 * n + 1));
        double *m = malloc(sizeof(double) * (n + 1)), *force = malloc(sizeof(double) * (3 * n + 1));
        Bead *mine = malloc(sizeof(Bead) * (n + 1));
        if (tumble_ids(sim, ids, n) != TUMBLE_STATUS_OK ||
            tumble_get(sim, TUMBLE_FIELD_POSITION, x, 3 * n) != TUMBLE_STATUS_OK ||
            tumble_get(sim, TUMBLE_FIELD_VELOCITY, v, 3 * n) != TUMBLE_STATUS_OK ||
            tumble_get(sim, TUMBLE_FIELD_MASS, m, n) != TUMBLE_STATUS_OK) {
            die("cannot read the beads");
        }
        for (size_t i = 0; i < n; i++) {
            mine[i].id = (double)ids[i];
            memcpy(mine[i].x, x + 3 * i, sizeof(double) * 3);
            memcpy(mine[i].v, v + 3 * i, sizeof(double) * 3);
            mine[i].m = m[i];
        }
        /* The fluid side: every bead to every rank; each rank loads those in its sector. */
        void *all_beads;
        int count = allgather(mine, (int)n, sizeof(Bead), &all_beads, ranks);
        Bead *beads = all_beads;
        Load *computed = malloc(sizeof(Load) * (count + 1));
        int computed_n = 0;
        for (int b = 0; b < count; b++) {
            if (sector(beads[b].x, ranks) != rank) {
                continue;
            }
            const double *p = beads[b].x, *u = beads[b].v;
            const double fluid[3] = {-OMEGA * p[1], OMEGA * p[0], 0.0};
            Load *l = &computed[computed_n++];
            l->id = beads[b].id;
            for (int a = 0; a < 3; a++) {
                l->f[a] = beads[b].m * (fluid[a] - u[a]) / TAU;
            }
        }
        /* The loads back to the beads' owners. */
        void *all_loads;
        int loads_n = allgather(computed, computed_n, sizeof(Load), &all_loads, ranks);
        Load *loads = all_loads;
        check(loads_n == count, "every bead got one load");
        qsort(loads, (size_t)loads_n, sizeof(Load), by_id);
        for (size_t i = 0; i < n; i++) {
            Load key = {mine[i].id, {0, 0, 0}};
            Load *l = bsearch(&key, loads, (size_t)loads_n, sizeof(Load), by_id);
            if (l == NULL) {
                fprintf(stderr, "rank %d: no load for bead %llu\n", rank, (unsigned long long)ids[i]);
                MPI_Abort(MPI_COMM_WORLD, 1);
            }
            memcpy(force + 3 * i, l->f, sizeof(double) * 3);
        }
        if (tumble_step(sim, force, NULL, n, dt_c, NULL) != TUMBLE_STATUS_OK) {
            die("the coupling step failed");
        }
        total_owned = (size_t)count;
        free(ids), free(x), free(v), free(m), free(force), free(mine);
        free(all_beads), free(computed), free(all_loads);
    }

    /* The beads turn with the fluid: the mean of v_theta / (OMEGA r) over all of them. */
    size_t n = tumble_particle_count(sim);
    double *x = malloc(sizeof(double) * (3 * n + 1)), *v = malloc(sizeof(double) * (3 * n + 1));
    if (tumble_get(sim, TUMBLE_FIELD_POSITION, x, 3 * n) != TUMBLE_STATUS_OK ||
        tumble_get(sim, TUMBLE_FIELD_VELOCITY, v, 3 * n) != TUMBLE_STATUS_OK) {
        die("cannot read the beads");
    }
    double sums[2] = {0.0, (double)n}, all[2];
    for (size_t i = 0; i < n; i++) {
        const double *p = x + 3 * i, *u = v + 3 * i;
        double r2 = p[0] * p[0] + p[1] * p[1];
        sums[0] += (p[0] * u[1] - p[1] * u[0]) / (OMEGA * r2);
    }
    MPI_Allreduce(sums, all, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    double ratio = all[0] / all[1];
    check((size_t)all[1] == total_owned && total_owned == 200, "each bead owned by one rank");
    /* Drag alone leaves a steady lag of 2 (OMEGA TAU)^2 = 0.5% (the Coriolis force of the
     * beads' outward drift, tau Omega^2 r) once the start's transient, e^-10, has gone: at
     * most 0.995. Contacts with the shell and the end caps slow the beads touching them: 1%
     * more is allowed (0.6% on 2026-12-24). */
    check(ratio > 0.985 && ratio < 0.9951, "the beads turn with the fluid");
    /* What needs the whole simulation says so, and changes nothing. */
    check(tumble_write_state(sim, "never-written.csv") == TUMBLE_STATUS_INVALID_ARGUMENT &&
              strstr(tumble_last_error(), "split across MPI ranks") != NULL,
          "tumble_write_state on a split simulation is refused with the reason");
    FILE *never = fopen("never-written.csv", "r");
    check(never == NULL, "the refused call wrote no file");
    if (never != NULL) {
        fclose(never);
    }
    if (tumble_write_checkpoint(sim, checkpoint) != TUMBLE_STATUS_OK) {
        die("cannot write the checkpoint");
    }
    tumble_free(sim);
    int local = failures, any = 0;
    MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    if (rank == 0) {
        printf("%d coupling steps on %d rank(s), fluid in %d sectors: mean v_theta / (omega r) "
               "= %.4f; state in %s\n",
               steps, ranks, ranks, ratio, checkpoint);
        if (any == 0) {
            printf("all checks passed\n");
        }
    }
    MPI_Finalize();
    return any == 0 ? 0 : 1;
}
