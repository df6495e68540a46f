//! What of an insertion region lies behind the walls: inside a lifter bar, behind a liner
//! shell or a plane. The contacts of a sphere find it only where it touches a surface; a
//! sphere wholly inside a closed lifter bar touches nothing, so a fill needs to know the
//! solid side of each mesh as well.
//!
//! An analytic wall's solid side is fixed by its kind (outside a drum shell, under a plane):
//! a point there already "touches" it (its contact query at radius 0 answers). A mesh's is
//! told by its winding ([`crate::engine::wall::mesh::MeshShape::side`]), but STL files follow
//! two conventions (normals out of the solid, as CAD exports a liner; or out of the drum's
//! cavity, as `tumble mesh drum` writes it), so the particles' side of each mesh is taken as
//! the side on which the greater part of the region lies, sampled on a lattice, unless the
//! case says (`particle_side`). A region that lies more than a quarter on the lesser side, or
//! mostly on the other side of a turning mesh than its axis, is refused as ambiguous.

use crate::Vec3;
use crate::base::rng::Rng;
use crate::engine::region::Region;
use crate::engine::wall::{Wall, WallHit, WallScratch};

/// Sample points per axis over the region's bounding box: 32^3 points, stratified, of which a
/// cylinder keeps pi/4, resolve a share of the region's volume to about 0.2% (the cells that
/// a surface cuts each add a chance error; a drum's lifter bars are 1-10% of its volume).
pub const SAMPLES: usize = 32;

/// The walls' sides in one region.
#[derive(Clone, Debug, PartialEq)]
pub struct WallSides {
    /// For each mesh wall with an inside: its index and the sign of
    /// [`Wall::side`] on the particles' side.
    pub mesh_sides: Vec<(usize, f64)>,
    /// For each wall the region reaches behind: its index and the share of the region's
    /// volume behind it.
    pub behind: Vec<(usize, f64)>,
    /// The share of the region's volume clear of every wall's solid side.
    pub free_share: f64,
}

impl WallSides {
    /// No wall with an inside: spheres need only be clear of the surfaces.
    pub fn none() -> Self {
        Self {
            mesh_sides: Vec::new(),
            behind: Vec::new(),
            free_share: 1.0,
        }
    }

    /// Whether the point `x` lies on the particles' side of every mesh wall.
    pub fn clear_of_insides(&self, walls: &[Wall], x: Vec3) -> bool {
        self.mesh_sides
            .iter()
            .all(|&(w, sign)| walls[w].side(x).is_none_or(|d| d * sign >= 0.0))
    }
}

/// The sample points of `region`: one point at a uniformly random place in each cell of a
/// [`SAMPLES`]^3 grid over its bounds (stratified sampling, from a fixed seed: a regular
/// lattice aliases with the thin shapes it samples, a lifter bar or the ring behind a shell
/// as thin as a cell), kept where it lies inside the region.
fn lattice(region: &Region) -> Vec<Vec3> {
    let (lo, hi) = region.bounds();
    let step = (hi - lo) / SAMPLES as f64;
    let mut rng = Rng::new(0x5eed);
    let mut points = Vec::new();
    for k in 0..SAMPLES {
        for j in 0..SAMPLES {
            for i in 0..SAMPLES {
                let u = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
                let x = lo + step * (Vec3::new(i as f64, j as f64, k as f64) + u);
                if region.contains(x) {
                    points.push(x);
                }
            }
        }
    }
    if points.is_empty() {
        points.push(0.5 * (lo + hi));
    }
    points
}

/// A region whose placement does not tell which side of a mesh wall is its inside.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct Ambiguous {
    /// The wall's index.
    pub wall: usize,
    /// The share of the region on the side taken as the inside (the lesser).
    pub other_share: f64,
    /// The wall turns, and its axis (a mill's inside holds it) lies on the lesser side.
    pub axis_disagrees: bool,
}

impl Ambiguous {
    fn describe(&self) -> String {
        let share = format!("{:.0}%", 100.0 * self.other_share);
        if self.axis_disagrees {
            format!(
                "the region lies mostly on the side of the mesh that its rotation axis is not on \
                 ({share} of it on the axis' side): tumble cannot tell which side is the inside"
            )
        } else {
            format!(
                "{share} of the region lies on one side of the mesh and the rest on the other: \
                 tumble cannot tell which side is the inside (a fill region of a drum lies \
                 inside it, but for a quarter or less in its lifters or behind its shell)"
            )
        }
    }
}

