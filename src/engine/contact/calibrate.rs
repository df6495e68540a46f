//! Damping from restitution by calibration (SPEC section 3).
//!
//! The realised restitution of any normal law ([`ImpactLaw`]) is measured by integrating the isolated
//! two-body head-on impact `m* x'' = -F(x, x')` (`x` the overlap, `x'` the approach speed) from
//! `x = 0, x' = v` until the bodies separate (`x <= 0`), with or without tensile clipping. The
//! damping parameter giving a target `e` is then found by bisection. The same routine checks the
//! closed forms of LSD and TTIn (see the tests), and is the only route for KKn and ZZYn, whose
//! restitution depends on the impact speed.

use super::NormalLaw;
use super::axes::{Damping, Elastic};
use crate::engine::integrate::Integrator;

/// What calibration needs of a normal law: its force, its elastic contact time and its one
/// damping parameter.
pub trait ImpactLaw: Copy {
    /// `f_el + f_diss` at overlap `x` and approach speed `u`, before clipping.
    fn force(&self, x: f64, u: f64, r_eff: f64, m_eff: f64) -> f64;
    fn contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64;
    fn damping(&self) -> f64;
    fn with_damping(self, parameter: f64) -> Self;
    /// The damping parameter's natural scale for this impact.
    fn damping_scale(&self, m_eff: f64, r_eff: f64, v: f64) -> f64;
}

impl<E: Elastic, D: Damping> ImpactLaw for NormalLaw<E, D> {
    fn force(&self, x: f64, u: f64, r_eff: f64, m_eff: f64) -> f64 {
        self.unclipped(x, u, r_eff, m_eff).0
    }

    fn contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        self.elastic.contact_time(m_eff, r_eff, v)
    }

    fn damping(&self) -> f64 {
        self.damping.parameter()
    }

    fn with_damping(self, parameter: f64) -> Self {
        NormalLaw::with_damping(self, parameter)
    }

    fn damping_scale(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
        let k = self.elastic.force(1.0, r_eff).constant;
        self.damping.scale(k, m_eff, r_eff, v)
    }
}

/// Why a target restitution cannot be reached.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error("restitution {target} is outside (0, 1]")]
    OutOfRange { target: f64 },
    #[error(
        "restitution {target} cannot be reached with tensile clipping: the lowest realised \
         restitution found is {lowest:.4}; disable clip_tensile or raise e"
    )]
    Unattainable { target: f64, lowest: f64 },
}

/// Integration steps per elastic contact time. The damping term is singular at `x = 0`
/// (`x^{1/4}` for TTIn), which limits fourth-order RK to an error of order
/// `(1/STEPS)^{5/4}` there: about 1e-6 in `e` at this resolution.
const STEPS_PER_CONTACT: f64 = 8000.0;

/// Realised restitution `e = -x'(end)/x'(0)` of a head-on impact at approach speed `v`.
///
/// Returns 0 when the bodies never separate within 100 elastic contact times (an overdamped,
/// unclipped contact that creeps back to zero overlap).
pub fn restitution<N: ImpactLaw>(model: &N, m_eff: f64, r_eff: f64, v: f64, clip: bool) -> f64 {
    let t_c = model.contact_time(m_eff, r_eff, v);
    let impact = Impact {
        model,
        m_eff,
        r_eff,
        clip,
    };
    let h = t_c / STEPS_PER_CONTACT;
    let (mut x, mut u) = (0.0_f64, v);
    let max_steps = (100.0 * STEPS_PER_CONTACT) as usize;
    for _ in 0..max_steps {
        let (x_new, u_new) = impact.rk4(x, u, h);
        if x_new <= 0.0 && u_new < 0.0 {
            return -impact.exit_speed(x, u, h, 3) / v;
        }
        x = x_new;
        u = u_new;
    }
    0.0
}

/// Above this many DEM steps per contact the discrete restitution is the continuous one.
const MAX_DISCRETE_STEPS_PER_CONTACT: f64 = 1e5;

