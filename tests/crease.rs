//! Shallow creases on mesh walls (issue 24, item 5): a sphere in a V-groove of 2 to 20
//! degrees against two analytic planes, and at the facets and vertices of polygonal shells of
//! 180 to 18 segments against the analytic cylinder.
//!
//! The expected values come from the crease rule written out here again, apart from
//! `src/engine/wall/zones.rs` and `src/engine/wall/mesh.rs`: a face contact of overlap `dn` presses on a
//! disc of radius `a = sqrt(R dn)` (the Hertz contact radius) about its contact point, and
//! bears the fraction of its loads that the disc has on its own side of a concave crease line
//! `u` away: all of it for `u >= a`, otherwise the disc less the circular segment beyond the
//! line, `1 - (a^2 acos(u/a) - u sqrt(a^2 - u^2)) / (pi a^2)`. A frictionless sphere at rest
//! on two faces whose normals lean `h = theta/2` either side of the vertical touches each at
//! `u = (R - dn) tan h` from the crease, so `2 w k_H dn^1.5 cos h = m g`, solved below by
//! bisection.

mod common;
use common::*;
use tumble::Vec3;

// The mesh-contact set of chung_ooi.toml, as tests/mesh.rs.
use common::mesh_set::*;

const ANGLES: [f64; 5] = [2.0, 4.0, 8.0, 12.0, 20.0];

fn weight(g: f64) -> f64 {
    mass() * g
}

/// The fraction of a contact of overlap `dn` whose point lies `u` from a concave crease.
fn share(dn: f64, u: f64) -> f64 {
    let a = (R * dn).sqrt();
    if u >= a {
        return 1.0;
    }
    let beyond = a * a * (u / a).acos() - u * (a * a - u * u).sqrt();
    1.0 - beyond / (std::f64::consts::PI * a * a)
}

