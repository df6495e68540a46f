//! Regions of space that fills and factories place spheres in: a box or a cylinder.

use crate::Vec3;
use crate::base::rng::Rng;

/// Where spheres are inserted. The whole sphere lies inside the region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    Box {
        min: Vec3,
        max: Vec3,
    },
    Cylinder {
        centre: Vec3,
        /// Unit axis.
        axis: Vec3,
        radius: f64,
        half_length: f64,
    },
}

impl Region {
    /// Volume of the region.
    pub fn volume(&self) -> f64 {
        match *self {
            Region::Box { min, max } => {
                let e = max - min;
                e.x * e.y * e.z
            }
            Region::Cylinder {
                radius,
                half_length,
                ..
            } => std::f64::consts::PI * radius * radius * 2.0 * half_length,
        }
    }

    /// Whether `x` lies inside the region.
    pub fn contains(&self, x: Vec3) -> bool {
        self.holds(x, 0.0)
    }

    /// The interval the region covers along the unit direction `u`.
    pub fn extent(&self, u: Vec3) -> (f64, f64) {
        match *self {
            Region::Box { min, max } => {
                let (c, h) = (0.5 * (min + max), 0.5 * (max - min));
                let reach = h.x * u.x.abs() + h.y * u.y.abs() + h.z * u.z.abs();
                (c.dot(u) - reach, c.dot(u) + reach)
            }
            Region::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                let along = axis.dot(u);
                let reach =
                    half_length * along.abs() + radius * (1.0 - along * along).max(0.0).sqrt();
                (centre.dot(u) - reach, centre.dot(u) + reach)
            }
        }
    }

    /// The region's axis-aligned bounding box `(min, max)`.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let [x, y, z] = [Vec3::X, Vec3::Y, Vec3::Z].map(|u| self.extent(u));
        (Vec3::new(x.0, y.0, z.0), Vec3::new(x.1, y.1, z.1))
    }

    /// Whether a sphere of radius `r` at `x` lies wholly inside the region.
    pub fn holds(&self, x: Vec3, r: f64) -> bool {
        match *self {
            Region::Box { min, max } => {
                x.cmpge(min + Vec3::splat(r)).all() && x.cmple(max - Vec3::splat(r)).all()
            }
            Region::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                let rel = x - centre;
                let z = rel.dot(axis);
                z.abs() + r <= half_length && (rel - z * axis).length() + r <= radius
            }
        }
    }

    /// A uniformly random centre for a sphere of radius `r` fully inside, or `None` when the
    /// region is too thin for it.
    pub(crate) fn sample(&self, r: f64, rng: &mut Rng) -> Option<Vec3> {
        match *self {
            Region::Box { min, max } => {
                let (lo, hi) = (min + Vec3::splat(r), max - Vec3::splat(r));
                if lo.cmpgt(hi).any() {
                    return None;
                }
                Some(Vec3::new(
                    rng.range(lo.x, hi.x),
                    rng.range(lo.y, hi.y),
                    rng.range(lo.z, hi.z),
                ))
            }
            Region::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                let (rr, hl) = (radius - r, half_length - r);
                if rr <= 0.0 || hl < 0.0 {
                    return None;
                }
                let (u, v) = axis.any_orthonormal_pair();
                // Uniform in the disc: radius ~ sqrt(uniform).
                let rho = rr * rng.uniform().sqrt();
                let phi = rng.range(0.0, std::f64::consts::TAU);
                let z = rng.range(-hl, hl);
                Some(centre + axis * z + u * (rho * phi.cos()) + v * (rho * phi.sin()))
            }
        }
    }
}