/// The largest share of a region that `particle_side = "auto"` takes as a mesh's inside:
/// a box around a drum has 1 - pi/4 = 21% of its volume behind the shell.
pub const MOST_BEHIND: f64 = 0.25;

/// The particles' side of mesh wall `wall` from the values `d` of [`Wall::side`] over the
/// region's points: as declared, or the greater part's (`region_centre` for the axis test).
fn particle_sign(
    wall: usize,
    walls: &[Wall],
    d: &[f64],
    region_centre: Vec3,
) -> Result<f64, Ambiguous> {
    use crate::engine::kinematics::Motion;
    use crate::engine::wall::Shape;
    use crate::engine::wall::mesh::ParticleSide;
    match &walls[wall].shape {
        Shape::Mesh(m) if m.particle_side == ParticleSide::Front => return Ok(1.0),
        Shape::Mesh(m) if m.particle_side == ParticleSide::Back => return Ok(-1.0),
        _ => {}
    }
    let positive = d.iter().filter(|&&d| d > 0.0).count();
    let negative = d.iter().filter(|&&d| d < 0.0).count();
    let sign = if positive >= negative { 1.0 } else { -1.0 };
    let other_share = positive.min(negative) as f64 / d.len() as f64;
    let mut axis_disagrees = false;
    if let Motion::Rotating(r) = &walls[wall].motion {
        let on_axis = r.axis_point + r.axis * (region_centre - r.axis_point).dot(r.axis);
        axis_disagrees = walls[wall].side(on_axis).is_some_and(|a| a * sign < 0.0);
    }
    if other_share > MOST_BEHIND || axis_disagrees {
        return Err(Ambiguous {
            wall,
            other_share,
            axis_disagrees,
        });
    }
    Ok(sign)
}

