//! A run split across ranks by slabs (src/engine/parallel/decomp.rs, issue 26) has the same bits as
//! on one rank: every particle's position, velocity and spin, and every wall's load, on 1, 2
//! and 3 ranks (threads of this process standing in for MPI ranks).

use std::collections::BTreeMap;
use std::path::Path;
use tumble::api::Scene;
use tumble::api::Simulation;
use tumble::api::parallel::{Communicator, Decomposed, ThreadRanks};

/// Per particle id, the bits of its position, velocity and angular velocity.
type States = BTreeMap<u64, [u64; 9]>;

fn bits(sim: &Simulation, i: usize) -> [u64; 9] {
    let p = sim.particles();
    let v = [p.position[i], p.velocity[i], p.angular_velocity[i]];
    let mut out = [0; 9];
    for (k, x) in v.iter().flat_map(|v| v.to_array()).enumerate() {
        out[k] = x.to_bits();
    }
    out
}

fn wall_bits(sim: &Simulation) -> Vec<[u64; 6]> {
    let loads = sim.wall_loads().iter();
    loads
        .map(|l| {
            let (f, m) = (l.force.to_array(), l.moment.to_array());
            [f[0], f[1], f[2], m[0], m[1], m[2]].map(f64::to_bits)
        })
        .collect()
}

fn scene(path: &str) -> Scene {
    let mut scene = tumble::api::load(Path::new(path)).unwrap();
    scene.neighbor.sort_interval = Some(0);
    scene
}

/// The run on one rank, undivided.
fn undivided(scene: &Scene, steps: usize) -> (States, Vec<[u64; 6]>) {
    let mut sim = scene.simulation().unwrap();
    sim.set_exact_wall_loads(true);
    for _ in 0..steps {
        sim.step();
    }
    let states = (0..sim.particles().len())
        .map(|i| (sim.particles().id[i], bits(&sim, i)))
        .collect();
    (states, wall_bits(&sim))
}

/// What a divided run ends with.
struct Divided {
    /// The owned particles of all ranks.
    states: States,
    /// Rank 0's wall loads (every rank's are the same).
    walls: Vec<[u64; 6]>,
    /// Particles that changed owner along the way.
    moved: usize,
    /// Rebalancings of the slabs, and the particles each rank owns at the end.
    rebalances: u64,
    counts: Vec<i64>,
}

