//! Drum geometry for mesh walls: the cross-section of a drum with optional lifter bars,
//! extruded along z, with optional end caps. Behind `tumble mesh drum`.
//!
//! The drum's axis is z, centred at the origin, `z` in `[-L/2, L/2]`. Triangles are wound so
//! that their normals point out of the drum's interior (the space the particles fill); with
//! caps the surface is closed and encloses the interior with a positive volume.

use crate::Vec3;
use std::f64::consts::TAU;

/// Shape of a lifter bar's cross-section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LifterProfile {
    /// Straight sides, top as wide as the base.
    Rectangle,
    /// Straight sides, top half as wide as the base.
    Trapezoid,
}

/// Lifter bars along the shell, evenly spaced, the first centred at angle 0 (the +x axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lifters {
    pub count: usize,
    /// Radial height from the shell, m.
    pub height: f64,
    /// Width at the shell, m.
    pub width: f64,
    pub profile: LifterProfile,
}

/// A drum to mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrumSpec {
    pub diameter: f64,
    pub length: f64,
    /// Segments of the full circle (the shell between lifters follows these angles).
    pub segments: usize,
    pub lifters: Option<Lifters>,
}

/// Why a drum cannot be meshed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error("{0}")]
    Invalid(String),
}

/// Largest gap between the tessellated circle and the true one (the sagitta),
/// `R (1 - cos(pi/N))`.
pub fn faceting_error(diameter: f64, segments: usize) -> f64 {
    0.5 * diameter * (1.0 - (std::f64::consts::PI / segments as f64).cos())
}

impl DrumSpec {
    fn check(&self) -> Result<(), GeometryError> {
        let bad = |m: String| Err(GeometryError::Invalid(m));
        if !(self.diameter > 0.0 && self.length > 0.0) {
            return bad("diameter and length must be positive".into());
        }
        if self.segments < 8 {
            return bad(format!(
                "segments = {} is too coarse; use at least 8",
                self.segments
            ));
        }
        if let Some(l) = self.lifters {
            let r = 0.5 * self.diameter;
            if l.count == 0 || !(l.height > 0.0 && l.width > 0.0) {
                return bad("lifters need a count >= 1 and a positive height and width".into());
            }
            if l.height >= 0.5 * r || l.width >= r {
                return bad("lifters must be lower than a quarter of the diameter and narrower than the radius".into());
            }
            let span = 2.0 * (0.5 * l.width / r).asin();
            if span * l.count as f64 >= 0.9 * TAU {
                return bad("the lifters are too wide for their number: they would touch".into());
            }
        }
        Ok(())
    }

    /// The interior's cross-section as a counter-clockwise polygon (x, y).
    pub fn profile(&self) -> Result<Vec<[f64; 2]>, GeometryError> {
        self.check()?;
        let r = 0.5 * self.diameter;
        let n = self.segments;
        let circle = |a: f64| [r * a.cos(), r * a.sin()];
        let Some(l) = self.lifters else {
            return Ok((0..n).map(|k| circle(TAU * k as f64 / n as f64)).collect());
        };
        let half_span = (0.5 * l.width / r).asin();
        let top_half = match l.profile {
            LifterProfile::Rectangle => 0.5 * l.width,
            LifterProfile::Trapezoid => 0.25 * l.width,
        };
        let mut out = Vec::new();
        for k in 0..l.count {
            let centre = TAU * k as f64 / l.count as f64;
            let (c, s) = (centre.cos(), centre.sin());
            // Local frame of the lifter: u along its centreline (outward), v tangential.
            let local = |u: f64, v: f64| [u * c - v * s, u * s + v * c];
            let base = (r * r - 0.25 * l.width * l.width).sqrt();
            let top = r - l.height;
            // Counter-clockwise: up the trailing side, across the top, down the leading side.
            out.push(local(base, -0.5 * l.width));
            out.push(local(top, -top_half));
            out.push(local(top, top_half));
            out.push(local(base, 0.5 * l.width));
            // The shell up to the next lifter, on the global segment angles, leaving out those
            // within half a segment of a lifter (they would make sliver triangles).
            let step = TAU / n as f64;
            let from = centre + half_span;
            let to = TAU * (k + 1) as f64 / l.count as f64 - half_span;
            let mut j = (from / step).floor() as usize + 1;
            loop {
                let a = step * j as f64;
                if a >= to - 0.5 * step {
                    break;
                }
                if a > from + 0.5 * step {
                    out.push(circle(a));
                }
                j += 1;
            }
        }
        Ok(out)
    }

