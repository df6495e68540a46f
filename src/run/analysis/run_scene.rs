//! The scene a run folder ran: its case with, for a wear campaign's interval, the worn walls
//! it ran on. What the analyses of a run and of a campaign both start from.

use super::AnalysisError;
use crate::engine::wall::Wall;
use crate::run::campaign::read_worn;
use std::path::{Path, PathBuf};

/// The scene of the run in `dir`: its `case.toml` (or `case`), with, for a wear campaign's
/// interval, the worn walls it ran on.
pub fn load_scene(
    dir: &Path,
    case: Option<&Path>,
) -> Result<crate::io::scene::Scene, AnalysisError> {
    let copy = dir.join("case.toml");
    let text = std::fs::read_to_string(case.unwrap_or(&copy))
        .map_err(|e| AnalysisError::io(case.unwrap_or(&copy), e))?;
    let resolve = match case {
        Some(c) => c.to_path_buf(),
        None => std::fs::read_to_string(dir.join("case_path.txt"))
            .map(|p| PathBuf::from(p.trim()))
            .unwrap_or(copy),
    };
    let mut scene =
        crate::io::config::load_str(&text, &resolve).map_err(|e| AnalysisError::Case {
            file: resolve.clone(),
            problem: e.to_string(),
            fix: "pass the original case file with --case".into(),
        })?;
    worn_walls(dir, &mut scene)?;
    Ok(scene)
}

/// For interval `K > 0` of a wear campaign (`dir` is `OUT/interval-K`), the walls as interval
/// `K - 1` left them (its worn STLs), which interval `K` ran on.
fn worn_walls(dir: &Path, scene: &mut crate::io::scene::Scene) -> Result<(), AnalysisError> {
    let k = dir
        .file_name()
        .and_then(|n| n.to_str())
        .and_then(|n| n.strip_prefix("interval-"))
        .and_then(|k| k.parse::<u32>().ok());
    let (Some(k), Some(out)) = (k, dir.parent()) else {
        return Ok(());
    };
    if k == 0 {
        return Ok(());
    }
    for wall in scene.walls.iter_mut() {
        let path = crate::run::campaign::worn_stl(out, k - 1, &wall.name);
        if path.exists() {
            *wall = worn_wall(wall, &path)?;
        }
    }
    Ok(())
}

/// `wall` as the worn STL at `path` left it ([`read_worn`]), for the analyses.
pub(crate) fn worn_wall(wall: &Wall, path: &Path) -> Result<Wall, AnalysisError> {
    read_worn(wall, path).map_err(|e| {
        let problem = match e {
            crate::engine::error::RunError::Campaign(m) => m,
            other => other.to_string(),
        };
        AnalysisError::io(path, std::io::Error::other(problem))
    })
}
