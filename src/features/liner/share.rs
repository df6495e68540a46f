//! How one contact's load is shared among mesh triangles: by the area of its contact disc
//! that each triangle covers, seen along the contact normal.
//!
//! The disc is centred on the contact point, in the plane normal to the contact normal, with
//! the Hertz contact radius of a sphere on a plane, `a = sqrt(R dn)` (Johnson, *Contact
//! Mechanics*, 1985, eq. 4.23 with `R* = R`), whatever the normal law. A contact whose disc
//! lies inside its own triangle (nearly all of them: `a` is a few per cent of `R`) goes to that
//! triangle alone. Otherwise each triangle within `a` of the contact point and facing the
//! sphere (its normal within 60 degrees of the contact normal, either orientation of the
//! mesh) gets the share of the disc that its projection onto the disc's plane covers. On two
//! coplanar triangles this is exact; across a crease it is the projected area.

use crate::Vec3;

/// The area of the disc of radius `r` about the origin that the triangle `(a, b, c)` covers
/// (2-D, either winding).
pub fn disc_triangle_area(r: f64, [a, b, c]: [[f64; 2]; 3]) -> f64 {
    (sector_part(r, a, b) + sector_part(r, b, c) + sector_part(r, c, a)).abs()
}

fn cross(p: [f64; 2], q: [f64; 2]) -> f64 {
    p[0] * q[1] - p[1] * q[0]
}

/// The signed area of the disc of radius `r` about the origin within the triangle
/// `(0, p, q)`: the segment `p q` cut where it crosses the circle, each piece inside the circle
/// contributing its triangle with the origin and each piece outside the circular sector it
/// spans (the standard decomposition of a polygon's intersection with a disc).
fn sector_part(r: f64, p: [f64; 2], q: [f64; 2]) -> f64 {
    let d = [q[0] - p[0], q[1] - p[1]];
    let (a, b, c) = (
        d[0] * d[0] + d[1] * d[1],
        2.0 * (p[0] * d[0] + p[1] * d[1]),
        p[0] * p[0] + p[1] * p[1] - r * r,
    );
    let mut cuts = [0.0, 1.0, 1.0, 1.0];
    let mut n = 1;
    let disc = b * b - 4.0 * a * c;
    if a > 0.0 && disc > 0.0 {
        let s = disc.sqrt();
        for t in [(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)] {
            if t > 0.0 && t < 1.0 {
                cuts[n] = t;
                n += 1;
            }
        }
    }
    cuts[n] = 1.0;
    let at = |t: f64| [p[0] + t * d[0], p[1] + t * d[1]];
    let mut area = 0.0;
    for k in 0..n {
        let (u, v) = (at(cuts[k]), at(cuts[k + 1]));
        let mid = at(0.5 * (cuts[k] + cuts[k + 1]));
        if mid[0] * mid[0] + mid[1] * mid[1] <= r * r {
            area += 0.5 * cross(u, v);
        } else {
            let angle = cross(u, v).atan2(u[0] * v[0] + u[1] * v[1]);
            area += 0.5 * r * r * angle;
        }
    }
    area
}

/// A unit vector normal to `n` and a second completing the frame.
fn tangent_frame(n: Vec3) -> (Vec3, Vec3) {
    let helper = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let u = n.cross(helper).normalize();
    (u, n.cross(u))
}

/// The unit normals of the edges `k -> k+1` of the triangle `corners`, in its plane, pointing
/// inwards (either winding).
pub fn inward_normals(corners: [Vec3; 3]) -> [Vec3; 3] {
    let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
    [0, 1, 2].map(|k| {
        let (p, q) = (corners[k], corners[(k + 1) % 3]);
        normal.cross(q - p).normalize_or_zero()
    })
}

/// Whether the disc of radius `a` about `c` (in the triangle's plane) lies wholly inside the
/// triangle `corners` with inward edge normals `inward`.
fn disc_inside(c: Vec3, a: f64, corners: [Vec3; 3], inward: [Vec3; 3]) -> bool {
    // Each edge's distance to c, positive on the triangle's side.
    (0..3).all(|k| (c - corners[k]).dot(inward[k]) >= a)
}

/// A contact's disc: on triangle `own` (where its point lies), centred at `centre` (body
/// frame), normal to `normal` (from the sphere towards the wall), of radius `radius`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    pub own: u32,
    pub centre: Vec3,
    pub normal: Vec3,
    pub radius: f64,
}

/// The triangles of a mesh as the share computation needs them.
pub struct Facets<'a> {
    pub vertices: &'a [Vec3],
    pub indices: &'a [[u32; 3]],
    /// Unit normal of each triangle (by its winding).
    pub normals: &'a [Vec3],
    /// Inward edge normals of each triangle ([`inward_normals`]).
    pub inward: &'a [[Vec3; 3]],
}

