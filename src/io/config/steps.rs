//! The time step of the case file (`[simulation]`): its values, its limits (SPEC section 6) against the contacts' time scales, the impact speed they are taken at and the default Verlet skin.

use super::KeySeg;
use super::model::*;
use super::problems::Problems;
use super::schema::*;
use crate::Vec3;
use crate::base::format::{sig, sig_below};
use crate::engine::contact::select::BuiltLaws;
use crate::engine::kinematics::Motion;
use crate::engine::material::Material;
use crate::engine::particles::ParticleInit;
use crate::engine::wall::{Shape, Wall};
use crate::io::scene::TimeStepReport;

/// SPEC section 6: `dt` may be at most this fraction of the Rayleigh time.
pub const MAX_DT_FRACTION_OF_RAYLEIGH: f64 = 0.3;

/// SPEC section 6: an elastic contact at the impact speed must last at least this many steps.
pub const MIN_STEPS_PER_CONTACT: f64 = 20.0;

/// `dt` may be at most this fraction of the shortest critical step the parts declare
/// ([`crate::engine::contact::StepLimits`]): the Rayleigh criterion's fraction, which also keeps a
/// particle stable under up to 11 such springs acting along one line (the frequency grows as
/// the square root of the summed stiffness, `1/sqrt(11) = 0.30`), more than a packing of
/// spheres can put there.
pub const MAX_DT_FRACTION_OF_CRITICAL: f64 = 0.3;

/// Largest distance a particle at the impact speed may move in one step, as a fraction of the
/// smallest radius (tunnelling through thin walls).
pub const MAX_TRAVEL_PER_STEP: f64 = 0.1;

/// The most steps a run may have: 1e12 steps is years of CPU time for one particle.
pub(super) const MAX_STEPS: f64 = 1e12;

/// `[simulation]`: the step, the duration, the output interval, gravity, the impact speed and
/// the overlap limit. Returns gravity and the overlap limit.
pub(super) fn simulation_values(pr: &mut Problems, sim: &SimulationSection) -> (Vec3, f64) {
    pr.positive(k!["simulation", "dt"], sim.dt, "dt");
    pr.positive(k!["simulation", "duration"], sim.duration, "duration");
    let steps = sim.duration / sim.dt;
    if sim.dt > 0.0 && sim.duration > 0.0 && (steps.is_nan() || steps > MAX_STEPS) {
        pr.fix(
            k!["simulation", "dt"],
            format!(
                "duration / dt = {} steps, more than any run can take ({MAX_STEPS:.0e})",
                sig(steps)
            ),
            "raise dt to the stable limit `tumble check` reports, or shorten duration",
        );
    }
    if sim.output_every == 0 {
        pr.fix(
            k!["simulation", "output_every"],
            "output_every must be at least 1 step",
            "set output_every = 1000 (steps between timeseries rows)",
        );
    }
    let gravity = Vec3::from_array(sim.gravity);
    if !gravity.is_finite() {
        pr.fix(
            k!["simulation", "gravity"],
            "gravity must be finite",
            "gravity = [0, -9.81, 0]",
        );
    }
    if let Some(v) = sim.impact_velocity {
        pr.positive(k!["simulation", "impact_velocity"], v, "impact_velocity");
    }
    let max_overlap_ratio = sim.max_overlap_ratio.unwrap_or(0.3);
    if !(max_overlap_ratio > 0.0 && max_overlap_ratio <= 1.0) {
        pr.fix(
            k!["simulation", "max_overlap_ratio"],
            format!("max_overlap_ratio must be in (0, 1], got {max_overlap_ratio}"),
            "leave it out (default 0.3)",
        );
    }

    (gravity, max_overlap_ratio)
}

/// The time-step limits of SPEC section 6 (Rayleigh time, contact time) and the tunnelling
/// limit, checked against `dt` unless `allow_large_dt`.
pub(super) fn time_step(
    pr: &mut Problems,
    sim: &SimulationSection,
    laws: &BuiltLaws,
    materials: &[Material],
    meeting: &Meeting,
    (impact_velocity, estimated): (f64, bool),
) -> TimeStepReport {
    let (rayleigh, contact_time, critical) = time_scales(laws, materials, meeting, impact_velocity);
    let limit = (contact_time / MIN_STEPS_PER_CONTACT)
        .min(rayleigh.map_or(f64::INFINITY, |t| MAX_DT_FRACTION_OF_RAYLEIGH * t))
        .min(critical.map_or(f64::INFINITY, |c| MAX_DT_FRACTION_OF_CRITICAL * c.time));
    if sim.dt > limit && !sim.allow_large_dt {
        let rayleigh_text = rayleigh.map_or("not used (linear spring)".to_string(), |t| {
            format!("{} s", sig(t))
        });
        let part_text = critical.map_or(String::new(), |c| {
            format!(
                ", shortest critical step of a part h_c = {} s ({}; limit {MAX_DT_FRACTION_OF_CRITICAL} h_c)",
                sig(c.time),
                c.describe(materials),
            )
        });
        pr.fix(
            k!["simulation", "dt"],
            format!(
                "dt = {} s is above the stable limit {} s: Rayleigh time t_R = {rayleigh_text} \
                 (limit {MAX_DT_FRACTION_OF_RAYLEIGH} t_R), shortest elastic contact time t_c = {} s at an impact speed of \
                 {} m/s{} (limit t_c/{MIN_STEPS_PER_CONTACT}){part_text}",
                sig(sim.dt),
                sig(limit),
                sig(contact_time),
                sig(impact_velocity),
                if estimated { " (estimated; set [simulation] impact_velocity)" } else { "" }
            ),
            format!("set dt <= {}, lower youngs_modulus, or set allow_large_dt = true if you know better", sig_below(limit)),
        );
    }
    let radius_min = &meeting.radius_min;
    // Tunnelling: a particle must not move a good part of its radius in one step, or it can
    // pass through a thin wall (a mesh sheet) between two force evaluations.
    let r_smallest = radius_min.iter().copied().fold(f64::INFINITY, f64::min);
    let travel = impact_velocity * sim.dt;
    if travel > MAX_TRAVEL_PER_STEP * r_smallest && !sim.allow_large_dt {
        pr.fix(
            k!["simulation", "dt"],
            format!(
                "at {} m/s a particle moves {} m per step, {} radii of the smallest \
                 sphere ({} m; limit {:.0}% of a radius): it could pass through a thin wall without \
                 touching it",
                sig(impact_velocity),
                sig(travel),
                sig(travel / r_smallest),
                sig(r_smallest),
                100.0 * MAX_TRAVEL_PER_STEP
            ),
            format!(
                "set dt <= {}, or allow_large_dt = true if no wall is thin",
                sig_below(MAX_TRAVEL_PER_STEP * r_smallest / impact_velocity)
            ),
        );
    }

    TimeStepReport {
        rayleigh,
        contact_time,
        critical,
        limit,
        impact_velocity,
        impact_velocity_estimated: estimated,
    }
}