/// Realised restitution of the same head-on impact integrated the way the DEM integrates it:
/// with `integrator` at step `dt`, the contact starting exactly at a step. This exposes the
/// integrator's own error, e.g. the energy that forward Euler adds to a stiff contact
/// resolved by few steps.
pub fn discrete_restitution<N: ImpactLaw>(
    model: &N,
    m_eff: f64,
    r_eff: f64,
    v: f64,
    clip: bool,
    integrator: Integrator,
    dt: f64,
) -> f64 {
    let impact = Impact {
        model,
        m_eff,
        r_eff,
        clip,
    };
    let steps_per_contact = model.contact_time(m_eff, r_eff, v) / dt;
    // Resolved by millions of steps (or by none: a NaN or infinite ratio from odd inputs), the
    // step cannot change the result: the continuous impact answers, in bounded time.
    if steps_per_contact.is_nan() || steps_per_contact > MAX_DISCRETE_STEPS_PER_CONTACT {
        return restitution(model, m_eff, r_eff, v, clip);
    }
    let max_steps = (100.0 * steps_per_contact) as usize + 10;
    let (mut x, mut u) = (0.0_f64, v);
    let mut a = impact.accel(x, u);
    for _ in 0..max_steps {
        match integrator {
            Integrator::ForwardEuler => {
                let a = impact.accel(x, u);
                x += u * dt;
                u += a * dt;
            }
            Integrator::SymplecticEuler => {
                u += impact.accel(x, u) * dt;
                x += u * dt;
            }
            Integrator::VelocityVerlet => {
                u += 0.5 * a * dt;
                x += u * dt;
                a = impact.accel(x, u);
                u += 0.5 * a * dt;
            }
        }
        if x < 0.0 {
            return -u / v;
        }
    }
    0.0
}

/// The isolated head-on impact `m* x'' = -F(x, x')`.
struct Impact<'a, N> {
    model: &'a N,
    m_eff: f64,
    r_eff: f64,
    clip: bool,
}

impl<N: ImpactLaw> Impact<'_, N> {
    /// `x''` at overlap `x` and approach speed `u`; the bodies touch while `x >= 0`.
    fn accel(&self, x: f64, u: f64) -> f64 {
        if x < 0.0 {
            return 0.0;
        }
        let f = self.model.force(x, u, self.r_eff, self.m_eff);
        let f = if self.clip { f.max(0.0) } else { f };
        -f / self.m_eff
    }

    /// One classical fourth-order Runge-Kutta step of `(x, u)`.
    fn rk4(&self, x: f64, u: f64, h: f64) -> (f64, f64) {
        let (k1x, k1u) = (u, self.accel(x, u));
        let (k2x, k2u) = (
            u + 0.5 * h * k1u,
            self.accel(x + 0.5 * h * k1x, u + 0.5 * h * k1u),
        );
        let (k3x, k3u) = (
            u + 0.5 * h * k2u,
            self.accel(x + 0.5 * h * k2x, u + 0.5 * h * k2u),
        );
        let (k4x, k4u) = (u + h * k3u, self.accel(x + h * k3x, u + h * k3u));
        (
            x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
            u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u),
        )
    }

    /// Speed at separation, given a step of length `h` from `(x, u)` that crosses `x = 0`.
    /// The force may jump at `x = 0` (a linear dashpot without clipping), so the crossing step
    /// is redone in 16 sub-steps, recursively `depth` times, before interpolating the last one.
    fn exit_speed(&self, x: f64, u: f64, h: f64, depth: u32) -> f64 {
        let (x_end, u_end) = self.rk4(x, u, h);
        if depth == 0 {
            return hermite_exit_speed(x, u, x_end, u_end, h);
        }
        let sub = h / 16.0;
        let (mut x, mut u) = (x, u);
        for _ in 0..16 {
            let (x_new, u_new) = self.rk4(x, u, sub);
            if x_new <= 0.0 {
                return self.exit_speed(x, u, sub, depth - 1);
            }
            x = x_new;
            u = u_new;
        }
        // Round-off put the crossing just past the end of the step.
        u
    }
}

