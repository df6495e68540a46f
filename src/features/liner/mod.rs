//! Liner loads on mesh walls: per triangle, summed over a window of simulated time, from the
//! particle-wall contacts of every step ([`crate::engine::sim::Simulation::wall_contacts`]).
//!
//! For a contact with force `F` on the particle, unit normal `n` (particle to wall), overlap
//! `dn`, and relative velocity `v` of the particle's contact point to the wall (all as the
//! contact law saw them), over a step of length `dt`:
//! - force on the wall `-F`, summed as the impulse `-F dt` in the wall's body frame (at each
//!   step its sum over the triangles, turned to the world, is the wall's total of
//!   `timeseries.csv` times `dt`, to round-off);
//! - normal force `f_n = -F . n` (positive in compression) and shear force
//!   `|F_t| = |F - (F . n) n|`, as the impulses `f_n dt` and `|F_t| dt`: over the window's length
//!   `T` and the triangle's area `A` they are the mean pressure `sum f_n dt / (T A)` and mean
//!   shear stress;
//! - sliding work `-F_t . v_t dt` with `v_t = v - (v . n) n`: the work of the tangential force
//!   against the slip (positive while it slides; the tangential spring gives some back);
//! - at the step a contact begins (no contact of the step before handed it its history, SPEC
//!   section 7), one contact and its normal impact energy `m (v . n)^2 / 2` (`m` the particle's
//!   mass: the wall is rigid and fixed in its own frame);
//! - the time a triangle is in contact: `dt` for every step with a share of a contact;
//! - with `[model] wear`, the volume each wear part takes from the wall (`crate::features::wear`).
//!
//! A contact near a triangle's edge shares all of these among the triangles its contact disc
//! covers ([`share`]).

pub mod observer;
pub mod share;

pub use observer::{KIND, asked};

use crate::Vec3;
use crate::engine::kinematics::Pose;
use crate::engine::sim::Simulation;
use crate::engine::wall::{NO_TRIANGLE, Shape, Wall};
use crate::features::wear::WearTable;
use serde::{Deserialize, Serialize};

/// What `[liner_loads]` asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct LinerSpec {
    /// Scene indices of the mesh walls.
    pub walls: Vec<usize>,
    /// Summing from `from` to `to` (s), restarting every `every` s when given.
    pub from: f64,
    pub to: f64,
    pub every: Option<f64>,
}

/// What one triangle has received over the window so far (one record per triangle, so that a
/// contact's update touches one cache line).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TriangleLoad {
    /// `sum -F dt`: impulse on the wall, N s, in the wall's body frame (the mesh file's axes).
    pub impulse: Vec3,
    /// `sum f_n dt`, N s.
    pub normal_impulse: f64,
    /// `sum |F_t| dt`, N s.
    pub shear_impulse: f64,
    /// Contacts begun (shared, so fractional at edges).
    pub contacts: f64,
    /// Normal impact energy of the contacts begun, J.
    pub impact_energy: f64,
    /// `sum -F_t . v_t dt`, J.
    pub sliding_work: f64,
    /// Time with at least one contact, s.
    pub contact_time: f64,
    /// The last step with a share of a contact (for the contact time).
    pub last_step: u64,
    /// Volume worn by each selected wear part (`[model] wear`, in its order), m^3.
    pub wear: [f64; WEAR_PARTS],
}

/// Room for every registered wear part.
pub const WEAR_PARTS: usize = crate::features::wear::INFOS.len();

/// A wall's triangles' loads.
pub type TriangleSums = Vec<TriangleLoad>;

/// `n` triangles with nothing received.
fn zeros(n: usize) -> TriangleSums {
    vec![
        TriangleLoad {
            last_step: u64::MAX,
            ..TriangleLoad::default()
        };
        n
    ]
}

/// The fixed geometry of one mesh wall's triangles (body frame).
#[derive(Clone, Debug)]
pub struct Facets {
    pub wall: usize,
    pub name: String,
    pub area: Vec<f64>,
    pub normal: Vec<Vec3>,
    pub centroid: Vec<Vec3>,
    /// Per triangle, the unit normals of its edges in its plane, pointing inwards.
    pub inward: Vec<[Vec3; 3]>,
}

