//! The registration list of the wear parts, one line each (see [`super`]).

/// Generates the part modules, [`AnyWear`] (one variant per part, dispatching by `match`),
/// [`INFOS`] and [`build`].
macro_rules! register_wear {
    ($($module:ident :: $part:ident),* $(,)?) => {
        $(pub mod $module;)*
        pub use self::{$($module::$part,)*};
        use super::{WearContact, WearInfo, WearPart};
        use crate::engine::contact::part::{ModelError, Values};

        /// A wear part of any registered kind.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub enum AnyWear {
            $($part($part)),*
        }

        impl AnyWear {
            pub fn volume(&self, c: &WearContact) -> f64 {
                match self {
                    $(Self::$part(p) => p.volume(c)),*
                }
            }
        }

        /// Every registered part's declaration, in registration order.
        pub const INFOS: &[WearInfo] = &[$(<$part as WearPart>::INFO),*];

        /// Registered part `k` (an index into [`INFOS`]) for one pair, from its keys.
        pub fn build(k: usize, pair: &Values) -> Result<AnyWear, ModelError> {
            let builders: &[fn(&Values) -> Result<AnyWear, ModelError>] =
                &[$(|p| $part::build(p).map(AnyWear::$part)),*];
            builders[k](pair)
        }
    };
}

register_wear! {
    archard::Archard,
    finnie::Finnie,
}