/// Speed at the zero crossing of `x` inside one step, from the cubic Hermite interpolant of
/// `x(t)` (with `x' = u` at both ends).
fn hermite_exit_speed(x0: f64, u0: f64, x1: f64, u1: f64, h: f64) -> f64 {
    let p = |s: f64| -> (f64, f64) {
        let (s2, s3) = (s * s, s * s * s);
        let x = (2.0 * s3 - 3.0 * s2 + 1.0) * x0
            + (s3 - 2.0 * s2 + s) * h * u0
            + (-2.0 * s3 + 3.0 * s2) * x1
            + (s3 - s2) * h * u1;
        let dx = ((6.0 * s2 - 6.0 * s) * x0
            + (3.0 * s2 - 4.0 * s + 1.0) * h * u0
            + (-6.0 * s2 + 6.0 * s) * x1
            + (3.0 * s2 - 2.0 * s) * h * u1)
            / h;
        (x, dx)
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if p(mid).0 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    p(0.5 * (lo + hi)).1
}

/// The model with its damping set so that a head-on impact of reduced mass `m_eff`, radius
/// `r_eff` at speed `v` rebounds with restitution `target`, to `|e - target| < 1e-7`.
pub fn calibrate<N: ImpactLaw>(
    model: N,
    target: f64,
    m_eff: f64,
    r_eff: f64,
    v: f64,
    clip: bool,
) -> Result<N, CalibrationError> {
    if !(target > 0.0 && target <= 1.0) {
        return Err(CalibrationError::OutOfRange { target });
    }
    if target == 1.0 {
        return Ok(model.with_damping(0.0));
    }
    let scale = model.damping_scale(m_eff, r_eff, v);
    let e_of = |beta: f64| restitution(&model.with_damping(beta * scale), m_eff, r_eff, v, clip);
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut e_hi = e_of(hi);
    let mut lowest = e_hi;
    let mut expansions = 0;
    while e_hi > target {
        expansions += 1;
        if expansions > 12 {
            return Err(CalibrationError::Unattainable { target, lowest });
        }
        lo = hi;
        hi *= 2.0;
        e_hi = e_of(hi);
        lowest = lowest.min(e_hi);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let e = e_of(mid);
        if (e - target).abs() < 1e-7 {
            return Ok(model.with_damping(mid * scale));
        }
        if e > target {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 * hi {
            break;
        }
    }
    Ok(model.with_damping(0.5 * (lo + hi) * scale))
}

#[cfg(test)]
mod tests {
    use super::super::parts::{
        Hertz, KuwabaraKonoDashpot, LinearSpring, TsujiDashpot, ViscousDashpot, tsuji, viscous,
    };
    use super::*;
    use crate::engine::integrate::Integrator;

    // Chung & Ooi test 1 glass pair (../shared/reference/chung_ooi.toml).
    const M: f64 = 0.0117286 / 2.0;
    const R: f64 = 0.005;
    const K_FACTOR: f64 = 4.0 / 3.0 * 2.5e10;

    fn ttin(beta: f64) -> NormalLaw<Hertz, TsujiDashpot> {
        NormalLaw {
            elastic: Hertz { k_factor: K_FACTOR },
            damping: TsujiDashpot { beta },
            clip_tensile: false,
        }
    }

    fn lsd(k_n: f64, beta: f64) -> NormalLaw<LinearSpring, ViscousDashpot> {
        NormalLaw {
            elastic: LinearSpring { k_n },
            damping: ViscousDashpot { beta },
            clip_tensile: false,
        }
    }

    #[test]
    fn elastic_impact_returns_unit_restitution() {
        let t = ttin(0.0);
        assert!((restitution(&t, M, R, 20.0, true) - 1.0).abs() < 1e-7);
    }

    #[test]
    fn calibration_recovers_the_exact_closed_forms() {
        // SPEC section 3: the LSD and TTIn closed forms are exact without clipping.
        for e in [0.1, 0.3, 0.5, 0.7, 0.9, 0.972] {
            let t = calibrate(ttin(0.0), e, M, R, 2.0, false).unwrap();
            assert!(
                (t.damping.beta - tsuji::beta_exact(e)).abs() < 2e-6 * (1.0 + tsuji::beta_exact(e)),
                "ttin e={e}: {} vs {}",
                t.damping.beta,
                tsuji::beta_exact(e)
            );
            let l = calibrate(lsd(1e6, 0.0), e, M, R, 2.0, false).unwrap();
            assert!(
                (l.damping.beta - viscous::beta_exact(e)).abs()
                    < 2e-6 * (1.0 + viscous::beta_exact(e)),
                "lsd e={e}"
            );
        }
    }

    #[test]
    fn clipped_closed_form_gives_the_published_higher_restitution() {
        // chung_ooi.toml, tsuji_hertz_dashpot_restitution: e_from_approx_clipped, and
        // linear_dashpot_restitution: e_clipped (Schwager & Poschel 2007), 4-5 digits given.
        let t = ttin(tsuji::beta_paper(0.5));
        assert!((restitution(&t, M, R, 2.0, true) - 0.5501).abs() < 1e-4);
        let l = lsd(1e6, viscous::beta_exact(0.1));
        assert!((restitution(&l, M, R, 2.0, true) - 0.25273).abs() < 1e-5);
    }

    #[test]
    fn viscoelastic_damping_is_scale_free_in_its_dimensionless_group() {
        // KKn: e depends on A only through beta = 3/2 A k_H x0^{3/2}/(m v); doubling the speed
        // at fixed beta leaves e unchanged, at fixed A lowers it (e falls with speed).
        let k = NormalLaw {
            elastic: Hertz { k_factor: K_FACTOR },
            damping: KuwabaraKonoDashpot { a: 0.0 },
            clip_tensile: true,
        };
        let cal = calibrate(k, 0.8, M, R, 1.0, true).unwrap();
        let beta = cal.damping.a / k.damping_scale(M, R, 1.0);
        let at_4 = k.with_damping(beta * k.damping_scale(M, R, 4.0));
        assert!((restitution(&at_4, M, R, 4.0, true) - 0.8).abs() < 1e-6);
        assert!(restitution(&cal, M, R, 4.0, true) < 0.8);
    }

    #[test]
    fn forward_euler_gains_energy_as_linear_stability_theory_says() {
        // Forward Euler multiplies the state of an undamped oscillator by 1 + i w dt per step:
        // modulus sqrt(1 + (w dt)^2), phase atan(w dt). A half period takes
        // N = pi / atan(w dt) steps, so the rebound speed grows by (1 + (w dt)^2)^(N/2),
        // with N rounded up to whole steps: 1.192 .. 1.199 at w dt = pi/28. Velocity Verlet is
        // symplectic and keeps e = 1 to O((w dt)^2).
        let k_n = 1e6;
        let l = lsd(k_n, 0.0);
        let w = (k_n / M).sqrt();
        let dt = std::f64::consts::PI / 28.0 / w;
        let fe = discrete_restitution(&l, M, R, 2.0, true, Integrator::ForwardEuler, dt);
        let wdt = w * dt;
        let n = std::f64::consts::PI / wdt.atan();
        let low = (1.0 + wdt * wdt).powf(n / 2.0);
        let high = (1.0 + wdt * wdt).powf(n.ceil() / 2.0);
        assert!(
            fe >= low * (1.0 - 1e-9) && fe <= high * (1.0 + 1e-9),
            "{low} <= {fe} <= {high}"
        );
        let vv = discrete_restitution(&l, M, R, 2.0, true, Integrator::VelocityVerlet, dt);
        assert!((vv - 1.0).abs() < wdt * wdt, "velocity Verlet: {vv}");
    }

    #[test]
    fn overdamped_clipped_targets_and_bad_targets() {
        // With clipping the linear dashpot reaches e = exp(-2) at critical damping
        // (Schwager & Poschel 2007); lower targets need an overdamped contact, still reachable.
        let l = lsd(1e6, 0.0);
        let critical = l.with_damping(2.0);
        assert!((restitution(&critical, M, R, 2.0, true) - (-2.0f64).exp()).abs() < 1e-5);
        let low = calibrate(l, 0.05, M, R, 2.0, true).unwrap();
        assert!(low.damping.beta > 2.0);
        assert!((restitution(&low, M, R, 2.0, true) - 0.05).abs() < 1e-6);
        assert!(calibrate(l, 1.5, M, R, 2.0, true).is_err());
        assert!(calibrate(l, 0.0, M, R, 2.0, true).is_err());
    }
}
