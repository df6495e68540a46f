//! What a contact part declares about itself: its axis, its case-file name, the keys it reads
//! from `[model]` and from each `[[pair]]`, with their units, checks and documentation.
//!
//! The case-file parser, `tumble check`, `tumble models` and the key tables of
//! `docs/case-file.md` all read these declarations (through [`super::parts`]); nothing else
//! lists a part's keys.

pub use crate::base::section::{Fallback, Range};
use crate::engine::material::Material;
use std::collections::BTreeMap;

/// The six axes a contact is composed of, in the order their forces are applied.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Axis {
    /// The elastic normal law, `f_el(dn)`.
    Elastic,
    /// The normal damping law, `f_diss(dn, v_rn)`.
    Damping,
    /// The tangential law with its own damping and its Coulomb limit.
    Tangential,
    /// How the tangential displacement is remembered and corrected (SPEC section 5).
    History,
    /// Rolling resistance: a torque opposing the relative rolling of the two bodies.
    Rolling,
    /// Adhesion: an attractive normal force.
    Adhesion,
}

impl Axis {
    /// Every axis, in application order.
    pub const ALL: [Axis; 6] = [
        Axis::Elastic,
        Axis::Damping,
        Axis::Tangential,
        Axis::History,
        Axis::Rolling,
        Axis::Adhesion,
    ];

    /// The `[model]` key that selects a part of this axis.
    pub fn key(self) -> &'static str {
        match self {
            Axis::Elastic => "normal",
            Axis::Damping => "normal_damping",
            Axis::Tangential => "tangential",
            Axis::History => "history",
            Axis::Rolling => "rolling",
            Axis::Adhesion => "adhesion",
        }
    }
}

/// A key's type, default and check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyKind {
    /// A number.
    Number { default: Fallback, range: Range },
    /// One of a list of names; the first is the default.
    Choice(&'static [&'static str]),
}

/// A key a part reads from the case file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    pub name: &'static str,
    pub kind: KeyKind,
    /// Unit, `"-"` for a dimensionless number or a name.
    pub unit: &'static str,
    /// What the value means, one line.
    pub doc: &'static str,
    /// An example of a typical value, for messages (`"0.3"` for a friction coefficient).
    pub example: &'static str,
}

impl Key {
    /// A required number.
    pub const fn required(
        name: &'static str,
        range: Range,
        unit: &'static str,
        doc: &'static str,
        example: &'static str,
    ) -> Self {
        Key {
            name,
            kind: KeyKind::Number {
                default: Fallback::Required,
                range,
            },
            unit,
            doc,
            example,
        }
    }

    /// A number with a default.
    pub const fn optional(
        name: &'static str,
        default: f64,
        range: Range,
        unit: &'static str,
        doc: &'static str,
    ) -> Self {
        Key {
            name,
            kind: KeyKind::Number {
                default: Fallback::Value(default),
                range,
            },
            unit,
            doc,
            example: "",
        }
    }

    /// A number that may be left out, the part then deriving what it needs as `derived` says.
    pub const fn derived(
        name: &'static str,
        derived: &'static str,
        range: Range,
        unit: &'static str,
        doc: &'static str,
    ) -> Self {
        Key {
            name,
            kind: KeyKind::Number {
                default: Fallback::Derived(derived),
                range,
            },
            unit,
            doc,
            example: "",
        }
    }

