//! Infinite plane wall: a half-space boundary.

use super::ShapeHit;
use crate::Vec3;

/// The plane through `point` with unit `normal` pointing into the particles' side. Everything
/// behind it is solid, so a sphere whose centre has crossed still feels the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub point: Vec3,
    pub normal: Vec3,
}

impl Plane {
    /// SPEC section 2 for a plane: overlap `R - h` with `h` the signed distance of the centre.
    #[inline(always)]
    pub fn query(&self, centre: Vec3, radius: f64, out: &mut Vec<ShapeHit>) {
        let h = (centre - self.point).dot(self.normal);
        if h < radius {
            out.push(ShapeHit::single(
                centre - h * self.normal,
                -self.normal,
                radius - h,
                super::NO_TRIANGLE,
            ));
        }
    }

    /// [`super::Shape::gap`]: a sphere touches while `h < R`.
    pub fn gap(&self, centre: Vec3, radius: f64) -> f64 {
        (centre - self.point).dot(self.normal) - radius
    }

    /// Unchanged by a rotation about an axis parallel to its normal.
    pub fn invariant_under(&self, _pivot: Vec3, axis: Vec3) -> bool {
        super::parallel(self.normal, axis)
    }
}
