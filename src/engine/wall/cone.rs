//! Inner conical shell of finite length: the conical head of a ball mill, a hopper's wall.
//!
//! The shell is the surface swept by the segment (its generatrix) from `(z, r) = (-h,
//! start_radius)` to `(h, end_radius)` turned about the axis, `z` along the axis from the centre
//! and `r` the distance from it. A sphere is queried in that half-plane: its signed distance
//! `s` from the generatrix's line (positive on the axis's side) gives the overlap `R - s`, as a
//! cylinder's does (`s = R_c - r` when both radii are equal).

use super::mesh::candidate::Candidate;
use super::shape::off_axis;
use super::{Geometry, Shape, ShapeHit, ShapeKind};
use crate::Vec3;
use crate::base::case_errors::KeySeg;
use crate::base::section::{Section, SectionInfo, SectionKey};
use crate::base::section::Range;

/// The inside of a truncated cone about the line through `centre` along unit `axis`: radius
/// `start_radius` at `centre - half_length axis` and `end_radius` at `centre + half_length
/// axis`. As for a cylinder shell, spheres whose centres lie beyond the ends of the generatrix
/// do not touch it, and a centre pushed past the shell still feels it (the solid is everything
/// outside).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConeShell {
    pub centre: Vec3,
    pub axis: Vec3,
    pub start_radius: f64,
    pub end_radius: f64,
    pub half_length: f64,
}

impl ConeShell {
    /// The generatrix's unit direction `(u_z, u_r)` and length.
    fn generatrix(&self) -> ((f64, f64), f64) {
        let (dz, dr) = (2.0 * self.half_length, self.end_radius - self.start_radius);
        let length = dz.hypot(dr);
        ((dz / length, dr / length), length)
    }

    /// Where the centre `x` lies: the distance `w` along the generatrix from its start, the
    /// signed distance `s` from its line (positive on the axis's side), the generatrix's
    /// length, the inward normal in the half-plane `(n_z, n_r)`, and the radial offset.
    fn locate(&self, x: Vec3) -> (f64, f64, f64, (f64, f64), Vec3) {
        let rel = x - self.centre;
        let z = rel.dot(self.axis);
        let radial = rel - z * self.axis;
        let r = radial.length();
        let ((uz, ur), length) = self.generatrix();
        let (pz, pr) = (z + self.half_length, r - self.start_radius);
        let n = (ur, -uz);
        (pz * uz + pr * ur, pz * n.0 + pr * n.1, length, n, radial)
    }

    /// The sphere's contact with the shell, if it overlaps it: the normal points from the
    /// sphere towards the shell.
    #[inline]
    pub fn query(&self, centre: Vec3, radius: f64, out: &mut Vec<ShapeHit>) {
        let (w, s, length, (nz, nr), radial) = self.locate(centre);
        if w < 0.0 || w > length || s >= radius {
            return;
        }
        let r = radial.length();
        if r <= 0.0 {
            return; // on the axis: the sphere would touch along a ring (see the kind's docs)
        }
        let inward = nz * self.axis + nr * (radial / r);
        out.push(ShapeHit::single(
            centre - s * inward,
            -inward,
            radius - s,
            super::NO_TRIANGLE,
        ));
    }

    /// A sphere touches only while its centre projects onto the generatrix and lies less
    /// than `R` inside its line: the largest of the three distances to those half-planes.
    pub fn gap(&self, centre: Vec3, radius: f64) -> f64 {
        let (w, s, length, _, _) = self.locate(centre);
        (s - radius).max(-w).max(w - length)
    }
}

impl Geometry for ConeShell {
    #[inline(always)]
    fn query(&self, centre: Vec3, radius: f64, _: &mut Vec<Candidate>, out: &mut Vec<ShapeHit>) {
        ConeShell::query(self, centre, radius, out)
    }
    fn gap(&self, x: Vec3, radius: f64) -> Option<f64> {
        Some(ConeShell::gap(self, x, radius))
    }
    fn natural_axis(&self) -> (Vec3, Vec3) {
        (self.centre, self.axis)
    }
    fn turns_about_natural_axis(&self) -> bool {
        true
    }
    /// Unchanged by a rotation about its own axis.
    fn invariant_under(&self, pivot: Vec3, axis: Vec3) -> bool {
        let scale = self.start_radius.max(self.end_radius);
        super::parallel(self.axis, axis) && super::on_line(self.centre, pivot, axis, scale)
    }
    /// The box of its two end circles, whose hull holds the shell.
    fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let ends = self.ends();
        let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
        for (c, r) in ends {
            let e = super::shape::round_extent(self.axis, r, 0.0);
            lo = lo.min(c - e);
            hi = hi.max(c + e);
        }
        Some((lo, hi))
    }
    /// The farther end circle's: the distance from a line is convex along the generatrix.
    fn reach(&self, pivot: Vec3, axis: Vec3) -> f64 {
        self.ends()
            .iter()
            .map(|&(c, r)| off_axis(c, pivot, axis) + r)
            .fold(0.0, f64::max)
    }
}

