//! Mesh walls against the analytic answer (SPEC section 7, issue 3): one force per physical
//! contact on triangulated planes, edges, ridges, grooves and boxes.
//!
//! The meshes are written as binary STL (single precision) with dyadic coordinates, so the
//! triangulated surfaces are exactly the analytic ones.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use tumble::Vec3;
use tumble::api::rng::Rng;

use common::mesh_set::*;

/// Hertz static overlap `(m g / k_H)^(2/3)` of the sphere on the wall.
fn static_overlap() -> f64 {
    (mass() * G / k_hertz()).powf(2.0 / 3.0)
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("mesh")
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The square [-1, 1]^2 at z = 0 as an `n x n` grid, each cell split along a random diagonal
/// (or all the same way for `seed = None`).
fn grid(n: usize, seed: Option<u64>) -> Vec<[Vec3; 3]> {
    let mut rng = seed.map(Rng::new);
    let h = 2.0 / n as f64;
    let p = |i: usize, j: usize| Vec3::new(-1.0 + h * i as f64, -1.0 + h * j as f64, 0.0);
    let mut t = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            let flip = rng.as_mut().is_some_and(|r| r.uniform() < 0.5);
            if flip {
                t.push([a, b, d]);
                t.push([b, c, d]);
            } else {
                t.push([a, b, c]);
                t.push([a, c, d]);
            }
        }
    }
    t
}

/// A case with one sphere and the given walls (TOML `[[wall]]` tables), gravity along `g`.
fn one_sphere(
    walls: &str,
    position: Vec3,
    velocity: Vec3,
    mu: f64,
    g: Vec3,
    dt: f64,
    tangential: &str,
) -> String {
    format!(
        "[simulation]\ndt = {dt:e}\nduration = 10\ngravity = {:?}\nallow_initial_overlap = true\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"{tangential}\"\ndamping = \"exact\"\nclip_tensile = false\n\n{}{}{}\
         {walls}\n\
         [[particles]]\nmaterial = \"ball\"\nradius = {R}\npositions = [{:?}]\nvelocities = [{:?}]\n",
        g.to_array(),
        material("ball", E, NU, RHO),
        material("wall", E_WALL, NU, 1000.0),
        pair("ball", "wall", mu, 0.5),
        position.to_array(),
        velocity.to_array(),
    )
}

fn mesh_wall(name: &str, file: &str) -> String {
    format!(
        "[[wall]]\nname = \"{name}\"\nkind = \"mesh\"\nmaterial = \"wall\"\nfile = \"{file}\"\n\n"
    )
}

fn plane_wall(name: &str, point: Vec3, normal: Vec3) -> String {
    format!(
        "[[wall]]\nname = \"{name}\"\nkind = \"plane\"\nmaterial = \"wall\"\npoint = {:?}\nnormal = {:?}\n\n",
        point.to_array(),
        normal.to_array()
    )
}

/// Vertices of a triangulation with exactly `k` incident triangles, away from the border.
fn vertices_with(triangles: &[[Vec3; 3]], k: usize) -> Vec<Vec3> {
    let mut count: std::collections::HashMap<[u64; 3], (Vec3, usize)> = Default::default();
    for t in triangles {
        for v in t {
            count
                .entry(v.to_array().map(f64::to_bits))
                .or_insert((*v, 0))
                .1 += 1;
        }
    }
    let mut out: Vec<Vec3> = count
        .values()
        .filter(|(v, n)| *n == k && v.x.abs() < 0.6 && v.y.abs() < 0.6)
        .map(|(v, _)| *v)
        .collect();
    out.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    out
}

