//! `[liner_loads]`: the liner-loads observer ([`crate::features::liner`]): per-triangle loads
//! of the chosen mesh walls over each window, written as `liner/<wall>_<K>.csv` when window
//! `K` ends (and, so far, at checkpoints and at the run's end), and lent ([`Lent`]) to the
//! snapshots as the mesh walls' cell data and to a wear campaign as its interval's sums.

use crate::base::saved::SavedState;
use crate::base::section::{Fallback, KeyType, Range, Section, SectionInfo, SectionKey};
use crate::engine::error::RunError;
use crate::engine::kinematics::Pose;
use crate::engine::sim::Simulation;
use crate::engine::wall::Shape;
use crate::engine::wall::mesh::CellArray;
use crate::features::liner::{LinerLoads, LinerSpec};
use crate::features::observer::{Lent, Observer, StepInfo, in_window};
use crate::features::wear::WearTable;
use crate::features::plugin::RunContext;
use crate::features::{Configured, Kind, Read};
use crate::io::scene::Scene;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The loads, shared with the snapshots that draw them and the campaign that wears by them.
pub type SharedLoads = Arc<Mutex<LinerLoads>>;

/// The kind: `[liner_loads]`.
pub const KIND: Kind = Kind {
    sections: &[SectionInfo {
        name: "liner_loads",
        summary: "Per-triangle loads on mesh walls ([`liners.md`](liners.md) defines every \
                  quantity), with `[model] wear` the volume each wear part takes: \
                  `liner/<wall>_<K>.csv` per window `K`, drawn on the mesh walls of the VTK \
                  snapshots. In a `[wear_campaign]` each interval is one window (no `from`, \
                  `to`, `every`).",
        keys: &[
            SectionKey {
                name: "walls",
                kind: KeyType::Names {
                    default: Fallback::Derived("every mesh wall"),
                },
                unit: "-",
                doc: "the mesh walls to load, by name",
            },
            SectionKey::window_from("start of the summing"),
            SectionKey::window_to("end of the summing"),
            SectionKey {
                name: "every",
                kind: KeyType::Number {
                    default: Fallback::Derived("one window"),
                    range: Range::Positive,
                },
                unit: "s",
                doc: "window length: the sums restart every this long, and each window is \
                      written to `liner/<wall>_<K>.csv`",
            },
        ],
    }],
    many: false,
    read: Read::Scene(read),
    absent: Some(absent),
};

/// The liner loads a scene asks for: its walls and windows, and the wear of its walls.
#[derive(Clone, Debug)]
pub struct Asked {
    pub spec: LinerSpec,
    /// The wear parts' laws for the pairs of the walls' materials (`[model] wear`).
    pub wear: Option<WearTable>,
    /// The walls' names, for `tumble check`.
    names: Vec<String>,
    /// Whether a wear campaign runs it (one window per interval).
    campaign: bool,
    dt: f64,
}

/// The liner loads of `scene`, if it asks for them.
pub fn asked(scene: &Scene) -> Option<&Asked> {
    crate::features::find(&scene.plugins)
}

fn read(section: &mut Section<'_>, scene: &Scene) -> Option<Arc<dyn Configured>> {
    let walls = chosen_walls(section, scene);
    let campaign = scene.campaign.is_some();
    if campaign {
        campaign_checks(section, scene, &walls);
    }
    let every = section.number("every");
    let (from, to) = section.window()?;
    let wear = crate::features::wear::table(
        section,
        &scene.wear_parts,
        (&walls, &scene.walls),
        &scene.pair_uses,
    );
    (!section.failed()).then(|| {
        Arc::new(Asked {
            names: walls.iter().map(|&w| scene.walls[w].name.clone()).collect(),
            spec: LinerSpec {
                walls,
                from,
                to,
                every,
            },
            wear,
            campaign,
            dt: scene.dt,
        }) as Arc<dyn Configured>
    })
}

