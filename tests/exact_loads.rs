//! Wall loads summed exactly (issue 26, docs/parallel.md): each wall's load is the correctly
//! rounded sum of its contacts' reactions, whatever the storage order of the particles.

mod common;

use common::fsum;
use std::path::Path;
use tumble::api::Simulation;

fn mesh_drum(exact: bool) -> Simulation {
    let mut scene =
        tumble::api::load(Path::new("cases/bench/xu2010-mesh-20rpm-settled.toml")).unwrap();
    scene.neighbor.sort_interval = Some(0);
    let mut sim = scene.simulation().unwrap();
    sim.set_exact_wall_loads(exact);
    sim.set_contact_records(true);
    for _ in 0..20 {
        sim.step();
    }
    sim
}

/// Per wall, the reaction -F of each contact, component by component.
fn reactions(sim: &Simulation) -> Vec<[Vec<f64>; 3]> {
    let mut out = vec![[Vec::new(), Vec::new(), Vec::new()]; sim.walls().len()];
    assert!(sim.wall_contacts(|c| {
        for (k, terms) in out[c.wall].iter_mut().enumerate() {
            terms.push(-c.force[k]);
        }
    }));
    out
}

#[test]
fn each_wall_force_is_the_correctly_rounded_sum_of_its_reactions() {
    let sim = mesh_drum(true);
    let per_wall = reactions(&sim);
    let touched = per_wall.iter().filter(|t| t[0].len() > 100).count();
    assert!(
        touched >= 2,
        "the shell and a cap carry hundreds of contacts"
    );
    for (w, terms) in per_wall.iter().enumerate() {
        let load = sim.wall_loads()[w].force;
        for k in 0..3 {
            assert_eq!(
                load[k].to_bits(),
                fsum(&terms[k]).to_bits(),
                "wall {w}, axis {k}"
            );
        }
    }
}

#[test]
fn exact_loads_do_not_depend_on_the_storage_order() {
    // The step after a reordering evaluates every wall contact from the same particle states
    // and histories (they follow the particles bit for bit, tests/reorder.rs), but books them
    // in other chunks.
    let (mut kept, mut sorted) = (mesh_drum(true), mesh_drum(true));
    sorted.sort_particles();
    kept.step();
    sorted.step();
    let bits = |s: &Simulation| -> Vec<[u64; 6]> {
        let loads = s.wall_loads().iter();
        loads
            .map(|l| {
                let (f, m) = (l.force.to_array(), l.moment.to_array());
                [f[0], f[1], f[2], m[0], m[1], m[2]].map(f64::to_bits)
            })
            .collect()
    };
    assert_eq!(bits(&kept), bits(&sorted));
}
