//! Whole-scene behaviour: static equilibrium, independence of the neighbour search settings,
//! walls and their loads.

mod common;
use common::*;

#[test]
fn a_sphere_resting_on_a_plane_settles_to_the_hertz_overlap() {
    // chung_ooi.toml, mesh_contact_tests: R = 0.1 m, rho = 2600, E = 2e7, nu = 0.3 on a wall of
    // E = 1e12 (nu = 0.3) under g = 9.81: weight 106.8393 N and static overlap
    // (m g / k_H)^(2/3) = 5.10358e-4 m. Released touching the plane, the damped contact
    // (e = 0.5) rings down in a few tens of contact times; after 1 s the residual oscillation is
    // below 1e-9 of the overlap, so 1e-5 relative bounds the reference's 6 digits.
    for normal in ["ttin", "kkn", "zzyn"] {
        let text = format!(
            "[simulation]\ndt = 2e-5\nduration = 1\nintegrator = \"velocity_verlet\"\ngravity = [0, -9.81, 0]\n\n\
             [model]\nnormal = \"{normal}\"\ntangential = \"ddt\"\ndamping = \"calibrated\"\n\n{}{}{}\
             [[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"wall\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
             [[particles]]\nmaterial = \"ball\"\nradius = 0.1\npositions = [[0, 0.1, 0]]\n",
            material("ball", 2e7, 0.3, 2600.0),
            material("wall", 1e12, 0.3, 1000.0),
            pair("ball", "wall", 0.5, 0.5)
        );
        let scene = scene(&text);
        let mut sim = scene.simulation().unwrap();
        for _ in 0..scene.steps() {
            sim.step();
        }
        let overlap = 0.1 - sim.particles().position[0].y;
        assert!(
            (overlap / 5.10358e-4 - 1.0).abs() < 1e-5,
            "{normal}: overlap {overlap}"
        );
        // The plane carries the weight.
        let load = sim.wall_loads()[0].force;
        assert!(
            (load.y / -106.8393 - 1.0).abs() < 1e-5,
            "{normal}: floor load {load:?}"
        );
    }
}

/// A small drum with a fill, for comparing settings.
fn drum(skin: &str, cell: &str) -> String {
    format!(
        "[simulation]\ndt = 1e-5\nduration = 0.3\nintegrator = \"velocity_verlet\"\nseed = 3\n\n\
         [model]\nnormal = \"ttin\"\ntangential = \"ddt\"\n\n\
         [neighbor]\n{skin}\n{cell}\n\n{}{}{}{}\
         [[wall]]\nname = \"shell\"\nkind = \"cylinder\"\nmaterial = \"liner\"\ncentre = [0, 0, 0]\naxis = [0, 0, 1]\n\
         radius = 0.06\nlength = 0.03\nrotation = {{ rpm = 40, start = 0.05, ramp = 0.05 }}\n\n\
         [[wall]]\nname = \"back\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, -0.015]\nnormal = [0, 0, 1]\nradius = 0.06\n\n\
         [[wall]]\nname = \"front\"\nkind = \"disc\"\nmaterial = \"liner\"\ncentre = [0, 0, 0.015]\nnormal = [0, 0, -1]\nradius = 0.06\n\n\
         [[particles]]\nmaterial = \"b\"\ncount = 120\nradius_range = [0.003, 0.005]\n\
         region = {{ kind = \"inside_wall\", wall = \"shell\" }}\n",
        material("b", 5e7, 0.25, 2500.0),
        material("liner", 2e8, 0.3, 1000.0),
        pair("b", "b", 0.3, 0.8),
        pair("b", "liner", 0.6, 0.7),
    )
}