#[test]
fn a_resting_sphere_has_one_contact_on_any_triangulation_and_feature() {
    // Issue 3: on 2, 8 and 200 triangles, above a face, a shared edge and vertices of 4 and 6
    // triangles: one contact, the floor carries m g, the overlap is the Hertz static overlap to
    // 1e-9 (released touching, the e = 0.5 contact rings down by a factor e^-100 in 3 s).
    let dir = scratch("resting");
    let overlap = static_overlap();
    assert!((overlap / 5.10358e-4 - 1.0).abs() < 1e-5, "reference value");
    let meshes = [
        ("two", grid(1, None)),
        ("eight", grid(2, None)),
        ("random", grid(10, Some(7))),
    ];
    for (name, triangles) in &meshes {
        let file = stl(&dir, &format!("{name}.stl"), triangles);
        let mut spots = vec![
            ("face", Vec3::new(0.13, -0.31, 0.0)),
            ("diagonal edge", Vec3::new(0.0, 0.0, 0.0)),
        ];
        if *name == "two" {
            spots[1] = ("diagonal edge", Vec3::new(0.25, 0.25, 0.0));
        }
        if *name == "random" {
            spots[1] = ("grid edge", Vec3::new(0.2, 0.3, 0.0));
            for k in [4, 6] {
                let v = vertices_with(triangles, k);
                assert!(
                    !v.is_empty(),
                    "the random grid has a vertex of {k} triangles"
                );
                spots.push((if k == 4 { "vertex of 4" } else { "vertex of 6" }, v[0]));
            }
        }
        for (what, at) in spots {
            let text = one_sphere(
                &mesh_wall("floor", &file),
                at + Vec3::Z * R,
                Vec3::ZERO,
                0.5,
                Vec3::new(0.0, 0.0, -G),
                1e-4,
                "ddt",
            );
            let mut max_contacts = 0;
            let sim = run(&text, 30_000, |s| {
                max_contacts = max_contacts.max(s.contact_stats().particle_wall)
            });
            assert_eq!(max_contacts, 1, "{name}, {what}");
            let got = R - sim.particles().position[0].z;
            assert!(
                (got / overlap - 1.0).abs() < 1e-9,
                "{name}, {what}: overlap {got} vs {overlap}"
            );
            let load = sim.wall_loads()[0].force;
            assert!(
                (load.z / -(mass() * G) - 1.0).abs() < 1e-9,
                "{name}, {what}: load {load:?}"
            );
        }
    }
}

#[test]
fn sliding_and_rolling_across_triangles_match_the_analytic_plane() {
    // The sphere starts at its static overlap and crosses a random 200-triangle grid
    // (0.1 m cells, 800 triangles) diagonally, through edges and vertices. Frictionless it
    // slides; with mu = 0.3 it slides,
    // then rolls, carrying its tangential history from triangle to triangle. Both runs must
    // follow the analytic plane's trajectory to 1e-9 and keep the normal force at m g to 1e-9.
    let dir = scratch("sliding");
    let file = stl(&dir, "floor.stl", &grid(20, Some(11)));
    let start = Vec3::new(-0.7, -0.6, R - static_overlap());
    for (mu, speed) in [(0.0, 1.0), (0.3, 0.5), (0.3, 0.1)] {
        let v = Vec3::new(0.8, 0.6, 0.0) * speed;
        // About 1.2 m of travel at the launch speed (the plate is 2 m wide), at most 3 s.
        let steps = ((1.2 / speed / 1e-4) as usize).min(30_000);
        let mesh = one_sphere(
            &mesh_wall("floor", &file),
            start,
            v,
            mu,
            Vec3::new(0.0, 0.0, -G),
            1e-4,
            "ddt",
        );
        let plane = one_sphere(
            &plane_wall("floor", Vec3::ZERO, Vec3::Z),
            start,
            v,
            mu,
            Vec3::new(0.0, 0.0, -G),
            1e-4,
            "ddt",
        );
        let weight = mass() * G;
        let mut worst_fn: f64 = 0.0;
        let mut trajectory = Vec::new();
        let m = run(&mesh, steps, |s| {
            worst_fn = worst_fn.max((s.wall_loads()[0].force.z / -weight - 1.0).abs());
            trajectory.push(s.particles().position[0]);
        });
        let mut k = 0;
        let mut worst_x: f64 = 0.0;
        let p = run(&plane, steps, |s| {
            worst_x = worst_x.max((s.particles().position[0] - trajectory[k]).length());
            k += 1;
        });
        let travelled = (m.particles().position[0] - start).length();
        assert!(
            travelled > 0.2,
            "mu {mu}: the sphere must cross many triangles ({travelled} m)"
        );
        assert!(
            worst_fn < 1e-9,
            "mu {mu}, {speed} m/s: normal force off by {worst_fn}"
        );
        assert!(
            worst_x < 1e-9 * travelled,
            "mu {mu}, {speed} m/s: trajectories differ by {worst_x} m"
        );
        let (wm, wp) = (
            m.particles().angular_velocity[0],
            p.particles().angular_velocity[0],
        );
        assert!(
            (wm - wp).length() <= 1e-9 * wp.length().max(1e-12),
            "spin {wm} vs {wp}"
        );
    }
}

