//! From a scene's choice of parts to its contact laws: every material pair's parts built once
//! from its keys, the damping calibrated, and the kernel chosen ([`super::hot`]).

use super::axes::{Damping, Elastic, Tangential};
use super::calibrate;
use super::hot::{self, KernelSetup};
use super::kernel::ForceKernel;
pub use super::part::PartNames;
use super::part::{Axis, Inputs, Key, ModelError, PartInfo, RESTITUTION, Values};
use super::parts::{self, AnyHistory, AnyLaws, AnyTangential, Frictionless, NoHistory};
use super::{ContactLaw, Laws, NormalLaw, StepLimits};
use crate::engine::integrate::Integrator;
use crate::engine::material::{Material, PairTable};

impl PartNames {
    /// The declaration of the selected part of `axis`.
    pub fn info(&self, axis: Axis) -> PartInfo {
        let name = self.get(axis);
        parts::infos(axis)
            .iter()
            .copied()
            .find(|p| p.name == name)
            .unwrap_or(PartInfo::new(axis, "?", "not a registered part"))
    }

    /// The normal law's name: the paper's shorthand when the damping law makes one with the
    /// elastic law (`ttin`), else `elastic+damping`.
    pub fn normal_name(&self) -> String {
        match self.info(Axis::Damping).shorthand {
            Some(s) if s.elastic == self.elastic => s.name.to_string(),
            _ => format!("{}+{}", self.elastic, self.damping),
        }
    }

    /// How the case file selects the part of `axis`, for messages: `tangential = "ddt"`.
    pub fn label(&self, axis: Axis) -> String {
        match axis {
            Axis::Elastic | Axis::Damping => match self.info(Axis::Damping).shorthand {
                Some(s) if s.elastic == self.elastic => format!("normal = \"{}\"", s.name),
                _ => format!("{} = \"{}\"", axis.key(), self.get(axis)),
            },
            _ => format!("{} = \"{}\"", axis.key(), self.get(axis)),
        }
    }

    /// The keys the selected parts read from `[model]` (`pair = false`) or from each
    /// `[[pair]]`, each with how its part is selected.
    pub fn declared(&self, pair: bool) -> Vec<(&'static Key, String)> {
        Axis::ALL
            .iter()
            .flat_map(|&axis| {
                let info = self.info(axis);
                let keys = if pair {
                    info.pair_keys
                } else {
                    info.model_keys
                };
                let label = self.label(axis);
                keys.iter().map(move |k| (k, label.clone()))
            })
            .collect()
    }
}

/// Selects parts by name. `normal` is an elastic law's name (then `damping` must name a damping
/// law) or a damping law's shorthand (`ttin`; then `damping` must be `None`).
pub fn select_parts(
    normal: &str,
    damping: Option<&str>,
    tangential: &str,
    history: &str,
    rolling: &str,
    adhesion: &str,
) -> Result<PartNames, (Axis, String, String)> {
    let find = |axis: Axis, name: &str| -> Result<&'static str, (Axis, String, String)> {
        parts::infos(axis)
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.name)
            .ok_or_else(|| {
                (
                    axis,
                    format!(
                        "{} = \"{name}\" is not a registered {} law",
                        axis.key(),
                        axis_words(axis)
                    ),
                    format!("use one of {}", known(axis)),
                )
            })
    };
    let shorthand = parts::infos(Axis::Damping).iter().find_map(|p| {
        p.shorthand
            .filter(|s| s.name == normal)
            .map(|s| (s, p.name))
    });
    let (elastic, damping) = match (shorthand, damping) {
        (Some((s, d)), None) => (find(Axis::Elastic, s.elastic)?, d),
        (Some((s, _)), Some(_)) => {
            return Err((
                Axis::Damping,
                format!(
                    "normal = \"{}\" already names its damping law; normal_damping is for an elastic law such as normal = \"{}\"",
                    s.name, s.elastic
                ),
                "remove normal_damping, or name the elastic law in normal".to_string(),
            ));
        }
        (None, Some(d)) => (find(Axis::Elastic, normal)?, find(Axis::Damping, d)?),
        (None, None) => {
            let elastic = find(Axis::Elastic, normal).map_err(|(a, m, _)| {
                (
                    a,
                    m,
                    format!(
                        "use one of {}, or one of {}",
                        shorthands(),
                        known(Axis::Elastic)
                    ),
                )
            })?;
            return Err((
                Axis::Damping,
                format!("normal = \"{elastic}\" is an elastic law and needs a damping law"),
                format!("add normal_damping = one of {}", known(Axis::Damping)),
            ));
        }
    };
    Ok(PartNames {
        elastic,
        damping,
        tangential: find(Axis::Tangential, tangential)?,
        history: find(Axis::History, history)?,
        rolling: find(Axis::Rolling, rolling)?,
        adhesion: find(Axis::Adhesion, adhesion)?,
    })
}