/// The mesh walls `walls` names (default: every mesh wall).
fn chosen_walls(section: &mut Section<'_>, scene: &Scene) -> Vec<usize> {
    let walls = &scene.walls;
    let meshes: Vec<usize> = (0..walls.len())
        .filter(|&w| matches!(walls[w].shape, Shape::Mesh(_)))
        .collect();
    let mesh_names: Vec<&str> = meshes.iter().map(|&w| walls[w].name.as_str()).collect();
    let Some(names) = section.names("walls") else {
        if meshes.is_empty() {
            section.problem(
                &[],
                "the case has no mesh wall",
                "liner loads are per triangle of a mesh wall: add one, or remove [liner_loads]",
            );
        }
        return meshes;
    };
    let mut chosen = Vec::new();
    for (i, name) in names.into_iter().enumerate() {
        match walls.iter().position(|w| w.name == name) {
            Some(w) if meshes.contains(&w) => chosen.push(w),
            Some(_) => section.problem(
                &["walls".into(), i.into()],
                format!("wall \"{name}\" is not a mesh"),
                format!("liner loads are per triangle: name mesh walls ({mesh_names:?})"),
            ),
            None => section.problem(
                &["walls".into(), i.into()],
                format!("no wall is called \"{name}\""),
                format!("use one of the mesh walls {mesh_names:?}"),
            ),
        }
    }
    chosen
}

/// A wear campaign sums each interval as one window, and wears walls whose outside is known.
fn campaign_checks(section: &mut Section<'_>, scene: &Scene, walls: &[usize]) {
    if ["from", "to", "every"].iter().any(|k| section.has(k)) {
        section.problem(
            &[],
            "a wear campaign sums each interval as one window of liner loads",
            "remove from, to and every from [liner_loads] (set [wear_campaign] from instead)",
        );
    }
    for &w in walls {
        if let Shape::Mesh(m) = &scene.walls[w].shape
            && !m.info().consistently_oriented()
        {
            section.problem(
                &["walls".into()],
                format!(
                    "mesh wall \"{}\" is not consistently oriented: which side of a triangle \
                     wears away is not known",
                    scene.walls[w].name
                ),
                "orient the mesh's triangles consistently (most CAD exports do; MeshLab's \
                 re-orient filter does)",
            );
        }
    }
}

/// `[model] wear` is summed by the liner loads alone.
fn absent(section: &mut Section<'_>, scene: &Scene) {
    if !scene.wear_parts.is_empty() {
        section.problem_at(
            &["model".into(), "wear".into()],
            "wear is summed per triangle with the liner loads, and the case has no [liner_loads]",
            Some("add [liner_loads] (its walls are the ones that wear)".into()),
        );
    }
}

impl Configured for Asked {
    fn describe(&self) -> String {
        let names = self.names.join(", ");
        let mut line = if self.campaign {
            format!("liner loads: {names}, over each interval of the campaign")
        } else {
            let every = self
                .spec
                .every
                .map_or(String::new(), |e| format!(" in windows of {e} s"));
            format!(
                "liner loads: {names} from t = {} to {} s{every}",
                self.spec.from, self.spec.to
            )
        };
        if let Some(w) = &self.wear {
            line += &format!("\nwear: {} on the liner-loads walls", w.names().join(" + "));
        }
        line
    }

    fn in_window(&self, from: f64, to: f64) -> Option<Arc<dyn Configured>> {
        let mut s = self.clone();
        (s.spec.from, s.spec.to, s.spec.every) = (from, to, None);
        Some(Arc::new(s))
    }

    fn observer(&self, run: &RunContext<'_>) -> Option<Box<dyn Observer + Send>> {
        let loads = LinerLoads::new(run.walls, &self.spec.walls).with_wear(self.wear.clone());
        let loads = Arc::new(Mutex::new(loads));
        Some(Box::new(Liner::new(run.out, self.spec.clone(), loads, self.dt)))
    }
}

