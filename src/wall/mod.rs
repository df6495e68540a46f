//! Walls: geometry, motion and the loads particles put on them.
//!
//! A wall answers one question for the force kernel: which contacts does a sphere of centre `x`
//! and radius `R` make with me now? ([`Wall::contacts`]). The answer is a list of
//! [`WallHit`]s, so a triangle mesh (several hits per sphere) slots in beside the analytic
//! shapes (at most one) without the kernel knowing which it talks to. Geometry is queried in the
//! wall's body frame: the sphere is moved into it, never the wall.

pub mod cylinder;
pub mod disc;
pub mod plane;

pub use cylinder::CylinderShell;
pub use disc::Disc;
pub use plane::Plane;

use crate::Vec3;
use crate::kinematics::{Motion, Pose};

/// One contact in the frame in which the shape was queried.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeHit {
    /// Closest point of the wall to the sphere centre.
    pub point: Vec3,
    /// Unit normal from the sphere centre towards the wall.
    pub normal: Vec3,
    /// Overlap `dn = R - distance > 0`.
    pub overlap: f64,
}

/// One contact of a sphere with a wall, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallHit {
    pub point: Vec3,
    pub normal: Vec3,
    pub overlap: f64,
    /// The contact point in the wall's body frame, which identifies the contact from one step
    /// to the next (SPEC section 7).
    pub body_point: Vec3,
}

/// The geometry of a wall, in its body frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Plane(Plane),
    Cylinder(CylinderShell),
    Disc(Disc),
}

impl Shape {
    /// Appends the contacts of a sphere (centre in the body frame).
    #[inline]
    pub fn query(&self, centre: Vec3, radius: f64, out: &mut Vec<ShapeHit>) {
        match self {
            Shape::Plane(s) => s.query(centre, radius, out),
            Shape::Cylinder(s) => s.query(centre, radius, out),
            Shape::Disc(s) => s.query(centre, radius, out),
        }
    }

    /// The axis a shape naturally turns about: `(point, unit direction)`.
    pub fn natural_axis(&self) -> (Vec3, Vec3) {
        match self {
            Shape::Plane(s) => (s.point, s.normal),
            Shape::Cylinder(s) => (s.centre, s.axis),
            Shape::Disc(s) => (s.centre, s.normal),
        }
    }

    /// Whether a rotation about this axis leaves the shape where it is (so it can be queried
    /// in world coordinates).
    pub fn invariant_under(&self, pivot: Vec3, axis: Vec3) -> bool {
        match self {
            Shape::Plane(s) => s.invariant_under(pivot, axis),
            Shape::Cylinder(s) => s.invariant_under(pivot, axis),
            Shape::Disc(s) => s.invariant_under(pivot, axis),
        }
    }

    /// Kind name as in case files.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Plane(_) => "plane",
            Shape::Cylinder(_) => "cylinder",
            Shape::Disc(_) => "disc",
        }
    }
}

/// Whether two unit vectors are parallel or anti-parallel to round-off.
pub(crate) fn parallel(a: Vec3, b: Vec3) -> bool {
    a.cross(b).length() < 1e-12
}

/// Whether `x` lies on the line through `p` along unit `axis`, relative to length `scale`.
pub(crate) fn on_line(x: Vec3, p: Vec3, axis: Vec3, scale: f64) -> bool {
    let rel = x - p;
    (rel - rel.dot(axis) * axis).length() <= 1e-12 * scale.max(1.0)
}

/// The force and moment that particles exert on one wall during one force evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallLoad {
    /// Sum of `-F` over the wall's contacts (the reaction of the force on each particle).
    pub force: Vec3,
    /// Sum of `(x_c - p) x (-F)` about the wall's load axis point `p`.
    pub moment: Vec3,
}

/// A wall of a scene.
#[derive(Clone, Debug)]
pub struct Wall {
    pub name: String,
    pub shape: Shape,
    /// Index into the scene's material list.
    pub material: u16,
    pub motion: Motion,
    pose: Pose,
    /// The motion leaves the shape in place (a drum shell turning about its axis).
    invariant: bool,
}

impl Wall {
    pub fn new(name: impl Into<String>, shape: Shape, material: u16, motion: Motion) -> Self {
        let invariant = match &motion {
            Motion::Fixed => true,
            Motion::Rotating(r) => shape.invariant_under(r.axis_point, r.axis),
        };
        Self {
            name: name.into(),
            shape,
            material,
            motion,
            pose: Pose::default(),
            invariant,
        }
    }

    /// Moves the wall to its pose at time `t`.
    pub fn set_time(&mut self, t: f64) {
        self.pose = Pose::at(&self.motion, t);
    }