impl Facets {
    /// The triangles of wall `w`, `None` for a wall that is not a mesh.
    pub fn of(walls: &[Wall], w: usize) -> Option<Self> {
        let Shape::Mesh(m) = &walls[w].shape else {
            return None;
        };
        let (v, idx) = (m.vertices(), m.indices());
        let corners = |t: &[u32; 3]| t.map(|k| v[k as usize]);
        let cross = |c: [Vec3; 3]| (c[1] - c[0]).cross(c[2] - c[0]);
        Some(Self {
            wall: w,
            name: walls[w].name.clone(),
            area: idx
                .iter()
                .map(|t| 0.5 * cross(corners(t)).length())
                .collect(),
            normal: idx.iter().map(|t| cross(corners(t)).normalize()).collect(),
            centroid: idx
                .iter()
                .map(|t| {
                    let c = corners(t);
                    (c[0] + c[1] + c[2]) / 3.0
                })
                .collect(),
            inward: idx
                .iter()
                .map(|t| share::inward_normals(corners(t)))
                .collect(),
        })
    }
}

/// The loads of the chosen mesh walls over the current window.
#[derive(Clone, Debug)]
pub struct LinerLoads {
    pub facets: Vec<Facets>,
    pub sums: Vec<TriangleSums>,
    /// Steps summed so far in this window, of length `dt` ([`LinerLoads::duration`]).
    pub steps: u64,
    pub dt: f64,
    /// Which tracked wall (index into `facets`) each scene wall is.
    slot: Vec<Option<usize>>,
    scratch: Vec<u32>,
    shares: Vec<(u32, f64)>,
    /// The wear parts and their laws, when the scene has wear.
    wear: Option<WearTable>,
}

/// What a checkpoint keeps of [`LinerLoads`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LinerState {
    pub sums: Vec<TriangleSums>,
    pub steps: u64,
    pub dt: f64,
}

impl LinerLoads {
    /// Zero loads on the mesh walls `walls[k]` for `k` in `which`.
    pub fn new(walls: &[Wall], which: &[usize]) -> Self {
        let facets: Vec<Facets> = which.iter().filter_map(|&w| Facets::of(walls, w)).collect();
        let mut slot = vec![None; walls.len()];
        for (k, f) in facets.iter().enumerate() {
            slot[f.wall] = Some(k);
        }
        Self {
            sums: facets.iter().map(|f| zeros(f.area.len())).collect(),
            facets,
            steps: 0,
            dt: 0.0,
            slot,
            scratch: Vec::new(),
            shares: Vec::new(),
            wear: None,
        }
    }

    /// With the worn volume of each of `wear`'s parts summed per triangle.
    pub fn with_wear(mut self, wear: Option<WearTable>) -> Self {
        self.wear = wear;
        self
    }

    /// Starts a new window.
    pub fn reset(&mut self) {
        for (s, f) in self.sums.iter_mut().zip(&self.facets) {
            *s = zeros(f.area.len());
        }
        self.steps = 0;
    }

    pub fn state(&self) -> LinerState {
        LinerState {
            sums: self.sums.clone(),
            steps: self.steps,
            dt: self.dt,
        }
    }

    /// Continues from a checkpoint's state (of the same walls).
    pub fn restore(&mut self, state: &LinerState) -> Result<(), String> {
        let shape = |s: &TriangleSums| s.len();
        let same = state.sums.len() == self.sums.len()
            && state
                .sums
                .iter()
                .zip(&self.sums)
                .all(|(a, b)| shape(a) == shape(b));
        if !same {
            return Err("the checkpoint's liner loads are of other meshes".into());
        }
        self.sums = state.sums.clone();
        self.steps = state.steps;
        self.dt = state.dt;
        Ok(())
    }

