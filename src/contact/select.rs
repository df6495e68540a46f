//! Choosing the force laws of a scene: from the case file's `[model]` names to one
//! monomorphised [`Kernel`], with every material pair's constants derived once.

use super::PairModel;
use super::calibrate::{self, CalibrationError};
use super::history::{NoHistory, ScalarCorrection, Uncorrected, VectorCorrection};
use super::kernel::{ForceKernel, Kernel};
use super::normal::*;
use super::tangential::*;
use crate::integrate::Integrator;
use crate::material::{
    Material, PairProps, PairTable, effective_shear_modulus, effective_youngs_modulus,
};

/// Table 1 normal models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalKind {
    Lsd,
    Kkn,
    Ttin,
    Zzyn,
}

/// Table 2 tangential models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TangentialKind {
    Lsd,
    Ddt,
    Ltht,
    Zzyt,
}

/// Tangential history corrections (SPEC section 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum HistoryKind {
    Vector,
    Scalar,
    Uncorrected,
    None,
}

/// How the normal damping follows from the restitution coefficient (SPEC section 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingMethod {
    /// The exact closed form without clipping (LSD, TTIn).
    Exact,
    /// The paper's TTIn fit `-2.2664 ln e / sqrt(ln^2 e + 10.1354)` (TTIn only).
    PaperFit,
    /// Numerical calibration of the isolated impact at the reference speed, honouring
    /// `clip_tensile` (all models; the only one for KKn and ZZYn).
    Calibrated,
}

impl DampingMethod {
    /// The default for a normal model: the paper's fit for TTIn, exact for LSD, calibration
    /// for the speed-dependent models.
    pub fn default_for(normal: NormalKind) -> Self {
        match normal {
            NormalKind::Lsd => DampingMethod::Exact,
            NormalKind::Ttin => DampingMethod::PaperFit,
            NormalKind::Kkn | NormalKind::Zzyn => DampingMethod::Calibrated,
        }
    }
}

/// The scene's choice of force laws and their global parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelSpec {
    pub normal: NormalKind,
    pub tangential: TangentialKind,
    pub history: HistoryKind,
    pub clip_tensile: bool,
    pub damping: DampingMethod,
    /// LSD normal stiffness `k_n` in N/m.
    pub normal_stiffness: Option<f64>,
    /// LSD tangential stiffness `k_t` in N/m; defaults to `kt_over_kn k_n` with LSD normal.
    pub tangential_stiffness: Option<f64>,
    pub kt_over_kn: f64,
    /// Impact speed at which speed-dependent damping is calibrated, in m/s.
    pub impact_velocity: f64,
}

/// A material pair the scene uses, with the sizes at which its damping is calibrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairUse {
    pub props: PairProps,
    /// Nominal `R*` and `m*` of the pair (mean particle sizes; a wall is `R* = R`, `m* = m`).
    pub r_eff: f64,
    pub m_eff: f64,
}

/// Derived constants of one used pair, for `tumble check`.
#[derive(Clone, Debug, PartialEq)]
pub struct PairSummary {
    pub materials: (usize, usize),
    /// Stiffness at the nominal size: `k_n` (N/m) for LSD, `k_H` (N/m^1.5) for Hertz laws.
    pub stiffness: f64,
    /// The normal model's damping parameter and its meaning.
    pub damping: f64,
    pub damping_meaning: &'static str,
    /// Realised restitution of the nominal head-on impact at the reference speed, with the
    /// scene's clipping setting.
    pub realised_restitution: f64,
    /// The same impact integrated with the scene's integrator and time step (`None` when the
    /// kernel was built without them).
    pub restitution_at_dt: Option<f64>,
    /// Elastic contact time of the nominal impact at the reference speed, in s.
    pub contact_time: f64,
}

/// Why a scene's force laws cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("[model] damping = \"{method}\" is not available for normal = \"{normal}\"; {fix}")]
    DampingUnavailable {
        method: &'static str,
        normal: &'static str,
        fix: &'static str,
    },
    #[error("normal = \"lsd\" needs [model] normal_stiffness (N/m)")]
    MissingNormalStiffness,
    #[error(
        "tangential = \"lsd\" needs [model] tangential_stiffness (N/m) unless normal = \"lsd\" \
         (then kt_over_kn applies)"
    )]
    MissingTangentialStiffness,
    #[error("pair {a} - {b}: {source}")]
    Calibration {
        a: String,
        b: String,
        source: CalibrationError,
    },
}

/// `(N, summary-meaning)` builder of one pair's normal law.
fn normal_for<N: NormalModel>(
    base: N,
    spec: &ModelSpec,
    u: &PairUse,
    names: (&str, &str),
    closed_form: Option<f64>,
) -> Result<N, ModelError> {
    match closed_form {
        Some(beta) => Ok(base.with_damping(beta)),
        None => calibrate::calibrate(
            base,
            u.props.restitution,
            u.m_eff,
            u.r_eff,
            spec.impact_velocity,
            spec.clip_tensile,
        )
        .map_err(|source| ModelError::Calibration {
            a: names.0.to_string(),
            b: names.1.to_string(),
            source,
        }),
    }
}

