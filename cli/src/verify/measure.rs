//! Measuring one impact in a running simulation: contact time, largest overlap and force, the
//! force-time curve, and the state after separation.

use tumble::Vec3;
use tumble::api::Simulation;

/// What one impact did to body 0 (and body 1 when there is one).
#[derive(Clone, Debug, Default)]
pub struct Impact {
    /// Duration of the contact. Between two spheres, entry and exit are interpolated linearly
    /// on the signed overlap of their positions across the steps that bracket them; against a
    /// wall, extrapolated from the overlaps of the first and last two contact steps. Both are
    /// second order in dt.
    pub contact_time: f64,
    pub max_overlap: f64,
    /// Largest force on body 0.
    pub max_force: f64,
    /// `(t - t_in, |F|)` of every contact step.
    pub force_curve: Vec<(f64, f64)>,
    pub velocity: [Vec3; 2],
    pub angular_velocity: [Vec3; 2],
}

/// Steps until a contact has begun and ended, then `after` steps more, and reports it. `None`
/// when no contact ended within `max_steps`.
pub fn impact(sim: &mut Simulation, max_steps: usize, after: usize) -> Option<Impact> {
    let mut samples: Vec<(f64, f64, f64)> = Vec::new(); // (t, overlap, |F|)
    let radius = sim.particles().min_radius();
    // Signed overlap of spheres 0 and 1 from their positions, with the time of those positions.
    let pair_overlap = |sim: &Simulation| {
        let p = sim.particles();
        (p.len() >= 2).then(|| p.radius[0] + p.radius[1] - (p.position[1] - p.position[0]).length())
    };
    let (mut crossing_in, mut crossing_out) = (None, None);
    let mut previous = (sim.time(), pair_overlap(sim));
    for _ in 0..max_steps {
        sim.step();
        let now = (sim.time(), pair_overlap(sim));
        if let (Some(a), Some(b)) = (previous.1, now.1) {
            let at = previous.0 + (now.0 - previous.0) * a / (a - b);
            if a <= 0.0 && b > 0.0 && crossing_in.is_none() {
                crossing_in = Some(at);
            }
            if a > 0.0 && b <= 0.0 && crossing_in.is_some() {
                crossing_out = Some(at);
            }
        }
        previous = now;
        let stats = sim.contact_stats();
        if stats.total() > 0 {
            let overlap = stats.max_overlap_ratio * radius;
            samples.push((sim.force_time(), overlap, sim.particles().force[0].length()));
        } else if !samples.is_empty() {
            break;
        }
    }
    if samples.len() < 2 || sim.contact_stats().total() > 0 {
        return None;
    }
    for _ in 0..after {
        sim.step();
    }
    let dt = sim.dt();
    let k = samples.len();
    let rate_in = (samples[1].1 - samples[0].1) / dt;
    let rate_out = (samples[k - 2].1 - samples[k - 1].1) / dt;
    let t_in = crossing_in.unwrap_or(
        samples[0].0
            - if rate_in > 0.0 {
                samples[0].1 / rate_in
            } else {
                0.0
            },
    );
    let t_out = crossing_out.unwrap_or(
        samples[k - 1].0
            + if rate_out > 0.0 {
                samples[k - 1].1 / rate_out
            } else {
                0.0
            },
    );
    let peak = samples.iter().map(|s| s.2).fold(0.0f64, f64::max);
    let p = sim.particles();
    let other = |v: &[Vec3]| if v.len() > 1 { v[1] } else { Vec3::ZERO };
    Some(Impact {
        contact_time: t_out - t_in,
        max_overlap: samples.iter().map(|s| s.1).fold(0.0, f64::max),
        max_force: peak,
        force_curve: samples.iter().map(|s| (s.0 - t_in, s.2)).collect(),
        velocity: [p.velocity[0], other(&p.velocity)],
        angular_velocity: [p.angular_velocity[0], other(&p.angular_velocity)],
    })
}
