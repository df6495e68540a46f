//! A bead that slides and rolls along a floor across every slab of a 4-rank decomposition
//! (src/engine/parallel/decomp.rs, issue 26) keeps its wall-contact history at each change of owner:
//! its trajectory keeps every bit of the undivided run's. Ranks are threads of this process.

mod common;

use common::*;
use tumble::api::parallel::{Decomposed, ThreadRanks};

const STEPS: usize = 30_000;
const SLIDER: u64 = 0;

/// The slider (id 0) at x = -0.3 m, moving at 2 m/s along x without spin, so that it slides
/// and friction spins it up; seven beads at rest on the floor at z = 0.1 m, spread along x,
/// set the slabs' cuts (count quantiles: x = -0.133, 0, 0.133 on 4 ranks). The case file is
/// also run under mpirun by .ci/mpi.
const CASE: &str = "tests/cases/crossing.toml";

#[test]
fn a_bead_crossing_every_slab_keeps_its_history_and_its_bits() {
    let scene = scene_from(CASE);
    let mut sim = scene.simulation().unwrap();
    sim.set_exact_wall_loads(true);
    (0..STEPS).for_each(|_| sim.step());
    let p = sim.particles();
    let expected: Vec<u64> = [p.position[0], p.velocity[0], p.angular_velocity[0]]
        .iter()
        .flat_map(|v| v.to_array().map(f64::to_bits))
        .collect();
    assert!(
        p.position[0].x > 0.15,
        "the slider must pass the last cut: {}",
        p.position[0].x
    );
    // Per rank: the steps at which it owned the slider, its final state where it owns it.
    let per_rank: Vec<(Vec<usize>, Option<Vec<u64>>)> = std::thread::scope(|s| {
        let handles: Vec<_> = ThreadRanks::group(4)
            .into_iter()
            .map(|comm| {
                let scene = &scene;
                s.spawn(move || {
                    let mut d = Decomposed::new(scene.simulation().unwrap(), comm).unwrap();
                    // Fixed cuts: the slider, one bead in eight, would rebalance them.
                    d.set_imbalance_limit(f64::INFINITY);
                    let owns = |d: &Decomposed<ThreadRanks>| {
                        let p = d.simulation().particles();
                        p.id.iter()
                            .position(|&id| id == SLIDER)
                            .is_some_and(|i| d.owns(i))
                    };
                    let mut owned_at = Vec::new();
                    for step in 0..STEPS {
                        d.step().unwrap();
                        if owns(&d) {
                            owned_at.push(step);
                        }
                    }
                    let p = d.simulation().particles();
                    let last = owns(&d).then(|| {
                        [p.position[0], p.velocity[0], p.angular_velocity[0]]
                            .iter()
                            .flat_map(|v| v.to_array().map(f64::to_bits))
                            .collect()
                    });
                    (owned_at, last)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    // Owned by ranks 0, 1, 2, 3 in turn, by exactly one at each step.
    let firsts: Vec<usize> = per_rank
        .iter()
        .map(|(at, _)| at.first().copied().unwrap_or(usize::MAX))
        .collect();
    assert!(
        firsts.windows(2).all(|w| w[0] < w[1]),
        "the slider's first step on each rank: {firsts:?}"
    );
    let total: usize = per_rank.iter().map(|(at, _)| at.len()).sum();
    assert_eq!(total, STEPS, "one owner at each step");
    let finals: Vec<&Vec<u64>> = per_rank.iter().filter_map(|(_, f)| f.as_ref()).collect();
    assert_eq!(finals.len(), 1);
    assert_eq!(
        finals[0], &expected,
        "the slider's final position, velocity and spin"
    );
}
