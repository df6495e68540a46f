/* tumble's C ABI. Generated from capi/src/lib.rs by cbindgen (capi/build.rs): do not edit. */

#ifndef TUMBLE_H
#define TUMBLE_H



#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

// What a call did.
typedef enum TumbleStatus {
  // Success.
  TUMBLE_STATUS_OK = 0,
  // A null pointer, an array of the wrong length, or a non-finite value.
  TUMBLE_STATUS_INVALID_ARGUMENT = 1,
  // The case file or string was rejected (the message names the field and the fix).
  TUMBLE_STATUS_CASE = 2,
  // The simulation stopped: a blow-up, a particle out of the domain, a coupling step that
  // is not a multiple of the DEM step.
  TUMBLE_STATUS_RUN = 3,
  // A file could not be read or written.
  TUMBLE_STATUS_IO = 4,
  // A bug in tumble (a panic), caught at the boundary.
  TUMBLE_STATUS_PANIC = 5,
} TumbleStatus;

// Which per-particle quantity to copy.
typedef enum TumbleField {
  // Centres, m (3 values per particle).
  TUMBLE_FIELD_POSITION = 0,
  // m/s (3 per particle).
  TUMBLE_FIELD_VELOCITY = 1,
  // rad/s (3 per particle).
  TUMBLE_FIELD_ANGULAR_VELOCITY = 2,
  // m (1 per particle).
  TUMBLE_FIELD_RADIUS = 3,
  // kg (1 per particle).
  TUMBLE_FIELD_MASS = 4,
  // m^3 (1 per particle).
  TUMBLE_FIELD_VOLUME = 5,
} TumbleField;

// A simulation, opaque to C.
typedef struct TumbleSimulation TumbleSimulation;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

// Creates a simulation at t = 0 from the case file at `path` (relative paths in it resolve
// against its folder). On success `*out` owns it: free it with `tumble_free`.
enum TumbleStatus tumble_create_from_file(const char *path, struct TumbleSimulation **out);

// Creates a simulation from case-file text. `name` is the file name that messages quote and
// relative paths resolve against (e.g. "coupled.toml" for the working folder).
enum TumbleStatus tumble_create_from_string(const char *text,
                                            const char *name,
                                            struct TumbleSimulation **out);

#if defined(TUMBLE_MPI)
// As tumble_create_from_file, split across the ranks of an MPI communicator: a collective
// call, with the same case on every rank. `comm` is the communicator's Fortran handle,
// `MPI_Comm_c2f(comm)` in C (so that this header needs no mpi.h). Each rank then reads and
// loads the particles it owns (`tumble_particle_count`, `tumble_ids`, `tumble_get` and
// `tumble_step` see only those, in ascending id), and every call that changes the simulation
// is collective; the run has the same bits on any number of ranks (docs/coupling.md, "On
// several ranks"). Initialise MPI with MPI_Init_thread at MPI_THREAD_SERIALIZED to let a
// rank use more than one thread. Free it with tumble_free before MPI_Finalize.
// Only in a library built with the `mpi` feature.
enum TumbleStatus tumble_create_from_file_mpi(const char *path,
                                              int32_t comm,
                                              struct TumbleSimulation **out);
#endif

#if defined(TUMBLE_MPI)
// As tumble_create_from_string, split across the ranks of an MPI communicator (see
// tumble_create_from_file_mpi). Only in a library built with the `mpi` feature.
enum TumbleStatus tumble_create_from_string_mpi(const char *text,
                                                const char *name,
                                                int32_t comm,
                                                struct TumbleSimulation **out);
#endif

// Frees a simulation (NULL is ignored).
void tumble_free(struct TumbleSimulation *sim);

// The message of the last failed call on this thread ("" after a success). The string is
// owned by the library and valid until the next call on this thread.
const char *tumble_last_error(void);

// Number of particles (0 for NULL).
size_t tumble_particle_count(const struct TumbleSimulation *sim);

// Number of walls, in case-file order (0 for NULL).
size_t tumble_wall_count(const struct TumbleSimulation *sim);

// The DEM's time step, s (0 for NULL).
double tumble_dem_dt(const struct TumbleSimulation *sim);

// Simulated time, s (0 for NULL).
double tumble_time(const struct TumbleSimulation *sim);

// Copies the particle ids, ascending, into `ids` (`n` values, n = tumble_particle_count).
enum TumbleStatus tumble_ids(const struct TumbleSimulation *sim, uint64_t *ids, size_t n);

// Copies one quantity of every particle, in id order, into `values`: `len` doubles, which
// must be 3 n for vectors (interleaved x, y, z) and n for scalars. `field` is a
// `TumbleField`.
enum TumbleStatus tumble_get(const struct TumbleSimulation *sim,
                             int32_t field,
                             double *values,
                             size_t len);

