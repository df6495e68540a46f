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

/// An elastic normal law `f_el(dn)` (SPEC section 3).
pub trait Elastic: PartValue {
    fn force(&self, dn: f64, r_eff: f64) -> ElasticForce;
    /// Whether the stiffness is the materials' own (Hertz), so that the Rayleigh time limits the
    /// step; a linear spring's is chosen freely.
    fn material_stiffness(&self) -> bool;
    /// Duration of an elastic head-on impact of reduced mass `m_eff`, radius `r_eff` at speed
    /// `v`: the contact time the step must resolve.
    fn contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64;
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
}