/// The walls' sides over `region`, at the walls' present poses.
pub fn wall_sides(region: &Region, walls: &[Wall]) -> Result<WallSides, Ambiguous> {
    let points = lattice(region);
    let (lo, hi) = region.bounds();
    let mut solid = vec![false; points.len()];
    let mut sides = WallSides::none();
    let (mut scratch, mut hits) = (WallScratch::default(), Vec::<WallHit>::new());
    for (w, wall) in walls.iter().enumerate() {
        let behind: Vec<bool> = match wall.side(points[0]) {
            Some(_) => {
                let d: Vec<f64> = points
                    .iter()
                    .map(|&x| wall.side(x).unwrap_or(0.0))
                    .collect();
                let sign = particle_sign(w, walls, &d, 0.5 * (lo + hi))?;
                sides.mesh_sides.push((w, sign));
                d.iter().map(|&d| d * sign < 0.0).collect()
            }
            None => points
                .iter()
                .map(|&x| {
                    hits.clear();
                    wall.contacts(x, 0.0, &mut scratch, &mut hits);
                    !hits.is_empty()
                })
                .collect(),
        };
        let count = behind.iter().filter(|&&b| b).count();
        if count > 0 {
            sides.behind.push((w, count as f64 / points.len() as f64));
        }
        for (s, b) in solid.iter_mut().zip(behind) {
            *s |= b;
        }
    }
    sides.free_share = solid.iter().filter(|&&s| !s).count() as f64 / points.len() as f64;
    Ok(sides)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::{DrumSpec, LifterProfile, Lifters};
    use crate::engine::insert::{Amount, Fill, FillMethod, SizeDistribution, TagRule, fill};
    use crate::engine::kinematics::Motion;
    use crate::engine::wall::Shape;
    use crate::engine::wall::cylinder::CylinderShell;
    use crate::engine::wall::mesh::{MeshShape, ParticleSide};

    /// The 12 triangles of the box `[lo, hi]`, wound so that their normals point out of it.
    fn box_triangles(lo: Vec3, hi: Vec3) -> Vec<[Vec3; 3]> {
        let c = |i: usize| {
            Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        };
        // Each face as four corners, counter-clockwise seen from outside.
        let faces = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        faces
            .iter()
            .flat_map(|f| [[c(f[0]), c(f[1]), c(f[2])], [c(f[0]), c(f[2]), c(f[3])]])
            .collect()
    }

    /// The signed distance from the box `[lo, hi]`, positive outside (closed form).
    fn box_distance(x: Vec3, lo: Vec3, hi: Vec3) -> f64 {
        let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let q = (x - c).abs() - h;
        q.max(Vec3::ZERO).length() + q.max_element().min(0.0)
    }

    #[test]
    fn side_of_a_closed_box_is_its_signed_distance() {
        let (lo, hi) = (Vec3::new(-1.0, -0.5, -0.25), Vec3::new(1.0, 0.5, 0.25));
        let mesh = MeshShape::from_triangles(&box_triangles(lo, hi)).unwrap();
        let flipped: Vec<_> = box_triangles(lo, hi)
            .into_iter()
            .map(|[a, b, c]| [a, c, b])
            .collect();
        let flipped = MeshShape::from_triangles(&flipped).unwrap();
        let mut rng = Rng::new(7);
        // Points near faces, edges and corners (outside, the closest feature is each of them).
        for _ in 0..20_000 {
            let x = Vec3::new(
                rng.range(-2.0, 2.0),
                rng.range(-1.5, 1.5),
                rng.range(-1.0, 1.0),
            );
            let exact = box_distance(x, lo, hi);
            let side = mesh.side(x).unwrap();
            assert!((side - exact).abs() < 1e-12, "{x}: {side} vs {exact}");
            assert!((flipped.side(x).unwrap() + exact).abs() < 1e-12, "{x}");
        }
    }

    /// Whether `p` lies inside the polygon (crossing number): a second classification of the
    /// drum's interior, written apart from the pseudo-normals.
    fn inside_polygon(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
        let mut inside = false;
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Distance from `p` to the polygon's edges.
    fn polygon_distance(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
        (0..poly.len())
            .map(|k| {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                let (ab, ap) = ([b[0] - a[0], b[1] - a[1]], [p[0] - a[0], p[1] - a[1]]);
                let t = ((ab[0] * ap[0] + ab[1] * ap[1]) / (ab[0] * ab[0] + ab[1] * ab[1]))
                    .clamp(0.0, 1.0);
                (ap[0] - t * ab[0]).hypot(ap[1] - t * ab[1])
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn lifter_drum() -> DrumSpec {
        DrumSpec {
            diameter: 0.241,
            length: 0.064,
            segments: 180,
            lifters: Some(Lifters {
                count: 8,
                height: 0.012,
                width: 0.012,
                profile: LifterProfile::Rectangle,
            }),
        }
    }

    fn region(radius: f64, half_length: f64) -> Region {
        Region::Cylinder {
            centre: Vec3::ZERO,
            axis: Vec3::Z,
            radius,
            half_length,
        }
    }

    #[test]
    fn an_open_liner_shell_keeps_its_lifters_and_the_space_behind_it_out() {
        let spec = lifter_drum();
        let shell = MeshShape::from_triangles(&spec.triangles(false).unwrap()).unwrap();
        assert!(!shell.info().closed());
        let walls = [Wall::new(
            "shell",
            Shape::Mesh(Box::new(shell)),
            0,
            Motion::Fixed,
        )];
        // A region reaching 1 cm behind the shell.
        let sides = wall_sides(&region(0.13, 0.03), &walls).unwrap();
        // Normals point out of the interior (crate::engine::geometry): the particles are on
        // the negative side.
        assert_eq!(sides.mesh_sides, vec![(0, -1.0)]);
        let poly = spec.profile().unwrap();
        let points = lattice(&region(0.13, 0.03));
        let mut disagree = 0;
        for &x in &points {
            let free = inside_polygon(&poly, [x.x, x.y]);
            let near = polygon_distance(&poly, [x.x, x.y]) < 1e-9;
            if !near && free != sides.clear_of_insides(&walls, x) {
                disagree += 1;
            }
        }
        assert_eq!(disagree, 0, "of {}", points.len());
        // The share behind: 1 - (interior cross-section) / (region's), the interior's area by
        // the shoelace formula over the profile.
        let area: f64 = (0..poly.len())
            .map(|k| {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                0.5 * (a[0] * b[1] - b[0] * a[1])
            })
            .sum();
        let expected = 1.0 - area / (std::f64::consts::PI * 0.13 * 0.13);
        let (_, share) = sides.behind[0];
        // The cells are 8.1 mm across: about 230 per layer are cut by the 1.9 m of outline
        // (region rim, shell and lifters), 7400 in all, each adding a chance error of at most
        // 1/2 point, so the count's standard error is at most sqrt(7400)/2 = 43 of 26,000
        // points, 0.17%: within 0.5%, three of them.
        assert!((share - expected).abs() < 0.005, "{share} vs {expected}");
    }

    #[test]
    fn a_fill_places_no_sphere_inside_a_lifter_or_behind_the_shell() {
        let spec = lifter_drum();
        let shell = MeshShape::from_triangles(&spec.triangles(false).unwrap()).unwrap();
        let walls = [Wall::new(
            "shell",
            Shape::Mesh(Box::new(shell)),
            0,
            Motion::Fixed,
        )];
        // The region spans the whole drum, lifters included; the spheres are smaller than
        // the lifters, so that one fits wholly inside a bar.
        let request = Fill {
            amount: Amount::Count(4000),
            radius: SizeDistribution::Uniform(0.002, 0.004),
            method: FillMethod::Random,
            region: region(0.1205, 0.032),
            material: 0,
            tags: TagRule::Fixed(0),
            velocity: Vec3::ZERO,
            seed: 3,
        };
        let sides = wall_sides(&request.region, &walls).unwrap();
        let spheres = fill(&request, &[], &walls, &sides).unwrap();
        let poly = spec.profile().unwrap();
        for p in &spheres {
            let x = [p.position.x, p.position.y];
            assert!(inside_polygon(&poly, x), "{} inside the liner", p.position);
            assert!(polygon_distance(&poly, x) >= p.radius, "{}", p.position);
        }
        // Without the sides, the same fill puts spheres in the bars (the defect it fixes).
        let blind = fill(&request, &[], &walls, &WallSides::none()).unwrap();
        let inside = blind
            .iter()
            .filter(|p| !inside_polygon(&poly, [p.position.x, p.position.y]))
            .count();
        assert!(inside > 0);
    }

    #[test]
    fn a_closed_lifter_bar_in_an_analytic_drum_is_kept_empty() {
        // A CAD-style solid: normals out of the bar, particles on the positive side.
        let (lo, hi) = (Vec3::new(0.08, -0.01, -0.03), Vec3::new(0.1, 0.01, 0.03));
        let bar = MeshShape::from_triangles(&box_triangles(lo, hi)).unwrap();
        let shell = CylinderShell {
            centre: Vec3::ZERO,
            axis: Vec3::Z,
            radius: 0.1,
            half_length: 0.03,
        };
        let walls = [
            Wall::new("shell", Shape::Cylinder(shell), 0, Motion::Fixed),
            Wall::new("bar", Shape::Mesh(Box::new(bar)), 0, Motion::Fixed),
        ];
        // A box region around the drum: its corners are behind the analytic shell.
        let request = Fill {
            amount: Amount::Count(3000),
            radius: SizeDistribution::Uniform(0.002, 0.003),
            method: FillMethod::Random,
            region: Region::Box {
                min: Vec3::new(-0.1, -0.1, -0.03),
                max: Vec3::new(0.1, 0.1, 0.03),
            },
            material: 0,
            tags: TagRule::Fixed(0),
            velocity: Vec3::ZERO,
            seed: 5,
        };
        let sides = wall_sides(&request.region, &walls).unwrap();
        assert_eq!(sides.mesh_sides, vec![(1, 1.0)]);
        // Behind the shell: 1 - pi/4 of the box; inside the bar 0.02 x 0.02 of 0.2 x 0.2.
        // Within three standard errors of the stratified count (cells 6.25 mm across): the
        // circle cuts about 100 cells per layer, 3200 in all, at most 28 points of 32,768
        // (0.09%); the bar's outline 13 per layer, 410 in all, at most 10 points (0.03%).
        let shares: Vec<usize> = sides.behind.iter().map(|b| b.0).collect();
        assert_eq!(shares, vec![0, 1]);
        let behind_shell = 1.0 - std::f64::consts::FRAC_PI_4;
        assert!(
            (sides.behind[0].1 - behind_shell).abs() < 0.0026,
            "{:?}",
            sides.behind
        );
        assert!(
            (sides.behind[1].1 - 0.01).abs() < 0.001,
            "{:?}",
            sides.behind
        );
        let spheres = fill(&request, &[], &walls, &sides).unwrap();
        for p in &spheres {
            assert!(
                box_distance(p.position, lo, hi) >= p.radius,
                "{}",
                p.position
            );
            assert!(p.position.truncate().length() + p.radius <= 0.1);
        }
    }

    #[test]
    fn a_sheet_cutting_a_region_is_ambiguous_unless_its_side_is_given() {
        let sheet = [
            [
                Vec3::new(0.0, -1.0, -1.0),
                Vec3::new(0.0, 1.0, -1.0),
                Vec3::new(0.0, 1.0, 1.0),
            ],
            [
                Vec3::new(0.0, -1.0, -1.0),
                Vec3::new(0.0, 1.0, 1.0),
                Vec3::new(0.0, -1.0, 1.0),
            ],
        ];
        let mesh = MeshShape::from_triangles(&sheet).unwrap();
        let region = Region::Box {
            min: Vec3::new(-0.3, -0.5, -0.5),
            max: Vec3::new(0.7, 0.5, 0.5),
        };
        let wall = |side: ParticleSide| {
            let mut m = mesh.clone();
            m.particle_side = side;
            [Wall::new(
                "sheet",
                Shape::Mesh(Box::new(m)),
                0,
                Motion::Fixed,
            )]
        };
        // 30% of the region (x < 0) on the back: more than a quarter, refused. One layer of
        // 32 x 32 cells is cut, a standard error of at most 16 of 32,768 points (0.05%).
        let Err(e) = wall_sides(&region, &wall(ParticleSide::Auto)) else {
            panic!("a region cut 30/70 was taken as clear");
        };
        assert!((e.other_share - 0.3).abs() < 0.0015, "{e:?}");
        assert!(!e.axis_disagrees);
        // Declared: the front (x > 0) is the particles' side, the 30% behind it is kept empty.
        let sides = wall_sides(&region, &wall(ParticleSide::Front)).unwrap();
        assert_eq!(sides.mesh_sides, vec![(0, 1.0)]);
        assert!(
            (sides.behind[0].1 - 0.3).abs() < 0.0015,
            "{:?}",
            sides.behind
        );
        let back = wall_sides(&region, &wall(ParticleSide::Back)).unwrap();
        assert!((back.behind[0].1 - 0.7).abs() < 0.0015, "{:?}", back.behind);
        // Both sides: no inside.
        assert_eq!(
            wall_sides(&region, &wall(ParticleSide::Both)).unwrap(),
            WallSides::none()
        );
    }

    #[test]
    fn a_turning_mesh_whose_axis_is_on_the_lesser_side_is_ambiguous() {
        // The lifter drum's shell, turning about its axis, and a region off to one side that
        // lies 20% behind the shell, less than a quarter: the axis, inside the drum, agrees.
        let spec = lifter_drum();
        let shell = MeshShape::from_triangles(&spec.triangles(false).unwrap()).unwrap();
        let turning = Motion::Rotating(crate::engine::kinematics::Rotation {
            axis_point: Vec3::ZERO,
            axis: Vec3::Z,
            omega: 1.0,
            start: 0.0,
            ramp: 0.0,
        });
        let walls = [Wall::new("shell", Shape::Mesh(Box::new(shell)), 0, turning)];
        assert!(wall_sides(&region(0.125, 0.03), &walls).is_ok());
        // A narrow box from 1.85 cm inside the shell to 8 cm beyond it: less than a quarter
        // of it inside the drum (the lifter on +x takes some of that), so by its parts alone
        // the drum would be the inside; the axis, inside the drum, says otherwise: refused.
        let outward = Region::Box {
            min: Vec3::new(0.102, -0.01, -0.03),
            max: Vec3::new(0.2, 0.01, 0.03),
        };
        let Err(e) = wall_sides(&outward, &walls) else {
            panic!("a region mostly behind the shell was taken as clear");
        };
        assert!(e.axis_disagrees && e.other_share < MOST_BEHIND, "{e:?}");
    }
}
