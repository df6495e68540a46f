//! Flat disc or annulus: the end cap of a drum.

use super::ShapeHit;
use crate::Vec3;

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
