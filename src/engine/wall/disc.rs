//! Flat disc or annulus: the end cap of a drum.

use super::mesh::candidate::Candidate;
use super::shape::{off_axis, round_extent};
use super::{Geometry, Shape, ShapeHit, ShapeKind};
use crate::Vec3;
use crate::base::case_errors::KeySeg;
use crate::base::section::{KeyType, Section, SectionInfo, SectionKey};
use crate::base::section::{Fallback, Range};

/// A disc (or an annulus when `inner_radius > 0`) centred at `centre` in the plane of unit
/// `normal`, which points into the particles' side.
///
/// A sphere facing the disc face touches it with the face normal; one beyond the rim (or inside
/// the hole) touches the rim edge at its closest point, with the normal from the sphere centre
/// to that point. A centre up to one radius behind the face still feels the face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    pub centre: Vec3,
    pub normal: Vec3,
    pub radius: f64,
    pub inner_radius: f64,
}

impl Disc {
    #[inline(always)]
    pub fn query(&self, centre: Vec3, radius: f64, out: &mut Vec<ShapeHit>) {
        let rel = centre - self.centre;
        let h = rel.dot(self.normal);
        if h >= radius || h <= -radius {
            return;
        }
        let in_plane = rel - h * self.normal;
        let rho = in_plane.length();
        if rho <= self.radius && rho >= self.inner_radius {
            out.push(ShapeHit::single(
                centre - h * self.normal,
                -self.normal,
                radius - h,
                super::NO_TRIANGLE,
            ));
            return;
        }
        if rho <= 0.0 {
            return;
        }
        let rim = if rho > self.radius {
            self.radius
        } else {
            self.inner_radius
        };
        let closest = self.centre + in_plane * (rim / rho);
        let to_rim = closest - centre;
        let distance = to_rim.length();
        if distance < radius && distance > 0.0 {
            out.push(ShapeHit::single(
                closest,
                to_rim / distance,
                radius - distance,
                super::NO_TRIANGLE,
            ));
        }
    }

    /// [`super::Shape::gap`]: a sphere touches the face or the rim only while `|h| < R`.
    pub fn gap(&self, centre: Vec3, radius: f64) -> f64 {
        (centre - self.centre).dot(self.normal).abs() - radius
    }

    /// Unchanged by a rotation about its own normal through its centre.
    pub fn invariant_under(&self, pivot: Vec3, axis: Vec3) -> bool {
        super::parallel(self.normal, axis) && super::on_line(self.centre, pivot, axis, self.radius)
    }
}

impl Geometry for Disc {
    #[inline(always)]
    fn query(&self, centre: Vec3, radius: f64, _: &mut Vec<Candidate>, out: &mut Vec<ShapeHit>) {
        Disc::query(self, centre, radius, out)
    }
    fn gap(&self, x: Vec3, radius: f64) -> Option<f64> {
        Some(Disc::gap(self, x, radius))
    }
    fn natural_axis(&self) -> (Vec3, Vec3) {
        (self.centre, self.normal)
    }
    fn invariant_under(&self, pivot: Vec3, axis: Vec3) -> bool {
        Disc::invariant_under(self, pivot, axis)
    }
    fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let e = round_extent(self.normal, self.radius, 0.0);
        Some((self.centre - e, self.centre + e))
    }
    fn reach(&self, pivot: Vec3, axis: Vec3) -> f64 {
        self.radius + off_axis(self.centre, pivot, axis)
    }
}

/// `kind = "disc"`.
pub const KIND: ShapeKind = ShapeKind {
    keys: SectionInfo {
        name: "disc",
        summary: "A flat end cap, or an annulus when `inner_radius > 0`.",
        keys: &[
            SectionKey::vector("centre", "m", "the centre of the disc"),
            SectionKey::vector(
                "normal",
                "-",
                "the normal towards the particles, of any non-zero length",
            ),
            SectionKey::number("radius", Range::Positive, "m", "the outer radius"),
            SectionKey {
                name: "inner_radius",
                kind: KeyType::Number {
                    default: Fallback::Value(0.0),
                    range: Range::NonNegative,
                },
                unit: "m",
                doc: "the radius of the hole of an annulus, below `radius`",
            },
        ],
    },
    read,
};

/// A disc wall, full or a ring.
fn read(s: &mut Section<'_>, _: &mut super::ShapeInput<'_>) -> Option<Shape> {
    let centre = s.vector("centre");
    let normal = s.direction("normal");
    let radius = s.number("radius");
    let inner = s.number("inner_radius");
    if let (Some(r), Some(inner)) = (radius, inner)
        && inner >= r
    {
        s.problem(
            &[KeySeg::Key("inner_radius".into())],
            format!("inner_radius must lie in [0, radius), got {inner}"),
            "leave it out for a full disc",
        );
        return None;
    }
    Some(Shape::Disc(Disc {
        centre: centre?,
        normal: normal?,
        radius: radius?,
        inner_radius: inner?,
    }))
}
