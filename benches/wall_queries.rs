//! Cost of one sphere-wall query: the validation drum's shell as a 180-segment mesh against the
//! analytic cylinder, for spheres touching the shell and for spheres in the interior.
//!
//!     cargo bench --bench wall_queries

use std::hint::black_box;
use std::time::Instant;
use tumble::Vec3;
use tumble::api::Motion;
use tumble::api::geometry::DrumSpec;
use tumble::api::rng::Rng;
use tumble::api::wall::{CylinderShell, MeshShape, NearTriangles, Shape, Wall, WallScratch};

fn time_queries(wall: &Wall, centres: &[Vec3], radius: f64, repeats: usize) -> (f64, usize) {
    let mut scratch = WallScratch::default();
    let mut hits = Vec::new();
    let mut found = 0;
    let start = Instant::now();
    for _ in 0..repeats {
        for c in centres {
            hits.clear();
            wall.contacts(black_box(*c), radius, &mut scratch, &mut hits);
            found += hits.len();
        }
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / (repeats * centres.len()) as f64;
    (ns, found / repeats)
}

/// Steady-state cost with each particle's cached nearby triangles (filled on the first pass).
fn time_cached(wall: &Wall, centres: &[Vec3], radius: f64, repeats: usize) -> f64 {
    let mut scratch = WallScratch::default();
    let mut hits = Vec::new();
    let mut caches = vec![NearTriangles::default(); centres.len()];
    for (c, cache) in centres.iter().zip(caches.iter_mut()) {
        wall.contacts_cached(*c, radius, cache, &mut scratch, &mut hits);
    }
    let start = Instant::now();
    for _ in 0..repeats {
        for (c, cache) in centres.iter().zip(caches.iter_mut()) {
            hits.clear();
            wall.contacts_cached(black_box(*c), radius, cache, &mut scratch, &mut hits);
        }
    }
    start.elapsed().as_secs_f64() * 1e9 / (repeats * centres.len()) as f64
}

fn main() {
    let (r_drum, r_bead) = (0.1205, 0.00507);
    let spec = DrumSpec {
        diameter: 2.0 * r_drum,
        length: 0.064,
        segments: 180,
        lifters: None,
    };
    let mesh = MeshShape::from_triangles(&spec.triangles(false).unwrap()).unwrap();
    let analytic = CylinderShell {
        centre: Vec3::ZERO,
        axis: Vec3::Z,
        radius: r_drum,
        half_length: 0.032,
    };
    let walls = [
        (
            "analytic cylinder",
            Wall::new("shell", Shape::Cylinder(analytic), 0, Motion::Fixed),
        ),
        (
            "mesh, 360 triangles",
            Wall::new("shell", Shape::Mesh(Box::new(mesh)), 0, Motion::Fixed),
        ),
    ];
    let mut rng = Rng::new(1);
    let mut at_radius = |lo: f64, hi: f64| -> Vec<Vec3> {
        (0..100_000)
            .map(|_| {
                let (r, a) = (rng.range(lo, hi), rng.range(0.0, std::f64::consts::TAU));
                Vec3::new(r * a.cos(), r * a.sin(), rng.range(-0.027, 0.027))
            })
            .collect()
    };
    let touching = at_radius(r_drum - r_bead + 1e-5, r_drum - r_bead + 1e-4);
    let interior = at_radius(0.0, r_drum - 2.0 * r_bead);
    println!(
        "{:<22} {:>22} {:>22}",
        "wall", "touching the shell", "interior (no contact)"
    );
    // An end cap (the fan of 178 thin triangles `tumble mesh drum --split` writes) and beads
    // touching it.
    let cap = MeshShape::from_triangles(&spec.cap(true).unwrap()).unwrap();
    let cap = Wall::new("front", Shape::Mesh(Box::new(cap)), 0, Motion::Fixed);
    let on_cap: Vec<Vec3> = touching
        .iter()
        .map(|c| {
            let inward = (r_drum - 2.0 * r_bead) / r_drum;
            Vec3::new(c.x * inward, c.y * inward, 0.032 - r_bead + 5e-5)
        })
        .collect();
    let (t_cap, n_cap) = time_queries(&cap, &on_cap, r_bead, 20);
    let c_cap = time_cached(&cap, &on_cap, r_bead, 20);
    println!(
        "{:<22} {:>14.1} ns/query, cached {:.1} ns/query   ({} contacts per 100000)",
        "mesh end cap, touching", t_cap, c_cap, n_cap
    );
    for (name, wall) in &walls {
        let (t_touch, n_touch) = time_queries(wall, &touching, r_bead, 20);
        let (t_inner, n_inner) = time_queries(wall, &interior, r_bead, 20);
        assert_eq!(n_inner, 0);
        println!(
            "{name:<22} {:>14.1} ns/query {:>14.1} ns/query   ({} contacts per 100000)",
            t_touch, t_inner, n_touch
        );
        if matches!(wall.shape, Shape::Mesh(_)) {
            let c_touch = time_cached(wall, &touching, r_bead, 20);
            let c_inner = time_cached(wall, &interior, r_bead, 20);
            println!(
                "{:<22} {:>14.1} ns/query {:>14.1} ns/query   (steady state)",
                "  cached triangles", c_touch, c_inner
            );
        }
    }
}