/// The integrator's own restitution error (e.g. forward Euler adding energy), as warnings.
pub(super) fn integrator_warnings(
    sim: &SimulationSection,
    laws: &BuiltLaws,
    materials: &[Material],
    impact_velocity: f64,
    warnings: &mut Vec<String>,
) {
    for summary in &laws.summaries {
        let Some(e_dt) = summary.restitution_at_dt else {
            continue;
        };
        let e = summary.realised_restitution;
        let (a, b) = summary.materials;
        let pair = format!("{} - {}", materials[a].name, materials[b].name);
        if (e_dt - e).abs() > 0.01 * e {
            // Suggest velocity Verlet only to a case that does not already use it.
            let or_verlet =
                if sim.integrator == crate::engine::integrate::Integrator::VelocityVerlet {
                    ""
                } else {
                    " or integrator = \"velocity_verlet\""
                };
            warnings.push(format!(
                "pair {pair}: an isolated impact at {} m/s rebounds with e = {e_dt:.4} when integrated \
                 with {:?} at dt = {} s, against e = {e:.4} for the exact contact law{}. \
                 Fix: a smaller dt (the contact lasts {:.1} steps){or_verlet}",
                sig(impact_velocity),
                sim.integrator,
                sig(sim.dt),
                if e_dt > 1.0 { ": every collision gains energy" } else { "" },
                summary.steps.contact_time / sim.dt
            ));
        }
    }
}

/// The largest plausible approach speed: twice the fastest initial sphere, the fastest wall
/// surface, and free fall across the scene's height (SPEC section 6).
/// Steps a particle at the impact speed takes to cross half the default skin (and so trigger a
/// rebuild): enough that rebuilds cost little, while a thinner skin keeps fewer pairs in the
/// list.
pub const DEFAULT_SKIN_STEPS: f64 = 100.0;

/// The default Verlet skin: `2 DEFAULT_SKIN_STEPS v dt`, kept between 0.1 and 0.5 of the
/// smallest radius `r`.
pub fn default_skin(impact_velocity: f64, dt: f64, r: f64) -> f64 {
    (2.0 * DEFAULT_SKIN_STEPS * impact_velocity * dt).clamp(0.1 * r, 0.5 * r)
}

pub(super) fn estimate_impact_velocity(
    gravity: Vec3,
    particles: &[ParticleInit],
    walls: &[Wall],
) -> f64 {
    let v_particles = particles
        .iter()
        .map(|p| p.velocity.length())
        .fold(0.0, f64::max)
        * 2.0;
    let mut v_walls: f64 = 0.0;
    let g = gravity.length();
    let down = if g > 0.0 { gravity / g } else { Vec3::ZERO };
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in particles {
        let h = p.position.dot(down);
        lo = lo.min(h - p.radius);
        hi = hi.max(h + p.radius);
    }
    for w in walls {
        if let Motion::Rotating(r) = &w.motion {
            v_walls = v_walls.max(r.omega.abs() * w.shape.reach(r.axis_point, r.axis));
        }
        if particles.is_empty() {
            continue;
        }
        let interval = match (&w.shape, w.swept_bounds()) {
            (Shape::Plane(p), _) => {
                (p.normal.dot(down).abs() > 0.99).then(|| (p.point.dot(down), p.point.dot(down)))
            }
            (_, Some((min, max))) => {
                // Projection of the box on the vertical.
                let centre = 0.5 * (min + max);
                let half = 0.5 * (max - min);
                let reach = half.x * down.x.abs() + half.y * down.y.abs() + half.z * down.z.abs();
                Some((centre.dot(down) - reach, centre.dot(down) + reach))
            }
            _ => None,
        };
        if let Some((a, b)) = interval {
            lo = lo.min(a);
            hi = hi.max(b);
        }
    }
    let height = if hi > lo { hi - lo } else { 0.0 };
    let v_fall = (2.0 * g * height).sqrt();
    v_particles.max(v_walls).max(v_fall).max(0.1)
}
