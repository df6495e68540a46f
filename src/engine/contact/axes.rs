//! The traits of the six axes a contact is composed of (see [`super::Laws`]).
//!
//! A part of an axis is a `Copy` value holding the constants of one material pair. It reads the
//! shared [`Contact`] data and writes its own contribution into [`Loads`]: a force on body `i`
//! (body `j` receives the opposite) and torques on both bodies. The composition
//! ([`super::ContactLaw::contact`] of [`super::Laws`]) calls the axes in a fixed order (normal, adhesion, tangential,
//! rolling), as LIGGGHTS 3.x calls its sub-models, and the kernel applies what they wrote.
//!
//! `ACTIVE = false` marks the parts that do nothing ("none"): every computation that depends
//! only on them is removed at compile time.

use super::part::{Inputs, ModelError, Part};

/// What every part value is: small, copyable, shareable across threads.
pub trait PartValue: Copy + Send + Sync + std::fmt::Debug + 'static {}

impl<T: Copy + Send + Sync + std::fmt::Debug + 'static> PartValue for T {}
use super::{Contact, ContactState, Loads, NormalForce};
use crate::Vec3;

/// A part's constructor: reads the part's declared keys for one material pair.
pub trait Build: Part + Sized {
    fn build(inputs: &Inputs) -> Result<Self, ModelError>;
}

/// `f_el` and the stiffnesses derived from it, for one overlap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticForce {
    /// `f_el(dn)`, repulsive positive.
    pub force: f64,
    /// The law's constant `k` in `f_el = k dn^p`: `k_H = 4/3 E* sqrt(R*)` (Hertz), `k_n`
    /// (linear).
    pub constant: f64,
    /// Tangent stiffness `d f_el / d dn` (Hertz: `S_n = 2 E* sqrt(R* dn)`).
    pub tangent: f64,
    /// Secant stiffness `f_el / dn` (Hertz: `k_n = 4/3 E* sqrt(R* dn)`, LIGGGHTS' `kn`).
    pub secant: f64,
}

/// The reference contact at which every part declares the time its forces take to act: the
/// pair's head-on impact at the reference speed, at its deepest overlap (SPEC section 6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    pub m_eff: f64,
    pub r_eff: f64,
    /// The rolling inertia of Ai et al. (2011), the moments about the contact point in series:
    /// `I_r = 1/(1/(I_i + m_i R_i^2) + 1/(I_j + m_j R_j^2))`, `I_i + m_i R_i^2` against a wall.
    pub inertia: f64,
    /// Reference impact speed.
    pub speed: f64,
    /// Deepest overlap of the elastic impact ([`Elastic::peak_overlap`]).
    pub overlap: f64,
    /// The elastic law there.
    pub elastic: ElasticForce,
}

/// `1 + 1/kappa` for solid spheres, `kappa = I / (m R^2) = 2/5`: the contact point of two
/// spheres (or a sphere on a wall) moves tangentially as a mass `m* / (1 + 1/kappa)`, so that
/// a stuck spring `k_t` oscillates at `sqrt((1 + 1/kappa) k_t / m*)`.
pub const TANGENTIAL_MASS_FACTOR: f64 = 3.5;

/// A spring and a dashpot on one degree of freedom of a contact: what a part declares for the
/// stable time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillator {
    /// The mass (or moment of inertia) they act on.
    pub mass: f64,
    pub stiffness: f64,
    pub damping: f64,
}

impl Oscillator {
    /// The largest stable step of `m x'' + c x' + k x = 0` under velocity Verlet and
    /// symplectic Euler, whose forces see the half-step (or the old) velocity: both reduce to
    /// `u' = u - h (k x' + c u) / m`, `x' = x + h u` with the characteristic polynomial
    /// `l^2 - (2 - W - G) l + (1 - G)`, `W = k h^2 / m`, `G = c h / m`, whose roots stay in
    /// the unit circle (Jury) while `W + 2 G <= 4`:
    ///
    /// `h_c = (2 / w) (sqrt(1 + z^2) - z)`, `w = sqrt(k / m)`, `z = c / (2 sqrt(k m))`
    ///
    /// (the central-difference limit of Belytschko, Liu & Moran 2000, ch. 6), `2 m / c` for a
    /// dashpot alone; `None` for neither.
    pub fn critical_step(&self) -> Option<f64> {
        let Oscillator {
            mass: m,
            stiffness: k,
            damping: c,
        } = *self;
        if k > 0.0 {
            let w = (k / m).sqrt();
            let z = c.max(0.0) / (2.0 * (k * m).sqrt());
            Some(2.0 / w * ((1.0 + z * z).sqrt() - z))
        } else if c > 0.0 {
            Some(2.0 * m / c)
        } else {
            None
        }
    }
}

