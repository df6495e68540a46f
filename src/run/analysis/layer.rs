//! The flowing layer of a rotating drum: the velocity parallel to the free surface against
//! depth, along the normal to the surface through the drum's centre, averaged over the steady
//! window; the layer's thickness, from where that velocity changes sign; and the surface
//! velocity along the chord (the profiles Lethe validates its drum with).
//!
//! In the cross-section (`h`, `v`: [`super::drum::Drum::section_axes`]) each snapshot's fitted
//! surface ([`super::repose::SurfaceFit`]) gives the downslope direction `d` (its `v`
//! component negative) and the upward normal `n`. A bead at `x` (relative to the axis) lies at
//! depth `delta = x_s . n - x . n` below the surface, `x_s` a point of the surface line, and at
//! `s = x . d` along it from the normal through the centre. Its velocity parallel to the
//! surface is `u = U . d`: positive where the layer flows down, negative in the bed carried up
//! by the drum. Beads within `half_width` of the normal line (`|s| < half_width`) make the
//! depth profile, in bins of `bin` depth; the beads of the top bin (`0 <= delta < bin`) make
//! the chord profile, in bins of `bin` along `s`.

use super::repose::SurfaceFit;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The beads of one snapshot in the section: `(h, v, u_h, u_v)`, position relative to the
/// axis and in-plane velocity.
pub type FlowSection = Vec<[f64; 4]>;

/// How the profiles are binned.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayerOptions {
    /// Bin width, m, in depth and along the chord.
    pub bin: f64,
    /// Half-width of the strip about the normal through the centre, m.
    pub half_width: f64,
}

/// The profiles over the window.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LayerProfile {
    /// Bin centres: depth below the surface, m (negative: above it, beads in flight).
    pub depth: Vec<f64>,
    /// Mean velocity parallel to the surface in each depth bin, m/s (positive downslope).
    pub velocity: Vec<f64>,
    /// Beads counted in each depth bin, over all snapshots.
    pub count: Vec<usize>,
    /// Depth where the velocity first turns from downslope to upslope below the surface, m
    /// (linear between the bins that bracket it); `None` if it does not.
    pub thickness: Option<f64>,
    /// Along the chord (bin centres, m from the normal through the centre, positive
    /// downslope): the top layer's mean velocity, m/s, and its count.
    pub chord: Vec<f64>,
    pub surface_velocity: Vec<f64>,
    pub chord_count: Vec<usize>,
    /// Snapshots averaged.
    pub snapshots: usize,
}

/// Sums of the velocities in bins, over snapshots.
#[derive(Clone, Debug)]
pub struct LayerAccumulator {
    options: LayerOptions,
    depth: BTreeMap<i64, (f64, usize)>,
    chord: BTreeMap<i64, (f64, usize)>,
    snapshots: usize,
}

impl LayerAccumulator {
    pub fn new(options: LayerOptions) -> Self {
        Self {
            options,
            depth: BTreeMap::new(),
            chord: BTreeMap::new(),
            snapshots: 0,
        }
    }

    /// Adds one snapshot's beads with its fitted surface.
    pub fn add(&mut self, beads: &[[f64; 4]], surface: &SurfaceFit) {
        let mut d = surface.direction;
        if d[1] > 0.0 {
            d = [-d[0], -d[1]];
        }
        // Upward normal: d turned by +90 degrees has v = d_h >= 0 when d points down and to
        // +h, and the opposite when it points down and to -h.
        let n = if d[0] >= 0.0 {
            [-d[1], d[0]]
        } else {
            [d[1], -d[0]]
        };
        let surface_level = surface.point[0] * n[0] + surface.point[1] * n[1];
        let bin = self.options.bin;
        for &[h, v, uh, uv] in beads {
            let delta = surface_level - (h * n[0] + v * n[1]);
            let s = h * d[0] + v * d[1];
            let u = uh * d[0] + uv * d[1];
            if s.abs() < self.options.half_width {
                let e = self.depth.entry((delta / bin).floor() as i64).or_default();
                e.0 += u;
                e.1 += 1;
            }
            if (0.0..bin).contains(&delta) {
                let e = self.chord.entry((s / bin).floor() as i64).or_default();
                e.0 += u;
                e.1 += 1;
            }
        }
        self.snapshots += 1;
    }

    /// The mean profiles.
    pub fn profile(&self) -> LayerProfile {
        let bin = self.options.bin;
        let centre = |k: i64| (k as f64 + 0.5) * bin;
        let mut p = LayerProfile {
            snapshots: self.snapshots,
            ..Default::default()
        };
        for (&k, &(sum, n)) in &self.depth {
            p.depth.push(centre(k));
            p.velocity.push(sum / n as f64);
            p.count.push(n);
        }
        for (&k, &(sum, n)) in &self.chord {
            p.chord.push(centre(k));
            p.surface_velocity.push(sum / n as f64);
            p.chord_count.push(n);
        }
        p.thickness = sign_change(&p.depth, &p.velocity);
        p
    }
}

