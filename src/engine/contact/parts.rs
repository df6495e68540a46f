//! The registration list: every contact part, by axis, one line each. A part is its file in
//! `parts/` plus its line here; everything else (the case-file names, the generic path's
//! dispatch, `tumble check`, `tumble models`, the key tables of `docs/case-file.md`) follows
//! from its declaration. See `docs/extending.md`.
//!
//! The first part of the rolling and adhesion axes is the default ("none").

crate::engine::contact::registry::register_parts! {
    elastic: [
        hertz::Hertz,
        linear::LinearSpring,
    ],
    damping: [
        tsuji::TsujiDashpot,
        viscous::ViscousDashpot,
        kuwabara_kono::KuwabaraKonoDashpot,
        zheng_zhu_yu::ZhengZhuYuDashpot,
        mindlin_damping::MindlinDashpot,
    ],
    tangential: [
        frictionless::Frictionless,
        lsd_tangential::LinearTangential,
        di_renzo_di_maio::DiRenzoDiMaio,
        langston_tuzun_heyes::LangstonTuzunHeyes,
        zheng_zhu_yu_tangential::ZhengZhuYuTangential,
        mindlin::MindlinTangential,
    ],
    history: [
        vector::VectorCorrection,
        scalar::ScalarCorrection,
        uncorrected::Uncorrected,
        no_history::NoHistory,
    ],
    rolling: [
        no_rolling::NoRolling,
        cdt::ConstantTorque,
        epsd::Epsd,
        epsd2::Epsd2,
    ],
    adhesion: [
        no_adhesion::NoAdhesion,
        sjkr::SimplifiedJkr,
    ],
}
