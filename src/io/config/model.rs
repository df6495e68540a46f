//! The contact model of the case file (`[model]`, `[[pair]]`): which material pairs meet, the parts they select, their keys, and the force laws built from them.

use super::KeySeg;
use super::problems::{Materials, Problems};
use super::schema::*;
use crate::engine::contact::axes::Elastic;
use crate::engine::contact::part::{self, Axis, ErrorKey, Given, Values};
use crate::engine::contact::select::{self, BuiltLaws, ModelSpec, PairUse, PartNames, build_laws};
use crate::engine::material::{
    Material, PairTable, effective_mass, effective_radius, rayleigh_time, sphere_inertia,
    sphere_mass,
};
use crate::engine::particles::ParticleInit;
use crate::engine::wall::Wall;
use crate::io::scene::PartTime;

/// `[[pair]]`: each pair's entry index and the selected parts' keys, by material pair.
pub(super) fn pair_entries(
    pr: &mut Problems,
    case: &CaseFile,
    materials: &Materials,
    parts: Option<&PartNames>,
    wear: &[usize],
) -> PairTable<Option<(usize, Values)>> {
    let n_mat = materials.list.len();
    let mut pairs: PairTable<Option<(usize, Values)>> = PairTable::new(n_mat, None);
    for (i, p) in case.pairs.iter().enumerate() {
        let a = materials.lookup(pr, k!["pair", i, "materials"], &p.materials[0]);
        let b = materials.lookup(pr, k!["pair", i, "materials"], &p.materials[1]);
        let values = parts.map(|parts| pair_values(pr, i, &p.keys, parts, wear));
        if let (Some(a), Some(b)) = (a, b) {
            if pairs.get(a as usize, b as usize).is_some() {
                pr.fix(
                    k!["pair", i, "materials"],
                    format!("pair {:?} is defined twice", p.materials),
                    "keep one [[pair]] per pair of materials",
                );
            }
            pairs.set(
                a as usize,
                b as usize,
                Some((i, values.unwrap_or_default())),
            );
        }
    }

    pairs
}

/// The material pairs that can meet (particle-particle and particle-wall), each with its
/// nominal and smallest sizes and the counts and smallest radii of the particle materials.
pub(super) struct Meeting {
    pub(super) uses: PairTable<Option<PairUse>>,
    /// Each pair at the smallest radii.
    pub(super) min_sizes: Vec<SmallestPair>,
    pub(super) count_of: Vec<usize>,
    pub(super) radius_min: Vec<f64>,
}

/// A pair that can meet, at its materials' smallest radii.
pub(super) struct SmallestPair {
    pub(super) materials: (usize, usize),
    pub(super) r_eff: f64,
    pub(super) m_eff: f64,
    /// Ai et al.'s rolling inertia ([`crate::engine::contact::axes::Impact::inertia`]).
    pub(super) inertia: f64,
}

/// The moment of a sphere about a point of its surface, `I + m R^2`.
pub(super) fn inertia_about_contact(r: f64, m: f64) -> f64 {
    sphere_inertia(m, r) + m * r * r
}

/// Two moments about the contact acting in series, `1/(1/a + 1/b)`.
pub(super) fn in_series(a: f64, b: f64) -> f64 {
    a * b / (a + b)
}

/// Which pairs meet, and are they all defined?
pub(super) fn pair_uses(
    pr: &mut Problems,
    materials: &[Material],
    pairs: &PairTable<Option<(usize, Values)>>,
    particles: &[ParticleInit],
    walls: &[Wall],
) -> Meeting {
    let sizes = Sizes::of(particles, materials);
    let mut wall_materials: Vec<usize> = walls.iter().map(|w| w.material as usize).collect();
    wall_materials.sort_unstable();
    wall_materials.dedup();
    let mut met = Met {
        uses: PairTable::new(materials.len(), None),
        min_sizes: Vec::new(),
    };
    particle_pairs(pr, pairs, &sizes, &mut met);
    wall_pairs(pr, pairs, &sizes, &wall_materials, &mut met);
    Meeting {
        uses: met.uses,
        min_sizes: met.min_sizes,
        count_of: sizes.count_of,
        radius_min: sizes.radius_min,
    }
}

/// Per particle material: its count, the sum of its radii and the smallest.
struct Sizes<'a> {
    materials: &'a [Material],
    count_of: Vec<usize>,
    radius_sum: Vec<f64>,
    radius_min: Vec<f64>,
}

impl<'a> Sizes<'a> {
    fn of(particles: &[ParticleInit], materials: &'a [Material]) -> Self {
        let n_mat = materials.len();
        let mut s = Sizes {
            materials,
            count_of: vec![0usize; n_mat],
            radius_sum: vec![0.0; n_mat],
            radius_min: vec![f64::INFINITY; n_mat],
        };
        for p in particles {
            let m = p.material as usize;
            s.count_of[m] += 1;
            s.radius_sum[m] += p.radius;
            s.radius_min[m] = s.radius_min[m].min(p.radius);
        }
        s
    }

