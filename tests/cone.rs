//! The cone wall (`kind = "cone"`), added through the wall-shape registry alone (issue 39,
//! item 1): its file `src/engine/wall/cone.rs`, its line in `register_shapes!`, these tests and the
//! generated docs.

mod common;
use common::*;

/// A hopper: a cone about +y, radius 2 cm at the bottom and 8 cm at the top over 6 cm (a
/// 45-degree wall), with one bead resting on its inner face, friction `mu`.
fn hopper(mu: f64, extra: &str) -> String {
    let r: f64 = 0.005;
    // Touching the face at height 0, where the cone's radius is 5 cm: the centre lies R along
    // the inward normal, (up, in) / sqrt 2.
    let (x, y) = (0.05 - r / 2f64.sqrt(), r / 2f64.sqrt());
    format!(
        "[simulation]\ndt = 1e-5\nduration = 0.3\nintegrator = \"velocity_verlet\"\ngravity = [0, -9.81, 0]\n\
         impact_velocity = 0.5\n\n\
         [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n{}{}{}\
         [[wall]]\nname = \"hopper\"\nkind = \"cone\"\nmaterial = \"steel\"\ncentre = [0, 0, 0]\n\
         axis = [0, 1, 0]\nstart_radius = 0.02\nend_radius = 0.08\nlength = 0.06\n{extra}\n\
         [[particles]]\nmaterial = \"bead\"\nradius = {r}\npositions = [[{x}, {y}, 0]]\n",
        material("bead", 1e7, 0.3, 2500.0),
        rigid("steel", 0.3),
        pair("bead", "steel", mu, 0.5),
    )
}

/// How far the bead's centre falls in `t` on the hopper's 45-degree face with friction `mu`.
fn fall(mu: f64, t: f64) -> f64 {
    let steps = (t / 1e-5).round() as usize;
    let text = hopper(mu, "");
    let start = scene(&text).particles[0].position;
    let sim = run(&text, steps, |_| {});
    let p = sim.particles().position[0];
    assert!(p.z.abs() < 1e-12, "the bead left the meridional plane: {p}");
    start.y - p.y
}

#[test]
fn a_bead_slides_or_rolls_down_the_face_of_a_hopper_as_on_an_incline() {
    // In the meridional plane the face is a straight incline of 45 degrees, and by symmetry
    // the contact's normal lies in that plane: a frictionless bead slides with g sin(a), one
    // whose friction exceeds 2/7 tan(a) rolls without slipping with (5/7) g sin(a); its centre
    // falls s sin(a) for s = a t^2 / 2 along the face.
    let (g, sin) = (9.81, std::f64::consts::FRAC_1_SQRT_2);
    let t = 0.05;
    // The bead sinks into the face by its Hertz overlap under m g cos(a) against the rigid
    // wall, (3 N / (4 E* sqrt R))^(2/3) with E* = E / (1 - nu^2): about 4 micrometres, which
    // moves its centre that far along the normal. The tolerance is that overlap.
    let (r, rho, e, nu): (f64, f64, f64, f64) = (0.005, 2500.0, 1e7, 0.3);
    let normal = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * rho * g * sin;
    let sink = (3.0 * normal / (4.0 * e / (1.0 - nu * nu) * r.sqrt())).powf(2.0 / 3.0);
    for (mu, acceleration) in [(0.0, g * sin), (0.5, 5.0 / 7.0 * g * sin)] {
        let expected = 0.5 * acceleration * t * t * sin;
        let got = fall(mu, t);
        assert!(
            (got - expected).abs() < sink,
            "mu {mu}: fell {got:e} m, {expected:e} m expected, within {sink:e} m"
        );
    }
}

#[test]
fn a_cone_needs_a_radius_at_one_end_and_gives_only_its_keys() {
    let text = hopper(1.5, "").replace(
        "start_radius = 0.02\nend_radius = 0.08",
        "start_radius = 0\nend_radius = 0",
    );
    let e = rejection(&text);
    assert_eq!(e.problems[0].key, "wall[0].end_radius", "{e}");
    assert!(e.problems[0].message.contains("a radius above zero"), "{e}");
    let e = rejection(&hopper(1.5, "radius = 0.05"));
    assert_eq!(e.problems[0].key, "wall[0].radius", "{e}");
    assert!(
        e.problems[0]
            .message
            .contains("unknown key `radius` in the cone wall"),
        "{e}"
    );
}
