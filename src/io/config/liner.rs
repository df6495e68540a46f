//! `[liner_loads]`: which mesh walls get per-triangle loads, and over which windows
//! ([`crate::features::liner`]).

use super::KeySeg;
use super::problems::Problems;
use super::schema::CaseFile;
use crate::engine::contact::part::ErrorKey;
use crate::engine::contact::select::PairUse;
use crate::engine::material::PairTable;
use crate::engine::wall::{Shape, Wall};
use crate::features::liner::LinerSpec;
use crate::features::wear::campaign::CampaignSpec;
use crate::features::wear::{AnyWear, WearTable};
use std::collections::HashMap;

/// The liner loads the case asks for, if any.
pub(super) fn build_liner(
    pr: &mut Problems,
    case: &CaseFile,
    walls: &[Wall],
    wall_index: &HashMap<&str, usize>,
) -> Option<LinerSpec> {
    let entry = case.liner_loads.as_ref()?;
    let meshes: Vec<usize> = (0..walls.len())
        .filter(|&w| matches!(walls[w].shape, Shape::Mesh(_)))
        .collect();
    let names = || -> Vec<&str> { meshes.iter().map(|&w| walls[w].name.as_str()).collect() };
    let chosen: Vec<usize> = match &entry.walls {
        None => meshes.clone(),
        Some(list) => list
            .iter()
            .enumerate()
            .filter_map(|(i, name)| match wall_index.get(name.as_str()) {
                Some(&w) if meshes.contains(&w) => Some(w),
                Some(_) => {
                    pr.fix(
                        k!["liner_loads", "walls", i],
                        format!("wall \"{name}\" is not a mesh"),
                        format!(
                            "liner loads are per triangle: name mesh walls ({:?})",
                            names()
                        ),
                    );
                    None
                }
                None => {
                    pr.fix(
                        k!["liner_loads", "walls", i],
                        format!("no wall is called \"{name}\""),
                        format!("use one of the mesh walls {:?}", names()),
                    );
                    None
                }
            })
            .collect(),
    };
    if chosen.is_empty() && entry.walls.is_none() {
        pr.fix(
            k!["liner_loads"],
            "the case has no mesh wall",
            "liner loads are per triangle of a mesh wall: add one, or remove [liner_loads]",
        );
    }
    let (from, to) = window_of(
        pr,
        "liner_loads",
        (entry.from, entry.to),
        case.simulation.duration,
    )?;
    if let Some(e) = entry.every {
        pr.positive(k!["liner_loads", "every"], e, "every");
    }
    Some(LinerSpec {
        walls: chosen,
        from,
        to,
        every: entry.every,
    })
}

/// The window `(from, to]` of section `table` (`from` defaults to 0, `to` to the run's end);
/// `None`, with a note, when it starts at or after the run's end (a run cut short: a trial, a
/// test), and nothing is wrong.
fn window_of(
    pr: &mut Problems,
    table: &'static str,
    (from, to): (Option<f64>, Option<f64>),
    duration: f64,
) -> Option<(f64, f64)> {
    let from = from.unwrap_or(0.0);
    if to.is_none() && from.is_finite() && from >= duration {
        pr.notes.push(format!(
            "[{table}] starts at t = {from} s, at or after the run's end ({duration} s): nothing \
             is summed"
        ));
        return None;
    }
    let to = to.unwrap_or(duration);
    if !(from.is_finite() && from >= 0.0) {
        pr.fix(
            k![table, "from"],
            "must be a time >= 0 s",
            "give the window's start in s",
        );
    }
    if !(to.is_finite() && to > from) {
        pr.fix(
            k![table, "to"],
            format!("the window ends at {to} s, not after its start at {from} s"),
            "give an end after `from` (default: the run's end)",
        );
    }
    Some((from, to))
}