    /// The drum surface: the extruded profile and, with `caps`, the two end discs.
    pub fn triangles(&self, caps: bool) -> Result<Vec<[Vec3; 3]>, GeometryError> {
        let p = self.profile()?;
        let (z0, z1) = (-0.5 * self.length, 0.5 * self.length);
        let mut t = Vec::with_capacity(4 * p.len());
        let at = |q: [f64; 2], z: f64| Vec3::new(q[0], q[1], z);
        for k in 0..p.len() {
            let (a, b) = (p[k], p[(k + 1) % p.len()]);
            // Outward (away from the interior, which lies to the left of a -> b).
            t.push([at(a, z0), at(b, z0), at(b, z1)]);
            t.push([at(a, z0), at(b, z1), at(a, z1)]);
        }
        if caps {
            for [a, b, c] in ear_clip(&p) {
                // The cap at z1 faces +z, the one at z0 faces -z.
                t.push([at(p[a], z1), at(p[b], z1), at(p[c], z1)]);
                t.push([at(p[a], z0), at(p[c], z0), at(p[b], z0)]);
            }
        }
        Ok(t)
    }

    /// Only the end cap at `z = +L/2` (`front = true`, normal +z) or `-L/2` (normal -z).
    pub fn cap(&self, front: bool) -> Result<Vec<[Vec3; 3]>, GeometryError> {
        let p = self.profile()?;
        let z = if front { 0.5 } else { -0.5 } * self.length;
        let at = |q: [f64; 2]| Vec3::new(q[0], q[1], z);
        Ok(ear_clip(&p)
            .into_iter()
            .map(|[a, b, c]| {
                if front {
                    [at(p[a]), at(p[b]), at(p[c])]
                } else {
                    [at(p[a]), at(p[c]), at(p[b])]
                }
            })
            .collect())
    }
}

/// Triangulates a simple counter-clockwise polygon by ear clipping (counter-clockwise
/// triangles). A convex polygon becomes a fan from its first vertex.
pub fn ear_clip(polygon: &[[f64; 2]]) -> Vec<[usize; 3]> {
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let inside = |p: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        cross(a, b, p) > 0.0 && cross(b, c, p) > 0.0 && cross(c, a, p) > 0.0
    };
    let mut idx: Vec<usize> = (0..polygon.len()).collect();
    let mut out = Vec::with_capacity(polygon.len().saturating_sub(2));
    let mut guard = 0;
    while idx.len() > 3 && guard < 10 * polygon.len() * polygon.len() {
        guard += 1;
        let n = idx.len();
        let mut clipped = false;
        for k in 0..n {
            let (i0, i1, i2) = (idx[(k + n - 1) % n], idx[k], idx[(k + 1) % n]);
            let (a, b, c) = (polygon[i0], polygon[i1], polygon[i2]);
            if cross(a, b, c) <= 0.0 {
                continue; // reflex or flat corner
            }
            if idx
                .iter()
                .any(|&j| j != i0 && j != i1 && j != i2 && inside(polygon[j], a, b, c))
            {
                continue;
            }
            out.push([i0, i1, i2]);
            idx.remove(k);
            clipped = true;
            break;
        }
        if !clipped {
            break;
        }
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::wall::MeshShape;

    fn signed_volume(t: &[[Vec3; 3]]) -> f64 {
        t.iter().map(|[a, b, c]| a.dot(b.cross(*c)) / 6.0).sum()
    }

    #[test]
    fn closed_drum_is_watertight_outward_and_has_the_cylinder_volume() {
        let spec = DrumSpec {
            diameter: 0.241,
            length: 0.064,
            segments: 180,
            lifters: None,
        };
        let t = spec.triangles(true).unwrap();
        let m = MeshShape::from_triangles(&t).unwrap();
        assert!(m.info().closed() && m.info().consistently_oriented());
        // Volume of the inscribed 180-gon prism: (N/2) R^2 sin(2 pi/N) L.
        let r = 0.1205;
        let expected = 90.0 * r * r * (TAU / 180.0).sin() * 0.064;
        assert!((signed_volume(&t) / expected - 1.0).abs() < 1e-6);
        assert!(
            (faceting_error(0.241, 180) - r * (1.0 - (std::f64::consts::PI / 180.0).cos())).abs()
                < 1e-15
        );
    }

    #[test]
    fn lifter_drum_is_watertight_and_loses_the_lifter_volume() {
        for profile in [LifterProfile::Rectangle, LifterProfile::Trapezoid] {
            let lifters = Lifters {
                count: 8,
                height: 0.02,
                width: 0.02,
                profile,
            };
            let spec = DrumSpec {
                diameter: 0.241,
                length: 0.064,
                segments: 180,
                lifters: Some(lifters),
            };
            let t = spec.triangles(true).unwrap();
            let m = MeshShape::from_triangles(&t).unwrap();
            assert!(
                m.info().closed() && m.info().consistently_oriented(),
                "{profile:?}"
            );
            let plain = DrumSpec {
                lifters: None,
                ..spec
            };
            let lost = signed_volume(&plain.triangles(true).unwrap()) - signed_volume(&t);
            // Each lifter removes about its cross-section (height times mean width) times L.
            let mean_width = match profile {
                LifterProfile::Rectangle => 0.02,
                LifterProfile::Trapezoid => 0.015,
            };
            let expected = 8.0 * 0.02 * mean_width * 0.064;
            assert!(
                (lost / expected - 1.0).abs() < 0.05,
                "{profile:?}: {lost} vs {expected}"
            );
        }
    }
}
