//! Prescribed wall motion: fixed, or rotation about an axis from a start time with an optional
//! linear ramp of the angular speed (SPEC section 1).

use crate::{Quat, Vec3};

/// Rotation about a fixed axis at a prescribed angular speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation {
    /// A point on the axis.
    pub axis_point: Vec3,
    /// Unit axis direction; positive angular speed turns counter-clockwise about it.
    pub axis: Vec3,
    /// Steady angular speed `W` in rad/s.
    pub omega: f64,
    /// Time at which the rotation starts, in s.
    pub start: f64,
    /// Duration of the linear ramp from rest to `omega`, in s (0 for a step).
    pub ramp: f64,
}

impl Rotation {
    /// Angular speed at time `t`.
    pub fn angular_speed(&self, t: f64) -> f64 {
        let since = t - self.start;
        if since <= 0.0 {
            0.0
        } else if since < self.ramp {
            self.omega * since / self.ramp
        } else {
            self.omega
        }
    }

    /// Angle turned since `t = 0`, the exact integral of [`Rotation::angular_speed`].
    pub fn angle(&self, t: f64) -> f64 {
        let since = t - self.start;
        if since <= 0.0 {
            0.0
        } else if since < self.ramp {
            0.5 * self.omega * since * since / self.ramp
        } else {
            self.omega * (since - 0.5 * self.ramp)
        }
    }

    /// Revolutions since `t = 0`.
    pub fn revolutions(&self, t: f64) -> f64 {
        self.angle(t) / std::f64::consts::TAU
    }
}

/// How a wall moves.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Motion {
    #[default]
    Fixed,
    Rotating(Rotation),
}

/// Where a wall is at one instant: its orientation and its angular velocity vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Rotation from the body frame (the geometry as given at `t = 0`) to the world frame.
    pub orientation: Quat,
    /// Angular velocity vector `W(t) axis`.
    pub angular_velocity: Vec3,
    /// Pivot of the rotation.
    pub pivot: Vec3,
    /// Unit rotation axis (zero for a fixed wall).
    pub axis: Vec3,
    /// Angle turned since `t = 0`.
    pub angle: f64,
}

impl Default for Pose {
    fn default() -> Self {
        Self {
            axis: Vec3::ZERO,
            angle: 0.0,
            orientation: Quat::IDENTITY,
            angular_velocity: Vec3::ZERO,
            pivot: Vec3::ZERO,
        }
    }
}

impl Pose {
    /// The pose of a wall with this motion at time `t`.
    pub fn at(motion: &Motion, t: f64) -> Self {
        match motion {
            Motion::Fixed => Self::default(),
            Motion::Rotating(r) => Self {
                orientation: Quat::from_axis_angle(r.axis, r.angle(t)),
                angular_velocity: r.axis * r.angular_speed(t),
                pivot: r.axis_point,
                axis: r.axis,
                angle: r.angle(t),
            },
        }
    }

    /// Velocity of the wall's material point at world position `x`: `u = W x (x - p)`.
    #[inline(always)]
    pub fn velocity_at(&self, x: Vec3) -> Vec3 {
        self.angular_velocity.cross(x - self.pivot)
    }

    /// Distance of `x` from the rotation axis (0 for a fixed wall).
    #[inline(always)]
    pub fn distance_from_axis(&self, x: Vec3) -> f64 {
        let rel = x - self.pivot;
        (rel - rel.dot(self.axis) * self.axis).length()
    }

    /// World position to body frame.
    #[inline(always)]
    pub fn to_body(self, x: Vec3) -> Vec3 {
        self.pivot + self.orientation.inverse() * (x - self.pivot)
    }

    /// Body-frame position to world frame.
    #[inline(always)]
    pub fn to_world(self, x: Vec3) -> Vec3 {
        self.pivot + self.orientation * (x - self.pivot)
    }

    /// Body-frame direction to world frame.
    #[inline(always)]
    pub fn direction_to_world(&self, d: Vec3) -> Vec3 {
        self.orientation * d
    }

    /// World direction to body frame.
    #[inline(always)]
    pub fn direction_to_body(&self, d: Vec3) -> Vec3 {
        self.orientation.inverse() * d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_angle_is_the_integral_of_speed() {
        let r = Rotation {
            axis_point: Vec3::ZERO,
            axis: Vec3::Z,
            omega: 2.0,
            start: 1.0,
            ramp: 0.5,
        };
        // The trapezoidal rule is exact on a piecewise-linear speed whose kinks (t = 1, 1.5)
        // are nodes of the grid.
        let n = 3000;
        let t_end = 3.0;
        let h = t_end / n as f64;
        let integral: f64 = (0..n)
            .map(|k| {
                0.5 * h * (r.angular_speed(k as f64 * h) + r.angular_speed((k + 1) as f64 * h))
            })
            .sum();
        assert!((integral - r.angle(t_end)).abs() < 1e-9);
        assert_eq!(r.angle(3.0), 2.0 * (2.0 - 0.25));
    }

    #[test]
    fn rigid_body_velocity() {
        let r = Rotation {
            axis_point: Vec3::new(1.0, 0.0, 0.0),
            axis: Vec3::Z,
            omega: 3.0,
            start: 0.0,
            ramp: 0.0,
        };
        let pose = Pose::at(&Motion::Rotating(r), 1.0);
        let u = pose.velocity_at(Vec3::new(2.0, 0.0, 5.0));
        assert!((u - Vec3::new(0.0, 3.0, 0.0)).length() < 1e-15);
        let x = Vec3::new(0.3, -0.2, 0.7);
        assert!((pose.to_world(pose.to_body(x)) - x).length() < 1e-15);
    }
}