impl ConeShell {
    /// The centres and radii of its two end circles.
    fn ends(&self) -> [(Vec3, f64); 2] {
        let h = self.half_length * self.axis;
        [
            (self.centre - h, self.start_radius),
            (self.centre + h, self.end_radius),
        ]
    }
}

/// `kind = "cone"`.
pub const KIND: ShapeKind = ShapeKind {
    keys: SectionInfo {
        name: "cone",
        summary: "The inner shell of a truncated cone (the particles are inside): the conical \
                  head of a ball mill, a hopper. Open at its ends, like a cylinder. A sphere whose \
                  centre reaches the axis would touch it along a ring, which one contact does not \
                  model: keep the narrow radius above the particles'.",
        keys: &[
            SectionKey::vector("centre", "m", "the centre of the shell, half way along it"),
            SectionKey::vector("axis", "-", "the direction of its axis, of any non-zero length"),
            SectionKey::number(
                "start_radius",
                Range::NonNegative,
                "m",
                "the inner radius at `centre - length/2` along the axis",
            ),
            SectionKey::number(
                "end_radius",
                Range::NonNegative,
                "m",
                "the inner radius at `centre + length/2` along the axis (not both zero)",
            ),
            SectionKey::number("length", Range::Positive, "m", "the length along the axis"),
        ],
    },
    read,
};

