//! Wear of mesh walls: parts that turn each particle-wall contact of a step into a volume worn
//! from the wall, summed per triangle by the liner loads ([`crate::features::liner`]).
//!
//! A wear part is a contact part that writes no force: one file in `parts/` that declares its
//! case-file name and the keys it reads from each `[[pair]]` (a [`WearInfo`]), builds itself
//! from them, and computes [`WearPart::volume`]; plus one line in [`parts`]. `[model] wear`
//! selects any of them (`"archard"`, `["archard", "finnie"]`); their volumes add. A scene
//! without wear computes none, and a step whose outputs read no contacts keeps no record of
//! them ([`crate::engine::sim::Simulation::set_contact_records`]).

pub mod campaign;
pub mod parts;
pub mod profile;

use crate::Vec3;
use crate::engine::contact::part::{Key, ModelError, Values};
use crate::engine::material::PairTable;

pub use parts::{AnyWear, INFOS};

/// What a wear part declares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WearInfo {
    /// Its name in `[model] wear`.
    pub name: &'static str,
    /// What it is, one line, with its equation.
    pub summary: &'static str,
    /// Its column of worn volume in the liner-loads tables (`wear_volume_<name>`).
    pub column: &'static str,
    /// Keys it reads from the `[[pair]]` of a particle material and a worn wall's material.
    pub pair_keys: &'static [Key],
}

/// One particle-wall contact over one step, as the contact law saw it (SPEC section 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WearContact {
    /// `f_n = -F . n`, N (positive in compression).
    pub normal_force: f64,
    /// Unit normal from the particle to the wall.
    pub normal: Vec3,
    /// Velocity of the particle's contact point relative to the wall's surface, m/s.
    pub velocity: Vec3,
    /// How far the contact point slid over the wall in the step, m: the tangential motion
    /// less what the tangential spring took up (zero while the contact sticks).
    pub slip: Vec3,
    /// The contact began at this step (SPEC section 7).
    pub began: bool,
    /// The particle's mass, kg.
    pub mass: f64,
    pub dt: f64,
}

/// A wear part.
pub trait WearPart: Copy + std::fmt::Debug + Send + Sync + 'static {
    const INFO: WearInfo;
    /// The part for one material pair, from its `[[pair]]` keys.
    fn build(pair: &Values) -> Result<Self, ModelError>;
    /// The volume the contact wears from the wall over the step, m^3.
    fn volume(&self, c: &WearContact) -> f64;
}

/// The number under `key` of a pair's keys, or the error of a wear part that needs it.
pub fn required(pair: &Values, key: &Key, part: &str) -> Result<f64, ModelError> {
    let v = pair.number(key.name);
    if v.is_nan() {
        return Err(ModelError {
            key: crate::engine::contact::part::ErrorKey::Pair(key.name),
            message: format!(
                "missing key: {} (wear = \"{part}\" needs it for every pair of a particle \
                 material with a worn wall's: {})",
                key.name, key.doc
            ),
            fix: Some(format!("add `{} = {}`", key.name, key.example)),
        });
    }
    Ok(v)
}

/// The wear of a scene: the selected parts (indices into [`INFOS`]) and, per pair of a
/// particle material and a worn wall's material, their laws in that order.
#[derive(Clone, Debug, PartialEq)]
pub struct WearTable {
    pub parts: Vec<usize>,
    pub laws: PairTable<Vec<AnyWear>>,
}

impl WearTable {
    /// The selected parts' names.
    pub fn names(&self) -> Vec<&'static str> {
        self.parts.iter().map(|&k| INFOS[k].name).collect()
    }

    /// Each selected part's volume for contact `c` of a particle of material `a` on a wall of
    /// material `b`, into `out` (zeros for a pair without laws).
    pub fn volumes(&self, (a, b): (usize, usize), c: &WearContact, out: &mut [f64]) {
        let laws = self.laws.get(a, b);
        for (k, v) in out.iter_mut().enumerate() {
            *v = laws.get(k).map_or(0.0, |l| l.volume(c));
        }
    }
}

/// The declared `[[pair]]` keys of the selected parts, with how each is selected.
pub fn declared(parts: &[usize]) -> Vec<(&'static Key, String)> {
    parts
        .iter()
        .flat_map(|&k| {
            let info = &INFOS[k];
            info.pair_keys
                .iter()
                .map(move |key| (key, format!("wear = \"{}\"", info.name)))
        })
        .collect()
}

/// The wear part, not selected, that reads `key` (for the message about a key nothing reads).
pub fn reader_of(key: &str, selected: &[usize]) -> Option<String> {
    INFOS.iter().enumerate().find_map(|(k, info)| {
        (!selected.contains(&k) && info.pair_keys.iter().any(|p| p.name == key))
            .then(|| format!("wear = \"{}\"", info.name))
    })
}

/// The wear laws of `parts` for every pair of a particle material with the material of one
/// of the worn walls `worn` (scene indices into `walls`), built from the pairs' keys; each
/// key a law lacks is a problem of `section` at its `[[pair]]`. `None` without parts.
pub fn table(
    section: &mut crate::base::section::Section<'_>,
    parts: &[usize],
    (worn, walls): (&[usize], &[crate::engine::wall::Wall]),
    uses: &PairTable<Option<crate::engine::contact::select::PairUse>>,
) -> Option<WearTable> {
    use crate::base::case_errors::KeySeg;
    use crate::engine::contact::part::ErrorKey;
    if parts.is_empty() {
        return None;
    }
    let mut laws: PairTable<Vec<AnyWear>> = PairTable::new(uses.size(), Vec::new());
    for &w in worn {
        let b = walls[w].material as usize;
        for a in 0..uses.size() {
            let Some(u) = uses.get(a, b) else { continue };
            if !laws.get(a, b).is_empty() {
                continue; // another worn wall of the same material
            }
            let mut built = Vec::new();
            for &k in parts {
                match parts::build(k, &u.keys) {
                    Ok(law) => built.push(law),
                    Err(e) => {
                        let (ErrorKey::Pair(key) | ErrorKey::Model(key)) = e.key;
                        let path = [
                            KeySeg::from("pair"),
                            KeySeg::from(u.entry),
                            KeySeg::from(key),
                        ];
                        section.problem_at(&path, e.message, e.fix);
                    }
                }
            }
            laws.set(a, b, built.clone());
            laws.set(b, a, built);
        }
    }
    Some(WearTable {
        parts: parts.to_vec(),
        laws,
    })
}