/// The first depth below the surface where `u` turns from positive to negative, linear
/// between the two bins that bracket it.
fn sign_change(depth: &[f64], u: &[f64]) -> Option<f64> {
    let below = depth.iter().position(|&d| d >= 0.0)?;
    (below..depth.len().saturating_sub(1)).find_map(|k| {
        (u[k] > 0.0 && u[k + 1] <= 0.0)
            .then(|| depth[k] + (depth[k + 1] - depth[k]) * u[k] / (u[k] - u[k + 1]))
    })
}

/// `layer.csv` (depth profile) and `surface_velocity.csv` (along the chord) in `dir`.
pub fn write(dir: &std::path::Path, p: &LayerProfile) -> std::io::Result<()> {
    use std::fmt::Write;
    let mut text = String::from("depth_m,velocity_m_per_s,count\n");
    for k in 0..p.depth.len() {
        let _ = writeln!(text, "{},{},{}", p.depth[k], p.velocity[k], p.count[k]);
    }
    std::fs::write(dir.join("layer.csv"), text)?;
    let mut text = String::from("chord_m,velocity_m_per_s,count\n");
    for k in 0..p.chord.len() {
        let _ = writeln!(
            text,
            "{},{},{}",
            p.chord[k], p.surface_velocity[k], p.chord_count[k]
        );
    }
    std::fs::write(dir.join("surface_velocity.csv"), text)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point of the surface whose foot on the normal through the centre is the centre's:
    /// `s` is then measured from it.
    fn point() -> [f64; 2] {
        let a = -30f64.to_radians();
        [0.01, 0.01 * a.cos() / -a.sin()]
    }

    /// A surface at 30 degrees through [`point`], falling towards `+h`.
    fn surface() -> SurfaceFit {
        let a = -30f64.to_radians();
        SurfaceFit {
            angle_degrees: -30.0,
            point: point(),
            direction: [-a.cos(), -a.sin()],
            segment: [[0.0; 2]; 2],
            points_fitted: 0,
            rms_residual: 0.0,
            lower_third_degrees: -30.0,
            upper_third_degrees: -30.0,
            airborne_fraction: 0.0,
        }
    }

    /// Beads on a fine lattice below the surface moving parallel to it at `u(delta)`.
    fn field(u: impl Fn(f64, f64) -> f64) -> FlowSection {
        let a = -30f64.to_radians();
        let d = [a.cos(), a.sin()];
        let n = [-d[1], d[0]];
        let (p, step) = (point(), 2.5e-4);
        let mut beads = Vec::new();
        for i in -200..200 {
            for j in 0..200 {
                let (s, delta) = ((i as f64 + 0.5) * step, (j as f64 + 0.5) * step);
                let x = [
                    p[0] + s * d[0] - delta * n[0],
                    p[1] + s * d[1] - delta * n[1],
                ];
                // s measured from the normal through the centre, where the test reads it.
                let s0 = x[0] * d[0] + x[1] * d[1];
                let speed = u(delta, s0);
                beads.push([x[0], x[1], speed * d[0], speed * d[1]]);
            }
        }
        beads
    }

    #[test]
    fn a_linear_layer_gives_its_profile_and_thickness() {
        // u = 0.3 (1 - delta / 0.012): downslope above 12 mm, upslope below. Bins of 1 mm over
        // a lattice of 0.25 mm: each bin's mean is u at its centre (u is linear), and the
        // thickness is where u = 0, to round-off.
        let mut acc = LayerAccumulator::new(LayerOptions {
            bin: 1e-3,
            half_width: 5e-3,
        });
        let u = |delta: f64, _| 0.3 * (1.0 - delta / 0.012);
        acc.add(&field(u), &surface());
        acc.add(&field(u), &surface());
        let p = acc.profile();
        assert_eq!(p.snapshots, 2);
        assert!(p.depth.len() >= 40, "{}", p.depth.len());
        for (d, v) in p.depth.iter().zip(&p.velocity) {
            assert!((v - u(*d, 0.0)).abs() < 1e-12, "at {d}: {v}");
        }
        let t = p.thickness.expect("the velocity changes sign");
        assert!((t - 0.012).abs() < 1e-12, "{t}");
        // 40 lattice columns across the 10 mm strip, 4 rows a bin, 2 snapshots.
        assert_eq!(p.count[0], 2 * 4 * 40);
    }

    #[test]
    fn the_surface_velocity_is_read_along_the_chord() {
        // u = 0.5 + 10 s in the top millimetre: each chord bin's mean is u at its centre (u is
        // linear, and each bin holds 4 lattice points about its centre).
        let mut acc = LayerAccumulator::new(LayerOptions {
            bin: 1e-3,
            half_width: 5e-3,
        });
        let u = |_delta, s: f64| 0.5 + 10.0 * s;
        acc.add(&field(u), &surface());
        let p = acc.profile();
        assert!(p.chord.len() >= 90, "{}", p.chord.len());
        for (s, v) in p.chord.iter().zip(&p.surface_velocity) {
            assert!((v - u(0.0, *s)).abs() < 1e-12, "at {s}: {v}");
        }
    }

    #[test]
    fn a_bed_moving_with_the_drum_has_no_layer() {
        let mut acc = LayerAccumulator::new(LayerOptions {
            bin: 1e-3,
            half_width: 5e-3,
        });
        acc.add(&field(|_, _| -0.1), &surface());
        assert_eq!(acc.profile().thickness, None);
    }
}