    /// The mean radius of material `a`'s spheres and the mass of one of that radius.
    fn nominal(&self, a: usize) -> (f64, f64) {
        let r = self.radius_sum[a] / self.count_of[a] as f64;
        (
            r,
            sphere_mass(self.materials[a].density.unwrap_or(f64::NAN), r),
        )
    }

    /// The smallest radius of material `a`'s spheres and its mass.
    fn smallest(&self, a: usize) -> (f64, f64) {
        let r = self.radius_min[a];
        (
            r,
            sphere_mass(self.materials[a].density.unwrap_or(f64::NAN), r),
        )
    }

    /// A problem: materials `a` and `b` meet (`what`) and have no `[[pair]]`.
    fn missing(&self, pr: &mut Problems, a: usize, b: usize, what: &str) {
        let (a, b) = (&self.materials[a].name, &self.materials[b].name);
        pr.fix(
            k!["pair"],
            format!("no [[pair]] for materials \"{a}\" and \"{b}\", which meet ({what})"),
            format!("add [[pair]] materials = [\"{a}\", \"{b}\"] with friction and restitution"),
        );
    }
}

/// The pairs found to meet so far.
struct Met {
    uses: PairTable<Option<PairUse>>,
    min_sizes: Vec<SmallestPair>,
}

/// The particle-particle pairs that meet.
fn particle_pairs(
    pr: &mut Problems,
    pairs: &PairTable<Option<(usize, Values)>>,
    sizes: &Sizes<'_>,
    met: &mut Met,
) {
    let n_mat = sizes.materials.len();
    let count_of = &sizes.count_of;
    for a in 0..n_mat {
        for b in a..n_mat {
            let meet = if a == b {
                count_of[a] >= 2
            } else {
                count_of[a] > 0 && count_of[b] > 0
            };
            if !meet {
                continue;
            }
            let Some((entry, keys)) = pairs.get(a, b).clone() else {
                sizes.missing(pr, a, b, "particle-particle");
                continue;
            };
            let ((ra, ma), (rb, mb)) = (sizes.nominal(a), sizes.nominal(b));
            met.uses.set(
                a,
                b,
                Some(PairUse {
                    keys,
                    r_eff: effective_radius(ra, rb),
                    m_eff: effective_mass(ma, mb),
                    inertia: in_series(
                        inertia_about_contact(ra, ma),
                        inertia_about_contact(rb, mb),
                    ),
                    entry,
                }),
            );
            let ((ra, ma), (rb, mb)) = (sizes.smallest(a), sizes.smallest(b));
            met.min_sizes.push(SmallestPair {
                materials: (a, b),
                r_eff: effective_radius(ra, rb),
                m_eff: effective_mass(ma, mb),
                inertia: in_series(inertia_about_contact(ra, ma), inertia_about_contact(rb, mb)),
            });
        }
    }
}

/// The particle-wall pairs that meet.
fn wall_pairs(
    pr: &mut Problems,
    pairs: &PairTable<Option<(usize, Values)>>,
    sizes: &Sizes<'_>,
    wall_materials: &[usize],
    met: &mut Met,
) {
    for a in (0..sizes.materials.len()).filter(|&a| sizes.count_of[a] > 0) {
        for &w in wall_materials {
            // A pair already in use (an earlier wall, or particles of the wall's own material)
            // keeps its entry: one law per material pair.
            if met.uses.get(a, w).is_some() {
                continue;
            }
            let Some((entry, keys)) = pairs.get(a, w).clone() else {
                sizes.missing(pr, a, w, "particle-wall");
                continue;
            };
            let (ra, ma) = sizes.nominal(a);
            met.uses.set(
                a,
                w,
                Some(PairUse {
                    keys,
                    r_eff: ra,
                    m_eff: ma,
                    inertia: inertia_about_contact(ra, ma),
                    entry,
                }),
            );
            let (ra, ma) = sizes.smallest(a);
            met.min_sizes.push(SmallestPair {
                materials: (a, w),
                r_eff: ra,
                m_eff: ma,
                inertia: inertia_about_contact(ra, ma),
            });
        }
    }
}

/// The contact laws of every pair that can meet, built once; a part's error names its key.
pub(super) fn force_laws(
    pr: &mut Problems,
    sim: &SimulationSection,
    spec: &ModelSpec,
    materials: &[Material],
    uses: &PairTable<Option<PairUse>>,
) -> Option<BuiltLaws> {
    match build_laws(spec, materials, uses, Some((sim.integrator, sim.dt))) {
        Ok(laws) => Some(laws),
        Err(e) => {
            let key = match (&e.error.key, e.entry) {
                (ErrorKey::Model(key), _) => k!["model", *key],
                (ErrorKey::Pair(key), Some(i)) => k!["pair", i, *key],
                (ErrorKey::Pair(_), None) => k!["pair"],
            };
            pr.add(key, e.to_string(), e.error.fix.clone());
            None
        }
    }
}

