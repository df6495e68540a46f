//! `[liner_loads]`: which mesh walls get per-triangle loads, and over which windows
//! ([`crate::liner`]).

use super::KeySeg;
use super::schema::CaseFile;
use super::validate::Problems;
use crate::liner::LinerSpec;
use crate::wall::{Shape, Wall};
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
    let duration = case.simulation.duration;
    let from = entry.from.unwrap_or(0.0);
    if entry.to.is_none() && from.is_finite() && from >= duration {
        // A run cut short (a trial, a test): nothing to sum, and nothing wrong.
        pr.notes.push(format!(
            "[liner_loads] starts at t = {from} s, at or after the run's end ({duration} s): no \
             liner loads are summed"
        ));
        return None;
    }
    let to = entry.to.unwrap_or(duration);
    if !(from.is_finite() && from >= 0.0) {
        pr.fix(
            k!["liner_loads", "from"],
            "must be a time >= 0 s",
            "give the window's start in s",
        );
    }
    if !(to.is_finite() && to > from) {
        pr.fix(
            k!["liner_loads", "to"],
            format!("the window ends at {to} s, not after its start at {from} s"),
            "give an end after `from` (default: the run's end)",
        );
    }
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