#[test]
fn results_do_not_depend_on_skin_or_cell_size() {
    // SPEC section 8. Rows of the Verlet list are sorted by partner, so the forces are summed
    // in the same order whatever the skin and the cell size: the trajectories agree bit for bit
    // (a stronger property than agreement to round-off).
    let reference = {
        let mut sim = scene(&drum("", "")).simulation().unwrap();
        for _ in 0..30_000 {
            sim.step();
        }
        assert!(
            sim.contact_stats().total() > 100,
            "the bed must be in contact"
        );
        sim
    };
    for (skin, cell) in [
        ("skin = 0.0", ""),
        ("skin = 0.0002", "cell_size = 0.05"),
        ("skin = 0.004", ""),
        ("skin = 0.001", "cell_size = 0.013"),
    ] {
        let mut sim = scene(&drum(skin, cell)).simulation().unwrap();
        for _ in 0..30_000 {
            sim.step();
        }
        let (a, b) = (reference.particles(), sim.particles());
        for i in 0..a.len() {
            assert_eq!(a.position[i], b.position[i], "{skin} {cell}: particle {i}");
            assert_eq!(a.angular_velocity[i], b.angular_velocity[i]);
        }
        assert_ne!(
            reference.neighbor_builds(),
            sim.neighbor_builds(),
            "{skin} {cell}: the settings must actually change the list upkeep"
        );
    }
}

/// Total angular momentum about the z axis through the origin, `sum (x x m v + I w)_z`.
fn angular_momentum_z(p: &tumble::api::Particles) -> f64 {
    (0..p.len())
        .map(|i| {
            p.position[i].cross(p.mass[i] * p.velocity[i]).z
                + p.inertia(i) * p.angular_velocity[i].z
        })
        .sum()
}

#[test]
fn wall_loads_balance_the_momentum_of_the_charge() {
    // Newton and Euler for the whole charge in a turning drum: the impulse of gravity and of the
    // walls equals the change of momentum, and the angular impulse about the axis (gravity's
    // moment -M g x_c, the walls' reaction to the moments reported on them) equals the change
    // of angular momentum. Particle-particle forces cancel exactly in both. Velocity Verlet's
    // kicks integrate each evaluation's loads over dt, so the balance holds to the difference
    // between rectangle and trapezoid sums at the two ends of the window (dt/2 of one sample,
    // about 1e-4 of the impulse here) plus round-off.
    let scene = scene(&drum("", ""));
    let mut sim = scene.simulation().unwrap();
    let dt = sim.dt();
    let g = sim.gravity();
    let mass = sim.particles().total_mass();
    for _ in 0..30_000 {
        sim.step();
    }
    let (p0, l0) = (
        sim.particles().momentum(),
        angular_momentum_z(sim.particles()),
    );
    let (mut impulse, mut angular_impulse, mut scale) = (tumble::Vec3::ZERO, 0.0, 0.0);
    let mut xc_sum = 0.0;
    let steps = 60_000;
    for _ in 0..steps {
        sim.step();
        let on_walls: tumble::Vec3 = sim.wall_loads().iter().map(|l| l.force).sum();
        // About +z for every wall (each wall reports about its own axis, and the end caps'
        // normals point opposite ways).
        let moment_on_walls: f64 = sim.wall_loads().iter().map(|l| l.moment.z).sum();
        let xc = sim.particles().centroid();
        let gravity_moment = xc.cross(mass * g).z;
        impulse += (mass * g - on_walls) * dt;
        angular_impulse += (gravity_moment - moment_on_walls) * dt;
        scale += moment_on_walls.abs() * dt;
        xc_sum += xc.x;
    }
    let dp = sim.particles().momentum() - p0;
    let dl = angular_momentum_z(sim.particles()) - l0;
    let weight_impulse = mass * g.length() * dt * steps as f64;
    assert!(
        (impulse - dp).length() < 1e-3 * weight_impulse,
        "linear: {impulse:?} vs {dp:?}"
    );
    assert!(
        (angular_impulse - dl).abs() < 1e-3 * scale,
        "angular: {angular_impulse} vs {dl}"
    );
    // The drum lifts its bed to the right (counter-clockwise about +z), so the charge resists
    // the drive: a negative moment on the walls and a positive offset of the centroid.
    assert!(xc_sum > 0.0);
    let s = tumble::api::features::observe::sample(&sim, &scene.roles());
    assert!(s.revolutions > 0.4 && s.power.is_finite());
}
