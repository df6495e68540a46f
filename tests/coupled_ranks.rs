//! Coupling under a decomposition (issue 26, item 5; src/engine/parallel/coupled.rs): a solver that
//! loads each rank's own particles drives the same run, bit for bit, on 1, 2 and 3 ranks as
//! one undivided simulation driven through the same `Coupled` calls. Ranks are threads here
//! (`ThreadRanks`); `examples/c/coupled_mpi.c` does the same under mpirun.
//!
//! The loads are a drag and a spin drag towards a fluid turning about the drum's axis, a
//! function of each particle's own state, so particles cross the slab cuts while loaded;
//! particles are added (by two ranks) and removed (ids named by a rank that need not own them)
//! between coupling steps.

use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::path::Path;
use tumble::api::Scene;
use tumble::api::coupling::{Coupled, CouplingReport, ExternalLoads, NewParticle, ParticleState};
use tumble::api::parallel::{Communicator, Decomposed, ThreadRanks};

/// Coupling steps of the run, DEM steps in each, the step after which particles are added and
/// the one after which some are removed.
const STEPS: usize = 300;
const SUBSTEPS: f64 = 20.0;
const ADD_AT: usize = 100;
const REMOVE_AT: usize = 200;
/// The fluid's spin about z, rad/s, and the particles' drag response time, s.
const OMEGA: f64 = 12.0;
const TAU: f64 = 0.02;

fn scene() -> Scene {
    let mut scene = tumble::api::load(Path::new("cases/quickstart.toml")).unwrap();
    scene.neighbor.sort_interval = Some(0);
    scene
}

/// The fluid's loads on the particles of `s`, in its order: `m (u(x) - v) / tau` with
/// `u = Omega z x x`, and `(2/5) m r^2 (Omega z - w) / tau`.
fn loads(s: &ParticleState) -> ExternalLoads {
    let axis = Vector3::new(0.0, 0.0, OMEGA);
    let n = s.ids.len();
    let force = (0..n)
        .map(|k| s.masses[k] * (axis.cross(&s.positions[k]) - s.velocities[k]) / TAU)
        .collect();
    let torque = (0..n)
        .map(|k| {
            let inertia = 0.4 * s.masses[k] * s.radii[k] * s.radii[k];
            inertia * (axis - s.angular_velocities[k]) / TAU
        })
        .collect();
    ExternalLoads {
        force,
        torque: Some(torque),
    }
}

fn bead(position: Vector3<f64>) -> NewParticle {
    NewParticle {
        position,
        velocity: Vector3::zeros(),
        angular_velocity: Vector3::zeros(),
        radius: 0.004,
        material: 0,
        tag: 7,
    }
}

/// Free places for new beads in the state `s`: points of a 4 mm grid in the drum, clear of
/// every bead and of one another by a 0.5 mm gap, and of the shell and end caps by 1 mm.
fn free_places(s: &ParticleState, count: usize) -> Vec<Vector3<f64>> {
    let mut found: Vec<Vector3<f64>> = Vec::new();
    for (a, b, c) in
        (-18..=18).flat_map(|a| (-18..=18).flat_map(move |b| (-3..=3).map(move |c| (a, b, c))))
    {
        let x = Vector3::new(a as f64, b as f64, c as f64) * 0.004;
        let inside = x.xy().norm() < 0.08 - 0.005 && x.z.abs() < 0.02 - 0.005;
        let clear = s
            .positions
            .iter()
            .chain(&found)
            .all(|p| (p - x).norm() > 0.0085);
        if inside && clear && found.len() < count {
            found.push(x);
        }
    }
    assert_eq!(found.len(), count, "the drum has room for the new beads");
    found
}

/// Bits of every particle's state, by id.
fn bits(s: &ParticleState) -> BTreeMap<u64, Vec<u64>> {
    (0..s.ids.len())
        .map(|k| {
            let v = [s.positions[k], s.velocities[k], s.angular_velocities[k]];
            (
                s.ids[k],
                v.iter()
                    .flat_map(|v| v.iter())
                    .map(|x| x.to_bits())
                    .collect(),
            )
        })
        .collect()
}

fn report_bits(r: &CouplingReport) -> Vec<u64> {
    let v = [r.impulse, r.angular_impulse, r.wall_impulse];
    let mut out: Vec<u64> = v
        .iter()
        .flat_map(|v| v.iter())
        .map(|x| x.to_bits())
        .collect();
    out.extend([r.substeps, r.contacts as u64]);
    out
}

/// What one driven run produced: each coupling step's report, the final state, and (split
/// runs) how often a particle changed owner.
#[derive(Debug, PartialEq)]
struct Outcome {
    reports: Vec<Vec<u64>>,
    states: BTreeMap<u64, Vec<u64>>,
}

/// The ids the particles added at `ADD_AT` got, the places they went, and which ids go at
/// `REMOVE_AT`.
struct Edits {
    places: Vec<Vector3<f64>>,
    doomed: Vec<u64>,
}