/// An elastic normal law `f_el(dn)` (SPEC section 3).
pub trait Elastic: PartValue {
    fn force(&self, dn: f64, r_eff: f64) -> ElasticForce;
    /// Whether the stiffness is the materials' own (Hertz), so that the Rayleigh time limits the
    /// step; a linear spring's is chosen freely.
    fn material_stiffness(&self) -> bool;
    /// Duration of an elastic head-on impact of reduced mass `m_eff`, radius `r_eff` at speed
    /// `v`: the contact time the step must resolve.
    fn contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64;
    /// The deepest overlap of that impact, where `integral_0^dn f_el = m_eff v^2 / 2`.
    fn peak_overlap(&self, m_eff: f64, r_eff: f64, v: f64) -> f64;
}

/// A normal damping law `f_diss(dn, v_rn)`, parameterised by one value so that
/// [`super::calibrate`] can find the value that gives a target restitution.
pub trait Damping: PartValue {
    /// `f_diss` for overlap `dn`, approach speed `v_rn` (positive while approaching), with the
    /// elastic law's stiffnesses `el` at this overlap.
    fn force(&self, dn: f64, v_rn: f64, r_eff: f64, m_eff: f64, el: &ElasticForce) -> f64;
    /// The damping parameter.
    fn parameter(&self) -> f64;
    fn with_parameter(self, parameter: f64) -> Self;
    /// What the parameter is, with its unit, for `tumble check`.
    fn meaning(&self) -> &'static str;
    /// The parameter giving restitution `e` by `method` (a value of the part's `damping` key)
    /// in closed form; `None`: calibrate the isolated impact.
    fn closed_form(&self, method: &str, e: f64) -> Option<f64>;
    /// The natural scale of the parameter for an impact of `m_eff`, `r_eff` at speed `v`, given
    /// the elastic constant `k` at `r_eff` (the unit in which calibration searches).
    fn scale(&self, k: f64, m_eff: f64, r_eff: f64, v: f64) -> f64;
    /// The dashpot coefficient `c = f_diss / v_rn` at the reference impact's deepest overlap
    /// (a dashpot linear in `v_rn`, as all of the shipped ones are, has that one coefficient
    /// at every speed).
    fn coefficient(&self, at: &Impact) -> f64 {
        self.force(at.overlap, at.speed, at.r_eff, at.m_eff, &at.elastic) / at.speed
    }
}

/// A tangential law: its force, its damping and its Coulomb limit (SPEC section 4).
pub trait Tangential: PartValue {
    /// `false` only for "none": the kernel then drops every tangential computation.
    const ACTIVE: bool = true;
    fn active(&self) -> bool {
        Self::ACTIVE
    }
    /// Whether the law can never produce a force for this pair (zero friction): a scene whose
    /// pairs all are inert runs frictionless, without rotation.
    fn inert(&self) -> bool;
    /// Adds `F_t` and its torques to `loads`, updating the contact's stored displacement through
    /// `history`; returns the tangential stiffness `k_t` of this step (0 if it has none).
    fn apply<H: History>(
        &self,
        c: &Contact,
        normal: &NormalForce,
        history: &H,
        state: &mut H::State,
        loads: &mut Loads,
    ) -> f64;
    /// The spring `k_t` and dashpot `eta_t` the contact starts with (zero displacement) at the
    /// reference impact, on the stuck contact point's mass `m* / TANGENTIAL_MASS_FACTOR`;
    /// `(0, 0)` for none.
    fn stiffness(&self, at: &Impact) -> (f64, f64);
}

