//! The layered fill reaches a dense bed (issue 23, item 3): 1800 monodisperse beads in the
//! validation drum, where random insertion placed 941.

mod common;
use common::*;
use tumble::Vec3;

/// Solid fraction inside the box `[lo, hi]`, counted on a point lattice of spacing `h`: the
/// share of lattice points inside some sphere. Written apart from the fill (and exact up to
/// the lattice's resolution: with `h` a tenth of the radius, well under 1% here).
fn solid_fraction_in_box(centres: &[Vec3], r: f64, lo: Vec3, hi: Vec3, h: f64) -> f64 {
    let n = ((hi - lo) / h).ceil();
    let (nx, ny, nz) = (n.x as usize, n.y as usize, n.z as usize);
    // Spheres by cell of edge 2r, for the lookup.
    let cell = 2.0 * r;
    let mut grid = std::collections::HashMap::<(i64, i64, i64), Vec<Vec3>>::new();
    for &c in centres {
        let k = (c / cell).floor();
        grid.entry((k.x as i64, k.y as i64, k.z as i64))
            .or_default()
            .push(c);
    }
    let mut inside = 0usize;
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                let p = lo + Vec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * h;
                let c = (p / cell).floor();
                let hit = (-1..=1).any(|dx| {
                    (-1..=1).any(|dy| {
                        (-1..=1).any(|dz| {
                            grid.get(&(c.x as i64 + dx, c.y as i64 + dy, c.z as i64 + dz))
                                .is_some_and(|l| l.iter().any(|&q| (q - p).length() < r))
                        })
                    })
                });
                inside += hit as usize;
            }
        }
    }
    inside as f64 / (nx * ny * nz) as f64
}

#[test]
fn a_layered_fill_of_the_validation_drum_settles_dense() {
    let scene = scene_from("tests/cases/dense-fill.toml");
    assert_eq!(scene.particles.len(), 1800, "every bead placed");
    assert!(
        scene.notes.iter().any(|n| n.contains("solid fraction")),
        "the reached solid fraction is reported: {:?}",
        scene.notes
    );
    let mut sim = scene.simulation().unwrap();
    sim.set_threads(2).unwrap();
    sim.with_threads(|sim| {
        for _ in 0..scene.steps() {
            sim.step();
        }
    });
    // Settled: kinetic energy below 1e-6 of the bed's potential energy scale m g D.
    let p = sim.particles();
    let scale = p.total_mass() * 9.81 * 0.241;
    assert!(
        p.kinetic_energy() < 1e-6 * scale,
        "still moving: {} J",
        p.kinetic_energy()
    );
    // The bed's core: the whole length between the end discs (their wall layering included),
    // two diameters from the shell at the bottom corners and below the free surface.
    let top = p.position.iter().map(|x| x.y).fold(f64::MIN, f64::max);
    let (lo, hi) = (
        Vec3::new(-0.05, -0.09, -0.032),
        Vec3::new(0.05, top - 0.03, 0.032),
    );
    assert!(hi.y - lo.y > 0.04, "bed top at {top}");
    let phi = solid_fraction_in_box(&p.position, 0.00507, lo, hi, 0.0005);
    eprintln!(
        "settled solid fraction {phi:.4} in y [{:.3}, {:.3}]",
        lo.y, hi.y
    );
    assert!(phi >= 0.55, "settled solid fraction {phi}");
}

/// A fill with a sieve table in a roomy box (solid fraction 0.1, so the random placement
/// rejects few and sizes alike). Returns the bed's radii.
fn sieve_bed(extra: &str, method: &str) -> Vec<f64> {
    let text = format!(
        "[simulation]\ndt = 1e-5\nduration = 0.001\ngravity = [0, -9.81, 0]\n\n\
         [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n{}{}\
         [[particles]]\nmaterial = \"ball\"\ncount = 3000\nmethod = \"{method}\"\n\
         region = {{ kind = \"box\", min = [0, 0, 0], max = [0.3, 0.3, 0.3] }}\n{extra}\n",
        material("ball", 1e7, 0.3, 2500.0),
        pair("ball", "ball", 0.5, 0.5)
    );
    scene(&text).particles.iter().map(|p| p.radius).collect()
}

#[test]
fn a_sieve_fill_matches_its_mass_fractions() {
    // Classes 4-6, 6-10, 10-14 mm by diameter with 30/50/20% of the mass. Each class's mass
    // fraction within 4 standard errors of the request (delta method for a ratio of sums).
    let want = [0.3, 0.5, 0.2];
    let edges = [0.002, 0.003, 0.005, 0.007];
    for method in ["random", "layers"] {
        let radii = sieve_bed(
            "radius_distribution = { kind = \"sieve\", sieve_diameters = [0.004, 0.006, 0.010, 0.014], mass_fractions = [0.3, 0.5, 0.2] }",
            method,
        );
        assert_eq!(radii.len(), 3000);
        let m = |r: f64| r * r * r;
        let total: f64 = radii.iter().map(|&r| m(r)).sum();
        for k in 0..3 {
            let inside = |r: f64| (edges[k]..edges[k + 1]).contains(&r);
            let f: f64 = radii
                .iter()
                .filter(|&&r| inside(r))
                .map(|&r| m(r))
                .sum::<f64>()
                / total;
            let var: f64 = radii
                .iter()
                .map(|&r| (m(r) * (inside(r) as u8 as f64 - f)).powi(2))
                .sum::<f64>()
                / (total * total);
            assert!(
                (f - want[k]).abs() <= 4.0 * var.sqrt(),
                "{method}, class {k}: {f:.4} +- {:.4}, requested {}",
                var.sqrt(),
                want[k]
            );
        }
    }
}

#[test]
fn bad_distributions_are_refused_with_the_key() {
    let text = |dist: &str| {
        format!(
            "[simulation]\ndt = 1e-5\nduration = 0.001\n\n\
             [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n{}{}\
             [[particles]]\nmaterial = \"ball\"\ncount = 10\n\
             region = {{ kind = \"box\", min = [0, 0, 0], max = [0.3, 0.3, 0.3] }}\n{dist}\n",
            material("ball", 1e7, 0.3, 2500.0),
            pair("ball", "ball", 0.5, 0.5)
        )
    };
    for (dist, key, says) in [
        (
            "radius_distribution = { kind = \"sieve\", sieve_diameters = [0.004, 0.006], mass_fractions = [30.0] }",
            "particles[0].radius_distribution.mass_fractions",
            "sum to 1",
        ),
        (
            "radius_distribution = { kind = \"normal\", mean_radius = 0.005, std_radius = 0.001, min_radius = 0.004, max_radius = 0.006 }",
            "particles[0].radius_distribution.by",
            "missing key",
        ),
        (
            "radius_distribution = { kind = \"log_normal\", by = \"mass\", median_radius = 0.005, geometric_std = 0.5, min_radius = 0.004, max_radius = 0.006 }",
            "particles[0].radius_distribution.geometric_std",
            "exceed 1",
        ),
        (
            "radius_distribution = { kind = \"normal\", by = \"number\", mean_radius = 0.05, std_radius = 0.001, min_radius = 0.004, max_radius = 0.006 }",
            "particles[0].radius_distribution",
            "of the distribution",
        ),
        (
            "radius = 0.005\nradius_distribution = { kind = \"sieve\", sieve_diameters = [0.004, 0.006], mass_fractions = [1.0] }",
            "particles[0]",
            "exactly one of",
        ),
    ] {
        let e = rejection(&text(dist));
        assert!(
            e.problems
                .iter()
                .any(|p| p.key == key && p.message.contains(says)),
            "{dist}: {e}"
        );
    }
}