fn axis_words(axis: Axis) -> &'static str {
    match axis {
        Axis::Elastic => "elastic normal",
        Axis::Damping => "normal damping",
        Axis::Tangential => "tangential",
        Axis::History => "history correction",
        Axis::Rolling => "rolling resistance",
        Axis::Adhesion => "adhesion",
    }
}

fn known(axis: Axis) -> String {
    parts::infos(axis)
        .iter()
        .map(|p| format!("\"{}\"", p.name))
        .collect::<Vec<_>>()
        .join(", ")
}

fn shorthands() -> String {
    parts::infos(Axis::Damping)
        .iter()
        .filter_map(|p| p.shorthand)
        .map(|s| format!("\"{}\"", s.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The part of another axis or name than the selected one that reads `key` (for the message
/// about a key the selection does not read).
pub fn reader_of(key: &str, pair: bool, selected: &PartNames) -> Option<String> {
    Axis::ALL.iter().find_map(|&axis| {
        parts::infos(axis).iter().find_map(|p| {
            let keys = if pair { p.pair_keys } else { p.model_keys };
            (p.name != selected.get(axis) && keys.iter().any(|k| k.name == key))
                .then(|| format!("{} = \"{}\"", axis.key(), p.name))
        })
    })
}

/// The scene's choice of force laws.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSpec {
    pub parts: PartNames,
    pub clip_tensile: bool,
    /// The `[model]` keys of the selected parts (validated, defaults filled in).
    pub keys: Values,
    /// Impact speed at which speed-dependent damping is calibrated, in m/s.
    pub impact_velocity: f64,
}

impl ModelSpec {
    /// Selects a normal law by shorthand (`"lsd"`), as `normal = ...` would.
    pub fn select_normal(&mut self, shorthand: &str) -> Result<(), String> {
        let p = self.parts;
        self.parts = select_parts(
            shorthand,
            None,
            p.tangential,
            p.history,
            p.rolling,
            p.adhesion,
        )
        .map_err(|(_, m, _)| m)?;
        self.fill_defaults();
        Ok(())
    }

    /// Selects the part named `name` on `axis`.
    pub fn select(&mut self, axis: Axis, name: &str) -> Result<(), String> {
        let info = parts::infos(axis)
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| format!("no {} law is named \"{name}\"", axis_words(axis)))?;
        *self.parts.slot(axis) = info.name;
        self.fill_defaults();
        Ok(())
    }

    /// Gives every `[model]` key of the selected parts that has no value its default (after a
    /// change of parts; a value already there is kept when the new part reads the same key).
    fn fill_defaults(&mut self) {
        use super::part::{Fallback, KeyKind, Value};
        let declared = self.parts.declared(false);
        let stale: Vec<String> = self
            .keys
            .iter()
            .filter(|(name, value)| {
                !declared.iter().any(|(k, _)| {
                    k.name == *name
                        && match (k.kind, value) {
                            (KeyKind::Choice(options), Value::Choice(c)) => {
                                options.contains(&c.as_str())
                            }
                            (KeyKind::Number { .. }, Value::Number(_)) => true,
                            _ => false,
                        }
                })
            })
            .map(|(name, _)| name.to_string())
            .collect();
        for name in stale {
            self.keys.remove(&name);
        }
        for (key, _) in declared {
            if self.keys.iter().any(|(k, _)| k == key.name) {
                continue;
            }
            match key.kind {
                KeyKind::Number {
                    default: Fallback::Value(v),
                    ..
                } => self.keys.set_number(key.name, v),
                KeyKind::Choice(options) => self.keys.set_choice(key.name, options[0]),
                KeyKind::Number { .. } => {}
            }
        }
    }

    /// `normal + tangential + history` (and rolling, adhesion when there are any), as reports
    /// and checkpoints name the model; `(frictionless)` when no pair has friction.
    pub fn describe(&self, frictionless: bool) -> String {
        let p = &self.parts;
        let mut s = if frictionless {
            format!("{} (frictionless)", p.normal_name())
        } else {
            format!("{} + {} + {}", p.normal_name(), p.tangential, p.history)
        };
        for extra in [p.rolling, p.adhesion] {
            if extra != "none" {
                s += &format!(" + {extra}");
            }
        }
        s
    }
}

/// A material pair the scene uses: its keys and the sizes at which its damping is calibrated.
#[derive(Clone, Debug, PartialEq)]
pub struct PairUse {
    /// The `[[pair]]` keys of the selected parts (validated, defaults filled in).
    pub keys: Values,
    /// Nominal `R*` and `m*` of the pair (mean particle sizes; a wall is `R* = R`, `m* = m`).
    pub r_eff: f64,
    pub m_eff: f64,
    /// The nominal rolling inertia ([`super::axes::Impact::inertia`]).
    pub inertia: f64,
    /// Index of the `[[pair]]` in the case file (for messages).
    pub entry: usize,
}

/// Derived constants of one used pair, for `tumble check`.
#[derive(Clone, Debug, PartialEq)]
pub struct PairSummary {
    pub materials: (usize, usize),
    /// Stiffness at the nominal size: `k_n` (N/m) for a linear spring, `k_H` (N/m^1.5) for
    /// Hertz.
    pub stiffness: f64,
    /// The damping law's parameter and its meaning.
    pub damping: f64,
    pub damping_meaning: &'static str,
    /// Realised restitution of the nominal head-on impact at the reference speed, with the
    /// scene's clipping setting.
    pub realised_restitution: f64,
    /// The same impact integrated with the scene's integrator and time step (`None` when
    /// built without them).
    pub restitution_at_dt: Option<f64>,
    /// What the parts declare for the time step at the nominal impact at the reference speed,
    /// with its elastic contact time.
    pub steps: StepLimits,
}

/// Why a scene's force laws cannot be built: the part's error, and the material pair it was
/// built for.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}{error}", pair_prefix(.materials))]
pub struct BuildError {
    pub error: Box<ModelError>,
    /// The pair's material names, or `None` for a problem of the model itself.
    pub materials: Option<Box<(String, String)>>,
    /// The index of the pair's `[[pair]]` entry.
    pub entry: Option<usize>,
}

fn pair_prefix(materials: &Option<Box<(String, String)>>) -> String {
    materials
        .as_ref()
        .map_or(String::new(), |m| format!("pair {} - {}: ", m.0, m.1))
}

/// A scene's contact laws, built once: every material pair's (those that cannot meet hold a
/// copy of one that can, never evaluated), and what the kernel is told.
#[derive(Clone, Debug)]
pub struct BuiltLaws {
    pub laws: PairTable<AnyLaws>,
    pub setup: KernelSetup,
    pub summaries: Vec<PairSummary>,
    /// Whether the pairs that can meet run frictionless (every tangential law inert).
    pub frictionless: bool,
    /// Per pair, whether it can meet.
    pub used: PairTable<bool>,
    /// What they were built from (a scene edited since builds them again).
    pub spec: ModelSpec,
    pub uses: PairTable<Option<PairUse>>,
}

impl BuiltLaws {
    /// A new force kernel over these laws, and whether it is a monomorphised one.
    pub fn kernel(&self) -> (Box<dyn ForceKernel>, bool) {
        hot::kernel(&self.laws, self.setup.clone())
    }
}

/// Builds the laws of every used pair of `uses` (the others are `None`). With `stepping` (the
/// scene's integrator and `dt`) the summaries include the restitution the discrete integration
/// realises.
pub fn build_laws(
    spec: &ModelSpec,
    materials: &[Material],
    uses: &PairTable<Option<PairUse>>,
    stepping: Option<(Integrator, f64)>,
) -> Result<BuiltLaws, BuildError> {
    let mut summaries = Vec::new();
    let built = uses.try_map(|a, b, u| {
        let Some(u) = u else { return Ok(None) };
        let fail = |error: ModelError| BuildError {
            error: Box::new(error),
            materials: Some(Box::new((
                materials[a].name.clone(),
                materials[b].name.clone(),
            ))),
            entry: Some(u.entry),
        };
        let laws = pair_laws(spec, (&materials[a], &materials[b]), u).map_err(fail)?;
        if a <= b {
            summaries.push(summary(spec, (a, b), u, &laws, stepping));
        }
        Ok(Some(laws))
    })?;
    let used = built.map(|_, _, l| l.is_some());
    let live: Vec<AnyLaws> = (0..built.size())
        .flat_map(|a| (0..built.size()).map(move |b| (a, b)))
        .filter_map(|(a, b)| *built.get(a, b))
        .collect();
    let frictionless = live.iter().all(|l| l.tangential.inert());
    let placeholder = live.first().copied().unwrap_or_else(inert_laws);
    let laws = built.map(|_, _, l| {
        let mut l = l.unwrap_or(placeholder);
        if frictionless {
            l.tangential = AnyTangential::from(Frictionless);
            l.history = AnyHistory::from(NoHistory);
        }
        l
    });
    let rotation = (0..laws.size())
        .flat_map(|a| (0..laws.size()).map(move |b| (a, b)))
        .any(|(a, b)| *used.get(a, b) && laws.get(a, b).spins());
    Ok(BuiltLaws {
        laws,
        setup: KernelSetup {
            rotation,
            description: spec.describe(frictionless),
        },
        summaries,
        frictionless,
        used,
        spec: spec.clone(),
        uses: uses.clone(),
    })
}

/// Laws that produce nothing, for a scene in which no two bodies can meet.
fn inert_laws() -> AnyLaws {
    Laws {
        normal: NormalLaw {
            elastic: parts::LinearSpring { k_n: 0.0 }.into(),
            damping: parts::ViscousDashpot { beta: 0.0 }.into(),
            clip_tensile: true,
        },
        tangential: Frictionless.into(),
        history: NoHistory.into(),
        rolling: parts::NoRolling.into(),
        adhesion: parts::NoAdhesion.into(),
    }
}

/// One pair's parts, built from its keys, with the damping that gives its restitution.
fn pair_laws(
    spec: &ModelSpec,
    materials: (&Material, &Material),
    u: &PairUse,
) -> Result<AnyLaws, ModelError> {
    let inputs = Inputs {
        materials,
        model: &spec.keys,
        pair: &u.keys,
        r_eff: u.r_eff,
        m_eff: u.m_eff,
        impact_velocity: spec.impact_velocity,
        clip_tensile: spec.clip_tensile,
    };
    let mut laws = parts::build(&spec.parts, &inputs).ok_or_else(|| {
        ModelError::model(
            "normal",
            "the model names a part that is not registered",
            "use the names `tumble models` lists",
        )
    })??;
    laws.normal = damped(spec, &laws.normal, u)?;
    Ok(laws)
}

/// The normal law with the damping parameter of the pair's restitution: the damping law's
/// closed form for the scene's `damping` method, or a calibration of the isolated impact.
fn damped<E: Elastic, D: Damping>(
    spec: &ModelSpec,
    normal: &NormalLaw<E, D>,
    u: &PairUse,
) -> Result<NormalLaw<E, D>, ModelError> {
    let reads_restitution = spec
        .parts
        .info(Axis::Damping)
        .pair_keys
        .iter()
        .any(|k| k.name == RESTITUTION.name);
    if !reads_restitution {
        return Ok(*normal);
    }
    let e = u.keys.number(RESTITUTION.name);
    let method = spec.keys.choice("damping");
    match normal.damping.closed_form(method, e) {
        Some(p) => Ok(normal.with_damping(p)),
        None => calibrate::calibrate(
            *normal,
            e,
            u.m_eff,
            u.r_eff,
            spec.impact_velocity,
            spec.clip_tensile,
        )
        .map_err(|e| {
            ModelError::pair(
                RESTITUTION.name,
                e.to_string(),
                Some("raise the restitution, or set clip_tensile = false".to_string()),
            )
        }),
    }
}

fn summary(
    spec: &ModelSpec,
    materials: (usize, usize),
    u: &PairUse,
    laws: &AnyLaws,
    stepping: Option<(Integrator, f64)>,
) -> PairSummary {
    let normal = &laws.normal;
    let v = spec.impact_velocity;
    let clip = spec.clip_tensile;
    PairSummary {
        materials,
        stiffness: normal.elastic.force(1.0, u.r_eff).force,
        damping: normal.damping.parameter(),
        damping_meaning: normal.damping.meaning(),
        realised_restitution: calibrate::restitution(normal, u.m_eff, u.r_eff, v, clip),
        restitution_at_dt: stepping.map(|(integrator, dt)| {
            calibrate::discrete_restitution(normal, u.m_eff, u.r_eff, v, clip, integrator, dt)
        }),
        steps: laws.step_limits(u.m_eff, u.r_eff, u.inertia, v),
    }
}
