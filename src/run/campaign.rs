//! Runs a wear campaign (`crate::features::wear::campaign`): interval `K` is a run of its own in
//! `OUT/interval-K/` (every output of a run, the liner loads summed over the interval as one
//! window), going on from the last state of interval `K - 1` (its final checkpoint) with the
//! geometry that interval left; after it, each worn wall's vertices move by the interval's wear
//! depth times the acceleration (`crate::features::wear::profile`), written to
//! `OUT/interval-K/worn/<wall>.stl`, and `OUT/interval-K/wear.csv` records the interval
//! (`OUT/campaign.csv` collects them all).
//!
//! An interval is done when its `wear.csv` exists. A campaign run again with `resume` goes on
//! from the first interval not done: from inside it if its folder has a checkpoint, else from
//! the interval before's end. Its results are bit for bit those of a campaign run through.

use super::{Progress, RunOptions, default_observers_sharing, run_observed};
use crate::Vec3;
use crate::engine::error::RunError;
use crate::engine::wall::{Shape, Wall};
use crate::features::liner::LinerLoads;
use crate::features::wear::campaign::CampaignSpec;
use crate::features::wear::profile;
use crate::io::scene::Scene;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What a campaign did.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignSummary {
    /// Intervals run by this invocation, from `first`.
    pub first: u32,
    pub done: u32,
    /// The checkpoint it stopped at, if it was stopped.
    pub stopped: Option<PathBuf>,
}

/// `OUT/interval-K`.
pub fn interval_dir(out: &Path, k: u32) -> PathBuf {
    out.join(format!("interval-{k}"))
}

/// `OUT/interval-K/worn/<wall>.stl`.
pub fn worn_stl(out: &Path, k: u32, wall: &str) -> PathBuf {
    interval_dir(out, k)
        .join("worn")
        .join(format!("{wall}.stl"))
}

