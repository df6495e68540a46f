//! The free surface of a drum's bed and its upper dynamic angle of repose (SPEC section 9).
//!
//! The bed is seen in the drum's cross-section: `h` horizontal (perpendicular to the axis and
//! to gravity), `v` up. In a frame turned by the current estimate of the surface angle, the
//! chord of the bed is cut into bins one mean diameter wide; in each bin the surface is the top
//! of the highest bead that rests on the bed (at least [`SurfaceOptions::support`] other beads
//! within two diameters below it, so that beads in flight are not taken for the surface). A
//! straight line is fitted by least squares to the surface points over the central part of the
//! chord (away from the toe and the shoulder, where the bed meets the wall), and fitted again
//! without the points more than a radius off it (bins the top layer left empty), the frame is turned
//! by the fitted slope, and this repeats until the slope in the turned frame vanishes: the
//! angle is then that of the surface to the horizontal, whatever its steepness.

use serde::{Deserialize, Serialize};

/// A bed in the drum's cross-section (coordinates relative to the drum axis).
#[derive(Clone, Debug, Default)]
pub struct Section {
    /// Horizontal coordinate, m: along `up x axis`.
    pub h: Vec<f64>,
    /// Vertical coordinate (against gravity), m.
    pub v: Vec<f64>,
    pub radius: Vec<f64>,
}

impl Section {
    pub fn len(&self) -> usize {
        self.h.len()
    }

    pub fn is_empty(&self) -> bool {
        self.h.is_empty()
    }

    pub fn push(&mut self, h: f64, v: f64, radius: f64) {
        self.h.push(h);
        self.v.push(v);
        self.radius.push(radius);
    }
}

/// How the surface is found.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceOptions {
    /// Share of the chord, centred, over which the line is fitted.
    pub central_fraction: f64,
    /// Beads within two diameters below a surface bead, in its bin.
    pub support: usize,
}

impl Default for SurfaceOptions {
    fn default() -> Self {
        Self {
            central_fraction: 0.6,
            support: 4,
        }
    }
}

/// A fitted free surface.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SurfaceFit {
    /// Angle of the surface to the horizontal, degrees, positive when it rises towards `+h`.
    pub angle_degrees: f64,
    /// A point of the fitted line and its unit direction, in `(h, v)`.
    pub point: [f64; 2],
    pub direction: [f64; 2],
    /// The fitted segment's ends (the central part of the chord), in `(h, v)`.
    pub segment: [[f64; 2]; 2],
    /// Surface points fitted, and their root-mean-square distance from the line, m.
    pub points_fitted: usize,
    pub rms_residual: f64,
    /// Angles (degrees) of lines fitted to the lower and the upper third of the whole chord's
    /// surface: close for a flat (rolling) bed, apart for a curved (cascading) one.
    pub lower_third_degrees: f64,
    pub upper_third_degrees: f64,
    /// Beads above their bin's surface bead (in flight), as a share of all.
    pub airborne_fraction: f64,
}

/// Least-squares line `t = a + b s`; `None` for fewer than two distinct `s`.
fn fit_line(points: &[[f64; 2]]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let (ms, mt) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p[0] / n, b + p[1] / n));
    let (sxx, sxt) = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p[0] - ms).powi(2), b + (p[0] - ms) * (p[1] - mt))
    });
    if sxx <= 0.0 {
        return None;
    }
    let b = sxt / sxx;
    Some((mt - b * ms, b))
}

/// Surface points in the frame turned by `phi`: `(s, t)` per bin, `s` along the surface and `t`
/// the height of the top of the bin's surface bead; and the count of beads above them.
fn surface_points(bed: &Section, phi: f64, bin: f64, support: usize) -> (Vec<[f64; 2]>, usize) {
    let (c, s) = (phi.cos(), phi.sin());
    let mut beads: Vec<(i64, f64, f64, f64)> = (0..bed.len())
        .map(|i| {
            let along = bed.h[i] * c + bed.v[i] * s;
            let top = -bed.h[i] * s + bed.v[i] * c + bed.radius[i];
            (
                (along / bin).floor() as i64,
                along,
                top,
                2.0 * bed.radius[i],
            )
        })
        .collect();
    // By bin, then from the top down.
    beads.sort_by(|a, b| a.0.cmp(&b.0).then(b.2.total_cmp(&a.2)));
    let mut points = Vec::new();
    let mut airborne = 0;
    let mut start = 0;
    while start < beads.len() {
        let end = start + beads[start..].partition_point(|b| b.0 == beads[start].0);
        let column = &beads[start..end];
        for (k, &(_, along, top, diameter)) in column.iter().enumerate() {
            let below = column[k + 1..]
                .iter()
                .take_while(|b| b.2 >= top - 2.0 * diameter)
                .count();
            if below >= support {
                points.push([along, top]);
                airborne += k;
                break;
            }
        }
        start = end;
    }
    (points, airborne)
}