/// The closed-form dimensionless damping of LSD and TTIn, or `None` when calibrating.
fn closed_form(spec: &ModelSpec, e: f64) -> Result<Option<f64>, ModelError> {
    let normal = spec.normal;
    match (spec.damping, normal) {
        (DampingMethod::Calibrated, _) => Ok(None),
        (DampingMethod::Exact, NormalKind::Lsd) => Ok(Some(lsd_beta(e))),
        (DampingMethod::Exact, NormalKind::Ttin) => Ok(Some(tsuji_beta_exact(e))),
        (DampingMethod::PaperFit, NormalKind::Ttin) => Ok(Some(tsuji_beta_paper(e))),
        (DampingMethod::PaperFit, NormalKind::Lsd) => Err(ModelError::DampingUnavailable {
            method: "paper_fit",
            normal: "lsd",
            fix: "the paper's fit is a TTIn formula; use \"exact\" (LSD's closed form) or \"calibrated\"",
        }),
        (m, NormalKind::Kkn | NormalKind::Zzyn) => Err(ModelError::DampingUnavailable {
            method: if m == DampingMethod::Exact {
                "exact"
            } else {
                "paper_fit"
            },
            normal: if normal == NormalKind::Kkn {
                "kkn"
            } else {
                "zzyn"
            },
            fix: "its restitution depends on impact speed and has no closed form; use \"calibrated\"",
        }),
    }
}

/// The Poisson ratio and shear modulus a pair's micro-slip laws use: the mean of the two
/// bodies, ignoring a rigid one (whose elastic constants do not enter its deformation).
fn slip_constants(a: &Material, b: &Material) -> (f64, f64) {
    match (a.youngs_modulus, b.youngs_modulus) {
        (Some(_), None) => (a.poisson, a.shear_modulus()),
        (None, Some(_)) => (b.poisson, b.shear_modulus()),
        _ => (
            0.5 * (a.poisson + b.poisson),
            0.5 * (a.shear_modulus() + b.shear_modulus()),
        ),
    }
}

/// Builds the scene's kernel and a summary of every used pair.
///
/// `uses` has an entry for each material pair that can meet (particle-particle and
/// particle-wall); other entries are `None` and get inert placeholder laws. With `stepping`
/// (the scene's integrator and `dt`) the summaries include the restitution the discrete
/// integration realises.
pub fn build_kernel(
    spec: &ModelSpec,
    materials: &[Material],
    uses: &PairTable<Option<PairUse>>,
    stepping: Option<(Integrator, f64)>,
) -> Result<(Box<dyn ForceKernel>, Vec<PairSummary>), ModelError> {
    let mut summaries = Vec::new();
    let frictionless = (0..uses.size())
        .flat_map(|a| (0..uses.size()).map(move |b| (a, b)))
        .filter_map(|(a, b)| *uses.get(a, b))
        .all(|u| u.props.friction == 0.0);
    let kernel = match spec.normal {
        NormalKind::Lsd => {
            let k_n = spec
                .normal_stiffness
                .ok_or(ModelError::MissingNormalStiffness)?;
            let base = LinearSpringDashpot { k_n, beta: 0.0 };
            let t = normal_table(spec, materials, uses, stepping, &mut summaries, |_, _| base)?;
            with_normal(spec, materials, uses, t, frictionless)?
        }
        NormalKind::Ttin => {
            let t = normal_table(spec, materials, uses, stepping, &mut summaries, |a, b| {
                TsujiTanakaIshida {
                    k_factor: 4.0 / 3.0 * effective_youngs_modulus(a, b),
                    beta: 0.0,
                }
            })?;
            with_normal(spec, materials, uses, t, frictionless)?
        }
        NormalKind::Kkn => {
            let t = normal_table(spec, materials, uses, stepping, &mut summaries, |a, b| {
                KuwabaraKono {
                    k_factor: 4.0 / 3.0 * effective_youngs_modulus(a, b),
                    a: 0.0,
                }
            })?;
            with_normal(spec, materials, uses, t, frictionless)?
        }
        NormalKind::Zzyn => {
            let t = normal_table(spec, materials, uses, stepping, &mut summaries, |a, b| {
                ZhengZhuYu {
                    k_factor: 4.0 / 3.0 * effective_youngs_modulus(a, b),
                    c_eta: 0.0,
                }
            })?;
            with_normal(spec, materials, uses, t, frictionless)?
        }
    };
    Ok((kernel, summaries))
}

fn damping_meaning(normal: NormalKind) -> &'static str {
    match normal {
        NormalKind::Lsd | NormalKind::Ttin => "beta = eta_n / sqrt(m* k) (dimensionless)",
        NormalKind::Kkn => "A in eta_n = 3/2 A k_H (s)",
        NormalKind::Zzyn => "C_n eta_n (Pa s)",
    }
}