/// Runs the campaign of `scene` into `out` (see the module's documentation); `on_progress`
/// gets the interval and its run's progress.
pub fn run_campaign(
    scene: &Scene,
    out: &Path,
    options: &RunOptions<'_>,
    mut on_progress: impl FnMut(u32, &Progress<'_>) + Send,
) -> Result<CampaignSummary, RunError> {
    let spec = scene
        .campaign
        .as_ref()
        .ok_or_else(|| RunError::Campaign("the case has no [wear_campaign]".into()))?;
    let liner = crate::features::liner::asked(scene)
        .ok_or_else(|| RunError::Campaign("the case has no [liner_loads]".into()))?;
    std::fs::create_dir_all(out).map_err(|e| RunError::io(out, e))?;
    let done = |k: u32| interval_dir(out, k).join("wear.csv").exists();
    let first = (0..spec.intervals)
        .find(|&k| !done(k))
        .unwrap_or(spec.intervals);
    let mut walls = scene.walls.clone();
    if first > 0 {
        for &w in &liner.spec.walls {
            walls[w] = read_worn(&walls[w], &worn_stl(out, first - 1, &walls[w].name))?;
        }
    }
    for k in first..spec.intervals {
        let dir = interval_dir(out, k);
        let scene_k = interval_scene(scene, spec, k, &walls);
        let inside = options.resume
            && !crate::io::output::checkpoint::CheckpointDir::new(&dir)
                .list()
                .is_empty();
        let start = (k > 0 && !inside).then(|| final_checkpoint(out, scene, spec, k - 1));
        if let Some(path) = &start
            && !path.exists()
        {
            return Err(RunError::Campaign(format!(
                "interval {k} starts from {}, which is missing: run interval {} again (remove \
                 its wear.csv)",
                path.display(),
                k - 1
            )));
        }
        let run_options = RunOptions {
            threads: options.threads,
            resume: inside,
            stop: options.stop,
            start: start.as_deref(),
            final_checkpoint: true,
            clock: options.clock,
        };
        let (observers, lent) = default_observers_sharing(&scene_k, &dir, |p| on_progress(k, p));
        let summary = run_observed(&scene_k, &dir, &run_options, observers)?;
        if summary.stopped.is_some() {
            return Ok(CampaignSummary {
                first,
                done: k - first,
                stopped: summary.stopped,
            });
        }
        let loads = lent
            .iter()
            .find_map(|l| (l.as_ref() as &dyn std::any::Any).downcast_ref::<Mutex<LinerLoads>>())
            .ok_or_else(|| RunError::Campaign("the case has no [liner_loads]".into()))?;
        walls = wear_interval((spec, &liner.spec.walls, loads), k, out, &walls)?;
        write_table(out, k)?;
    }
    Ok(CampaignSummary {
        first,
        done: spec.intervals - first,
        stopped: None,
    })
}

/// Interval `k`'s scene: `walls`, run to the interval's end, the plug-ins with a window (the
/// liner loads, the spectra) counting over the interval.
fn interval_scene(scene: &Scene, spec: &CampaignSpec, k: u32, walls: &[Wall]) -> Scene {
    let (from, to) = spec.window(k);
    let mut s = scene.clone();
    s.walls = walls.to_vec();
    s.duration = to;
    s.plugins = scene
        .plugins
        .iter()
        .map(|p| p.in_window(from, to).unwrap_or_else(|| p.clone()))
        .collect();
    s
}

/// The checkpoint of interval `k`'s last step.
fn final_checkpoint(out: &Path, scene: &Scene, spec: &CampaignSpec, k: u32) -> PathBuf {
    let steps = scene.steps_until(spec.end(k + 1));
    interval_dir(out, k)
        .join("checkpoints")
        .join(format!("step-{steps:012}.tck"))
}

/// `wall` with the vertices of the worn STL at `path` (written by `wear_interval`: the same
/// triangles in the same order).
pub fn read_worn(wall: &Wall, path: &Path) -> Result<Wall, RunError> {
    let Shape::Mesh(mesh) = &wall.shape else {
        return Ok(wall.clone());
    };
    let triangles = crate::engine::wall::stl::read(path)
        .map_err(|e| RunError::Campaign(format!("cannot read the worn liner: {e}")))?;
    if triangles.len() != mesh.indices().len() {
        return Err(RunError::Campaign(format!(
            "{} has {} triangles, not the {} of wall {}",
            path.display(),
            triangles.len(),
            mesh.indices().len(),
            wall.name
        )));
    }
    let mut vertices = vec![Vec3::ZERO; mesh.vertices().len()];
    for (t, ids) in mesh.indices().iter().enumerate() {
        for (c, &k) in ids.iter().enumerate() {
            vertices[k as usize] = triangles[t][c];
        }
    }
    rebuilt(wall, mesh, &vertices, &path.display().to_string())
}

/// `wall` with its mesh's vertices at `vertices`.
fn rebuilt(
    wall: &Wall,
    mesh: &crate::engine::wall::MeshShape,
    vertices: &[Vec3],
    what: &str,
) -> Result<Wall, RunError> {
    match mesh.with_vertices(vertices) {
        Some(Ok(m)) => Ok(Wall::new(
            wall.name.clone(),
            Shape::Mesh(Box::new(m)),
            wall.material,
            wall.motion,
        )),
        Some(Err(e)) => Err(RunError::Campaign(format!("{what}: {e}"))),
        None => Err(RunError::Campaign(format!(
            "{what}: the worn mesh of wall {} would merge vertices or lose a triangle. Fix: lower \
             [wear_campaign] acceleration",
            wall.name
        ))),
    }
}

/// Wears the walls of interval `k` by its liner loads (`loads`, as the interval's run summed
/// them, in memory), writes the worn STLs and the interval's `wear.csv`, and returns the walls
/// for the next interval.
fn wear_interval(
    (spec, worn, loads): (&CampaignSpec, &[usize], &Mutex<LinerLoads>),
    k: u32,
    out: &Path,
    walls: &[Wall],
) -> Result<Vec<Wall>, RunError> {
    let dir = interval_dir(out, k);
    let mut next = walls.to_vec();
    let mut row = IntervalRow {
        interval: k,
        window: spec.window(k),
        campaign_time: spec.campaign_time(k),
        power: mean_power(&dir, spec.window(k))?,
        ..IntervalRow::default()
    };
    for &w in worn {
        let wall = &walls[w];
        let Shape::Mesh(mesh) = &wall.shape else {
            continue;
        };
        let loads = loads.lock().unwrap_or_else(|e| e.into_inner());
        let table = loads.tracked(w).map(|t| (t, &loads.facets[t]));
        let Some((t, facets)) = table else {
            return Err(RunError::Campaign(format!(
                "wall {} is not among the liner loads' walls",
                wall.name
            )));
        };
        let column = |name: &str| {
            loads.column(t, name).ok_or_else(|| {
                RunError::Campaign(format!("the liner loads of {} have no {name}", wall.name))
            })
        };
        let depth = column("wear_depth")?;
        let (fx, fy, fz) = (column("force_x")?, column("force_y")?, column("force_z")?);
        // The triangles' winding normals point into the wall where the particles push along
        // them: the sign of the total normal load.
        let push: f64 = (0..depth.len())
            .map(|t| Vec3::new(fx[t], fy[t], fz[t]).dot(facets.normal[t]) * facets.area[t])
            .sum();
        let into = if push >= 0.0 { 1.0 } else { -1.0 };
        let (v, idx) = (mesh.vertices(), mesh.indices());
        let u = profile::displacements(v, idx, &depth, into, spec.acceleration);
        let moved = profile::apply(v, idx, &u).map_err(|e| {
            RunError::Campaign(format!(
                "interval {k}, wall {}: {e}. Fix: lower [wear_campaign] acceleration to {} or \
                 less, or make the intervals shorter",
                wall.name,
                crate::base::format::sig_below(e.smaller_factor(spec.acceleration))
            ))
        })?;
        // As the STL keeps them (single precision), so that a campaign resumed from the file
        // goes on with the same geometry.
        let rounded: Vec<Vec3> = moved
            .iter()
            .map(|p| Vec3::new(p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64))
            .collect();
        let worn = rebuilt(wall, mesh, &rounded, &format!("interval {k}"))?;
        let stl = worn_stl(out, k, &wall.name);
        std::fs::create_dir_all(dir.join("worn")).map_err(|e| RunError::io(dir.join("worn"), e))?;
        let triangles: Vec<[Vec3; 3]> =
            idx.iter().map(|t| t.map(|i| rounded[i as usize])).collect();
        crate::engine::wall::stl::write(&stl, &triangles).map_err(|e| RunError::io(&stl, e))?;
        let accelerated: Vec<f64> = depth.iter().map(|d| d * spec.acceleration).collect();
        row.max_depth = row
            .max_depth
            .max(accelerated.iter().copied().fold(0.0, f64::max));
        row.volume += accelerated
            .iter()
            .zip(&facets.area)
            .map(|(d, a)| d * a)
            .sum::<f64>();
        row.max_move = row
            .max_move
            .max(u.iter().map(|d| d.length()).fold(0.0, f64::max));
        next[w] = worn;
    }
    let path = dir.join("wear.csv");
    crate::base::files::write_atomic(
        &path,
        format!("{}\n{}\n", IntervalRow::HEADER, row.csv()).as_bytes(),
    )
    .map_err(|e| RunError::io(&path, e))?;
    Ok(next)
}

/// One interval's line of `campaign.csv`.
#[derive(Clone, Debug, Default, PartialEq)]
struct IntervalRow {
    interval: u32,
    window: (f64, f64),
    campaign_time: f64,
    /// Mean drive power and its standard error.
    power: (f64, f64),
    max_depth: f64,
    volume: f64,
    max_move: f64,
}

impl IntervalRow {
    const HEADER: &'static str = "interval,t_from,t_to,campaign_time,mean_power,max_wear_depth,\
                                  worn_volume,max_vertex_move,power_error";

    fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{}",
            self.interval,
            self.window.0,
            self.window.1,
            self.campaign_time,
            self.power.0,
            self.max_depth,
            self.volume,
            self.max_move,
            self.power.1
        )
    }
}