    /// The current pose.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// Velocity of the wall surface at world point `x`.
    #[inline(always)]
    pub fn velocity_at(&self, x: Vec3) -> Vec3 {
        self.pose.velocity_at(x)
    }

    /// The axis about which the wall's torque is reported: the rotation axis when it rotates,
    /// else the shape's natural axis.
    pub fn load_axis(&self) -> (Vec3, Vec3) {
        match &self.motion {
            Motion::Rotating(r) => (r.axis_point, r.axis),
            Motion::Fixed => self.shape.natural_axis(),
        }
    }

    /// Appends the contacts of a sphere with centre `x` (world) and radius `radius` to `out`,
    /// using `scratch` for the body-frame query.
    #[inline]
    pub fn contacts(
        &self,
        x: Vec3,
        radius: f64,
        scratch: &mut Vec<ShapeHit>,
        out: &mut Vec<WallHit>,
    ) {
        scratch.clear();
        if self.invariant {
            self.shape.query(x, radius, scratch);
            for h in scratch.iter() {
                out.push(WallHit {
                    point: h.point,
                    normal: h.normal,
                    overlap: h.overlap,
                    body_point: self.pose.to_body(h.point),
                });
            }
        } else {
            self.shape.query(self.pose.to_body(x), radius, scratch);
            for h in scratch.iter() {
                out.push(WallHit {
                    point: self.pose.to_world(h.point),
                    normal: self.pose.direction_to_world(h.normal),
                    overlap: h.overlap,
                    body_point: h.point,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Rotation;

    #[test]
    fn shell_contact_is_radial() {
        let shell = CylinderShell {
            centre: Vec3::ZERO,
            axis: Vec3::Z,
            radius: 0.1,
            half_length: 0.05,
        };
        let mut hits = Vec::new();
        shell.query(Vec3::new(0.0, -0.095, 0.01), 0.01, &mut hits);
        assert_eq!(hits.len(), 1);
        assert!((hits[0].overlap - 0.005).abs() < 1e-15);
        assert!((hits[0].normal - Vec3::new(0.0, -1.0, 0.0)).length() < 1e-15);
        assert!((hits[0].point - Vec3::new(0.0, -0.1, 0.01)).length() < 1e-15);
        hits.clear();
        shell.query(Vec3::new(0.0, -0.095, 0.06), 0.01, &mut hits);
        assert!(hits.is_empty(), "beyond the shell's end");
    }

    #[test]
    fn disc_face_and_rim() {
        let disc = Disc {
            centre: Vec3::ZERO,
            normal: Vec3::Z,
            radius: 0.1,
            inner_radius: 0.0,
        };
        let mut hits = Vec::new();
        disc.query(Vec3::new(0.05, 0.0, 0.004), 0.005, &mut hits);
        assert_eq!(hits.len(), 1);
        assert!((hits[0].overlap - 0.001).abs() < 1e-15);
        assert_eq!(hits[0].normal, -Vec3::Z);
        hits.clear();
        // Beyond the rim, 3-4-5 triangle to the edge.
        disc.query(Vec3::new(0.103, 0.0, 0.004), 0.006, &mut hits);
        assert_eq!(hits.len(), 1);
        assert!((hits[0].overlap - 0.001).abs() < 1e-12);
        assert!((hits[0].normal - Vec3::new(-0.6, 0.0, -0.8)).length() < 1e-12);
    }

    #[test]
    fn rotating_plane_is_queried_in_its_body_frame() {
        // A plane y = 0 (normal +y) turning a quarter turn about z becomes x = 0 (normal -x).
        let rotation = Rotation {
            axis_point: Vec3::ZERO,
            axis: Vec3::Z,
            omega: std::f64::consts::FRAC_PI_2,
            start: 0.0,
            ramp: 0.0,
        };
        let mut wall = Wall::new(
            "paddle",
            Shape::Plane(Plane {
                point: Vec3::ZERO,
                normal: Vec3::Y,
            }),
            0,
            Motion::Rotating(rotation),
        );
        wall.set_time(1.0);
        let (mut scratch, mut hits) = (Vec::new(), Vec::new());
        wall.contacts(Vec3::new(-0.5, 3.0, 0.0), 1.0, &mut scratch, &mut hits);
        assert_eq!(hits.len(), 1);
        assert!((hits[0].overlap - 0.5).abs() < 1e-12);
        assert!((hits[0].normal - Vec3::X).length() < 1e-12);
        assert!((hits[0].point - Vec3::new(0.0, 3.0, 0.0)).length() < 1e-12);
    }
}