#[test]
fn rolling_down_a_triangulated_incline_at_five_sevenths_g_sin() {
    // The 20-degree incline is the random grid with gravity tilted; the sphere rolls across
    // dozens of triangles. a = 5/7 g sin(20 deg) within 0.5% (least-squares fit of x(t) over
    // 0.5 s, which averages the tangential spring's oscillation).
    let dir = scratch("incline");
    let file = stl(&dir, "incline.stl", &grid(20, Some(5)));
    let theta = 20f64.to_radians();
    let g = Vec3::new(G * theta.sin(), 0.0, -G * theta.cos());
    let m = mass();
    let e_star = 1.0 / ((1.0 - NU * NU) / E + (1.0 - NU * NU) / E_WALL);
    let overlap = (m * G * theta.cos() / (4.0 / 3.0 * e_star * R.sqrt())).powf(2.0 / 3.0);
    let text = one_sphere(
        &mesh_wall("incline", &file),
        Vec3::new(-0.9, 0.1, R - overlap),
        Vec3::ZERO,
        0.5,
        g,
        1e-4,
        "ddt",
    );
    let mut samples = Vec::new();
    let mut contacts_seen = std::collections::BTreeSet::new();
    let sim = run(&text, 7_000, |s| {
        if s.steps() > 1000 {
            samples.push((s.time(), s.particles().position[0].x));
        }
        let x = s.particles().position[0];
        contacts_seen.insert(((x.x * 10.0).floor() as i64, (x.y * 10.0).floor() as i64));
    });
    let n = samples.len() as f64;
    let t_mean = samples.iter().map(|s| s.0).sum::<f64>() / n;
    // Fit x = c0 + c1 (t - tm) + c2 (t - tm)^2 with centred time (well conditioned).
    let (mut s2, mut s3, mut s4, mut sx, mut s1x, mut s2x) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for &(t, x) in &samples {
        let u = t - t_mean;
        s2 += u * u;
        s3 += u * u * u;
        s4 += u * u * u * u;
        sx += x;
        s1x += u * x;
        s2x += u * u * x;
    }
    // Normal equations with sum(u) = 0.
    let a = [[n, 0.0, s2], [0.0, s2, s3], [s2, s3, s4]];
    let b = [sx, s1x, s2x];
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let mut a2 = a;
    for row in 0..3 {
        a2[row][2] = b[row];
    }
    let acc = 2.0 * det(a2) / det(a);
    let expected = 5.0 / 7.0 * G * theta.sin();
    assert!(
        (acc / expected - 1.0).abs() < 5e-3,
        "a = {acc}, expected {expected}"
    );
    assert!(
        sim.particles().position[0].x > -0.4,
        "rolled across the grid"
    );
    assert!(contacts_seen.len() >= 5, "crossed many cells");
}

/// A drop from `height` above the contact, measured until the sphere leaves the wall.
fn drop_measure(text: &str) -> (f64, f64, f64, usize) {
    let mut sim = scene(text).simulation().unwrap();
    let v0 = sim.particles().velocity[0].length();
    let (mut touching, mut t_in, mut t_out, mut f_max, mut max_contacts) =
        (false, 0.0, 0.0, 0.0f64, 0usize);
    for _ in 0..200_000 {
        sim.step();
        let c = sim.contact_stats().particle_wall;
        max_contacts = max_contacts.max(c);
        let f: f64 = sim.wall_loads().iter().map(|l| l.force.length()).sum();
        f_max = f_max.max(f);
        if c > 0 && !touching {
            touching = true;
            t_in = sim.time();
        }
        if c == 0 && touching {
            t_out = sim.time();
            break;
        }
    }
    let e = sim.particles().velocity[0].length() / v0;
    (e, t_out - t_in, f_max, max_contacts)
}

