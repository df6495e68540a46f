//! Adding and removing particles between steps (issue 7): ids stay stable, every remaining
//! contact history (pair and wall, mesh included) is kept bit for bit, and particles that do
//! not touch the change move exactly as if nothing had happened.

use std::collections::HashMap;
use std::path::Path;
use tumble::Vec3;
use tumble::api::EditError;
use tumble::api::Integrator;
use tumble::api::ParticleInit;
use tumble::api::Scene;
use tumble::api::Simulation;

/// The settled bed of the paper's mesh drum (1200 beads resting on the shell's triangles and
/// the end caps, thousands of lasting contacts), without the periodic reordering so that the
/// storage order changes only where a test changes it.
fn settled_bed(integrator: Integrator) -> Scene {
    let mut scene =
        tumble::api::load(Path::new("cases/bench/xu2010-mesh-20rpm-settled.toml")).unwrap();
    scene.neighbor.sort_interval = Some(0);
    scene.integrator = integrator;
    scene
}

/// Every stored tangential displacement keyed by particle ids (pairs from the smaller id,
/// wall contacts by id, wall and value), as bits.
fn histories_by_id(sim: &Simulation) -> HashMap<(u64, u64, i64), [u64; 3]> {
    let id = &sim.particles().id;
    let bits = |d: Vec3| d.to_array().map(f64::to_bits);
    let mut out = HashMap::new();
    for s in sim.stored_displacements() {
        let (key, value) = match (s.partner, s.wall) {
            (Some(j), None) if id[s.particle] < id[j] => {
                ((id[s.particle], id[j], -1), bits(s.displacement))
            }
            (Some(j), None) => ((id[j], id[s.particle], -1), bits(-s.displacement)),
            (None, Some(w)) => (
                (id[s.particle], w as u64, s.displacement.x.to_bits() as i64),
                bits(s.displacement),
            ),
            _ => unreachable!("a contact has a partner or a wall"),
        };
        assert!(out.insert(key, value).is_none());
    }
    out
}

/// Position and velocity bits of each particle by id.
fn state_by_id(sim: &Simulation) -> HashMap<u64, [u64; 6]> {
    let p = sim.particles();
    (0..p.len())
        .map(|i| {
            let (x, v) = (p.position[i].to_array(), p.velocity[i].to_array());
            let both: [f64; 6] = [x, v].concat().try_into().unwrap();
            (p.id[i], both.map(f64::to_bits))
        })
        .collect()
}

fn steps(sim: &mut Simulation, n: usize) {
    for _ in 0..n {
        sim.step();
    }
    sim.check_health().unwrap();
}

#[test]
fn removal_keeps_every_other_history_and_id() {
    for integrator in [Integrator::ForwardEuler, Integrator::VelocityVerlet] {
        let mut sim = settled_bed(integrator).simulation().unwrap();
        steps(&mut sim, 100);
        let before = histories_by_id(&sim);
        // Every seventh bead, spread through the bed and its wall contacts; the first ones
        // shift the storage slot of every bead after them.
        let doomed: Vec<u64> = sim.particles().id.iter().copied().step_by(7).collect();
        let n = sim.particles().len();
        sim.remove_particles(&doomed).unwrap();
        assert_eq!(sim.particles().len(), n - doomed.len());
        let gone = |id: u64| doomed.binary_search(&id).is_ok();
        let expected: HashMap<_, _> = before
            .into_iter()
            .filter(|(k, _)| !gone(k.0) && (k.2 != -1 || !gone(k.1)))
            .collect();
        let walls = expected.keys().filter(|k| k.2 != -1).count();
        assert!(
            walls > 300 && expected.len() - walls > 1000,
            "too few histories to test"
        );
        assert_eq!(histories_by_id(&sim), expected, "{integrator:?}");
        // The survivors keep their ids, in order; the bed goes on (with holes it will sag).
        let ids = &sim.particles().id;
        assert!(ids.iter().all(|&id| !gone(id)) && ids.windows(2).all(|w| w[0] < w[1]));
        steps(&mut sim, 200);
    }
}

