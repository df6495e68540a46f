//! Contact mechanics: a contact is composed of parts, one per axis (SPEC sections 3-5):
//!
//! | axis | what it writes | parts |
//! |---|---|---|
//! | elastic normal law | `f_el(dn)` | [`parts::hertz`], [`parts::linear`] |
//! | normal damping | `f_diss(dn, v_rn)` | [`parts::tsuji`], [`parts::viscous`], [`parts::kuwabara_kono`], [`parts::zheng_zhu_yu`] |
//! | tangential law | `F_t`, its damping, its Coulomb limit, the torques | [`parts::lsd_tangential`], [`parts::di_renzo_di_maio`], ... |
//! | history correction | the stored `d_t` (Eqs. 9-13) | [`parts::vector`], [`parts::scalar`], ... |
//! | rolling resistance | a couple on both bodies | [`parts::no_rolling`] |
//! | adhesion | an attractive normal force | [`parts::no_adhesion`] |
//!
//! Each part is one file in `parts/` that declares its case-file name, its `[model]` and
//! `[[pair]]` keys ([`part::PartInfo`]) and writes its own force and torque into [`Loads`];
//! [`parts`] registers them (one line each) and generates the dispatch. [`Laws`] composes one
//! part of each axis in a fixed order; the kernel ([`kernel`]) applies the loads and knows no
//! part. The combinations the shipped cases use are monomorphised ([`hot`]); every other runs
//! through one generic path over the registered parts, with the same arithmetic, so the same
//! bits. `docs/extending.md` shows how to add a part.

pub mod axes;
pub mod calibrate;
pub mod catalog;
pub mod coulomb;
pub mod hot;
pub mod kernel;
pub mod part;
pub mod parts;
mod registry;
pub mod select;

use crate::Vec3;
use axes::{Adhesion, Damping, Elastic, ElasticForce, History, Rolling, Tangential};

/// Per-contact memory: stored from a contact's first step until it separates.
pub trait ContactState:
    Copy
    + Default
    + PartialEq
    + Send
    + Sync
    + std::fmt::Debug
    + serde::Serialize
    + serde::de::DeserializeOwned
{
}

impl<T> ContactState for T where
    T: Copy
        + Default
        + PartialEq
        + Send
        + Sync
        + std::fmt::Debug
        + serde::Serialize
        + serde::de::DeserializeOwned
{
}

/// Everything a part may read about one contact in one step, as seen from body `i` (SPEC
/// section 2). For a wall contact `j` is the wall.
#[derive(Clone, Copy, Debug)]
pub struct Contact {
    /// Unit normal from `i` towards `j`.
    pub normal: Vec3,
    /// Overlap `dn > 0`.
    pub overlap: f64,
    /// `R*` and `m*` (wall: `R_i`, `m_i`).
    pub r_eff: f64,
    pub m_eff: f64,
    /// Velocity of `i` relative to `j` at the contact point, `v_r` (with the spins when the
    /// laws use them: [`ContactLaw::spins`]).
    pub velocity: Vec3,
    /// `v_rn = v_r . n`, positive while approaching.
    pub normal_speed: f64,
    /// Branch lengths `(a_i, a_j)` from each centre to the contact point; a wall's is 0 (its
    /// torque is taken about the contact point).
    pub branch: (f64, f64),
    /// Radii `(R_i, R_j)` (wall: `R_j` infinite).
    pub radii: (f64, f64),
    /// Masses `(m_i, m_j)` (wall: `m_j` infinite).
    pub masses: (f64, f64),
    /// Distance from `i`'s centre to `j`'s (wall: to the contact point).
    pub distance: f64,
    /// Relative angular velocity `w_i - w_j` (wall: `w_i` minus the wall's).
    pub spin: Vec3,
    pub wall: bool,
    pub dt: f64,
}

impl Contact {
    /// The tangential relative velocity `v_t = v_r - v_rn n`.
    #[inline(always)]
    pub fn tangential_velocity(&self) -> Vec3 {
        self.velocity - self.normal_speed * self.normal
    }
}

/// The normal force of a contact, after the normal law, for the parts that follow it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalForce {
    /// `f_el + f_diss`, clipped at zero when the scene clips: repulsive positive.
    pub total: f64,
    /// The elastic law at this overlap.
    pub elastic: ElasticForce,
}