/// The undivided run, and the edits it chose (free places at ADD_AT).
fn undivided() -> (Outcome, Edits) {
    let mut sim = scene().simulation().unwrap();
    sim.set_exact_wall_loads(true);
    let dt_c = SUBSTEPS * sim.dem_dt();
    let mut reports = Vec::new();
    let mut places = Vec::new();
    let doomed = vec![3, 150, 301];
    for k in 0..STEPS {
        let state = sim.particle_state();
        let report = sim.step_with_external_forces(&loads(&state), dt_c).unwrap();
        reports.push(report_bits(&report));
        if k == ADD_AT {
            places = free_places(&sim.particle_state(), 3);
            // Rank 0 of a split run adds the first, rank 1 the other two: ids in that order.
            let ids = Coupled::add_particles(
                &mut sim,
                &places.iter().map(|&x| bead(x)).collect::<Vec<_>>(),
            )
            .unwrap();
            assert_eq!(ids, vec![300, 301, 302]);
        }
        if k == REMOVE_AT {
            Coupled::remove_particles(&mut sim, &doomed).unwrap();
        }
    }
    let states = bits(&sim.particle_state());
    (Outcome { reports, states }, Edits { places, doomed })
}

/// The run split over `ranks` ranks, each loading its own particles; also the number of
/// times a particle was owned by a rank other than the one owning it the step before.
fn divided(ranks: usize, edits: &Edits) -> (Outcome, usize) {
    let parts: Vec<(Vec<Vec<u64>>, ParticleState, usize)> = std::thread::scope(|s| {
        let handles: Vec<_> = ThreadRanks::group(ranks)
            .into_iter()
            .map(|comm| {
                s.spawn(move || {
                    let me = comm.rank();
                    let mut d = Decomposed::new(scene().simulation().unwrap(), comm).unwrap();
                    let dt_c = SUBSTEPS * d.dem_dt();
                    let (mut reports, mut arrived) = (Vec::new(), 0);
                    for k in 0..STEPS {
                        let before = d.owned_ids();
                        let state = d.particle_state();
                        assert_eq!(state.ids, before, "the state is of the owned ids, in order");
                        let report = d.step_with_external_forces(&loads(&state), dt_c).unwrap();
                        reports.push(report_bits(&report));
                        arrived += d
                            .owned_ids()
                            .iter()
                            .filter(|id| before.binary_search(id).is_err())
                            .count();
                        if k == ADD_AT {
                            // Bead j is added by rank [0, 1, 1][j] (rank 0 alone on 1 rank).
                            let by: Vec<usize> = [0, 1, 1].map(|r| r % ranks).to_vec();
                            let mine: Vec<usize> = (0..3).filter(|&j| by[j] == me).collect();
                            let new: Vec<NewParticle> =
                                mine.iter().map(|&j| bead(edits.places[j])).collect();
                            let ids = d.add_particles(&new).unwrap();
                            let expected: Vec<u64> = mine.iter().map(|&j| 300 + j as u64).collect();
                            assert_eq!(ids, expected, "rank {me}'s new ids");
                        }
                        if k == REMOVE_AT {
                            let named = if me + 1 == ranks {
                                edits.doomed.clone()
                            } else {
                                Vec::new()
                            };
                            d.remove_particles(&named).unwrap();
                        }
                    }
                    (reports, d.particle_state(), arrived)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let reports = parts[0].0.clone();
    for (r, p) in parts.iter().enumerate() {
        assert_eq!(p.0, reports, "rank {r}'s reports equal rank 0's");
    }
    let mut states = BTreeMap::new();
    for p in &parts {
        for (id, b) in bits(&p.1) {
            assert!(states.insert(id, b).is_none(), "particle {id} owned twice");
        }
    }
    let arrived = parts.iter().map(|p| p.2).sum();
    (Outcome { reports, states }, arrived)
}

#[test]
fn a_coupled_run_has_the_same_bits_on_one_two_and_three_ranks() {
    let (whole, edits) = undivided();
    assert_eq!(whole.states.len(), 300 + 3 - 3);
    for ranks in 1..=3 {
        let (split, arrived) = divided(ranks, &edits);
        assert_eq!(
            split.states.len(),
            whole.states.len(),
            "{ranks} ranks: particle count"
        );
        for (k, (a, b)) in split.reports.iter().zip(&whole.reports).enumerate() {
            assert_eq!(a, b, "{ranks} ranks: coupling step {k}'s report");
        }
        assert!(
            split.states == whole.states,
            "{ranks} ranks: the final state's bits"
        );
        if ranks > 1 {
            // Else the test would not show that loads follow particles to their new ranks.
            assert!(
                arrived > 20,
                "{ranks} ranks: only {arrived} particles changed rank"
            );
        }
    }
}