    /// A choice among names; the first is the default.
    pub const fn choice(
        name: &'static str,
        options: &'static [&'static str],
        doc: &'static str,
    ) -> Self {
        Key {
            name,
            kind: KeyKind::Choice(options),
            unit: "-",
            doc,
            example: "",
        }
    }

    /// The default, in words for the docs.
    pub fn default_text(&self) -> String {
        match self.kind {
            KeyKind::Number { default, .. } => match default {
                Fallback::Required => "required".to_string(),
                Fallback::Value(d) => short(d),
                Fallback::Derived(how) => how.to_string(),
            },
            KeyKind::Choice(options) => options
                .first()
                .map_or(String::new(), |o| format!("\"{o}\"")),
        }
    }

    /// The condition a value must meet, in words.
    pub fn condition(&self) -> String {
        match self.kind {
            KeyKind::Number { range, .. } => range.describe().to_string(),
            KeyKind::Choice(options) => format!(
                "one of {}",
                options
                    .iter()
                    .map(|o| format!("\"{o}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }
}

/// `x` with at most 6 significant digits (`2/7` as `0.285714`).
fn short(x: f64) -> String {
    let s = format!("{x:.6e}");
    match s.split_once('e') {
        Some((m, e)) => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            let e: i32 = e.parse().unwrap_or(0);
            if (-4..6).contains(&e) {
                let v: f64 = format!("{m}e{e}").parse().unwrap_or(x);
                format!("{v}")
            } else {
                format!("{m}e{e}")
            }
        }
        None => s,
    }
}

/// The sliding friction coefficient `mu` of the Coulomb limit (Eq. 6), read by every tangential
/// law.
pub const FRICTION: Key = Key::required(
    "friction",
    Range::NonNegative,
    "-",
    "sliding friction coefficient mu of the Coulomb limit (Eq. 6)",
    "0.3",
);

/// The normal coefficient of restitution, read by the damping laws that follow from it.
pub const RESTITUTION: Key = Key::required(
    "restitution",
    Range::UnitInterval,
    "-",
    "normal coefficient of restitution e of a head-on impact at the reference speed",
    "0.8",
);

/// The tangential damping coefficient `eta_t` of Table 2 (its unit depends on the law).
pub const fn tangential_damping(unit: &'static str, doc: &'static str) -> Key {
    Key::optional("tangential_damping", 0.0, Range::NonNegative, unit, doc)
}

/// Everything a part declares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartInfo {
    pub axis: Axis,
    /// Its name in the case file.
    pub name: &'static str,
    /// What it is, one line (with the equation it implements).
    pub summary: &'static str,
    /// Keys it reads from `[model]`.
    pub model_keys: &'static [Key],
    /// Keys it reads from each `[[pair]]`.
    pub pair_keys: &'static [Key],
    /// For a damping law: the paper's name of the normal law it makes with an elastic law
    /// (`normal = "ttin"` is Hertz with the Tsuji dashpot).
    pub shorthand: Option<Shorthand>,
}

/// A normal law named by one word: an elastic law and a damping law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shorthand {
    pub name: &'static str,
    pub elastic: &'static str,
}

impl PartInfo {
    /// A part without keys.
    pub const fn new(axis: Axis, name: &'static str, summary: &'static str) -> Self {
        Self {
            axis,
            name,
            summary,
            model_keys: &[],
            pair_keys: &[],
            shorthand: None,
        }
    }

    /// Every key it declares, `[model]` ones first.
    pub fn keys(&self) -> impl Iterator<Item = &'static Key> {
        self.model_keys.iter().chain(self.pair_keys.iter())
    }
}

/// A contact part: a small `Copy` value holding the constants of one material pair, with its
/// declaration.
pub trait Part: Copy + Send + Sync + std::fmt::Debug + 'static {
    const INFO: PartInfo;
}

/// The parts a scene selects, by case-file name (each a registered part's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PartNames {
    pub elastic: &'static str,
    pub damping: &'static str,
    pub tangential: &'static str,
    pub history: &'static str,
    pub rolling: &'static str,
    pub adhesion: &'static str,
}

impl PartNames {
    pub fn get(&self, axis: Axis) -> &'static str {
        match axis {
            Axis::Elastic => self.elastic,
            Axis::Damping => self.damping,
            Axis::Tangential => self.tangential,
            Axis::History => self.history,
            Axis::Rolling => self.rolling,
            Axis::Adhesion => self.adhesion,
        }
    }

    pub(crate) fn slot(&mut self, axis: Axis) -> &mut &'static str {
        match axis {
            Axis::Elastic => &mut self.elastic,
            Axis::Damping => &mut self.damping,
            Axis::Tangential => &mut self.tangential,
            Axis::History => &mut self.history,
            Axis::Rolling => &mut self.rolling,
            Axis::Adhesion => &mut self.adhesion,
        }
    }
}

/// A validated key value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Number(f64),
    Choice(String),
}

/// Validated key values by name: every key a selected part declares has one (given in the case
/// file, or its default).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values(BTreeMap<String, Value>);

