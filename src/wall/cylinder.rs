//! Inner cylinder shell of finite length: the mantle of a drum.

use super::ShapeHit;
use crate::Vec3;

/// The inside of a cylinder of `radius` about the line through `centre` along unit `axis`,
/// extending `half_length` either side of `centre`. Spheres whose centres lie beyond the ends
/// do not touch it (end caps close a drum); spheres inside feel the shell as a concave wall,
/// and a centre pushed past the shell still feels it (the solid is everything outside).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CylinderShell {
    pub centre: Vec3,
    pub axis: Vec3,
    pub radius: f64,
    pub half_length: f64,
}

impl CylinderShell {
    /// Overlap `R - (R_c - r)` with `r` the centre's distance from the axis; the normal is
    /// radial, from the sphere towards the shell.
    #[inline(always)]
    pub fn query(&self, centre: Vec3, radius: f64, out: &mut Vec<ShapeHit>) {
        let rel = centre - self.centre;
        let z = rel.dot(self.axis);
        if z.abs() > self.half_length {
            return;
        }
        let radial = rel - z * self.axis;
        // Clear of the shell: r <= R_c - R, tested on squares to skip the root.
        let clear = self.radius - radius;
        let r_sq = radial.length_squared();
        if clear > 0.0 && r_sq <= clear * clear {
            return;
        }
        let r = r_sq.sqrt();
        let gap = self.radius - r;
        if gap >= radius || r <= 0.0 {
            return;
        }
        let normal = radial / r;
        out.push(ShapeHit::single(
            self.centre + z * self.axis + self.radius * normal,
            normal,
            radius - gap,
            super::NO_TRIANGLE,
        ));
    }

    /// [`super::Shape::gap`]: a sphere touches only while `|z| <= half_length` and
    /// `r > R_c - R` (see [`CylinderShell::query`]).
    pub fn gap(&self, centre: Vec3, radius: f64) -> f64 {
        let rel = centre - self.centre;
        let z = rel.dot(self.axis);
        let r = (rel - z * self.axis).length();
        (z.abs() - self.half_length).max(self.radius - radius - r)
    }

    /// Unchanged by a rotation about its own axis.
    pub fn invariant_under(&self, pivot: Vec3, axis: Vec3) -> bool {
        super::parallel(self.axis, axis) && super::on_line(self.centre, pivot, axis, self.radius)
    }
}
