//! The walls in the drum's cross-section, for the section plot: each wall at its pose at a
//! time, cut by the plane through the drum's centre normal to its axis, in the section's
//! coordinates ([`Drum::section_axes`]).

use super::drum::Drum;
use crate::Vec3;
use crate::kinematics::Pose;
use crate::wall::{Shape, Wall};

/// The cut of the walls at time `t`, as polylines `(h, v)` in m: a cylinder coaxial with the
/// drum as a circle (a tilted one, and discs and planes, which the plane cuts in lines or not
/// at all, are left out), a mesh as the segments where the plane crosses its triangles.
pub fn section_outline(walls: &[Wall], drum: &Drum, t: f64) -> Vec<Vec<(f64, f64)>> {
    let (e_h, e_v) = drum.section_axes();
    let project = |x: Vec3| {
        let d = x - drum.centre;
        (d.dot(e_h), d.dot(e_v))
    };
    let mut out = Vec::new();
    for w in walls {
        let pose = Pose::at(&w.motion, t);
        match &w.shape {
            Shape::Cylinder(c) => {
                let axis = pose.direction_to_world(c.axis);
                if axis.cross(drum.axis).length() > 1e-9 {
                    continue;
                }
                let (h, v) = project(pose.to_world(c.centre));
                out.push(
                    (0..=360)
                        .map(|k| {
                            let a = f64::from(k).to_radians();
                            (h + c.radius * a.cos(), v + c.radius * a.sin())
                        })
                        .collect(),
                );
            }
            Shape::Mesh(m) => {
                for (_, [a, b]) in mesh_cut(m, &pose, drum.centre, drum.axis) {
                    out.push(vec![project(a), project(b)]);
                }
            }
            Shape::Disc(_) | Shape::Plane(_) => {}
        }
    }
    out
}

/// The segments (world frame, for the mesh at `pose`) where the plane through `point` normal
/// to `normal` crosses the mesh's triangles, each with its triangle.
pub fn mesh_cut(
    mesh: &crate::wall::MeshShape,
    pose: &Pose,
    point: Vec3,
    normal: Vec3,
) -> Vec<(u32, [Vec3; 2])> {
    let world: Vec<Vec3> = mesh.vertices().iter().map(|&v| pose.to_world(v)).collect();
    mesh.indices()
        .iter()
        .enumerate()
        .filter_map(|(t, tri)| {
            let corners = tri.map(|k| world[k as usize]);
            cut(corners, point, normal).map(|s| (t as u32, s))
        })
        .collect()
}

/// Where the plane through `point` normal to `normal` crosses the triangle `corners`: the two
/// points on its edges, or `None` when it does not cross (or only touches a corner or lies in
/// the plane). A corner on the plane counts as on its positive side, so that an edge there is
/// cut once.
fn cut(corners: [Vec3; 3], point: Vec3, normal: Vec3) -> Option<[Vec3; 2]> {
    let s = corners.map(|x| (x - point).dot(normal));
    let side = s.map(|d| d >= 0.0);
    let mut found = Vec::with_capacity(2);
    for (i, j) in [(0, 1), (1, 2), (2, 0)] {
        if side[i] != side[j] {
            let f = s[i] / (s[i] - s[j]);
            found.push(corners[i] + f * (corners[j] - corners[i]));
        }
    }
    (found.len() == 2).then(|| [found[0], found[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangle_across_the_plane_is_cut_on_its_two_crossing_edges() {
        // Corners at z = -1, +1, +1: the plane z = 0 cuts edges 0-1 and 2-0 at their middles.
        let t = [
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(2.0, 0.0, 1.0),
            Vec3::new(0.0, 2.0, 1.0),
        ];
        let [a, b] = cut(t, Vec3::ZERO, Vec3::Z).unwrap();
        assert_eq!((a, b), (Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)));
        // Wholly on one side: no cut.
        let above = t.map(|x| x + 2.0 * Vec3::Z);
        assert!(cut(above, Vec3::ZERO, Vec3::Z).is_none());
    }
}