// Advances `dt_coupling` seconds (a whole multiple of tumble_dem_dt) holding the forces
// `forces` (3 n doubles, id order, N) and, unless NULL, the torques `torques` (3 n, N m)
// constant. `substeps` (unless NULL) receives the number of DEM steps taken. On an error
// the state is unchanged if the arguments were refused (TUMBLE_STATUS_INVALID_ARGUMENT) and
// is the failing step's if the run stopped (TUMBLE_STATUS_RUN).
enum TumbleStatus tumble_step(struct TumbleSimulation *sim,
                              const double *forces,
                              const double *torques,
                              size_t n,
                              double dt_coupling,
                              uint64_t *substeps);

// Copies each wall's load of the last force evaluation, in case-file order: the force the
// particles exert on it (N) into `forces` and its moment about the wall's load axis point
// (N m) into `moments` (either may be NULL); each 3 * walls doubles, walls =
// tumble_wall_count.
enum TumbleStatus tumble_wall_loads(const struct TumbleSimulation *sim,
                                    double *forces,
                                    double *moments,
                                    size_t walls);

// Writes the simulation's complete state to the checkpoint file `path` (atomically: a
// temporary file, flushed and renamed). On a split simulation a collective call: rank 0
// gathers the state and writes it, the same file as one rank would write.
// `tumble_restore_checkpoint` on a simulation created from the same case continues from it
// bit for bit.
enum TumbleStatus tumble_write_checkpoint(struct TumbleSimulation *sim, const char *path);

// Replaces the simulation's state with the checkpoint at `path` (on a split simulation a
// collective call: every rank reads the file, and it may have been written on any number
// of ranks), written by
// `tumble_write_checkpoint` (or `tumble run`) for the same case: the same time step,
// integrator, models and walls, else TUMBLE_STATUS_CASE and nothing changes.
enum TumbleStatus tumble_restore_checkpoint(struct TumbleSimulation *sim, const char *path);

// Adds `n` particles between coupling steps: `positions` (3 n doubles, m), `radii` (n, m),
// and unless NULL `velocities` and `angular_velocities` (3 n each; NULL: at rest), all of
// material `material` (an index of the case's particle materials, case-file order) and tag
// `tag`. Unless NULL, `ids` (n values) receives their new ids, each above every earlier one.
// All or none are added; the other particles keep their ids, order and histories.
enum TumbleStatus tumble_add_particles(struct TumbleSimulation *sim,
                                       size_t n,
                                       const double *positions,
                                       const double *radii,
                                       const double *velocities,
                                       const double *angular_velocities,
                                       uint16_t material,
                                       uint32_t tag,
                                       uint64_t *ids);

// Removes the `n` particles whose ids are in `ids`, between coupling steps (all or none).
enum TumbleStatus tumble_remove_particles(struct TumbleSimulation *sim,
                                          const uint64_t *ids,
                                          size_t n);

// Deposits the particles' volume on the grid of `dims[0] x dims[1] x dims[2]` cells of size
// `cell` (3 doubles, m) from the corner `origin` (3 doubles): `solid_fraction` (`len` =
// dims[0] dims[1] dims[2] doubles) receives each cell's particle volume over its volume,
// cell (i, j, k) at index i + dims[0] (j + dims[1] k) (x fastest). Each sphere's volume is
// split exactly between the cells it overlaps (docs/coupling.md).
enum TumbleStatus tumble_solid_fraction(const struct TumbleSimulation *sim,
                                        const double *origin,
                                        const double *cell,
                                        const size_t *dims,
                                        double *solid_fraction,
                                        size_t len);

// Sets the number of threads stepping uses (at least 1; results do not depend on it).
enum TumbleStatus tumble_set_threads(struct TumbleSimulation *sim, size_t threads);

// Writes the particles' state to `path` as `tumble run` writes `final.csv` (a case file's
// `[[particles]] file` group starts from it).
enum TumbleStatus tumble_write_state(const struct TumbleSimulation *sim, const char *path);

// Creates (replaces) `dir/timeseries.csv` and `dir/timeseries_columns.csv`, the time series
// of a `tumble run` (SPEC section 9 observables and each wall's load), for the rows
// `tumble_write_timeseries` appends. `dir` must exist.
enum TumbleStatus tumble_open_timeseries(struct TumbleSimulation *sim, const char *dir);

// Appends the current state's row (time, contacts, the loads of the last force evaluation)
// to the series `tumble_open_timeseries` opened, flushed at once.
enum TumbleStatus tumble_write_timeseries(struct TumbleSimulation *sim);

// Writes a VTK PolyData snapshot of the particles to `path` (`.vtp`, as a run's `vtk/`
// series: radius, velocity, material, resultant contact force, coordination number).
enum TumbleStatus tumble_write_vtp(const struct TumbleSimulation *sim, const char *path);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* TUMBLE_H */