impl Facets<'_> {
    fn corners(&self, t: u32) -> [Vec3; 3] {
        self.indices[t as usize].map(|k| self.vertices[k as usize])
    }

    /// Whether a disc of radius `a` about `c` on triangle `own` lies wholly inside it (then
    /// [`Facets::shares`] gives it all to `own`).
    pub fn inside(&self, own: u32, c: Vec3, a: f64) -> bool {
        a <= 0.0 || disc_inside(c, a, self.corners(own), self.inward[own as usize])
    }

    /// The shares of a contact's disc, written to `out` as `(triangle, weight)` with weights
    /// summing to 1. `near` lists the triangles within the disc's radius of its centre (into
    /// `scratch`; called only when the disc leaves its own triangle).
    pub fn shares(
        &self,
        disc: Disc,
        near: impl FnOnce(&mut Vec<u32>),
        scratch: &mut Vec<u32>,
        out: &mut Vec<(u32, f64)>,
    ) {
        let Disc {
            own,
            centre: c,
            normal: n,
            radius: a,
        } = disc;
        out.clear();
        let own_normal = self.normals[own as usize];
        if self.inside(own, c, a) {
            out.push((own, 1.0));
            return;
        }
        scratch.clear();
        near(scratch);
        let (u, v) = tangent_frame(n);
        let side = own_normal.dot(n).signum();
        let mut total = 0.0;
        for &t in scratch.iter() {
            let m = self.normals[t as usize];
            if m.dot(n) * side < 0.5 {
                continue;
            }
            let flat = self.corners(t).map(|x| {
                let d = x - c;
                [d.dot(u), d.dot(v)]
            });
            let area = disc_triangle_area(a, flat);
            if area > 0.0 {
                out.push((t, area));
                total += area;
            }
        }
        if total <= 0.0 {
            out.clear();
            out.push((own, 1.0));
            return;
        }
        for s in out.iter_mut() {
            s.1 /= total;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn disc_and_triangle_areas_in_closed_form() {
        let big = [[-10.0, -10.0], [10.0, -10.0], [0.0, 10.0]];
        // A disc inside a large triangle: pi r^2.
        assert!((disc_triangle_area(1.0, big) - PI).abs() < 1e-14);
        // A small triangle inside the disc: its own area.
        let small = [[0.1, 0.1], [0.3, 0.1], [0.1, 0.4]];
        assert!((disc_triangle_area(1.0, small) - 0.03).abs() < 1e-15);
        // A half-plane through the centre (a large triangle with an edge on x = 0): half.
        let half = [[0.0, -10.0], [10.0, 0.0], [0.0, 10.0]];
        assert!((disc_triangle_area(1.0, half) - 0.5 * PI).abs() < 1e-14);
        // A circular segment: the part of the unit disc beyond x = 0.5 is
        // acos(0.5) - 0.5 sqrt(1 - 0.25) = pi/3 - sqrt(3)/4.
        let beyond = [[0.5, -10.0], [20.0, 0.0], [0.5, 10.0]];
        let segment = PI / 3.0 - 3f64.sqrt() / 4.0;
        assert!((disc_triangle_area(1.0, beyond) - segment).abs() < 1e-14);
        // A quarter: the first quadrant of the disc (right angle at the centre).
        let quarter = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
        assert!((disc_triangle_area(1.0, quarter) - 0.25 * PI).abs() < 1e-14);
        // Winding does not matter.
        let reversed = [quarter[0], quarter[2], quarter[1]];
        assert_eq!(
            disc_triangle_area(1.0, reversed),
            disc_triangle_area(1.0, quarter)
        );
    }

    /// Two coplanar triangles (a unit square in z = 0 cut along its diagonal).
    fn square() -> (Vec<Vec3>, Vec<[u32; 3]>, Vec<Vec3>) {
        let v = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        (v, vec![[0, 1, 2], [0, 2, 3]], vec![Vec3::Z; 2])
    }

    #[test]
    fn a_contact_on_the_shared_edge_is_split_in_half_and_one_inside_is_not() {
        let (vertices, indices, normals) = square();
        let inward: Vec<[Vec3; 3]> = indices
            .iter()
            .map(|t| inward_normals(t.map(|k| vertices[k as usize])))
            .collect();
        let f = Facets {
            vertices: &vertices,
            indices: &indices,
            normals: &normals,
            inward: &inward,
        };
        let (mut scratch, mut out) = (Vec::new(), Vec::new());
        let all = |s: &mut Vec<u32>| s.extend([0, 1]);
        // On the diagonal, disc radius 0.1: half each.
        let c = Vec3::new(0.5, 0.5, 0.0);
        let disc = |centre| Disc {
            own: 0,
            centre,
            normal: -Vec3::Z,
            radius: 0.1,
        };
        f.shares(disc(c), all, &mut scratch, &mut out);
        assert_eq!(out.len(), 2);
        for (_, w) in &out {
            assert!((w - 0.5).abs() < 1e-14, "{out:?}");
        }
        // Well inside triangle 0 (below the diagonal): all of it, without asking for
        // neighbours.
        let inside = Vec3::new(0.7, 0.2, 0.0);
        let never = |_: &mut Vec<u32>| panic!("the disc is inside its triangle");
        f.shares(disc(inside), never, &mut scratch, &mut out);
        assert_eq!(out, [(0, 1.0)]);
        // Off the diagonal by half the radius: the circular segment beyond the diagonal,
        // pi/3 - sqrt(3)/4 of a unit disc, goes across.
        let off = c + 0.05 * Vec3::new(1.0, -1.0, 0.0).normalize();
        f.shares(disc(off), all, &mut scratch, &mut out);
        let across = (PI / 3.0 - 3f64.sqrt() / 4.0) / PI;
        assert_eq!(out.len(), 2);
        assert!((out[1].1 - across).abs() < 1e-13, "{out:?}");
        assert!((out[0].1 + out[1].1 - 1.0).abs() < 1e-15);
    }
}