    /// Adds the contacts of the step just taken (`step`, of length `dt`).
    pub fn add_step(&mut self, sim: &Simulation, step: u64) {
        let dt = sim.dt();
        let (p, walls) = (sim.particles(), sim.walls());
        let Self {
            facets,
            sums,
            slot,
            scratch,
            shares,
            wear,
            ..
        } = self;
        let mut worn = [0.0; WEAR_PARTS];
        sim.wall_contacts(|c| {
            let Some(k) = slot[c.wall] else { return };
            let Shape::Mesh(mesh) = &walls[c.wall].shape else {
                return;
            };
            if c.triangle == NO_TRIANGLE {
                return;
            }
            let pose: &Pose = walls[c.wall].pose();
            let a = (p.radius[c.particle] * c.overlap).max(0.0).sqrt();
            let geometry = share::Facets {
                vertices: mesh.vertices(),
                indices: mesh.indices(),
                normals: &facets[k].normal,
                inward: &facets[k].inward,
            };
            if geometry.inside(c.triangle, c.body_point, a) {
                // Nearly every contact: its disc on its own triangle.
                shares.clear();
                shares.push((c.triangle, 1.0));
            } else {
                let near = |out: &mut Vec<u32>| mesh.triangles_near(c.body_point, a, out);
                let disc = share::Disc {
                    own: c.triangle,
                    centre: c.body_point,
                    normal: pose.direction_to_body(c.normal),
                    radius: a,
                };
                geometry.shares(disc, near, scratch, shares);
            }
            let f = c.force;
            let f_body = pose.direction_to_body(f);
            let f_n = -f.dot(c.normal);
            let f_t = f - f.dot(c.normal) * c.normal;
            let v_n = c.velocity.dot(c.normal);
            let v_t = c.velocity - v_n * c.normal;
            let impact = if c.began && v_n > 0.0 {
                0.5 * p.mass[c.particle] * v_n * v_n
            } else {
                0.0
            };
            let (shear, slide) = (f_t.length(), -f_t.dot(v_t));
            if let Some(table) = wear {
                let contact = crate::features::wear::WearContact {
                    normal_force: f_n,
                    normal: c.normal,
                    velocity: c.velocity,
                    slip: c.slip,
                    began: c.began,
                    mass: p.mass[c.particle],
                    dt,
                };
                let pair = (
                    p.material[c.particle] as usize,
                    walls[c.wall].material as usize,
                );
                table.volumes(pair, &contact, &mut worn[..table.parts.len()]);
            }
            for &(t, w) in shares.iter() {
                let l = &mut sums[k][t as usize];
                l.impulse -= (w * dt) * f_body;
                l.normal_impulse += w * f_n * dt;
                l.shear_impulse += w * shear * dt;
                l.sliding_work += w * slide * dt;
                if c.began {
                    l.contacts += w;
                    l.impact_energy += w * impact;
                }
                for (sum, v) in l.wear.iter_mut().zip(&worn) {
                    *sum += w * v;
                }
                if l.last_step != step {
                    l.last_step = step;
                    l.contact_time += dt;
                }
            }
        });
        self.steps += 1;
        self.dt = dt;
    }

    /// Seconds of simulated time summed so far in this window.
    pub fn duration(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// `1 / duration`, for the means (0 before the window has any time).
    fn per_time(&self) -> f64 {
        if self.steps > 0 {
            1.0 / self.duration()
        } else {
            0.0
        }
    }
}

/// One column of the per-triangle table: its name, unit and values.
pub struct Column {
    pub name: &'static str,
    pub unit: &'static str,
    pub values: Vec<f64>,
}

impl LinerLoads {
    /// The tracked wall (index into `facets`) that scene wall `w` is, if it is tracked.
    pub fn tracked(&self, w: usize) -> Option<usize> {
        self.slot.get(w).copied().flatten()
    }

    /// Column `name` of [`LinerLoads::columns`] of tracked wall `k`, if it has one.
    pub fn column(&self, k: usize, name: &str) -> Option<Vec<f64>> {
        self.columns(k)
            .into_iter()
            .find(|c| c.name == name)
            .map(|c| c.values)
    }