impl NormalForce {
    /// The compressive part of the normal force, `max(f_el + f_diss, 0)`: what presses the
    /// surfaces together, and so what bounds friction (Eq. 6: `f_C = mu |F_n|` for the
    /// repulsive force). A tensile total (an unclipped dashpot pulling as the bodies part)
    /// presses nothing and allows no friction; adhesion does not enter it (the parts of the
    /// adhesion axis add their force after the normal law).
    #[inline(always)]
    pub fn compressive(&self) -> f64 {
        if self.total > 0.0 { self.total } else { 0.0 }
    }
}

/// What a contact's parts write: the force on `i` (`j` receives `-force`) and the torques on
/// both bodies about their centres (a wall's about the contact point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Loads {
    pub force: Vec3,
    pub torque_i: Vec3,
    pub torque_j: Vec3,
}

impl Loads {
    /// The loads of a contact whose normal law wrote `force`, before the other parts add theirs.
    /// The torques start at `-0.0`, the identity of floating-point addition (`-0 + x` is `x`
    /// for every `x`, where `+0 + (-0)` is `+0`), so that the first part to add a torque costs
    /// no addition and changes no bit.
    #[inline(always)]
    pub fn new(force: Vec3) -> Self {
        Self {
            force,
            torque_i: Vec3::splat(-0.0),
            torque_j: Vec3::splat(-0.0),
        }
    }

    /// The loads times `share` (a contact bearing part of a shared zone,
    /// [`crate::engine::wall::zones`]).
    #[inline]
    pub fn scale(&mut self, share: f64) {
        self.force *= share;
        self.torque_i *= share;
        self.torque_j *= share;
    }

    /// Adds a force `f` on `i` acting at the contact point (`-f` on `j`), with its moments
    /// `a_i n x f` on `i` and `a_j n x f` on `j` (SPEC section 4: both resist the slip).
    #[inline(always)]
    pub fn add_at_contact(&mut self, c: &Contact, f: Vec3) {
        self.force += f;
        let lever = c.normal.cross(f);
        self.torque_i += c.branch.0 * lever;
        self.torque_j += c.branch.1 * lever;
    }

    /// Adds a couple `t` on `i` and `-t` on `j`.
    #[inline(always)]
    pub fn add_couple(&mut self, t: Vec3) {
        self.torque_i += t;
        self.torque_j -= t;
    }
}

/// The normal law: an elastic law and a damping law, clipped at zero when `clip_tensile`
/// (Eqs. 3-4: `F_n = -(f_el + f_diss) n`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalLaw<E, D> {
    pub elastic: E,
    pub damping: D,
    pub clip_tensile: bool,
}

impl<E: Elastic, D: Damping> NormalLaw<E, D> {
    /// `f_el + f_diss` before clipping (the isolated impact of [`calibrate`] integrates it).
    #[inline(always)]
    pub fn unclipped(&self, dn: f64, v_rn: f64, r_eff: f64, m_eff: f64) -> (f64, ElasticForce) {
        let el = self.elastic.force(dn, r_eff);
        (
            el.force + self.damping.force(dn, v_rn, r_eff, m_eff, &el),
            el,
        )
    }

    #[inline(always)]
    pub fn force(&self, c: &Contact) -> NormalForce {
        let (mut total, elastic) = self.unclipped(c.overlap, c.normal_speed, c.r_eff, c.m_eff);
        if self.clip_tensile && total < 0.0 {
            total = 0.0;
        }
        NormalForce { total, elastic }
    }

    /// The same law with another damping parameter.
    pub fn with_damping(self, parameter: f64) -> Self {
        Self {
            damping: self.damping.with_parameter(parameter),
            ..self
        }
    }
}

/// The per-contact memory of a composed contact: the tangential history and the rolling
/// spring.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct State<H, R> {
    pub tangential: H,
    pub rolling: R,
}

/// A contact composed of one part per axis, for one material pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Laws<E, D, T, H, R, A> {
    pub normal: NormalLaw<E, D>,
    pub tangential: T,
    pub history: H,
    pub rolling: R,
    pub adhesion: A,
}

/// What the kernel needs of a contact law (implemented by [`Laws`]).
pub trait ContactLaw: Copy + Send + Sync + std::fmt::Debug + 'static {
    type State: ContactState;
    /// Whether any part may produce a torque (at compile time: `false` removes every torque
    /// computation from the kernel).
    const TORQUES: bool;
    /// Whether any part may put a couple on the partner beyond the moment of the contact force
    /// (rolling resistance): then the wall loads take `torque_j` too.
    const COUPLES: bool;
    /// The loads of one contact this step, updating its memory.
    fn contact(&self, c: &Contact, state: &mut Self::State) -> Loads;
    /// Whether the loads depend on the spins (the relative velocity then includes them) and
    /// produce torques, for this pair.
    fn spins(&self) -> bool;
    /// The stored tangential displacement (diagnostics).
    fn displacement(state: &Self::State) -> Vec3;
    /// The memory of the same contact seen from the other body.
    fn reversed(state: Self::State) -> Self::State;
}