fn normal_table<N: NormalModel>(
    spec: &ModelSpec,
    materials: &[Material],
    uses: &PairTable<Option<PairUse>>,
    stepping: Option<(Integrator, f64)>,
    summaries: &mut Vec<PairSummary>,
    base: impl Fn(&Material, &Material) -> N,
) -> Result<PairTable<N>, ModelError> {
    uses.try_map(|a, b, u| {
        let (ma, mb) = (&materials[a], &materials[b]);
        let model = base(ma, mb);
        let Some(u) = u else {
            return Ok(model);
        };
        let cf = closed_form(spec, u.props.restitution)?;
        let model = normal_for(model, spec, u, (&ma.name, &mb.name), cf)?;
        if a <= b {
            let v = spec.impact_velocity;
            summaries.push(PairSummary {
                materials: (a, b),
                stiffness: model.elastic(1.0, u.r_eff),
                damping: model.damping(),
                damping_meaning: damping_meaning(spec.normal),
                realised_restitution: calibrate::restitution(
                    &model,
                    u.m_eff,
                    u.r_eff,
                    v,
                    spec.clip_tensile,
                ),
                restitution_at_dt: stepping.map(|(integrator, dt)| {
                    calibrate::discrete_restitution(
                        &model,
                        u.m_eff,
                        u.r_eff,
                        v,
                        spec.clip_tensile,
                        integrator,
                        dt,
                    )
                }),
                contact_time: model.elastic_contact_time(u.m_eff, u.r_eff, v),
            });
        }
        Ok(model)
    })
}

fn with_normal<N: NormalModel>(
    spec: &ModelSpec,
    materials: &[Material],
    uses: &PairTable<Option<PairUse>>,
    normal: PairTable<N>,
    frictionless: bool,
) -> Result<Box<dyn ForceKernel>, ModelError> {
    if frictionless {
        let pairs = normal.map(|_, _, n| PairModel {
            normal: *n,
            tangential: Frictionless,
            friction: 0.0,
        });
        return Ok(Box::new(Kernel::<N, Frictionless, NoHistory>::new(
            pairs,
            spec.clip_tensile,
        )));
    }
    let damping = |a: usize, b: usize| uses.get(a, b).map_or(0.0, |u| u.props.tangential_damping);
    match spec.tangential {
        TangentialKind::Lsd => {
            let k_t = match (
                spec.tangential_stiffness,
                spec.normal_stiffness,
                spec.normal,
            ) {
                (Some(k), _, _) => k,
                (None, Some(k_n), NormalKind::Lsd) => spec.kt_over_kn * k_n,
                _ => return Err(ModelError::MissingTangentialStiffness),
            };
            let t = normal.map(|a, b, _| LinearTangential {
                k_t,
                eta_t: damping(a, b),
            });
            Ok(with_tangential(spec, uses, normal, t))
        }
        TangentialKind::Ddt => {
            let t = normal.map(|a, b, _| DiRenzoDiMaio {
                g_factor: 16.0 / 3.0 * effective_shear_modulus(&materials[a], &materials[b]),
                eta_t: damping(a, b),
            });
            Ok(with_tangential(spec, uses, normal, t))
        }
        TangentialKind::Ltht => {
            let t = normal.map(|a, b, _| LangstonTuzunHeyes {
                slip_factor: slip_displacement_factor(
                    slip_constants(&materials[a], &materials[b]).0,
                ),
                eta_t: damping(a, b),
            });
            Ok(with_tangential(spec, uses, normal, t))
        }
        TangentialKind::Zzyt => {
            let t = normal.map(|a, b, _| {
                let (nu, g) = slip_constants(&materials[a], &materials[b]);
                ZhengZhuYuTangential {
                    slip_factor: slip_displacement_factor(nu),
                    relaxation_time: damping(a, b) / (2.0 * g),
                }
            });
            Ok(with_tangential(spec, uses, normal, t))
        }
    }
}

fn with_tangential<N: NormalModel, T: TangentialModel>(
    spec: &ModelSpec,
    uses: &PairTable<Option<PairUse>>,
    normal: PairTable<N>,
    tangential: PairTable<T>,
) -> Box<dyn ForceKernel> {
    let pairs = normal.map(|a, b, n| PairModel {
        normal: *n,
        tangential: *tangential.get(a, b),
        friction: uses.get(a, b).map_or(0.0, |u| u.props.friction),
    });
    let clip = spec.clip_tensile;
    match spec.history {
        HistoryKind::Vector => Box::new(Kernel::<N, T, VectorCorrection>::new(pairs, clip)),
        HistoryKind::Scalar => Box::new(Kernel::<N, T, ScalarCorrection>::new(pairs, clip)),
        HistoryKind::Uncorrected => Box::new(Kernel::<N, T, Uncorrected>::new(pairs, clip)),
        HistoryKind::None => Box::new(Kernel::<N, T, NoHistory>::new(pairs, clip)),
    }
}