/// Batches of the power's standard error (batch means, [`crate::run::analysis::stats::batch_error`]).
const POWER_BATCHES: usize = 10;

/// The mean of the `power` column over the samples in `(from, to]`, with its standard error by
/// batch means (0 when too few samples).
fn mean_power(dir: &Path, (from, to): (f64, f64)) -> Result<(f64, f64), RunError> {
    let series = crate::run::analysis::series::Series::read(dir)
        .map_err(|e| RunError::Campaign(e.to_string()))?;
    let column = |name: &str| series.names.iter().position(|n| n == name);
    let (Some(t), Some(p)) = (column("t"), column("power")) else {
        return Ok((0.0, 0.0));
    };
    let inside: Vec<f64> = series.columns[t]
        .iter()
        .zip(&series.columns[p])
        .filter(|(t, _)| **t > from && **t <= to)
        .map(|(_, p)| *p)
        .collect();
    if inside.is_empty() {
        return Ok((0.0, 0.0));
    }
    let mean_of = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let error =
        crate::run::analysis::stats::batch_error(&inside, POWER_BATCHES, mean_of).unwrap_or(0.0);
    Ok((mean_of(&inside), error))
}

/// `OUT/campaign.csv`: the rows of intervals 0 to `k`.
fn write_table(out: &Path, k: u32) -> Result<(), RunError> {
    let mut text = format!(
        "# wear campaign: per interval its window (s), the wear time it stands for (s: interval \
         x acceleration, summed), its mean drive power (W), its largest wear depth (m) and worn \
         volume (m^3), both times the acceleration, the largest vertex move (m), and the mean \
         power's standard error (W, batch means of 10 batches)\n{}\n",
        IntervalRow::HEADER
    );
    for i in 0..=k {
        let path = interval_dir(out, i).join("wear.csv");
        let row = std::fs::read_to_string(&path).map_err(|e| RunError::io(&path, e))?;
        text += row.lines().nth(1).unwrap_or("");
        text.push('\n');
    }
    let path = out.join("campaign.csv");
    crate::base::files::write_atomic(&path, text.as_bytes()).map_err(|e| RunError::io(&path, e))
}