/// The run on `ranks` ranks, rebalancing above `limit` (see `Decomposed::set_imbalance_limit`).
fn divided_with(scene: &Scene, steps: usize, ranks: usize, limit: f64) -> Divided {
    type Part = (States, Vec<[u64; 6]>, usize, u64, Vec<i64>);
    let results: Vec<Part> = std::thread::scope(|s| {
        let handles: Vec<_> = ThreadRanks::group(ranks)
            .into_iter()
            .map(|comm| {
                s.spawn(move || {
                    let mut d = Decomposed::new(scene.simulation().unwrap(), comm).unwrap();
                    d.set_imbalance_limit(limit);
                    let owners = |d: &Decomposed<ThreadRanks>| -> Vec<u64> {
                        let sim = d.simulation();
                        (0..sim.particles().len())
                            .filter(|&i| d.owns(i))
                            .map(|i| sim.particles().id[i])
                            .collect()
                    };
                    let first = owners(&d);
                    for _ in 0..steps {
                        d.step().unwrap();
                    }
                    let last = owners(&d);
                    let left = first.iter().filter(|id| !last.contains(id)).count();
                    let sim = d.simulation();
                    let states = (0..sim.particles().len())
                        .filter(|&i| d.owns(i))
                        .map(|i| (sim.particles().id[i], bits(sim, i)))
                        .collect();
                    (
                        states,
                        wall_bits(sim),
                        left,
                        d.rebalances(),
                        d.owned_counts(),
                    )
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut all = States::new();
    let mut moved = 0;
    for (states, walls, left, rebalances, counts) in &results {
        assert_eq!(
            walls, &results[0].1,
            "every rank holds the summed wall loads"
        );
        assert_eq!((rebalances, counts), (&results[0].3, &results[0].4));
        for (id, s) in states {
            assert!(all.insert(*id, *s).is_none(), "particle {id} owned twice");
        }
        moved += left;
    }
    Divided {
        states: all,
        walls: results[0].1.clone(),
        moved,
        rebalances: results[0].3,
        counts: results[0].4.clone(),
    }
}

fn divided(scene: &Scene, steps: usize, ranks: usize) -> Divided {
    divided_with(
        scene,
        steps,
        ranks,
        tumble::api::parallel::decomp::IMBALANCE_LIMIT,
    )
}

/// Checks the run of `path` for `steps` steps on 1, 2 and 3 ranks against the undivided run,
/// bit for bit, and returns how many particles changed owner on 2 and on 3 ranks.
fn same_bits_on_1_2_3_ranks(path: &str, steps: usize) -> [usize; 2] {
    let scene = scene(path);
    let (reference, walls) = undivided(&scene, steps);
    let mut moved = [0; 2];
    for ranks in 1..=3 {
        let d = divided(&scene, steps, ranks);
        let (states, wall_loads, left) = (d.states, d.walls, d.moved);
        assert_eq!(states.len(), reference.len(), "{path}, {ranks} ranks");
        let differ = states
            .iter()
            .filter(|(id, s)| reference.get(id) != Some(s))
            .count();
        assert_eq!(differ, 0, "{path}, {ranks} ranks: particles that differ");
        assert_eq!(wall_loads, walls, "{path}, {ranks} ranks: wall loads");
        if ranks > 1 {
            moved[ranks - 2] = left;
        }
    }
    moved
}

#[test]
fn the_quickstart_drum_has_the_same_bits_on_1_2_and_3_ranks() {
    // 0.2 s: the beads fall, land and start to tumble, many of them across the slabs' cuts.
    let moved = same_bits_on_1_2_3_ranks("cases/quickstart.toml", 20_000);
    assert!(
        moved.iter().all(|&m| m > 20),
        "particles that changed owner: {moved:?}"
    );
}

#[test]
fn the_mesh_drum_has_the_same_bits_on_1_2_and_3_ranks() {
    // The settled bed of the paper's drum as meshes: lasting pair and triangle contacts.
    same_bits_on_1_2_3_ranks("cases/bench/xu2010-mesh-20rpm-settled.toml", 3000);
}

#[test]
fn slabs_rebalance_as_the_beds_settle_and_the_bits_stay() {
    // The quickstart's beads fill the drum at the start and settle into its lower part, so
    // the count-balanced cuts of the start go out of balance.
    let scene = scene("cases/quickstart.toml");
    let steps = 20_000;
    let (reference, _) = undivided(&scene, steps);
    let fixed = divided_with(&scene, steps, 3, f64::INFINITY);
    let balanced = divided_with(&scene, steps, 3, 0.1);
    let imbalance = |c: &[i64]| {
        let mean = c.iter().sum::<i64>() as f64 / c.len() as f64;
        *c.iter().max().unwrap() as f64 / mean - 1.0
    };
    eprintln!(
        "fixed cuts: owned {:?}; rebalanced {} times: owned {:?}",
        fixed.counts, balanced.rebalances, balanced.counts
    );
    assert_eq!(fixed.rebalances, 0);
    assert!(
        imbalance(&fixed.counts) > 0.1,
        "the bed must shift: {:?}",
        fixed.counts
    );
    assert!(balanced.rebalances >= 1);
    assert!(imbalance(&balanced.counts) < imbalance(&fixed.counts));
    assert_eq!(balanced.states, reference, "rebalancing changes no bit");
    assert_eq!(fixed.states, reference);
}

#[test]
fn a_checkpoint_written_on_3_ranks_resumes_on_2_and_undivided_with_the_same_bits() {
    let scene = scene("cases/quickstart.toml");
    let (before, after) = (10_000, 10_000);
    let (reference, walls) = undivided(&scene, before + after);
    // Written on 3 ranks, gathered to rank 0, through its bytes.
    let states: Vec<Option<Vec<u8>>> = std::thread::scope(|s| {
        let handles: Vec<_> = ThreadRanks::group(3)
            .into_iter()
            .map(|comm| {
                let scene = &scene;
                s.spawn(move || {
                    let rank = comm.rank();
                    let mut d = Decomposed::new(scene.simulation().unwrap(), comm).unwrap();
                    (0..before).for_each(|_| d.step().unwrap());
                    let mut template = (rank == 0).then(|| scene.simulation().unwrap());
                    let state = d.checkpoint(template.as_mut()).unwrap();
                    state.map(|s| postcard::to_stdvec(&s).unwrap())
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(
        states[1..].iter().all(Option::is_none),
        "only rank 0 holds the state"
    );
    let bytes = states[0].clone().expect("rank 0 holds the state");
    let state: tumble::api::SimulationState = postcard::from_bytes(&bytes).unwrap();
    // Resumed undivided.
    let mut sim = scene.simulation().unwrap();
    sim.set_exact_wall_loads(true);
    sim.restore_state(state.clone()).unwrap();
    (0..after).for_each(|_| sim.step());
    let resumed: States = (0..sim.particles().len())
        .map(|i| (sim.particles().id[i], bits(&sim, i)))
        .collect();
    assert_eq!(resumed, reference, "resumed undivided");
    assert_eq!(wall_bits(&sim), walls, "resumed undivided: wall loads");
    // Resumed on 2 ranks.
    let parts: Vec<(States, Vec<[u64; 6]>)> = std::thread::scope(|s| {
        let handles: Vec<_> = ThreadRanks::group(2)
            .into_iter()
            .map(|comm| {
                let (scene, state) = (&scene, state.clone());
                s.spawn(move || {
                    let mut sim = scene.simulation().unwrap();
                    sim.restore_state(state).unwrap();
                    let mut d = Decomposed::new(sim, comm).unwrap();
                    (0..after).for_each(|_| d.step().unwrap());
                    let sim = d.simulation();
                    let states = (0..sim.particles().len())
                        .filter(|&i| d.owns(i))
                        .map(|i| (sim.particles().id[i], bits(sim, i)))
                        .collect::<States>();
                    (states, wall_bits(sim))
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut on_two = States::new();
    parts.iter().for_each(|(s, _)| on_two.extend(s.clone()));
    assert_eq!(on_two, reference, "resumed on 2 ranks");
    assert_eq!(parts[0].1, walls, "resumed on 2 ranks: wall loads");
}

#[test]
fn rank_0_gathers_the_contacts_and_counts_of_one_undivided_simulation() {
    let scene = scene("cases/quickstart.toml");
    let steps = 15_000;
    let mut sim = scene.simulation().unwrap();
    sim.set_exact_wall_loads(true);
    for step in 1..=steps {
        sim.set_contact_records(step == steps);
        sim.step();
    }
    let contacts = sim.contacts().unwrap();
    let mut walls = Vec::new();
    sim.wall_contacts(|c| walls.push(*c));
    let mut impacts = Vec::new();
    sim.pair_impacts(|c| impacts.push(*c));
    assert!(
        contacts.len() > 200 && !walls.is_empty() && !impacts.is_empty(),
        "a bed with contacts: {} contacts, {} on walls, {} impacts",
        contacts.len(),
        walls.len(),
        impacts.len()
    );
    for ranks in [2, 3] {
        let gathered = std::thread::scope(|s| {
            let handles: Vec<_> = ThreadRanks::group(ranks)
                .into_iter()
                .map(|comm| {
                    let scene = &scene;
                    s.spawn(move || {
                        let mut d = Decomposed::new(scene.simulation().unwrap(), comm).unwrap();
                        for step in 1..=steps {
                            d.set_contact_records(step == steps);
                            d.step().unwrap();
                        }
                        d.gather(true).unwrap()
                    })
                })
                .collect();
            let mut all: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
            assert!(all[1..].iter().all(Option::is_none));
            all.swap_remove(0).unwrap()
        });
        assert_eq!(gathered.particles.id, sim.particles().id, "{ranks} ranks");
        assert_eq!(gathered.particles.position, sim.particles().position);
        assert_eq!(gathered.particles.force, sim.particles().force);
        assert_eq!(gathered.stats, sim.contact_stats(), "{ranks} ranks: counts");
        let g = gathered.contacts.unwrap();
        let mut mirror = scene.simulation().unwrap();
        mirror.mirror(gathered.particles, gathered.stats, &sim, Some(g.clone()));
        assert_eq!(
            mirror.contacts().unwrap(),
            contacts,
            "{ranks} ranks: contacts"
        );
        assert_eq!(g.walls, walls, "{ranks} ranks: wall contacts");
        assert_eq!(g.impacts, impacts, "{ranks} ranks: impacts");
    }
}

/// The scene of `path` as it sorts by default: its ranks order their particles along a
/// Morton curve at each rebuild (1200 beads: above the 1024 from which a run sorts).
fn sorted_scene(path: &str) -> Scene {
    let scene = tumble::api::load(Path::new(path)).unwrap();
    assert!(
        scene
            .neighbor
            .sort_interval_for(scene.particles.len())
            .is_some(),
        "{path} sorts by default"
    );
    scene
}

/// `steps` steps on each of `ranks` ranks from `start` (else t = 0), then a checkpoint
/// gathered on rank 0 when `checkpoint`; the owned states, the wall loads, whether some
/// rank's storage is out of id order at the end, and the checkpoint.
fn split_run(
    scene: &Scene,
    ranks: usize,
    steps: usize,
    start: Option<&tumble::api::SimulationState>,
    checkpoint: bool,
) -> (
    States,
    Vec<[u64; 6]>,
    bool,
    Option<tumble::api::SimulationState>,
) {
    type Part = (
        States,
        Vec<[u64; 6]>,
        bool,
        Option<tumble::api::SimulationState>,
    );
    let parts: Vec<Part> = std::thread::scope(|s| {
        let handles: Vec<_> = ThreadRanks::group(ranks)
            .into_iter()
            .map(|comm| {
                s.spawn(move || {
                    let rank = comm.rank();
                    let mut sim = scene.simulation().unwrap();
                    if let Some(state) = start {
                        sim.restore_state(state.clone()).unwrap();
                    }
                    let mut d = Decomposed::new(sim, comm).unwrap();
                    (0..steps).for_each(|_| d.step().unwrap());
                    let mut template =
                        (rank == 0 && checkpoint).then(|| scene.simulation().unwrap());
                    let state = match checkpoint {
                        true => d.checkpoint(template.as_mut()).unwrap(),
                        false => None,
                    };
                    let sim = d.simulation();
                    let states = (0..sim.particles().len())
                        .filter(|&i| d.owns(i))
                        .map(|i| (sim.particles().id[i], bits(sim, i)))
                        .collect::<States>();
                    let shuffled = sim.particles().id.windows(2).any(|w| w[0] > w[1]);
                    (states, wall_bits(sim), shuffled, state)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut states = States::new();
    for p in &parts {
        assert_eq!(p.1, parts[0].1, "every rank holds the summed wall loads");
        for (id, b) in &p.0 {
            assert!(
                states.insert(*id, *b).is_none(),
                "particle {id} owned twice"
            );
        }
    }
    let shuffled = parts.iter().any(|p| p.2);
    let walls = parts[0].1.clone();
    let state = parts.into_iter().find_map(|p| p.3);
    (states, walls, shuffled, state)
}

#[test]
fn a_sorted_run_has_the_same_bits_on_1_2_and_3_ranks_and_after_a_resume_on_2() {
    // The ranks order their particles along a Morton curve of their positions at each
    // rebuild, so pairs turn round in storage and histories follow (docs/parallel.md).
    let scene = sorted_scene("cases/bench/xu2010-mesh-20rpm-settled.toml");
    let steps = 3000;
    let (reference, walls, shuffled, _) = split_run(&scene, 1, steps, None, false);
    assert!(
        shuffled,
        "the storage is out of id order: the Morton order is in use"
    );
    for ranks in [2, 3] {
        let (states, w, _, _) = split_run(&scene, ranks, steps, None, false);
        assert!(states == reference, "{ranks} ranks: the states' bits");
        assert_eq!(w, walls, "{ranks} ranks: the wall loads");
    }
    // A checkpoint mid-way, written on 3 ranks, resumed on 2: the storage order it holds is
    // the run's, so the resumed run sums in the same order.
    let (_, _, _, state) = split_run(&scene, 3, steps / 2, None, true);
    let state = state.expect("rank 0 gathered the checkpoint");
    let (resumed, w, _, _) = split_run(&scene, 2, steps - steps / 2, Some(&state), false);
    assert!(resumed == reference, "resumed on 2 ranks: the states' bits");
    assert_eq!(w, walls, "resumed on 2 ranks: the wall loads");
}