#[test]
fn drops_onto_shared_edges_and_vertices_bounce_like_the_plane() {
    // Without gravity a sphere hits the plane at 0.5 m/s, on a shared edge or a shared vertex
    // of coplanar triangles: restitution, contact time and peak force equal the analytic
    // plane's to 1e-9 (same contact geometry, so only round-off differs).
    let dir = scratch("drops");
    let triangles = grid(4, None);
    let file = stl(&dir, "floor.stl", &triangles);
    let v = Vec3::new(0.0, 0.0, -0.5);
    let mut hits = vec![("shared edge", Vec3::new(0.25, 0.0, 0.0))];
    hits.push(("shared vertex", vertices_with(&triangles, 6)[0]));
    hits.push(("diagonal", Vec3::new(0.25, 0.25, 0.0)));
    for (what, at) in hits {
        let start = at + Vec3::Z * (R + 1e-4);
        let mesh = one_sphere(
            &mesh_wall("floor", &file),
            start,
            v,
            0.3,
            Vec3::ZERO,
            2e-5,
            "ddt",
        );
        let plane = one_sphere(
            &plane_wall("floor", Vec3::ZERO, Vec3::Z),
            start,
            v,
            0.3,
            Vec3::ZERO,
            2e-5,
            "ddt",
        );
        let (em, tm, fm, cm) = drop_measure(&mesh);
        let (ep, tp, fp, _) = drop_measure(&plane);
        assert_eq!(cm, 1, "{what}: one contact");
        assert!(
            (em / ep - 1.0).abs() < 1e-9 && (em - 0.5).abs() < 1e-2,
            "{what}: e {em} vs {ep}"
        );
        assert!((tm - tp).abs() < 1e-9, "{what}: contact time {tm} vs {tp}");
        assert!(
            (fm / fp - 1.0).abs() < 1e-9,
            "{what}: peak force {fm} vs {fp}"
        );
    }
}

/// Two faces meeting at x = 0 along the y axis with outward normals `n1` and `n2` (a roof for
/// a convex ridge, a V for a concave groove).
fn two_faces(slope: f64, concave: bool) -> Vec<[Vec3; 3]> {
    // z = -slope |x| (ridge at the top) or z = +slope |x| (groove at the bottom).
    let s = if concave { slope } else { -slope };
    let (l, r) = (-1.0, 1.0);
    let p = |x: f64, y: f64| Vec3::new(x, y, s * x.abs());
    vec![
        [p(l, -1.0), p(0.0, -1.0), p(0.0, 1.0)],
        [p(l, -1.0), p(0.0, 1.0), p(l, 1.0)],
        [p(0.0, -1.0), p(r, -1.0), p(r, 1.0)],
        [p(0.0, -1.0), p(r, 1.0), p(0.0, 1.0)],
    ]
}

#[test]
fn a_drop_onto_a_convex_ridge_makes_one_edge_contact() {
    // A 90-degree roof (faces at +-45 degrees): the sphere falls onto the ridge line. One
    // contact, with the normal from the edge (vertical), and the force not doubled: the impact
    // equals the analytic plane's (an edge contact has R* = R, like the plane) to 1e-9.
    let dir = scratch("ridge");
    let file = stl(&dir, "ridge.stl", &two_faces(1.0, false));
    let v = Vec3::new(0.0, 0.0, -0.5);
    let start = Vec3::new(0.0, 0.1, R + 1e-4);
    let mesh = one_sphere(
        &mesh_wall("ridge", &file),
        start,
        v,
        0.0,
        Vec3::ZERO,
        2e-5,
        "ddt",
    );
    let plane = one_sphere(
        &plane_wall("floor", Vec3::ZERO, Vec3::Z),
        start,
        v,
        0.0,
        Vec3::ZERO,
        2e-5,
        "ddt",
    );
    let (em, tm, fm, cm) = drop_measure(&mesh);
    let (ep, tp, fp, _) = drop_measure(&plane);
    assert_eq!(cm, 1);
    assert!(
        (em / ep - 1.0).abs() < 1e-9 && (tm - tp).abs() < 1e-9 && (fm / fp - 1.0).abs() < 1e-9,
        "{em} {ep} {tm} {tp} {fm} {fp}"
    );
}

