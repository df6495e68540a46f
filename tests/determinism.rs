//! Bit-identical results at any thread count (issue 5): forces are computed into per-pair slots
//! and per-chunk wall buffers, then summed in a fixed order, so the threads only change who does
//! the work, never the arithmetic. (The pair kernel splits its first pass into two tasks per
//! thread and gathers inside a task where it can: five threads make ten tasks, with particles
//! left over at every task boundary.)

mod common;
use common::*;
use std::path::Path;
use tumble::api::PARALLEL_MIN_PARTICLES;
use tumble::api::geometry::{DrumSpec, LifterProfile, Lifters};

#[test]
fn one_two_and_five_threads_give_the_same_bits() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("determinism");
    std::fs::create_dir_all(&dir).unwrap();
    // A lifter drum as a mesh (so mesh walls run in chunks too) plus analytic end caps.
    let spec = DrumSpec {
        diameter: 0.2,
        length: 0.05,
        segments: 120,
        lifters: Some(Lifters {
            count: 6,
            height: 0.01,
            width: 0.01,
            profile: LifterProfile::Rectangle,
        }),
    };
    let stl = dir.join("drum.stl");
    tumble::api::wall::stl::write(&stl, &spec.triangles(false).unwrap()).unwrap();
    let rotation = "rotation = { rpm = 60, axis = [0, 0, 1], axis_point = [0, 0, 0] }";
    // Two interleaved groups moving against each other, so contacts start at once.
    let count = PARALLEL_MIN_PARTICLES.max(2_500);
    let text = format!(
        "[simulation]\ndt = 5e-6\nduration = 1\nseed = 8\ndomain = {{ min = [-0.2, -0.2, -0.1], max = [0.2, 0.2, 0.1] }}\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n{}{}{}{}\
         [[wall]]\nname = \"shell\"\nkind = \"mesh\"\nmaterial = \"liner\"\nfile = \"{}\"\n{rotation}\n\n\
         [[wall]]\nname = \"back\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, -0.025]\nnormal = [0, 0, 1]\nradius = 0.1\n{rotation}\n\n\
         [[wall]]\nname = \"front\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, 0.025]\nnormal = [0, 0, -1]\nradius = 0.1\n{rotation}\n\n\
         [[particles]]\nmaterial = \"b\"\ncount = {count}\nradius_range = [0.0015, 0.0025]\nvelocity = [0.5, 0.2, 0]\n\
         region = {{ kind = \"cylinder\", centre = [0, 0, 0], axis = [0, 0, 1], radius = 0.088, length = 0.048 }}\n\n\
         [[particles]]\nmaterial = \"b\"\ncount = {count}\nradius_range = [0.0015, 0.0025]\nvelocity = [-0.5, -0.2, 0]\n\
         region = {{ kind = \"cylinder\", centre = [0, 0, 0], axis = [0, 0, 1], radius = 0.088, length = 0.048 }}\n",
        material("b", 5e7, 0.25, 2500.0),
        material("liner", 2e8, 0.3, 1000.0),
        pair("b", "b", 0.3, 0.8),
        pair("b", "liner", 0.6, 0.7),
        stl.display()
    );
    let scene = scene(&text);
    let run = |threads: usize| {
        let mut sim = scene.simulation().unwrap();
        sim.set_threads(threads).unwrap();
        assert_eq!(sim.threads(), threads);
        let (mut pp, mut pw) = (0, 0);
        for _ in 0..3000 {
            sim.step();
            pp += sim.contact_stats().particle_particle;
            pw += sim.contact_stats().particle_wall;
        }
        (sim, pp, pw)
    };
    let ((one, pp, pw), (two, _, _), (five, _, _)) = (run(1), run(2), run(5));
    assert!(
        one.particles().len() >= PARALLEL_MIN_PARTICLES,
        "big enough to run in parallel"
    );
    assert!(
        pp > 100_000 && pw > 1_000,
        "contacts over the run: {pp} particle-particle, {pw} wall"
    );
    for other in [&two, &five] {
        let (a, b) = (one.particles(), other.particles());
        let threads = other.threads();
        for i in 0..a.len() {
            assert_eq!(
                a.position[i], b.position[i],
                "particle {i}, {threads} threads"
            );
            assert_eq!(
                a.velocity[i], b.velocity[i],
                "particle {i}, {threads} threads"
            );
            assert_eq!(
                a.angular_velocity[i], b.angular_velocity[i],
                "particle {i}, {threads} threads"
            );
        }
        assert_eq!(one.wall_loads(), other.wall_loads());
        assert_eq!(one.contact_stats(), other.contact_stats());
    }
}