/// How the tangential displacement is remembered between steps (Eqs. 9-13).
pub trait History: PartValue {
    /// Per-contact memory; zero-sized for "none".
    type State: ContactState;
    /// This step's displacement `d_t` from the stored state, the unit normal `n` and the
    /// tangential relative velocity `v_t` (perpendicular to `n`).
    fn advance(&self, state: &mut Self::State, n: Vec3, v_t: Vec3, dt: f64) -> Vec3;
    /// Remembers the displacement the spring carries after this step.
    fn store(&self, state: &mut Self::State, d_t: Vec3);
    /// The stored displacement vector (diagnostics and tests).
    fn displacement(state: &Self::State) -> Vec3;
    /// The same contact seen from the other body.
    fn reversed(state: Self::State) -> Self::State;
}

/// Rolling resistance: a torque against the relative rotation of the two bodies.
pub trait Rolling: PartValue {
    const ACTIVE: bool = true;
    type State: ContactState;
    fn active(&self) -> bool {
        Self::ACTIVE
    }
    /// Adds the rolling torque to `loads` (`k_t`: the tangential law's stiffness this step).
    fn apply(
        &self,
        c: &Contact,
        normal: &NormalForce,
        k_t: f64,
        state: &mut Self::State,
        loads: &mut Loads,
    );
    /// The rolling spring `k_r` and dashpot `c_r` at the reference impact, on
    /// [`Impact::inertia`], `k_t` the tangential law's stiffness there; `(0, 0)` for a law with
    /// neither.
    fn stiffness(&self, at: &Impact, k_t: f64) -> (f64, f64);
    /// The same contact seen from the other body.
    fn reversed(state: Self::State) -> Self::State;
}

/// Adhesion: an attractive normal force.
pub trait Adhesion: PartValue {
    const ACTIVE: bool = true;
    fn active(&self) -> bool {
        Self::ACTIVE
    }
    /// Adds the adhesive force to `loads`.
    fn apply(&self, c: &Contact, normal: &NormalForce, loads: &mut Loads);
    /// The normal stiffness the force adds at the reference impact (negative: it softens the
    /// contact).
    fn stiffness(&self, at: &Impact) -> f64;
}

#[cfg(test)]
mod tests {
    use super::Oscillator;

    /// The largest amplitude over `steps` of `m x'' + c x' + k x = 0` stepped as
    /// `integrate.rs` steps it (velocity Verlet: half kick, drift, force with the half-step
    /// velocity, half kick), from `x = 1`, `v = 1`: written here apart from the formula.
    fn peak_amplitude(o: &Oscillator, h: f64, steps: usize) -> f64 {
        let accel = |x: f64, v: f64| -(o.stiffness * x + o.damping * v) / o.mass;
        let (mut x, mut v) = (1.0_f64, 1.0_f64);
        let mut a = accel(x, v);
        let mut peak = 0.0_f64;
        for _ in 0..steps {
            v += 0.5 * h * a;
            x += h * v;
            a = accel(x, v);
            v += 0.5 * h * a;
            peak = peak.max(x.abs());
        }
        peak
    }

    #[test]
    fn the_critical_step_divides_bounded_from_growing_motion() {
        // Damping ratios 0 (h_c = 2/w), 0.3, 1, 3 and a dashpot alone (2m/c): a step 0.5%
        // below h_c keeps the motion bounded, 0.5% above it grows (the spectral radius passes
        // 1 there), over 2e5 steps.
        for (k, c) in [(1e4, 0.0), (1e4, 6.0), (1e4, 20.0), (1e4, 60.0), (0.0, 5.0)] {
            let o = Oscillator {
                mass: 1.0,
                stiffness: k,
                damping: c,
            };
            let h_c = o.critical_step().unwrap();
            if c == 0.0 {
                assert!((h_c - 2.0 / 100.0).abs() < 1e-15);
            }
            if k == 0.0 {
                assert!((h_c - 2.0 / 5.0).abs() < 1e-15);
            }
            let below = peak_amplitude(&o, 0.995 * h_c, 200_000);
            let above = peak_amplitude(&o, 1.005 * h_c, 200_000);
            assert!(below <= 2.0, "k {k}, c {c}: {below} below h_c");
            assert!(above > 1e3, "k {k}, c {c}: {above} above h_c");
        }
        let none = Oscillator {
            mass: 1.0,
            stiffness: 0.0,
            damping: 0.0,
        };
        assert_eq!(none.critical_step(), None);
    }
}