/// The free surface of `bed`, or `None` when it has too few beads to show one.
pub fn fit_surface(bed: &Section, options: &SurfaceOptions) -> Option<SurfaceFit> {
    if bed.len() < 10 {
        return None;
    }
    let bin = 2.0 * bed.radius.iter().sum::<f64>() / bed.len() as f64;
    let mut phi = 0.0_f64;
    let mut last = None;
    for _ in 0..50 {
        let (points, airborne) = surface_points(bed, phi, bin, options.support);
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[0]), hi.max(p[0]))
            });
        let margin = 0.5 * (1.0 - options.central_fraction) * (hi - lo);
        let central: Vec<[f64; 2]> = points
            .iter()
            .copied()
            .filter(|p| p[0] >= lo + margin && p[0] <= hi - margin)
            .collect();
        let (a, b) = fit_line(&central)?;
        // Refit without the bins whose top bead sits a radius off the line: a bin that the
        // surface layer happens to leave empty shows a bead of the layer below.
        let central: Vec<[f64; 2]> = central
            .into_iter()
            .filter(|p| (p[1] - a - b * p[0]).abs() <= 0.5 * bin)
            .collect();
        let (a, b) = fit_line(&central)?;
        let turn = b.atan();
        last = Some((
            phi,
            points,
            central,
            a,
            b,
            lo + margin,
            hi - margin,
            airborne,
        ));
        if turn.abs() < 1e-9 {
            break;
        }
        phi += turn;
    }
    let (phi, points, central, a, b, s0, s1, airborne) = last?;
    // Back to (h, v): the frame's axes are e = (cos phi, sin phi) and n = (-sin phi, cos phi).
    let (c, s) = (phi.cos(), phi.sin());
    let to_world = |along: f64, t: f64| [along * c - t * s, along * s + t * c];
    let angle = phi + b.atan();
    let residuals: f64 = central
        .iter()
        .map(|p| (p[1] - a - b * p[0]).powi(2) / (1.0 + b * b))
        .sum();
    // The thirds at either end of the chord, in the order of `s`: `s` runs uphill when the
    // surface rises towards `+h`, downhill otherwise.
    let third = |first: bool| {
        let (lo, hi) = (points[0][0], points[points.len() - 1][0]);
        let cut = if first {
            lo + (hi - lo) / 3.0
        } else {
            hi - (hi - lo) / 3.0
        };
        let part: Vec<[f64; 2]> = points
            .iter()
            .copied()
            .filter(|p| if first { p[0] <= cut } else { p[0] >= cut })
            .collect();
        fit_line(&part).map_or(f64::NAN, |(_, b)| (phi + b.atan()).to_degrees())
    };
    let uphill = angle >= 0.0;
    Some(SurfaceFit {
        angle_degrees: angle.to_degrees(),
        point: to_world(0.0, a),
        direction: [angle.cos(), angle.sin()],
        segment: [to_world(s0, a + b * s0), to_world(s1, a + b * s1)],
        points_fitted: central.len(),
        rms_residual: (residuals / central.len() as f64).sqrt(),
        lower_third_degrees: third(uphill),
        upper_third_degrees: third(!uphill),
        airborne_fraction: airborne as f64 / bed.len() as f64,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::base::rng::Rng;

    /// A synthetic bed in a drum of radius 0.12 m, beads of radius `r` = 5 mm, with its free
    /// surface the line through `(0, level)` at `angle` degrees: a surface layer of beads along
    /// the line (gaps of 0 to 0.3 r between neighbours, tops 0 to 0.2 r below the line, as in a
    /// random close packing's top layer) over an interior of beads on a jittered square lattice
    /// (turned by a random angle) whose tops stay at least r below the line. Every bead lies
    /// wholly inside the drum.
    pub(crate) fn synthetic_bed(angle: f64, level: f64, seed: u64) -> Section {
        let (drum, r) = (0.12_f64, 0.005_f64);
        let mut rng = Rng::new(seed);
        let (e, n) = {
            let a = angle.to_radians();
            ([a.cos(), a.sin()], [-a.sin(), a.cos()])
        };
        // Height of (h, v) above the line.
        let above = |h: f64, v: f64| h * n[0] + (v - level) * n[1];
        let inside = |h: f64, v: f64| h.hypot(v) + r <= drum;
        let mut bed = Section::default();
        for layer in 0..3 {
            let mut along = -drum + rng.range(0.0, 2.0 * r);
            while along < drum {
                let depth = r + rng.range(0.0, 0.2) * r;
                let (h, v) = (
                    along * e[0] - depth * n[0],
                    level + along * e[1] - depth * n[1],
                );
                if inside(h, v) {
                    bed.push(h, v, r);
                }
                along += 2.0 * r + rng.range(0.0, 0.3) * r;
            }
            let turn = rng.range(0.0, std::f64::consts::FRAC_PI_2);
            let (c, s) = (turn.cos(), turn.sin());
            let k = (drum / (2.0 * r)).ceil() as i64 + 2;
            for i in -k..=k {
                for j in -k..=k {
                    let (x, y) = (i as f64 * 2.0 * r, j as f64 * 2.0 * r);
                    let h = x * c - y * s + rng.range(-0.15, 0.15) * r + f64::from(layer) * r;
                    let v = x * s + y * c + rng.range(-0.15, 0.15) * r;
                    if inside(h, v) && above(h, v) + r <= -r {
                        bed.push(h, v, r);
                    }
                }
            }
        }
        bed
    }

    #[test]
    fn recovers_known_surface_angles() {
        // The acceptance test: 0 to 60 degrees within 0.5 degree. The surface beads'
        // tops scatter by 0.2 r about a line parallel to the true surface, over the some 12
        // bins of the central 60% of a chord of about 0.2 m.
        for angle in [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0] {
            for seed in 0..10 {
                let bed = synthetic_bed(angle, -0.03, seed);
                let fit = fit_surface(&bed, &SurfaceOptions::default()).unwrap();
                assert!(
                    (fit.angle_degrees - angle).abs() < 0.5,
                    "{angle} deg (seed {seed}): fitted {}",
                    fit.angle_degrees
                );
                // Only at the chord's ends, where bins thin out, may a top bead lack support.
                assert!(fit.airborne_fraction < 0.01, "{}", fit.airborne_fraction);
            }
        }
    }

    /// A bed whose surface is two straight pieces meeting at `h = 0`: `lower` degrees below,
    /// `upper` degrees above, rising towards `+h` (`mirror`: towards `-h`). Every surface bead
    /// sits on a short stack of beads, so that it counts as resting on the bed.
    fn kinked_bed(lower: f64, upper: f64, mirror: bool) -> Section {
        let (r, half_chord) = (0.005_f64, 0.1_f64);
        let mut bed = Section::default();
        let mut h = -half_chord;
        while h <= half_chord {
            let slope = if h < 0.0 { lower } else { upper };
            let v = h * slope.to_radians().tan() - r;
            for k in 0..6 {
                let x = if mirror { -h } else { h };
                bed.push(x, v - f64::from(k) * 0.3 * r, r);
            }
            h += 0.3 * r;
        }
        bed
    }

    #[test]
    fn thirds_are_named_by_height() {
        // The shallow piece is the lower one whichever way the surface rises; the thirds'
        // fits see only their own piece (the kink is in the middle third), so they recover
        // the pieces' angles up to the bead discretisation.
        for mirror in [false, true] {
            let fit =
                fit_surface(&kinked_bed(20.0, 45.0, mirror), &SurfaceOptions::default()).unwrap();
            let (lower, upper) = (fit.lower_third_degrees.abs(), fit.upper_third_degrees.abs());
            assert!((lower - 20.0).abs() < 1.0, "mirror {mirror}: lower {lower}");
            assert!((upper - 45.0).abs() < 1.0, "mirror {mirror}: upper {upper}");
        }
    }

    #[test]
    fn beads_in_flight_are_not_the_surface() {
        let mut bed = synthetic_bed(35.0, -0.02, 9);
        let clean = fit_surface(&bed, &SurfaceOptions::default()).unwrap();
        // Twenty beads scattered 4 to 8 diameters above the surface.
        let mut rng = Rng::new(4);
        let (e, n) = (clean.direction, [-clean.direction[1], clean.direction[0]]);
        for _ in 0..20 {
            let (along, up) = (rng.range(-0.06, 0.06), rng.range(0.04, 0.08));
            bed.push(
                clean.point[0] + along * e[0] + up * n[0],
                clean.point[1] + along * e[1] + up * n[1],
                0.005,
            );
        }
        let fit = fit_surface(&bed, &SurfaceOptions::default()).unwrap();
        assert!(
            (fit.angle_degrees - 35.0).abs() < 0.5,
            "{}",
            fit.angle_degrees
        );
        let flying = fit.airborne_fraction - clean.airborne_fraction;
        assert!(flying * bed.len() as f64 >= 15.0, "{flying}");
    }
}