#[test]
fn a_sphere_in_a_concave_groove_has_two_contacts_of_m_g_over_root_two() {
    // A 90-degree V (faces at +-45 degrees) as one mesh wall: two contacts, each carrying
    // m g / sqrt(2) (chung_ooi.toml M5: 75.5467 N), and the sphere sits where it sits between
    // two analytic planes at +-45 degrees.
    let dir = scratch("groove");
    let file = stl(&dir, "groove.stl", &two_faces(1.0, true));
    let h = 2f64.sqrt() / 2.0;
    let start = Vec3::new(0.0, 0.0, R * 2f64.sqrt());
    // Frictionless: with friction the split of the weight between the faces is statically
    // indeterminate.
    let mesh = one_sphere(
        &mesh_wall("groove", &file),
        start,
        Vec3::ZERO,
        0.0,
        Vec3::new(0.0, 0.0, -G),
        1e-4,
        "ddt",
    );
    let planes = one_sphere(
        &(plane_wall("left", Vec3::ZERO, Vec3::new(h, 0.0, h))
            + &plane_wall("right", Vec3::ZERO, Vec3::new(-h, 0.0, h))),
        start,
        Vec3::ZERO,
        0.0,
        Vec3::new(0.0, 0.0, -G),
        1e-4,
        "ddt",
    );
    let m = run(&mesh, 30_000, |_| {});
    let p = run(&planes, 30_000, |_| {});
    assert_eq!(m.contact_stats().particle_wall, 2);
    let each = mass() * G / 2f64.sqrt();
    assert!((each / 75.5467 - 1.0).abs() < 1e-5, "reference value");
    for l in p.wall_loads() {
        assert!(
            (l.force.length() / each - 1.0).abs() < 1e-9,
            "plane carries {:?}",
            l.force
        );
    }
    let total = m.wall_loads()[0].force;
    assert!((total.z / -(mass() * G) - 1.0).abs() < 1e-9 && total.x.abs() < 1e-9 * each);
    let (xm, xp) = (m.particles().position[0], p.particles().position[0]);
    assert!((xm - xp).length() < 1e-12, "{xm} vs {xp}");
}

/// The faces of the box [-0.5, 0.5]^3, outward.
fn box_mesh() -> Vec<[Vec3; 3]> {
    let mut t = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |a: f64, b: f64| {
                let mut p = [0.0; 3];
                p[axis] = 0.5 * sign;
                p[u] = a;
                p[v] = b;
                Vec3::from_array(p)
            };
            let (p00, p10, p11, p01) = (
                corner(-0.5, -0.5),
                corner(0.5, -0.5),
                corner(0.5, 0.5),
                corner(-0.5, 0.5),
            );
            if sign > 0.0 {
                t.push([p00, p10, p11]);
                t.push([p00, p11, p01]);
            } else {
                t.push([p00, p11, p10]);
                t.push([p00, p01, p11]);
            }
        }
    }
    t
}

#[test]
fn a_closed_mesh_box_bounces_a_sphere_like_six_analytic_planes() {
    // A frictional sphere thrown across the box bounces off floor, walls and corners for 1 s:
    // the mesh box (12 triangles, closed) and six planes give the same sequence of bounces,
    // position for position to 1e-9 m.
    let dir = scratch("box");
    let triangles = box_mesh();
    let info = tumble::api::wall::MeshShape::from_triangles(&triangles).unwrap();
    assert!(info.info().closed() && info.info().consistently_oriented());
    let file = stl(&dir, "box.stl", &triangles);
    let start = Vec3::new(-0.2, 0.1, 0.3);
    let v = Vec3::new(2.0, 1.3, -0.7);
    let mut planes = String::new();
    for (k, n) in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z]
        .iter()
        .enumerate()
    {
        planes += &plane_wall(&format!("p{k}"), -0.5 * *n, *n);
    }
    let g = Vec3::new(0.0, 0.0, -G);
    // Stiffer than the other tests' walls would make no difference; the sphere is R = 0.1.
    let mesh = one_sphere(&mesh_wall("box", &file), start, v, 0.3, g, 2e-5, "ddt");
    let analytic = one_sphere(&planes, start, v, 0.3, g, 2e-5, "ddt");
    let mut path = Vec::new();
    let mut bounces = 0;
    let mut touching = false;
    run(&mesh, 50_000, |s| {
        path.push(s.particles().position[0]);
        let c = s.contact_stats().particle_wall > 0;
        if c && !touching {
            bounces += 1;
        }
        touching = c;
    });
    assert!(bounces >= 5, "{bounces} bounces");
    let mut k = 0;
    let mut worst: f64 = 0.0;
    run(&analytic, 50_000, |s| {
        worst = worst.max((s.particles().position[0] - path[k]).length());
        k += 1;
    });
    assert!(worst < 1e-9, "the bounce sequences differ by {worst} m");
}