impl Values {
    /// The number under `key`: NaN if it has none (a part reading a key it did not declare).
    pub fn number(&self, key: &str) -> f64 {
        match self.0.get(key) {
            Some(Value::Number(v)) => *v,
            _ => f64::NAN,
        }
    }

    /// The number under `key`, if it was given or has a default.
    pub fn get_number(&self, key: &str) -> Option<f64> {
        match self.0.get(key) {
            Some(Value::Number(v)) => Some(*v),
            _ => None,
        }
    }

    /// The name under `key` (empty if it has none).
    pub fn choice(&self, key: &str) -> &str {
        match self.0.get(key) {
            Some(Value::Choice(c)) => c,
            _ => "",
        }
    }

    pub fn set_number(&mut self, key: &str, v: f64) {
        self.0.insert(key.to_string(), Value::Number(v));
    }

    pub fn set_choice(&mut self, key: &str, v: &str) {
        self.0.insert(key.to_string(), Value::Choice(v.to_string()));
    }

    pub fn remove(&mut self, key: &str) {
        self.0.remove(key);
    }

    pub fn iter(&self) -> impl Iterator<Item = (&str, &Value)> {
        self.0.iter().map(|(k, v)| (k.as_str(), v))
    }
}

/// A value given in the case file, before validation.
#[derive(Clone, Debug, PartialEq)]
pub enum Given {
    Number(f64),
    Text(String),
    /// Anything else (a table, a list, a boolean), named for the message.
    Other(&'static str),
}

/// What is wrong with one key.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyProblem {
    pub key: String,
    pub message: String,
    pub fix: String,
}

/// Validates the `given` keys against the `declared` ones (of the parts selected, each with
/// the part that declares it, for messages): every declared key gets its value or default,
/// every problem is listed. A key that no selected part declares is a problem too; `elsewhere`
/// names, for such a key, a part of another axis or name that would read it.
pub fn resolve(
    declared: &[(&Key, &str)],
    given: &BTreeMap<String, Given>,
    elsewhere: impl Fn(&str) -> Option<String>,
) -> (Values, Vec<KeyProblem>) {
    let mut values = Values::default();
    let mut problems = Vec::new();
    for (key, part) in declared {
        if values.0.contains_key(key.name) {
            continue; // declared by two parts (friction, restitution): one value
        }
        match (key.kind, given.get(key.name)) {
            (KeyKind::Number { default, .. }, None) => match default {
                Fallback::Value(d) => values.set_number(key.name, d),
                Fallback::Derived(_) => {}
                Fallback::Required => problems.push(KeyProblem {
                    key: key.name.to_string(),
                    message: format!("missing key: {} ({part} needs it: {})", key.name, key.doc),
                    fix: format!("add `{} = {}`", key.name, key.example),
                }),
            },
            (KeyKind::Number { range, .. }, Some(Given::Number(v))) => {
                if range.admits(*v) {
                    values.set_number(key.name, *v);
                } else {
                    problems.push(KeyProblem {
                        key: key.name.to_string(),
                        message: format!("{} must be {}, got {v}", key.name, range.describe()),
                        fix: format!(
                            "give {} a value {} ({})",
                            key.name,
                            range.describe(),
                            key.doc
                        ),
                    });
                }
            }
            (KeyKind::Choice(options), None) => values.set_choice(key.name, options[0]),
            (KeyKind::Choice(options), Some(Given::Text(t))) => {
                if options.contains(&t.as_str()) {
                    values.set_choice(key.name, t);
                } else {
                    problems.push(KeyProblem {
                        key: key.name.to_string(),
                        message: format!("{} = \"{t}\" is not available for {part}", key.name),
                        fix: format!("use {} (or leave it out)", key.condition()),
                    });
                }
            }
            (kind, Some(g)) => problems.push(KeyProblem {
                key: key.name.to_string(),
                message: format!(
                    "{} must be {}, got {}",
                    key.name,
                    match kind {
                        KeyKind::Number { .. } => "a number",
                        KeyKind::Choice(_) => "a name in quotes",
                    },
                    match g {
                        Given::Number(v) => format!("the number {v}"),
                        Given::Text(t) => format!("\"{t}\""),
                        Given::Other(what) => what.to_string(),
                    }
                ),
                fix: key.doc.to_string(),
            }),
        }
    }
    for name in given.keys() {
        if declared.iter().any(|(k, _)| k.name == name) {
            continue;
        }
        let known: Vec<&str> = {
            let mut k: Vec<&str> = declared.iter().map(|(k, _)| k.name).collect();
            k.sort_unstable();
            k.dedup();
            k
        };
        problems.push(KeyProblem {
            key: name.clone(),
            message: match elsewhere(name) {
                Some(owner) => {
                    format!("`{name}` is read by {owner}, which this case does not select")
                }
                None => format!("unknown key `{name}`"),
            },
            fix: if known.is_empty() {
                "remove it: the selected contact laws read no key here".to_string()
            } else {
                format!("remove it, or use one of the keys the selected laws read: {known:?}")
            },
        });
    }
    (values, problems)
}