/// The case file's values of a part's keys, as validation reads them.
pub(super) fn given(
    keys: &std::collections::BTreeMap<String, toml::Value>,
) -> std::collections::BTreeMap<String, Given> {
    keys.iter()
        .map(|(k, v)| {
            let g = match v {
                toml::Value::Float(x) => Given::Number(*x),
                toml::Value::Integer(i) => Given::Number(*i as f64),
                toml::Value::String(t) => Given::Text(t.clone()),
                toml::Value::Boolean(_) => Given::Other("true or false"),
                toml::Value::Array(_) => Given::Other("a list"),
                toml::Value::Table(_) => Given::Other("a table"),
                toml::Value::Datetime(_) => Given::Other("a date"),
            };
            (k.clone(), g)
        })
        .collect()
}

/// The parts `[model]` selects.
pub(super) fn model_parts(pr: &mut Problems, m: &ModelSection) -> Option<PartNames> {
    match select::select_parts(
        &m.normal,
        m.normal_damping.as_deref(),
        &m.tangential,
        &m.history,
        &m.rolling,
        &m.adhesion,
    ) {
        Ok(parts) => Some(parts),
        Err((axis, message, fix)) => {
            let key = match axis {
                Axis::Damping if m.normal_damping.is_some() => "normal_damping",
                Axis::Damping => "normal",
                other => other.key(),
            };
            pr.fix(k!["model", key], message, fix);
            None
        }
    }
}

/// The `[model]` keys of the selected parts.
pub(super) fn model_values(pr: &mut Problems, m: &ModelSection, parts: &PartNames) -> Values {
    let declared = parts.declared(false);
    let declared: Vec<(&part::Key, &str)> =
        declared.iter().map(|(k, l)| (*k, l.as_str())).collect();
    resolve_keys(pr, &declared, &m.keys, false, parts, |key| k!["model", key])
}

/// The `[[pair]]` keys of the selected parts for pair entry `i`.
pub(super) fn pair_values(
    pr: &mut Problems,
    i: usize,
    keys: &std::collections::BTreeMap<String, toml::Value>,
    parts: &PartNames,
    wear: &[usize],
) -> Values {
    let mut declared = parts.declared(true);
    declared.extend(crate::features::wear::declared(wear));
    let declared: Vec<(&part::Key, &str)> =
        declared.iter().map(|(k, l)| (*k, l.as_str())).collect();
    let (values, problems) = part::resolve(&declared, &given(keys), |key| {
        select::reader_of(key, true, parts).or_else(|| crate::features::wear::reader_of(key, wear))
    });
    for p in problems {
        pr.fix(k!["pair", i, p.key.as_str()], p.message, p.fix);
    }
    values
}

pub(super) fn resolve_keys(
    pr: &mut Problems,
    declared: &[(&part::Key, &str)],
    keys: &std::collections::BTreeMap<String, toml::Value>,
    pair: bool,
    parts: &PartNames,
    path: impl Fn(&str) -> Vec<KeySeg>,
) -> Values {
    let (values, problems) = part::resolve(declared, &given(keys), |key| {
        select::reader_of(key, pair, parts)
    });
    for p in problems {
        pr.fix(path(&p.key), p.message, p.fix);
    }
    values
}

/// The Rayleigh time (when a used pair's stiffness is the materials'), the shortest elastic
/// contact time, and the shortest critical step any part declares, over the used pairs at
/// their smallest sizes and the impact speed (SPEC section 6).
pub(super) fn time_scales(
    laws: &BuiltLaws,
    materials: &[Material],
    meeting: &Meeting,
    impact_velocity: f64,
) -> (Option<f64>, f64, Option<PartTime>) {
    let hertz = meeting.min_sizes.iter().any(|p| {
        let (a, b) = p.materials;
        laws.laws.get(a, b).normal.elastic.material_stiffness()
    });
    let rayleigh = hertz.then(|| {
        (0..materials.len())
            .filter(|&a| meeting.count_of[a] > 0)
            .map(|a| rayleigh_time(meeting.radius_min[a], &materials[a]))
            .fold(f64::INFINITY, f64::min)
    });
    let mut contact_time = f64::INFINITY;
    let mut critical: Option<PartTime> = None;
    for p in &meeting.min_sizes {
        let (a, b) = p.materials;
        let limits = laws
            .laws
            .get(a, b)
            .step_limits(p.m_eff, p.r_eff, p.inertia, impact_velocity);
        contact_time = contact_time.min(limits.contact_time);
        if let Some((axis, time)) = limits.shortest()
            && critical.is_none_or(|c| time < c.time)
        {
            critical = Some(PartTime {
                axis,
                part: laws.spec.parts.get(axis),
                time,
                materials: p.materials,
            });
        }
    }
    (rayleigh, contact_time, critical)
}