impl<E, D, T, H, R, A> ContactLaw for Laws<E, D, T, H, R, A>
where
    E: Elastic,
    D: Damping,
    T: Tangential,
    H: History,
    R: Rolling,
    A: Adhesion,
{
    type State = State<H::State, R::State>;
    const TORQUES: bool = T::ACTIVE || R::ACTIVE;
    const COUPLES: bool = R::ACTIVE;

    /// The parts in LIGGGHTS' order: the normal law writes `F_n` first, adhesion adds to it,
    /// the tangential law adds `F_t` and its torques, rolling resistance its couple.
    #[inline(always)]
    fn contact(&self, c: &Contact, state: &mut Self::State) -> Loads {
        let normal = self.normal.force(c);
        let mut loads = Loads::new(-normal.total * c.normal);
        if A::ACTIVE && self.adhesion.active() {
            self.adhesion.apply(c, &normal, &mut loads);
        }
        let mut k_t = 0.0;
        if T::ACTIVE && self.tangential.active() {
            k_t =
                self.tangential
                    .apply(c, &normal, &self.history, &mut state.tangential, &mut loads);
        }
        if R::ACTIVE && self.rolling.active() {
            self.rolling
                .apply(c, &normal, k_t, &mut state.rolling, &mut loads);
        }
        loads
    }

    #[inline(always)]
    fn spins(&self) -> bool {
        (T::ACTIVE && self.tangential.active()) || (R::ACTIVE && self.rolling.active())
    }

    fn displacement(state: &Self::State) -> Vec3 {
        H::displacement(&state.tangential)
    }

    fn reversed(state: Self::State) -> Self::State {
        State {
            tangential: H::reversed(state.tangential),
            rolling: R::reversed(state.rolling),
        }
    }
}

/// What a pair's parts declare for the time step, at one reference impact (SPEC section 6):
/// the elastic contact time, and the critical step ([`axes::Oscillator::critical_step`]) of
/// each spring and dashpot the parts put on the contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLimits {
    /// The elastic law's contact time.
    pub contact_time: f64,
    /// The normal spring (the elastic law's tangent stiffness at the deepest overlap, with
    /// adhesion's) and the normal dashpot, on `m*`.
    pub normal: Option<f64>,
    /// The tangential law's spring and dashpot on the contact point's mass; `None` also when
    /// the pair has no friction.
    pub tangential: Option<f64>,
    /// The rolling law's on [`axes::Impact::inertia`].
    pub rolling: Option<f64>,
}

impl StepLimits {
    /// Each critical step with the axis of the part that declares it (`Elastic`: the normal
    /// law).
    pub fn each(&self) -> impl Iterator<Item = (part::Axis, f64)> {
        use part::Axis;
        [
            (Axis::Elastic, self.normal),
            (Axis::Tangential, self.tangential),
            (Axis::Rolling, self.rolling),
        ]
        .into_iter()
        .filter_map(|(axis, t)| t.map(|t| (axis, t)))
    }

    /// The shortest critical step, with its axis; `None` for none.
    pub fn shortest(&self) -> Option<(part::Axis, f64)> {
        self.each().fold(
            None,
            |best: Option<(part::Axis, f64)>, (axis, t)| match best {
                Some((_, b)) if b <= t => best,
                _ => Some((axis, t)),
            },
        )
    }
}