/// The overlap of each face of a symmetric crease whose faces' normals make `half` (radians)
/// with the load, at rest under `load`.
fn crease_overlap(half: f64, load: f64) -> f64 {
    let force =
        |dn: f64| 2.0 * share(dn, (R - dn) * half.tan()) * k_hertz() * dn.powf(1.5) * half.cos();
    let (mut lo, mut hi) = (0.0, 0.1 * R);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if force(mid) < load {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// One sphere at `position` among `walls`, gravity `g` along -z, frictionless, e = 0.5.
fn one_sphere(walls: &str, position: Vec3, g: f64) -> String {
    format!(
        "[simulation]\ndt = 1e-4\nduration = 10\ngravity = [0, 0, {}]\nallow_initial_overlap = true\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\ndamping = \"exact\"\nclip_tensile = false\n\n{}{}{}\
         {walls}\n\
         [[particles]]\nmaterial = \"ball\"\nradius = {R}\npositions = [{:?}]\n",
        -g,
        material("ball", E, NU, RHO),
        material("wall", E_WALL, NU, 1000.0),
        pair("ball", "wall", 0.0, 0.5),
        position.to_array(),
    )
}

fn wall(name: &str, kind: &str, keys: &str) -> String {
    format!("[[wall]]\nname = \"{name}\"\nkind = \"{kind}\"\nmaterial = \"wall\"\n{keys}\n\n")
}

fn vector(v: Vec3) -> String {
    format!("{:?}", v.to_array())
}

/// A single-precision value, as the STL stores it.
fn f32_exact(x: f64) -> f64 {
    x as f32 as f64
}

/// The groove `z = slope |x|` over [-1, 1]^2 (the crease along y), with the slope the STL can
/// hold, so that the analytic planes are exactly the mesh's faces.
fn groove(slope: f64) -> Vec<[Vec3; 3]> {
    let p = |x: f64, y: f64| Vec3::new(x, y, slope * x.abs());
    vec![
        [p(-1.0, -1.0), p(0.0, -1.0), p(0.0, 1.0)],
        [p(-1.0, -1.0), p(0.0, 1.0), p(-1.0, 1.0)],
        [p(0.0, -1.0), p(1.0, -1.0), p(1.0, 1.0)],
        [p(0.0, -1.0), p(1.0, 1.0), p(0.0, 1.0)],
    ]
}

#[test]
fn a_sphere_at_rest_in_a_groove_of_2_to_20_degrees() {
    // Under g and 10 g, so that the contact discs overlap at 2 and 4 degrees and lie apart at
    // 12 and 20, with 8 degrees on either side. Where they lie apart the mesh is the two
    // analytic planes, position to 1e-12; where they overlap its overlap is the rule's, to
    // 1e-9 (the e = 0.5 contact rings down by e^-100 in 3 s), between the two planes' (each
    // carrying half) and a single plane's (carrying all), and the crease never doubles the
    // force the sphere feels.
    let dir = scratch("crease", "groove");
    let mut regimes = (0, 0);
    for g in [G, 10.0 * G] {
        let load = weight(g);
        for degrees in ANGLES {
            let slope = f32_exact((0.5 * degrees).to_radians().tan());
            let half = slope.atan();
            let file = stl(&dir, &format!("{degrees}.stl"), &groove(slope));
            let start = Vec3::new(0.0, 0.0, R / half.cos());
            let mesh = one_sphere(
                &wall("groove", "mesh", &format!("file = {file:?}")),
                start,
                g,
            );
            let normal = |sign: f64| Vec3::new(sign * half.sin(), 0.0, half.cos());
            let planes = one_sphere(
                &(wall(
                    "left",
                    "plane",
                    &format!("point = [0, 0, 0]\nnormal = {}", vector(normal(1.0))),
                ) + &wall(
                    "right",
                    "plane",
                    &format!("point = [0, 0, 0]\nnormal = {}", vector(normal(-1.0))),
                )),
                start,
                g,
            );
            let m = run(&mesh, 30_000, |_| {});
            let p = run(&planes, 30_000, |_| {});
            let (xm, xp) = (m.particles().position[0], p.particles().position[0]);
            let what = format!("{degrees} degrees, {:.0} g", g / G);
            assert_eq!(m.contact_stats().particle_wall, 2, "{what}");
            let got = R - xm.z * half.cos();
            let expected = crease_overlap(half, load);
            assert!(
                (got / expected - 1.0).abs() < 1e-9,
                "{what}: overlap {got} vs {expected}"
            );
            let planes_overlap = R - xp.z * half.cos();
            let single = (load / k_hertz()).powf(2.0 / 3.0);
            let apart = share(expected, (R - expected) * half.tan()) == 1.0;
            if apart {
                regimes.0 += 1;
                assert!((xm - xp).length() < 1e-12, "{what}: {xm} vs planes {xp}");
            } else {
                regimes.1 += 1;
                assert!(
                    planes_overlap < got && got < single,
                    "{what}: {got} not between the planes' {planes_overlap} and one plane's {single}"
                );
            }
            let total = m.wall_loads()[0].force;
            assert!(
                (total.z / -load - 1.0).abs() < 1e-9 && total.x.abs() < 1e-9 * load,
                "{what}: {total:?}"
            );
        }
    }
    assert_eq!(
        regimes,
        (4, 6),
        "cases with the discs apart and overlapping"
    );
}

#[test]
fn the_force_is_continuous_across_the_crease_at_every_angle() {
    // A sphere too heavy to be deflected (density 1e15, undamped) slides across the crease at
    // constant speed, at the height where it rests under g, from 3 contact radii on one side
    // to 3 on the other, 1/2000 of a contact radius per step: the force it feels is the force
    // field of the crease. The lateral force turns from one face's to the other's, by
    // 2 F sin(theta/2) in all, over a few contact radii, so one step changes it by about
    // 1/2000 of that turn where it turns fastest; twice that fails. (Without the contact with
    // the neighbour's plane, a face's contact would appear at once with the overlap it has
    // when the sphere's projection crosses onto it: a jump of 9 per cent of the turn at
    // 2 degrees and 3 at 4, checked by removing it. The rule before this one kept the deeper
    // contact below 10 degrees and turned the whole way in one step.)
    let dir = scratch("crease", "sweep");
    for degrees in ANGLES {
        let slope = f32_exact((0.5 * degrees).to_radians().tan());
        let half = slope.atan();
        let file = stl(&dir, &format!("{degrees}.stl"), &groove(slope));
        let dn = crease_overlap(half, weight(G));
        let a = (R * dn).sqrt();
        let (dt, steps) = (1e-4, 12_000);
        let speed = a / 2000.0 / dt;
        let start = Vec3::new(-3.0 * a, 0.0, (R - dn) / half.cos());
        let text = one_sphere(
            &wall("groove", "mesh", &format!("file = {file:?}")),
            start,
            0.0,
        )
        .replace("density = 2600", "density = 1e15")
        // Undamped: the dashpot of e = 0.5 scales with the square root of the mass.
        .replace("restitution = 0.5", "restitution = 1")
        .replace(
            &format!("positions = [{:?}]", start.to_array()),
            &format!(
                "positions = [{:?}]\nvelocities = [[{speed:e}, 0, 0]]",
                start.to_array()
            ),
        );
        let (mut previous, mut largest_jump, mut normal): (Option<f64>, f64, f64) =
            (None, 0.0, 0.0);
        let sim = run(&text, steps, |s| {
            let f = s.wall_loads()[0].force;
            if let Some(p) = previous {
                largest_jump = largest_jump.max((f.x - p).abs());
            }
            previous = Some(f.x);
            normal = normal.max(f.z.abs());
        });
        let x = sim.particles().position[0];
        assert!(
            x.x > 2.9 * a && (x.z - start.z).abs() < 1e-3 * dn,
            "{degrees} degrees: ends at {x} from {start}"
        );
        let turn = 2.0 * normal * half.sin();
        assert!(
            largest_jump < 1e-3 * turn,
            "{degrees} degrees: the lateral force jumps by {largest_jump} N in one step, of a {turn} N turn"
        );
    }
}

/// A polygonal shell of `segments` facets about the y axis, vertices on the circle of radius
/// `radius` at angles `offset + 2 pi k / segments` in the x-z plane, y in [-1, 1], each facet
/// split into two triangles; the vertices as the STL stores them.
fn polygon_shell(segments: usize, radius: f64, offset: f64) -> Vec<[Vec3; 3]> {
    // Vertex k % segments, so that the last facet shares the first's edge (a closed shell).
    let corner = |k: usize, y: f64| {
        let phi = offset + std::f64::consts::TAU * (k % segments) as f64 / segments as f64;
        Vec3::new(
            f32_exact(radius * phi.cos()),
            y,
            f32_exact(radius * phi.sin()),
        )
    };
    (0..segments)
        .flat_map(|k| {
            let (a, b, c, d) = (
                corner(k, -1.0),
                corner(k + 1, -1.0),
                corner(k + 1, 1.0),
                corner(k, 1.0),
            );
            [[a, b, c], [a, c, d]]
        })
        .collect()
}

const SHELL: f64 = 0.5;

fn cylinder() -> String {
    wall(
        "shell",
        "cylinder",
        &format!("centre = [0, 0, 0]\naxis = [0, 1, 0]\nradius = {SHELL}\nlength = 2"),
    )
}

#[test]
fn polygonal_shells_of_180_to_18_facets_against_the_analytic_cylinder() {
    // A sphere at rest at the bottom of a shell of N facets (N = 180, 90, 45, 30, 18: creases
    // of 2 to 20 degrees), with a facet at the bottom and with a vertex there. On the facet it
    // is the analytic cylinder's contact (one contact, R* = R on both), overlap to 1e-9. At the
    // vertex it rests in a crease whose faces lean pi/N either side: the rule's overlap, to
    // 1e-9. Where the two faces' contact discs lie apart (8, 12 and 20 degrees) that is two
    // independent contacts each bearing half the weight. Where the discs reach across the
    // crease (2 and 4 degrees) the vertex does not double the force: the overlap lies
    // between the independent contacts' and the cylinder's, and approaches the cylinder's as
    // the facets shrink.
    let dir = scratch("crease", "shells");
    let load = weight(G);
    let start = Vec3::new(0.0, 0.0, -(SHELL - R));
    let c = run(&one_sphere(&cylinder(), start, G), 30_000, |_| {});
    let on_cylinder = R - (SHELL - c.particles().position[0].z.abs());
    assert!((on_cylinder / (load / k_hertz()).powf(2.0 / 3.0) - 1.0).abs() < 1e-9);
    let mut ratios = Vec::new();
    for degrees in ANGLES {
        let n = (360.0 / degrees).round() as usize;
        let bottom = -std::f64::consts::FRAC_PI_2;
        let step = std::f64::consts::TAU / n as f64;
        for (what, offset) in [("facet", bottom - step / 2.0), ("vertex", bottom)] {
            let triangles = polygon_shell(n, SHELL, offset);
            let file = stl(&dir, &format!("{n}-{what}.stl"), &triangles);
            let m = run(
                &one_sphere(
                    &wall("shell", "mesh", &format!("file = {file:?}")),
                    start,
                    G,
                ),
                30_000,
                |_| {},
            );
            let x = m.particles().position[0];
            // The bottom facets' planes, from the stored vertices (facet k spans k to k + 1).
            let plane = |k: usize| {
                let [a, b, c] = triangles[2 * (k % n)];
                let normal = (b - a).cross(c - a).normalize();
                let normal = if normal.z < 0.0 { -normal } else { normal };
                (normal, normal.dot(a))
            };
            let overlap = |k: usize| {
                let (normal, d) = plane(k);
                R - (normal.dot(x) - d).abs()
            };
            let label = format!("{n} facets, {what} at the bottom");
            if what == "facet" {
                assert_eq!(m.contact_stats().particle_wall, 1, "{label}");
                let got = overlap(0);
                assert!(
                    (got / on_cylinder - 1.0).abs() < 1e-9,
                    "{label}: {got} vs the cylinder's {on_cylinder}"
                );
            } else {
                assert_eq!(m.contact_stats().particle_wall, 2, "{label}");
                let (left, right) = (overlap(n - 1), overlap(0));
                let half = plane(0).0.z.acos();
                let expected = crease_overlap(half, load);
                for got in [left, right] {
                    assert!(
                        (got / expected - 1.0).abs() < 1e-9,
                        "{label}: {got} vs {expected}"
                    );
                }
                let independent = (load / (2.0 * half.cos() * k_hertz())).powf(2.0 / 3.0);
                if share(expected, (R - expected) * half.tan()) == 1.0 {
                    assert!(
                        (left / independent - 1.0).abs() < 1e-9,
                        "{label}: {left} vs {independent}"
                    );
                } else {
                    assert!(independent < left && left < on_cylinder, "{label}: {left}");
                    ratios.push(left / on_cylinder);
                }
            }
        }
    }
    assert_eq!(
        ratios.len(),
        2,
        "shells whose vertex discs reach across the crease"
    );
    assert!(
        ratios.windows(2).all(|w| w[0] > w[1]),
        "closer to the cylinder on finer shells: {ratios:?}"
    );
}

#[test]
fn a_sphere_rolling_across_shell_vertices_keeps_its_contact_history() {
    // A shell of N facets turns at 3 RPM about a sphere with friction, which rolls near the
    // bottom while the facets pass beneath it. Where the sphere's contact patch spans the
    // crease (2 and 4 degrees: 180 and 90 facets), the contact on the next facet continues the
    // patch and takes over its history: no contact begins after the first step, across 19 to
    // 39 facets. On coarser shells the next facet is met apart from the patch on the last
    // (on 24 facets the two points are 0.26 R apart): a second contact, which begins at first
    // touch, with the overlap of one step's approach at most, while the first keeps its own
    // history until it lets go, so no load jumps. (The issue saw this as history lost; a
    // 15-degree crease is a corner at the scale of the contact, and the patch on the facet
    // left behind carries its own spring until it separates.) On 30 and 18 facets the sphere
    // hops from vertex to vertex.
    let dir = scratch("crease", "rolling");
    let dt = 1e-4;
    for n in [180, 90, 45, 30, 24, 18] {
        let triangles = polygon_shell(n, SHELL, 0.0);
        let file = stl(&dir, &format!("{n}.stl"), &triangles);
        let keys = format!(
            "file = {file:?}\nrotation = {{ rpm = 3, axis = [0, 1, 0], axis_point = [0, 0, 0] }}"
        );
        let text = one_sphere(
            &wall("shell", "mesh", &keys),
            Vec3::new(0.0, 0.0, -(SHELL - R)),
            G,
        )
        .replace("friction = 0", "friction = 0.5");
        let mut sim = scene(&text).simulation().unwrap();
        sim.set_contact_records(true);
        let (mut began, mut facets) = (0, std::collections::BTreeSet::new());
        for step in 0..40_000 {
            sim.step();
            sim.wall_contacts(|r| {
                facets.insert(r.triangle / 2);
                if r.began && step > 0 {
                    began += 1;
                    let approach = r.velocity.dot(r.normal).abs() * dt;
                    assert!(
                        r.overlap <= 2.0 * approach,
                        "{n} facets, step {step}: a contact began at overlap {} (one step's approach {approach})",
                        r.overlap
                    );
                }
            });
        }
        assert!(facets.len() >= 4, "{n} facets: it crossed only {facets:?}");
        if n >= 90 {
            assert_eq!(
                began, 0,
                "{n} facets: {began} contacts began without history"
            );
        } else {
            assert!(began > 0, "{n} facets: the next facet is a second contact");
        }
    }
}

#[test]
fn a_sphere_on_a_lifter_top_beside_its_edge_has_only_the_top_contact() {
    // A block's top face meets its side at a convex edge. A sphere resting on the top with its
    // centre a hair inside the side's plane (0.1 per cent of R) is behind the side face, and
    // the block's top bends towards its side of the side's plane; but seen from the top the
    // side bends away, so the edge is no concave crease and the side's plane is not a contact
    // (taking it for one put a contact of overlap ~R on such a sphere and blew up a drum).
    // One contact, the weight, the static overlap of one plane.
    let dir = scratch("crease", "lifter-top");
    let p = |x: f64, y: f64, z: f64| Vec3::new(x, y, z);
    let (top, side) = (0.25, 0.5);
    let block = vec![
        [p(-1.0, -1.0, top), p(side, -1.0, top), p(side, 1.0, top)],
        [p(-1.0, -1.0, top), p(side, 1.0, top), p(-1.0, 1.0, top)],
        [p(side, -1.0, top), p(side, -1.0, 0.0), p(side, 1.0, 0.0)],
        [p(side, -1.0, top), p(side, 1.0, 0.0), p(side, 1.0, top)],
    ];
    let file = stl(&dir, "block.stl", &block);
    let start = Vec3::new(side - 1e-3 * R, 0.0, top + R);
    let m = run(
        &one_sphere(
            &wall("block", "mesh", &format!("file = {file:?}")),
            start,
            G,
        ),
        30_000,
        |s| assert_eq!(s.contact_stats().particle_wall, 1),
    );
    let load = m.wall_loads()[0].force;
    assert!(
        (load.z / -weight(G) - 1.0).abs() < 1e-9 && load.x.abs() < 1e-9,
        "{load:?}"
    );
    let got = R - (m.particles().position[0].z - top);
    let expected = (weight(G) / k_hertz()).powf(2.0 / 3.0);
    assert!((got / expected - 1.0).abs() < 1e-9, "{got} vs {expected}");
}