/// A cone wall: both radii known, not both zero.
fn read(s: &mut Section<'_>, _: &mut super::ShapeInput<'_>) -> Option<Shape> {
    let centre = s.vector("centre");
    let axis = s.direction("axis");
    let (start, end) = (s.number("start_radius")?, s.number("end_radius")?);
    let length = s.number("length");
    if start == 0.0 && end == 0.0 {
        s.problem(
            &[KeySeg::Key("end_radius".into())],
            "a cone needs a radius above zero at one end at least",
            "give start_radius or end_radius a value > 0 (equal radii make a cylinder)",
        );
        return None;
    }
    Some(Shape::Cone(ConeShell {
        centre: centre?,
        axis: axis?,
        start_radius: start,
        end_radius: end,
        half_length: 0.5 * length?,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::wall::CylinderShell;

    /// A small generator of points, for the property checks.
    fn points(n: usize, scale: f64) -> Vec<Vec3> {
        let mut rng = crate::base::rng::Rng::new(11);
        (0..n)
            .map(|_| {
                Vec3::new(
                    rng.range(-scale, scale),
                    rng.range(-scale, scale),
                    rng.range(-scale, scale),
                )
            })
            .collect()
    }

    fn hits(f: impl Fn(&mut Vec<ShapeHit>)) -> Vec<ShapeHit> {
        let mut out = Vec::new();
        f(&mut out);
        out
    }

    #[test]
    fn with_equal_radii_it_is_the_cylinder() {
        // The cylinder shell is a second implementation of the equal-radii cone.
        let axis = Vec3::new(0.3, -0.2, 0.9).normalize();
        let centre = Vec3::new(0.01, 0.02, -0.03);
        let cone = ConeShell {
            centre,
            axis,
            start_radius: 0.1,
            end_radius: 0.1,
            half_length: 0.08,
        };
        let cyl = CylinderShell {
            centre,
            axis,
            radius: 0.1,
            half_length: 0.08,
        };
        let mut touching = 0;
        for x in points(20000, 0.14) {
            let (a, b) = (
                hits(|o| cone.query(x, 0.01, o)),
                hits(|o| cyl.query(x, 0.01, o)),
            );
            // Points within round-off of the ends may fall either side.
            let z = (x - centre).dot(axis).abs();
            if (z - 0.08).abs() < 1e-12 {
                continue;
            }
            assert_eq!(a.len(), b.len(), "at {x}");
            for (p, q) in a.iter().zip(&b) {
                // Round-off of the two ways of writing one distance: a few ulps of 0.1 m.
                assert!((p.overlap - q.overlap).abs() < 1e-15, "at {x}");
                assert!((p.point - q.point).length() < 1e-15, "at {x}");
                assert!((p.normal - q.normal).length() < 1e-13, "at {x}");
                touching += 1;
            }
            assert!((cone.gap(x, 0.01) - cyl.gap(x, 0.01)).abs() < 1e-15, "at {x}");
        }
        assert!(touching > 1000, "{touching} contacts compared");
    }

    #[test]
    fn the_contact_is_the_closest_point_of_the_generatrix() {
        // Along +z, from radius 0.05 at z = -0.1 to 0.15 at z = 0.1: at a point of the
        // x-z plane, the contact is the foot of the perpendicular on the segment from
        // (-0.1, 0.05) to (0.1, 0.15), and the overlap R minus the distance to it.
        let cone = ConeShell {
            centre: Vec3::ZERO,
            axis: Vec3::Z,
            start_radius: 0.05,
            end_radius: 0.15,
            half_length: 0.1,
        };
        let (a, b): ((f64, f64), (f64, f64)) = ((-0.1, 0.05), (0.1, 0.15));
        let radius = 0.02;
        for &(z, x) in &[(0.0f64, 0.09f64), (0.05, 0.11), (-0.08, 0.04), (0.02, 0.2)] {
            let (dz, dr) = (b.0 - a.0, b.1 - a.1);
            let t = ((z - a.0) * dz + (x - a.1) * dr) / (dz * dz + dr * dr);
            let foot = (a.0 + t * dz, a.1 + t * dr);
            let d = (z - foot.0).hypot(x - foot.1);
            let inside = x < foot.1;
            let got = hits(|o| cone.query(Vec3::new(x, 0.0, z), radius, o));
            let overlap = if inside { radius - d } else { radius + d };
            if overlap <= 0.0 {
                assert!(got.is_empty(), "at ({z}, {x})");
                continue;
            }
            let h = got[0];
            assert!((h.overlap - overlap).abs() < 1e-15, "at ({z}, {x}): {h:?}");
            assert!((h.point - Vec3::new(foot.1, 0.0, foot.0)).length() < 1e-15);
            // The normal points out of the cone, across the generatrix.
            let out = Vec3::new(dz, 0.0, -dr).normalize();
            assert!((h.normal - out).length() < 1e-14, "{h:?}");
        }
    }

    #[test]
    fn the_gap_bounds_the_distance_to_touching_and_moves_no_faster_than_the_centre() {
        let cone = ConeShell {
            centre: Vec3::new(0.0, 0.01, 0.0),
            axis: Vec3::new(1.0, 1.0, 0.0).normalize(),
            start_radius: 0.12,
            end_radius: 0.03,
            half_length: 0.06,
        };
        let radius = 0.008;
        let xs = points(5000, 0.15);
        for (x, y) in xs.iter().zip(xs.iter().skip(1)) {
            let (gx, gy) = (cone.gap(*x, radius), cone.gap(*y, radius));
            if !hits(|o| cone.query(*x, radius, o)).is_empty() {
                assert!(gx <= 0.0, "touching at {x} with gap {gx}");
            }
            assert!((gx - gy).abs() <= (*x - *y).length() * (1.0 + 1e-12), "{x} {y}");
        }
    }

    #[test]
    fn its_bounds_and_reach_hold_the_shell() {
        let cone = ConeShell {
            centre: Vec3::new(0.02, 0.0, 0.01),
            axis: Vec3::new(0.2, 0.1, 1.0).normalize(),
            start_radius: 0.1,
            end_radius: 0.04,
            half_length: 0.05,
        };
        let (lo, hi) = Geometry::bounds(&cone).unwrap();
        // About a tilted line the reach is an upper bound; about a parallel one it is the
        // farthest point's distance.
        let tilted = (Vec3::new(0.0, 0.01, 0.0), Vec3::new(0.0, 0.3, 1.0).normalize());
        let parallel = (Vec3::new(0.03, -0.02, 0.0), cone.axis);
        let (u, v) = cone.axis.any_orthonormal_pair();
        let mut widest = [0.0f64; 2];
        for a in 0..=200 {
            for b in 0..360 {
                let t = a as f64 / 200.0;
                let z = -cone.half_length + t * 2.0 * cone.half_length;
                let r = cone.start_radius + t * (cone.end_radius - cone.start_radius);
                let phi = f64::from(b).to_radians();
                let p = cone.centre + z * cone.axis + r * (phi.cos() * u + phi.sin() * v);
                assert!(p.cmpge(lo - 1e-15).all() && p.cmple(hi + 1e-15).all(), "{p}");
                for (w, (pivot, axis)) in widest.iter_mut().zip([tilted, parallel]) {
                    *w = w.max(off_axis(p, pivot, axis));
                }
            }
        }
        let reach = |(pivot, axis)| Geometry::reach(&cone, pivot, axis);
        assert!(widest[0] <= reach(tilted), "{widest:?}");
        // The sampled circle misses the farthest point by at most 1 - cos(0.5 degree).
        let parallel_reach = reach(parallel);
        assert!(widest[1] <= parallel_reach + 1e-15, "{widest:?}");
        assert!(widest[1] > parallel_reach * (1.0 - 4e-5), "{widest:?} {parallel_reach}");
    }
}
