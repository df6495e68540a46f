//! The output settings of the case file (`[output]`): the checkpoint cadence and the walls whose loads are the time series' columns.

use super::KeySeg;
use super::problems::Problems;
use super::schema::*;
use crate::engine::wall::{Shape, Wall};
use crate::io::output::cadence::Cadence;
use std::collections::HashMap;

/// `[output] checkpoint_every`: steps, a wall-clock interval, `"auto"` or 0 (absent: auto).
pub(super) fn checkpoint_cadence(pr: &mut Problems, given: Option<&toml::Value>) -> Cadence {
    let read = match given {
        None => Ok(Cadence::Auto),
        Some(toml::Value::Integer(n)) => u64::try_from(*n)
            .map(Cadence::steps)
            .map_err(|_| format!("{n} steps is negative")),
        Some(toml::Value::String(t)) => Cadence::parse(t),
        Some(other) => Err(format!("{} is a {}", other, other.type_str())),
    };
    read.unwrap_or_else(|why| {
        pr.fix(
            k!["output", "checkpoint_every"],
            format!("{why}: it must be a number of steps, a wall-clock interval or \"auto\""),
            "write e.g. checkpoint_every = 100000 (steps), \"10 min\" (or \"30 s\", \"1 h\"), \
             \"auto\" (the default: a tenth of the run, 10 s to 10 min apart) or 0 (none)",
        );
        Cadence::Auto
    })
}

/// The walls the drum-level observables refer to: `(shell walls, end wall)`.
pub(super) fn output_roles(
    pr: &mut Problems,
    case: &CaseFile,
    walls: &[Wall],
    wall_index: &HashMap<&str, usize>,
) -> (Vec<usize>, Option<usize>) {
    let shell_walls: Vec<usize> = match &case.output.shell_walls {
        Some(names) => names
            .iter()
            .filter_map(|name| {
                let found = wall_index.get(name.as_str()).copied();
                if found.is_none() {
                    pr.fix(
                        k!["output", "shell_walls"],
                        format!("no wall is named \"{name}\""),
                        format!(
                            "use names from {:?}",
                            case.walls.iter().map(|w| &w.name).collect::<Vec<_>>()
                        ),
                    );
                }
                found
            })
            .collect(),
        None => (0..walls.len())
            .filter(|&w| matches!(walls[w].shape, Shape::Cylinder(_)))
            .collect(),
    };
    let end_wall = match &case.output.end_wall {
        Some(name) => match wall_index.get(name.as_str()) {
            Some(&w) => Some(w),
            None => {
                pr.fix(
                    k!["output", "end_wall"],
                    format!("no wall is named \"{name}\""),
                    format!(
                        "use one of {:?}",
                        case.walls.iter().map(|w| &w.name).collect::<Vec<_>>()
                    ),
                );
                None
            }
        },
        None => walls.iter().position(|w| matches!(w.shape, Shape::Disc(_))),
    };

    (shell_walls, end_wall)
}
