//! The combinations monomorphised for speed, and the choice between them and the generic path.
//!
//! A scene's laws are built once as [`AnyLaws`] (the generic path: every axis an enum over its
//! registered parts). When every pair's laws are of one combination listed here, the kernel is
//! compiled for that combination, so the hot loop neither matches on a part nor computes what a
//! "none" part would not use; otherwise the generic kernel runs the same part code through the
//! enums, with the same arithmetic and so the same bits (tested in `tests/parts.rs`). Each
//! combination here costs compile time and binary size; list only what the speed of real cases
//! needs.

pub use super::kernel::KernelSetup;
use super::kernel::{ForceKernel, Kernel};
use super::parts::*;
use super::{Laws, NormalLaw};
use crate::engine::material::PairTable;

/// `l` as the concrete combination `(E, D, T, H, R, A)`, if each of its parts is of that type.
fn concrete<E, D, T, H, R, A>(l: &AnyLaws) -> Option<Laws<E, D, T, H, R, A>>
where
    E: TryFrom<AnyElastic>,
    D: TryFrom<AnyDamping>,
    T: TryFrom<AnyTangential>,
    H: TryFrom<AnyHistory>,
    R: TryFrom<AnyRolling>,
    A: TryFrom<AnyAdhesion>,
{
    Some(Laws {
        normal: NormalLaw {
            elastic: E::try_from(l.normal.elastic).ok()?,
            damping: D::try_from(l.normal.damping).ok()?,
            clip_tensile: l.normal.clip_tensile,
        },
        tangential: T::try_from(l.tangential).ok()?,
        history: H::try_from(l.history).ok()?,
        rolling: R::try_from(l.rolling).ok()?,
        adhesion: A::try_from(l.adhesion).ok()?,
    })
}

macro_rules! hot {
    ($(($e:ty, $d:ty, $t:ty, $h:ty, $r:ty, $a:ty)),* $(,)?) => {
        /// The kernel for `laws` (every material pair's): monomorphised when they are one of
        /// the combinations of [`HOT`], else the generic path. The flag says which.
        pub fn kernel(laws: &PairTable<AnyLaws>, setup: KernelSetup) -> (Box<dyn ForceKernel>, bool) {
            $(
                if let Ok(table) = laws.try_map(|_, _, l| concrete::<$e, $d, $t, $h, $r, $a>(l).ok_or(())) {
                    return (Box::new(Kernel::new(table, setup)), true);
                }
            )*
            (Box::new(Kernel::new(laws.clone(), setup)), false)
        }

        /// The monomorphised combinations, by part name (elastic, damping, tangential,
        /// history, rolling, adhesion).
        pub const HOT: &[[&str; 6]] = &[$([
            <$e as crate::engine::contact::part::Part>::INFO.name,
            <$d as crate::engine::contact::part::Part>::INFO.name,
            <$t as crate::engine::contact::part::Part>::INFO.name,
            <$h as crate::engine::contact::part::Part>::INFO.name,
            <$r as crate::engine::contact::part::Part>::INFO.name,
            <$a as crate::engine::contact::part::Part>::INFO.name,
        ]),*];
    };
}

hot! {
    // The paper's cases and every shipped case: TTIn + DDt + vector.
    (Hertz, TsujiDashpot, DiRenzoDiMaio, VectorCorrection, NoRolling, NoAdhesion),
    // Hertz-Mindlin (LIGGGHTS model hertz tangential history, EDEM), the users' usual law,
    // without and with rolling resistance.
    (Hertz, MindlinDashpot, MindlinTangential, VectorCorrection, NoRolling, NoAdhesion),
    (Hertz, MindlinDashpot, MindlinTangential, VectorCorrection, ConstantTorque, NoAdhesion),
    (Hertz, MindlinDashpot, MindlinTangential, VectorCorrection, Epsd, NoAdhesion),
}