    /// The per-triangle means and totals of tracked wall `k` over the window so far: mean
    /// normal and shear force, pressure and shear stress, contacts begun and their rate,
    /// impact energy, sliding work, contact time and its fraction of the window, and the mean
    /// force in the body frame (zero means before the window has any time).
    pub fn columns(&self, k: usize) -> Vec<Column> {
        let (s, f) = (&self.sums[k], &self.facets[k]);
        let per_time = self.per_time();
        let get = |g: fn(&TriangleLoad) -> f64| s.iter().map(g).collect::<Vec<f64>>();
        let mean = |g: fn(&TriangleLoad) -> f64| s.iter().map(|l| g(l) * per_time).collect();
        let per_area = |g: fn(&TriangleLoad) -> f64| {
            s.iter()
                .zip(&f.area)
                .map(|(l, a)| g(l) * per_time / a)
                .collect()
        };
        let axis = |i: usize| s.iter().map(|l| l.impulse[i] * per_time).collect();
        let col = |name, unit, values| Column { name, unit, values };
        let mut wear = Vec::new();
        if let Some(table) = &self.wear {
            let names = table.names();
            for (j, part) in table.parts.iter().enumerate() {
                let values = s.iter().map(|l| l.wear[j]).collect();
                wear.push(col(
                    crate::features::wear::INFOS[*part].column,
                    "m^3",
                    values,
                ));
            }
            let total: Vec<f64> = s
                .iter()
                .map(|l| l.wear[..names.len()].iter().sum())
                .collect();
            let depth: Vec<f64> = total.iter().zip(&f.area).map(|(v, a)| v / a).collect();
            let rate = depth.iter().map(|d| d * per_time).collect();
            wear.push(col("wear_volume", "m^3", total));
            wear.push(col("wear_depth", "m", depth));
            wear.push(col("wear_depth_rate", "m/s", rate));
        }
        let mut out = vec![
            col("normal_force", "N", mean(|l| l.normal_impulse)),
            col("pressure", "Pa", per_area(|l| l.normal_impulse)),
            col("shear_force", "N", mean(|l| l.shear_impulse)),
            col("shear_stress", "Pa", per_area(|l| l.shear_impulse)),
            col("contacts", "1", get(|l| l.contacts)),
            col("contact_rate", "1/s", mean(|l| l.contacts)),
            col("impact_energy", "J", get(|l| l.impact_energy)),
            col("sliding_work", "J", get(|l| l.sliding_work)),
            col("contact_time", "s", get(|l| l.contact_time)),
            col("contact_fraction", "1", mean(|l| l.contact_time)),
            col("force_x", "N", axis(0)),
            col("force_y", "N", axis(1)),
            col("force_z", "N", axis(2)),
        ];
        out.extend(wear);
        out
    }

    /// Tracked wall `k`'s table as CSV: the triangle, its centroid, area and unit normal (body
    /// frame), then [`LinerLoads::columns`], with the window in a comment line first.
    pub fn csv(&self, k: usize, from: f64, to: f64) -> String {
        let f = &self.facets[k];
        let columns = self.columns(k);
        let mut s = format!(
            "# liner loads of wall {} from t = {} s to t = {} s ({} s summed); body frame\n",
            f.name,
            crate::base::format::sig(from),
            crate::base::format::sig(to),
            crate::base::format::sig(self.duration())
        );
        s.push_str("# units: centroid m, area m^2, normal 1");
        for c in &columns {
            s.push_str(&format!(", {} {}", c.name, c.unit));
        }
        s.push('\n');
        s.push_str("triangle,centroid_x,centroid_y,centroid_z,area,normal_x,normal_y,normal_z");
        for c in &columns {
            s.push(',');
            s.push_str(c.name);
        }
        s.push('\n');
        for t in 0..f.area.len() {
            let (c, n) = (f.centroid[t], f.normal[t]);
            s.push_str(&format!(
                "{t},{},{},{},{},{},{},{}",
                c.x, c.y, c.z, f.area[t], n.x, n.y, n.z
            ));
            for col in &columns {
                s.push_str(&format!(",{}", col.values[t]));
            }
            s.push('\n');
        }
        s
    }
}

impl LinerLoads {
    /// Scene wall `w`'s loads as VTK cell data ([`LinerLoads::columns`], the mean force as
    /// one vector turned to the world by `pose`); none for a wall not tracked.
    pub fn cell_data(&self, w: usize, pose: &Pose) -> Vec<crate::engine::wall::mesh::CellArray> {
        let Some(k) = self.slot.get(w).copied().flatten() else {
            return Vec::new();
        };
        let columns = self.columns(k);
        let per_time = self.per_time();
        let force: Vec<f64> = self.sums[k]
            .iter()
            .flat_map(|l| pose.direction_to_world(l.impulse * per_time).to_array())
            .collect();
        let mut out: Vec<crate::engine::wall::mesh::CellArray> = columns
            .into_iter()
            .filter(|c| !c.name.starts_with("force_"))
            .map(|c| crate::engine::wall::mesh::CellArray {
                name: c.name.to_string(),
                components: 1,
                values: c.values,
            })
            .collect();
        out.push(crate::engine::wall::mesh::CellArray {
            name: "force".into(),
            components: 3,
            values: force,
        });
        out
    }
}
