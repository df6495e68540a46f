//! The macro behind [`super::parts`]: from the list of registered parts of each axis it
//! generates the part modules, an `Any*` enum per axis (the generic path's part: one variant per
//! registered part, dispatching each trait method by `match`), the conversions the
//! monomorphised path uses, the declarations by axis, and the builder that turns a case-file
//! name into a part.

/// Generates, for one axis, the `Any*` enum over its parts with `From`/`TryFrom` and `info`.
macro_rules! any_part {
    ($(#[$doc:meta])* $any:ident: $($part:ident),*) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub enum $any {
            $($part($part)),*
        }

        impl $any {
            /// The declaration of the part it holds.
            pub fn info(&self) -> PartInfo {
                match self {
                    $(Self::$part(_) => <$part as Part>::INFO),*
                }
            }
        }

        $(
            impl From<$part> for $any {
                fn from(p: $part) -> Self {
                    Self::$part(p)
                }
            }

            impl TryFrom<$any> for $part {
                type Error = ();
                #[allow(unreachable_patterns)]
                fn try_from(a: $any) -> Result<Self, ()> {
                    match a {
                        $any::$part(p) => Ok(p),
                        _ => Err(()),
                    }
                }
            }
        )*
    };
}

/// Generates the per-contact memory enum of an axis with state (history, rolling): `Clear` (no
/// memory) or the state of one part.
macro_rules! any_state {
    ($(#[$doc:meta])* $state:ident, $trait_:ident: $($part:ident),*) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
        pub enum $state {
            #[default]
            Clear,
            $($part(<$part as $trait_>::State)),*
        }
    };
}

/// Runs `$body` on the state of part `$part` held in `$state` (a default one if it holds
/// another), then stores it back (`Clear` when it is the default).
macro_rules! with_state {
    ($state:ident, $enum_:ident :: $part:ident, |$s:ident| $body:expr) => {{
        #[allow(unreachable_patterns)]
        let mut $s = match *$state {
            $enum_::$part(s) => s,
            _ => Default::default(),
        };
        let out = $body;
        *$state = if $s == Default::default() {
            $enum_::Clear
        } else {
            $enum_::$part($s)
        };
        out
    }};
}

/// The registration list (see [`super::parts`]).
macro_rules! register_parts {
    (
        elastic: [$($em:ident :: $et:ident),* $(,)?],
        damping: [$($dm:ident :: $dt:ident),* $(,)?],
        tangential: [$($tm:ident :: $tt:ident),* $(,)?],
        history: [$($hm:ident :: $ht:ident),* $(,)?],
        rolling: [$($rm:ident :: $rt:ident),* $(,)?],
        adhesion: [$($am:ident :: $at:ident),* $(,)?] $(,)?
    ) => {
        $(pub mod $em;)*
        $(pub mod $dm;)*
        $(pub mod $tm;)*
        $(pub mod $hm;)*
        $(pub mod $rm;)*
        $(pub mod $am;)*
        pub use self::{$($em::$et,)* $($dm::$dt,)* $($tm::$tt,)* $($hm::$ht,)* $($rm::$rt,)* $($am::$at,)*};

        use crate::Vec3;
        use crate::engine::contact::axes::{
            Adhesion, Build, Damping, Elastic, ElasticForce, History, Impact, Rolling, Tangential,
        };
        use crate::engine::contact::part::{Axis, Inputs, ModelError, Part, PartInfo};
        use crate::engine::contact::{Contact, Loads, NormalForce};

        /// The registered parts of an axis, in registration order.
        pub fn infos(axis: Axis) -> &'static [PartInfo] {
            match axis {
                Axis::Elastic => &[$(<$et as Part>::INFO),*],
                Axis::Damping => &[$(<$dt as Part>::INFO),*],
                Axis::Tangential => &[$(<$tt as Part>::INFO),*],
                Axis::History => &[$(<$ht as Part>::INFO),*],
                Axis::Rolling => &[$(<$rt as Part>::INFO),*],
                Axis::Adhesion => &[$(<$at as Part>::INFO),*],
            }
        }

        /// The parts selected by name for one material pair, built from its keys; `None` for a
        /// name no part of that axis has.
        pub fn build(
            names: &crate::engine::contact::part::PartNames,
            inputs: &Inputs,
        ) -> Option<Result<AnyLaws, ModelError>> {
            fn pick<T>(
                name: &str,
                candidates: &[(&str, fn(&Inputs) -> Result<T, ModelError>)],
                inputs: &Inputs,
            ) -> Option<Result<T, ModelError>> {
                candidates
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, build)| build(inputs))
            }
            let elastic = pick::<AnyElastic>(
                names.elastic,
                &[$((<$et as Part>::INFO.name, |i: &Inputs| $et::build(i).map(AnyElastic::from))),*],
                inputs,
            )?;
            let damping = pick::<AnyDamping>(
                names.damping,
                &[$((<$dt as Part>::INFO.name, |i: &Inputs| $dt::build(i).map(AnyDamping::from))),*],
                inputs,
            )?;
            let tangential = pick::<AnyTangential>(
                names.tangential,
                &[$((<$tt as Part>::INFO.name, |i: &Inputs| $tt::build(i).map(AnyTangential::from))),*],
                inputs,
            )?;
            let history = pick::<AnyHistory>(
                names.history,
                &[$((<$ht as Part>::INFO.name, |i: &Inputs| $ht::build(i).map(AnyHistory::from))),*],
                inputs,
            )?;
            let rolling = pick::<AnyRolling>(
                names.rolling,
                &[$((<$rt as Part>::INFO.name, |i: &Inputs| $rt::build(i).map(AnyRolling::from))),*],
                inputs,
            )?;
            let adhesion = pick::<AnyAdhesion>(
                names.adhesion,
                &[$((<$at as Part>::INFO.name, |i: &Inputs| $at::build(i).map(AnyAdhesion::from))),*],
                inputs,
            )?;
            let laws = (|| {
                Ok(crate::engine::contact::Laws {
                    normal: crate::engine::contact::NormalLaw {
                        elastic: elastic?,
                        damping: damping?,
                        clip_tensile: inputs.clip_tensile,
                    },
                    tangential: tangential?,
                    history: history?,
                    rolling: rolling?,
                    adhesion: adhesion?,
                })
            })();
            Some(laws)
        }

        /// A contact of the generic path: any registered part on each axis.
        pub type AnyLaws = crate::engine::contact::Laws<
            AnyElastic,
            AnyDamping,
            AnyTangential,
            AnyHistory,
            AnyRolling,
            AnyAdhesion,
        >;

        crate::engine::contact::registry::any_part!(
            /// Any registered elastic normal law.
            AnyElastic: $($et),*
        );
        crate::engine::contact::registry::any_part!(
            /// Any registered normal damping law.
            AnyDamping: $($dt),*
        );
        crate::engine::contact::registry::any_part!(
            /// Any registered tangential law.
            AnyTangential: $($tt),*
        );
        crate::engine::contact::registry::any_part!(
            /// Any registered history correction.
            AnyHistory: $($ht),*
        );
        crate::engine::contact::registry::any_part!(
            /// Any registered rolling resistance law.
            AnyRolling: $($rt),*
        );
        crate::engine::contact::registry::any_part!(
            /// Any registered adhesion law.
            AnyAdhesion: $($at),*
        );
        crate::engine::contact::registry::any_state!(
            /// The tangential memory of any registered history correction.
            AnyHistoryState, History: $($ht),*
        );
        crate::engine::contact::registry::any_state!(
            /// The memory of any registered rolling resistance law.
            AnyRollingState, Rolling: $($rt),*
        );

        impl Elastic for AnyElastic {
            #[inline]
            fn force(&self, dn: f64, r_eff: f64) -> ElasticForce {
                match self {
                    $(Self::$et(p) => p.force(dn, r_eff)),*
                }
            }

            fn material_stiffness(&self) -> bool {
                match self {
                    $(Self::$et(p) => p.material_stiffness()),*
                }
            }

            fn contact_time(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
                match self {
                    $(Self::$et(p) => p.contact_time(m_eff, r_eff, v)),*
                }
            }

            fn peak_overlap(&self, m_eff: f64, r_eff: f64, v: f64) -> f64 {
                match self {
                    $(Self::$et(p) => p.peak_overlap(m_eff, r_eff, v)),*
                }
            }
        }

        impl Damping for AnyDamping {
            #[inline]
            fn force(&self, dn: f64, v_rn: f64, r_eff: f64, m_eff: f64, el: &ElasticForce) -> f64 {
                match self {
                    $(Self::$dt(p) => p.force(dn, v_rn, r_eff, m_eff, el)),*
                }
            }

            fn parameter(&self) -> f64 {
                match self {
                    $(Self::$dt(p) => p.parameter()),*
                }
            }

            fn with_parameter(self, parameter: f64) -> Self {
                match self {
                    $(Self::$dt(p) => Self::$dt(p.with_parameter(parameter))),*
                }
            }

            fn meaning(&self) -> &'static str {
                match self {
                    $(Self::$dt(p) => p.meaning()),*
                }
            }

            fn closed_form(&self, method: &str, e: f64) -> Option<f64> {
                match self {
                    $(Self::$dt(p) => p.closed_form(method, e)),*
                }
            }

            fn scale(&self, k: f64, m_eff: f64, r_eff: f64, v: f64) -> f64 {
                match self {
                    $(Self::$dt(p) => p.scale(k, m_eff, r_eff, v)),*
                }
            }

            fn coefficient(&self, at: &Impact) -> f64 {
                match self {
                    $(Self::$dt(p) => p.coefficient(at)),*
                }
            }
        }

        impl Tangential for AnyTangential {
            #[inline]
            fn active(&self) -> bool {
                match self {
                    $(Self::$tt(p) => p.active()),*
                }
            }

            fn inert(&self) -> bool {
                match self {
                    $(Self::$tt(p) => p.inert()),*
                }
            }

            #[inline]
            fn apply<H: History>(
                &self,
                c: &Contact,
                normal: &NormalForce,
                history: &H,
                state: &mut H::State,
                loads: &mut Loads,
            ) -> f64 {
                match self {
                    $(Self::$tt(p) => p.apply(c, normal, history, state, loads)),*
                }
            }

            fn stiffness(&self, at: &Impact) -> (f64, f64) {
                match self {
                    $(Self::$tt(p) => p.stiffness(at)),*
                }
            }
        }

        impl History for AnyHistory {
            type State = AnyHistoryState;

            #[inline]
            fn advance(&self, state: &mut AnyHistoryState, n: Vec3, v_t: Vec3, dt: f64) -> Vec3 {
                match self {
                    $(Self::$ht(h) => crate::engine::contact::registry::with_state!(
                        state, AnyHistoryState::$ht, |s| h.advance(&mut s, n, v_t, dt)
                    )),*
                }
            }

            #[inline]
            fn store(&self, state: &mut AnyHistoryState, d_t: Vec3) {
                match self {
                    $(Self::$ht(h) => crate::engine::contact::registry::with_state!(
                        state, AnyHistoryState::$ht, |s| h.store(&mut s, d_t)
                    )),*
                }
            }

            fn displacement(state: &AnyHistoryState) -> Vec3 {
                match state {
                    AnyHistoryState::Clear => Vec3::ZERO,
                    $(AnyHistoryState::$ht(s) => <$ht as History>::displacement(s)),*
                }
            }

            fn reversed(state: AnyHistoryState) -> AnyHistoryState {
                match state {
                    AnyHistoryState::Clear => AnyHistoryState::Clear,
                    $(AnyHistoryState::$ht(s) => AnyHistoryState::$ht(<$ht as History>::reversed(s))),*
                }
            }
        }

        impl Rolling for AnyRolling {
            type State = AnyRollingState;

            #[inline]
            fn active(&self) -> bool {
                match self {
                    $(Self::$rt(p) => p.active()),*
                }
            }

            #[inline]
            fn apply(
                &self,
                c: &Contact,
                normal: &NormalForce,
                k_t: f64,
                state: &mut AnyRollingState,
                loads: &mut Loads,
            ) {
                match self {
                    $(Self::$rt(p) => crate::engine::contact::registry::with_state!(
                        state, AnyRollingState::$rt, |s| p.apply(c, normal, k_t, &mut s, loads)
                    )),*
                }
            }

            fn stiffness(&self, at: &Impact, k_t: f64) -> (f64, f64) {
                match self {
                    $(Self::$rt(p) => p.stiffness(at, k_t)),*
                }
            }

            fn reversed(state: AnyRollingState) -> AnyRollingState {
                match state {
                    AnyRollingState::Clear => AnyRollingState::Clear,
                    $(AnyRollingState::$rt(s) => AnyRollingState::$rt(<$rt as Rolling>::reversed(s))),*
                }
            }
        }

        impl Adhesion for AnyAdhesion {
            #[inline]
            fn active(&self) -> bool {
                match self {
                    $(Self::$at(p) => p.active()),*
                }
            }

            #[inline]
            fn apply(&self, c: &Contact, normal: &NormalForce, loads: &mut Loads) {
                match self {
                    $(Self::$at(p) => p.apply(c, normal, loads)),*
                }
            }

            fn stiffness(&self, at: &Impact) -> f64 {
                match self {
                    $(Self::$at(p) => p.stiffness(at)),*
                }
            }
        }
    };
}

pub(crate) use {any_part, any_state, register_parts, with_state};