#[test]
fn an_added_particle_changes_nothing_it_does_not_touch() {
    for integrator in [
        Integrator::ForwardEuler,
        Integrator::SymplecticEuler,
        Integrator::VelocityVerlet,
    ] {
        let scene = settled_bed(integrator);
        let (mut reference, mut edited) =
            (scene.simulation().unwrap(), scene.simulation().unwrap());
        steps(&mut reference, 100);
        steps(&mut edited, 100);
        let before = histories_by_id(&edited);
        // A bead at rest at the drum's axis, far above the bed: it falls freely for the next
        // 300 steps and touches nothing.
        let material = scene.particles[0].material;
        let radius = scene.particles[0].radius;
        let (x0, t0) = (Vec3::new(0.0, 0.0, 0.0), edited.time());
        let ids = edited
            .add_particles(&[ParticleInit {
                position: x0,
                velocity: Vec3::ZERO,
                angular_velocity: Vec3::ZERO,
                radius,
                material,
                tag: 7,
            }])
            .unwrap();
        assert_eq!(
            ids,
            vec![scene.particles.len() as u64],
            "the next unused id"
        );
        assert_eq!(histories_by_id(&edited), before, "{integrator:?}");
        steps(&mut reference, 300);
        steps(&mut edited, 300);
        // The bed, bit for bit: same pairs, same sums in the same order.
        let mut after = state_by_id(&edited);
        let new = after.remove(&ids[0]).unwrap();
        assert_eq!(after, state_by_id(&reference), "{integrator:?}");
        // The new bead in free fall: y = -g t^2 / 2 exactly for velocity Verlet (quadratic
        // motion is integrated exactly), within g dt t (the first-order schemes' lag) otherwise.
        let g = 9.81;
        let t = edited.time() - t0;
        let y = f64::from_bits(new[1]);
        let exact = -0.5 * g * t * t;
        let tolerance = match integrator {
            Integrator::VelocityVerlet => 1e-12,
            _ => g * edited.dt() * t,
        };
        assert!(
            (y - exact).abs() <= tolerance,
            "{integrator:?}: y = {y}, {exact}"
        );
        assert!(y < -0.5 * exact.abs(), "it fell");
    }
}

#[test]
fn bad_edits_change_nothing() {
    let scene = settled_bed(Integrator::VelocityVerlet);
    let mut sim = scene.simulation().unwrap();
    let n = sim.particles().len();
    let good = ParticleInit {
        position: Vec3::ZERO,
        velocity: Vec3::ZERO,
        angular_velocity: Vec3::ZERO,
        radius: scene.particles[0].radius,
        material: scene.particles[0].material,
        tag: 0,
    };
    let liner = scene
        .materials
        .iter()
        .position(|m| m.name != scene.materials[good.material as usize].name)
        .unwrap() as u16;
    let cases = [
        ParticleInit {
            material: liner,
            ..good
        },
        ParticleInit {
            radius: 0.0,
            ..good
        },
        ParticleInit {
            position: Vec3::new(f64::NAN, 0.0, 0.0),
            ..good
        },
        ParticleInit {
            position: Vec3::new(0.0, 10.0, 0.0),
            ..good
        },
    ];
    let errors: Vec<EditError> = cases
        .iter()
        .map(|c| sim.add_particles(&[good, *c]).unwrap_err())
        .collect();
    assert!(matches!(errors[0], EditError::UnknownMaterial { .. }));
    assert!(matches!(
        errors[1],
        EditError::Invalid { what: "radius", .. }
    ));
    assert!(matches!(
        errors[2],
        EditError::Invalid {
            what: "position",
            ..
        }
    ));
    assert!(matches!(errors[3], EditError::OutsideDomain { .. }));
    assert_eq!(
        sim.remove_particles(&[0, 99_999]),
        Err(EditError::UnknownId { id: 99_999 })
    );
    assert_eq!(sim.particles().len(), n, "nothing was added or removed");
    for e in &errors {
        assert!(e.to_string().contains("Fix:"), "{e}");
    }
}
