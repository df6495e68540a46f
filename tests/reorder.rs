//! Reordering the particles in memory (issue 5) must not change the physics: every contact
//! history follows its particles (reversed when the pair's owner changes), and the trajectory
//! goes on as if nothing happened, to the round-off of summing forces in another order.

use std::collections::HashMap;
use std::path::Path;
use tumble::Vec3;
use tumble::api::Simulation;

/// Every stored tangential displacement keyed by particle ids: pairs as (smaller id, larger
/// id, -1) seen from the smaller id, wall contacts as (id, wall, displacement bits).
fn histories_by_id(sim: &Simulation) -> HashMap<(u64, u64, i64), [u64; 3]> {
    let id = &sim.particles().id;
    let bits = |d: Vec3| d.to_array().map(f64::to_bits);
    let mut out = HashMap::new();
    for s in sim.stored_displacements() {
        let key_value = match (s.partner, s.wall) {
            (Some(j), None) => {
                let (a, b) = (id[s.particle], id[j]);
                if a < b {
                    ((a, b, -1), bits(s.displacement))
                } else {
                    ((b, a, -1), bits(-s.displacement))
                }
            }
            (None, Some(w)) => {
                // A particle can touch a wall at several points: tell them apart by value.
                let key = (id[s.particle], w as u64, s.displacement.x.to_bits() as i64);
                (key, bits(s.displacement))
            }
            _ => unreachable!("a contact has a partner or a wall"),
        };
        assert!(out.insert(key_value.0, key_value.1).is_none());
    }
    out
}

/// Position of each particle by id.
fn positions_by_id(sim: &Simulation) -> HashMap<u64, Vec3> {
    let p = sim.particles();
    p.id.iter()
        .copied()
        .zip(p.position.iter().copied())
        .collect()
}

#[test]
fn histories_and_trajectories_follow_the_particles() {
    // The settled bed of the paper's drum in its mesh version: thousands of lasting contacts
    // with the beads, the shell's triangles and the end caps.
    let mut scene =
        tumble::api::load(Path::new("cases/bench/xu2010-mesh-20rpm-settled.toml")).unwrap();
    scene.neighbor.sort_interval = Some(0);
    let run = || {
        let mut sim = scene.simulation().unwrap();
        for _ in 0..100 {
            sim.step();
        }
        sim
    };
    let (mut kept, mut sorted) = (run(), run());
    let before = histories_by_id(&sorted);
    let walls = before.keys().filter(|k| k.2 != -1).count();
    assert!(
        before.len() - walls > 2000 && walls > 300,
        "live histories: {} pairs, {walls} wall contacts",
        before.len() - walls
    );
    sorted.sort_particles();
    let ids = &sorted.particles().id;
    let moved = ids.iter().enumerate().filter(|&(k, &id)| id != k as u64);
    assert!(moved.count() > ids.len() / 2, "the order must change");
    // Exactly the same histories, bit for bit, on the same particles.
    assert_eq!(histories_by_id(&sorted), before);
    // And the same motion after. A lost or wrongly signed history changes a tangential force
    // by up to mu F_n (many bead weights deep in the bed), moving a bead by more than
    // (mu g) t^2 / 2 ~ 1e-7 m in 1000 steps of 1 us; summing forces in another order changes
    // them by ~1e-16 relative, which grows to far below the 1e-12 m tolerance.
    for _ in 0..1000 {
        kept.step();
        sorted.step();
    }
    let (a, b) = (positions_by_id(&kept), positions_by_id(&sorted));
    let worst = a
        .iter()
        .map(|(id, x)| (*x - b[id]).length())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "largest position difference {worst:e} m");
    eprintln!("largest position difference after 1000 steps: {worst:e} m");
    let (fa, fb) = (kept.wall_loads()[0].force, sorted.wall_loads()[0].force);
    assert!((fa - fb).length() < 1e-9 * fa.length(), "shell load");
}