impl Lent for Mutex<LinerLoads> {
    fn wall_cells(&self, wall: usize, pose: &Pose) -> Vec<CellArray> {
        // A panic elsewhere cannot leave the sums half-updated in a way that matters here.
        let loads = self.lock().unwrap_or_else(|e| e.into_inner());
        loads.cell_data(wall, pose)
    }
}

pub struct Liner {
    dir: PathBuf,
    spec: LinerSpec,
    loads: SharedLoads,
    /// The window being summed (0, 1, ...).
    window: u64,
    /// The time step (the time of step `k` is `k dt`).
    dt: f64,
}

impl Liner {
    pub fn new(out: &Path, spec: LinerSpec, loads: SharedLoads, dt: f64) -> Self {
        Self {
            dir: out.join("liner"),
            spec,
            loads,
            window: 0,
            dt,
        }
    }

    /// Window `k`'s span `(start, end]`.
    fn span(&self, k: u64) -> (f64, f64) {
        match self.spec.every {
            Some(e) => {
                let start = self.spec.from + k as f64 * e;
                (start, (start + e).min(self.spec.to))
            }
            None => (self.spec.from, self.spec.to),
        }
    }

    /// Whether step `step` counts for the window being summed ([`in_window`]).
    fn counts(&self, step: u64) -> bool {
        in_window(step, self.dt, (self.span(self.window).0, self.spec.to))
    }

    fn write(&self, loads: &LinerLoads) -> Result<(), RunError> {
        let (from, to) = self.span(self.window);
        std::fs::create_dir_all(&self.dir).map_err(|e| RunError::io(&self.dir, e))?;
        for (k, f) in loads.facets.iter().enumerate() {
            let path = self.dir.join(format!("{}_{}.csv", f.name, self.window));
            crate::base::files::write_atomic(&path, loads.csv(k, from, to).as_bytes())
                .map_err(|e| RunError::io(&path, e))?;
        }
        Ok(())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, LinerLoads> {
        // A panic elsewhere cannot leave the sums half-updated in a way that matters here.
        self.loads.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// The layout of the liner loads' saved state: the sums, and the window being summed.
const LINER_STATE: u32 = 1;

impl Observer for Liner {
    fn name(&self) -> &'static str {
        "liner_loads"
    }

    fn needs_state(&self, step: u64) -> bool {
        self.counts(step)
    }

    fn begin(&mut self, _: &Simulation, resumed: Option<&SavedState>) -> Result<(), RunError> {
        let saved: Option<(crate::features::liner::LinerState, u64)> = match resumed {
            Some(s) => s.get(self.name(), LINER_STATE)?,
            None => None,
        };
        if let Some((state, window)) = saved {
            self.window = window;
            let restored = self.lock().restore(&state);
            restored.map_err(|e| RunError::io(&self.dir, std::io::Error::other(e)))?;
        }
        Ok(())
    }

    fn needs_contacts(&self, step: u64) -> bool {
        self.counts(step)
    }

    fn after_step(&mut self, sim: &Simulation, info: &StepInfo<'_>) -> Result<(), RunError> {
        if !self.counts(info.step) {
            return Ok(());
        }
        let end = self.span(self.window).1;
        let mut loads = self.loads.lock().unwrap_or_else(|e| e.into_inner());
        loads.add_step(sim, info.step);
        if (info.step as f64 + 0.5) * self.dt >= end {
            self.write(&loads)?;
            if end < self.spec.to {
                loads.reset();
                self.window += 1;
            }
        }
        Ok(())
    }

    fn save(&mut self, state: &mut SavedState) -> Result<(), RunError> {
        let loads = self.lock();
        if loads.steps > 0 {
            self.write(&loads)?;
        }
        state.put(self.name(), LINER_STATE, &(loads.state(), self.window))?;
        Ok(())
    }

    fn end(&mut self, _: &Simulation) -> Result<(), RunError> {
        let loads = self.lock();
        if loads.steps > 0 {
            self.write(&loads)?;
        }
        Ok(())
    }

    fn lends(&self) -> Option<Arc<dyn Lent>> {
        Some(self.loads.clone())
    }
}