/// The wear parts `[model] wear` selects (indices into [`crate::features::wear::INFOS`]).
pub(super) fn wear_parts(pr: &mut Problems, model: &super::schema::ModelSection) -> Vec<usize> {
    let Some(names) = &model.wear else {
        return Vec::new();
    };
    let known = || {
        crate::features::wear::INFOS
            .iter()
            .map(|i| format!("\"{}\"", i.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut parts = Vec::new();
    for name in names.list() {
        match crate::features::wear::INFOS
            .iter()
            .position(|i| i.name == name)
        {
            Some(k) if parts.contains(&k) => pr.fix(
                k!["model", "wear"],
                format!("wear part \"{name}\" is named twice"),
                "name each wear part once",
            ),
            Some(k) => parts.push(k),
            None if name == "none" => {}
            None => pr.fix(
                k!["model", "wear"],
                format!("wear = \"{name}\" is not a registered wear part"),
                format!("use one or more of {} (a list for several)", known()),
            ),
        }
    }
    parts
}

/// The wear laws of every pair of a particle material with a worn wall's material (the
/// liner-loads walls), built from the pairs' keys.
pub(super) fn build_wear(
    pr: &mut Problems,
    parts: &[usize],
    liner: Option<&LinerSpec>,
    walls: &[Wall],
    uses: &PairTable<Option<PairUse>>,
) -> Option<WearTable> {
    if parts.is_empty() {
        return None;
    }
    let Some(liner) = liner else {
        pr.fix(
            k!["model", "wear"],
            "wear is summed per triangle with the liner loads, and the case has no [liner_loads]",
            "add [liner_loads] (its walls are the ones that wear)",
        );
        return None;
    };
    let mut laws: PairTable<Vec<AnyWear>> = PairTable::new(uses.size(), Vec::new());
    for &w in &liner.walls {
        let b = walls[w].material as usize;
        for a in 0..uses.size() {
            let Some(u) = uses.get(a, b) else { continue };
            if !laws.get(a, b).is_empty() {
                continue; // another worn wall of the same material
            }
            let mut built = Vec::new();
            for &k in parts {
                match crate::features::wear::parts::build(k, &u.keys) {
                    Ok(law) => built.push(law),
                    Err(e) => {
                        let key = match e.key {
                            ErrorKey::Pair(key) | ErrorKey::Model(key) => key,
                        };
                        pr.add(k!["pair", u.entry, key], e.message, e.fix);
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

/// The wear campaign the case asks for, if any: it needs wear on consistently oriented mesh
/// walls, and the run's duration must be its end.
pub(super) fn build_campaign(
    pr: &mut Problems,
    case: &CaseFile,
    wear: bool,
    liner: Option<&LinerSpec>,
    walls: &[Wall],
) -> Option<CampaignSpec> {
    let entry = case.wear_campaign.as_ref()?;
    if !wear {
        pr.fix(
            k!["wear_campaign"],
            "a wear campaign wears the liner-loads walls, and the case has no wear",
            "select wear parts with [model] wear (and give their keys in the [[pair]] tables)",
        );
    }
    if let Some(l) = case.liner_loads.as_ref()
        && (l.from.is_some() || l.to.is_some() || l.every.is_some())
    {
        pr.fix(
            k!["liner_loads"],
            "a wear campaign sums each interval as one window of liner loads",
            "remove from, to and every from [liner_loads] (set [wear_campaign] from instead)",
        );
    }
    for &w in liner.map_or(&[][..], |l| &l.walls) {
        if let Shape::Mesh(m) = &walls[w].shape
            && !m.info().consistently_oriented()
        {
            pr.fix(
                k!["liner_loads", "walls"],
                format!(
                    "mesh wall \"{}\" is not consistently oriented: which side of a triangle \
                     wears away is not known",
                    walls[w].name
                ),
                "orient the mesh's triangles consistently (most CAD exports do; MeshLab's \
                 re-orient filter does)",
            );
        }
    }
    let intervals = entry.intervals;
    if !(1..=100_000).contains(&intervals) {
        pr.fix(
            k!["wear_campaign", "intervals"],
            format!("{intervals} intervals"),
            "give a whole number of intervals >= 1",
        );
    }
    pr.positive(k!["wear_campaign", "interval"], entry.interval, "interval");
    pr.positive(
        k!["wear_campaign", "acceleration"],
        entry.acceleration,
        "acceleration",
    );
    let from = entry.from.unwrap_or(0.0);
    if !(from.is_finite() && from >= 0.0) {
        pr.fix(
            k!["wear_campaign", "from"],
            "must be a time >= 0 s",
            "give the time the first interval's wear starts counting",
        );
    }
    let spec = CampaignSpec {
        intervals: intervals.max(1) as u32,
        interval: entry.interval,
        acceleration: entry.acceleration,
        from,
    };
    let end = spec.end(spec.intervals);
    let duration = case.simulation.duration;
    if (duration - end).abs() > 1e-9 * end.max(1.0) && end.is_finite() {
        pr.fix(
            k!["simulation", "duration"],
            format!(
                "the campaign ends at from + intervals x interval = {end} s, not at the run's \
                 duration {duration} s"
            ),
            format!("set duration = {end}"),
        );
    }
    Some(spec)
}