impl<E, D, T, H, R, A> Laws<E, D, T, H, R, A>
where
    E: Elastic,
    D: Damping,
    T: Tangential,
    H: History,
    R: Rolling,
    A: Adhesion,
{
    /// What the parts declare at the head-on impact of a pair of reduced mass `m_eff`, radius
    /// `r_eff` and rolling inertia `inertia` ([`axes::Impact::inertia`]) at speed `v`.
    pub fn step_limits(&self, m_eff: f64, r_eff: f64, inertia: f64, v: f64) -> StepLimits {
        use axes::{Oscillator, TANGENTIAL_MASS_FACTOR};
        let elastic = &self.normal.elastic;
        let overlap = elastic.peak_overlap(m_eff, r_eff, v);
        let at = axes::Impact {
            m_eff,
            r_eff,
            inertia,
            speed: v,
            overlap,
            elastic: elastic.force(overlap, r_eff),
        };
        let normal = Oscillator {
            mass: m_eff,
            stiffness: (at.elastic.tangent + self.adhesion.stiffness(&at)).max(0.0),
            damping: self.normal.damping.coefficient(&at),
        };
        let friction = !self.tangential.inert();
        let (k_t, eta_t) = if friction {
            self.tangential.stiffness(&at)
        } else {
            (0.0, 0.0)
        };
        let tangential = Oscillator {
            mass: m_eff / TANGENTIAL_MASS_FACTOR,
            stiffness: k_t,
            damping: eta_t,
        };
        let (k_r, c_r) = self.rolling.stiffness(&at, k_t);
        let rolling = Oscillator {
            mass: inertia,
            stiffness: k_r,
            damping: c_r,
        };
        StepLimits {
            contact_time: elastic.contact_time(m_eff, r_eff, v),
            normal: normal.critical_step(),
            tangential: tangential.critical_step(),
            rolling: rolling.critical_step(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::parts::*;
    use super::*;

    fn head_on(overlap: f64, v_rn: f64) -> Contact {
        Contact {
            normal: Vec3::X,
            overlap,
            r_eff: 0.005,
            m_eff: 0.01,
            velocity: v_rn * Vec3::X,
            normal_speed: v_rn,
            branch: (0.01, 0.01),
            radii: (0.01, 0.01),
            masses: (0.02, 0.02),
            distance: 0.02 - overlap,
            spin: Vec3::ZERO,
            wall: false,
            dt: 1e-6,
        }
    }

    #[test]
    fn the_normal_law_pushes_i_away_from_j_and_clips() {
        let law = |clip_tensile| NormalLaw {
            elastic: LinearSpring { k_n: 1e5 },
            damping: ViscousDashpot { beta: 0.5 },
            clip_tensile,
        };
        assert_eq!(law(true).force(&head_on(1e-4, 0.0)).total, 10.0);
        // Fast separation: the dashpot exceeds the spring, so the clipped force is zero.
        assert_eq!(law(true).force(&head_on(1e-4, -100.0)).total, 0.0);
        assert!(law(false).force(&head_on(1e-4, -100.0)).total < 0.0);
        // The loads of the composed contact: -F_n n on i, no torque.
        let laws = Laws {
            normal: law(true),
            tangential: Frictionless,
            history: NoHistory,
            rolling: NoRolling,
            adhesion: NoAdhesion,
        };
        let loads = laws.contact(&head_on(1e-4, 0.0), &mut State::default());
        assert_eq!(loads.force, Vec3::new(-10.0, 0.0, 0.0));
    }

    #[test]
    fn every_hertz_normal_law_has_the_hertz_spring() {
        // Table 1: without motion every damping law adds nothing to k_H dn^1.5.
        let hertz = Hertz {
            k_factor: 4.0 / 3.0 * 2.5e10,
        };
        let (dn, r) = (1e-4_f64, 0.005_f64);
        let expected = hertz.k_factor * r.sqrt() * dn.powf(1.5);
        let at_rest = |n: &dyn Fn(f64, f64) -> f64| n(dn, 0.0);
        let laws: [&dyn Fn(f64, f64) -> f64; 4] = [
            &|dn, v| {
                NormalLaw {
                    elastic: hertz,
                    damping: TsujiDashpot { beta: 0.3 },
                    clip_tensile: false,
                }
                .unclipped(dn, v, r, 1.0)
                .0
            },
            &|dn, v| {
                NormalLaw {
                    elastic: hertz,
                    damping: KuwabaraKonoDashpot { a: 1e-6 },
                    clip_tensile: false,
                }
                .unclipped(dn, v, r, 1.0)
                .0
            },
            &|dn, v| {
                NormalLaw {
                    elastic: hertz,
                    damping: ZhengZhuYuDashpot { c_eta: 1e3 },
                    clip_tensile: false,
                }
                .unclipped(dn, v, r, 1.0)
                .0
            },
            &|dn, v| {
                NormalLaw {
                    elastic: hertz,
                    damping: MindlinDashpot { beta: 0.3 },
                    clip_tensile: false,
                }
                .unclipped(dn, v, r, 1.0)
                .0
            },
        ];
        for f in laws {
            assert!((at_rest(f) / expected - 1.0).abs() < 1e-14);
            // And every dashpot resists the approach.
            assert!(f(dn, 1.0) > at_rest(f));
        }
    }
}