/// What a part reads when it is built for one material pair.
#[derive(Clone, Copy, Debug)]
pub struct Inputs<'a> {
    /// The pair's two materials (particle first; the second may be a wall's).
    pub materials: (&'a Material, &'a Material),
    /// The `[model]` keys of the selected parts.
    pub model: &'a Values,
    /// This pair's `[[pair]]` keys.
    pub pair: &'a Values,
    /// Nominal `R*` and `m*` of the pair (mean particle sizes; a wall is `R* = R`, `m* = m`).
    pub r_eff: f64,
    pub m_eff: f64,
    /// The reference impact speed (speed-dependent damping is calibrated at it), m/s.
    pub impact_velocity: f64,
    /// Whether the total normal force is clipped at zero.
    pub clip_tensile: bool,
}

/// Why a part cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ModelError {
    /// Where the problem is: a `[model]` key, or a key of the pair's `[[pair]]`.
    pub key: ErrorKey,
    pub message: String,
    pub fix: Option<String>,
}

/// The key a [`ModelError`] is about.
#[derive(Clone, Debug, PartialEq)]
pub enum ErrorKey {
    Model(&'static str),
    Pair(&'static str),
}

impl ModelError {
    pub fn model(key: &'static str, message: impl Into<String>, fix: impl Into<String>) -> Self {
        Self {
            key: ErrorKey::Model(key),
            message: message.into(),
            fix: Some(fix.into()),
        }
    }

    pub fn pair(key: &'static str, message: impl Into<String>, fix: Option<String>) -> Self {
        Self {
            key: ErrorKey::Pair(key),
            message: message.into(),
            fix,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolve_fills_defaults_and_names_every_problem() {
        const STIFF: Key = Key::required("stiffness", Range::Positive, "N/m", "spring", "1e5");
        const CHOICE: Key = Key::choice("method", &["exact", "calibrated"], "how");
        let declared = [
            (&FRICTION, "a"),
            (&STIFF, "b"),
            (&CHOICE, "b"),
            (&FRICTION, "c"),
        ];
        let mut given = BTreeMap::new();
        given.insert("friction".to_string(), Given::Number(0.3));
        let (v, p) = resolve(&declared, &given, |_| None);
        assert_eq!(v.number("friction"), 0.3);
        assert_eq!(v.choice("method"), "exact");
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(p[0].message.contains("missing key: stiffness (b needs it"));
        given.insert("stiffness".to_string(), Given::Number(-1.0));
        given.insert("method".to_string(), Given::Text("paper_fit".into()));
        given.insert("colour".to_string(), Given::Number(1.0));
        given.insert("rolling_friction".to_string(), Given::Number(1.0));
        let (_, p) = resolve(&declared, &given, |k| {
            (k == "rolling_friction").then(|| "rolling = \"cdt\"".to_string())
        });
        let text: Vec<&str> = p.iter().map(|p| p.message.as_str()).collect();
        assert_eq!(p.len(), 4, "{text:?}");
        assert!(text.contains(&"stiffness must be > 0, got -1"));
        assert!(text.contains(&"method = \"paper_fit\" is not available for b"));
        assert!(text.contains(&"unknown key `colour`"));
        assert!(text.contains(
            &"`rolling_friction` is read by rolling = \"cdt\", which this case does not select"
        ));
    }
}
