//! The force kernel: every contact of one step, particle-particle and particle-wall, with the
//! same [`contact_force`] law.
//!
//! [`Kernel`] is generic over the normal model, the tangential model and the history
//! correction; the scene picks one combination once and talks to it through the object-safe
//! [`ForceKernel`] trait, one virtual call per step.

use super::history::HistoryModel;
use super::normal::NormalModel;
use super::tangential::TangentialModel;
use super::{ContactKinematics, PairModel, contact_force};
use crate::Vec3;
use crate::material::{PairTable, effective_mass, effective_radius};
use crate::neighbor::NeighborList;
use crate::particles::Particles;
use crate::wall::{NearTriangles, Shape, Wall, WallHit, WallLoad, WallScratch};

/// Counts of one force evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactStats {
    /// Particle-particle contacts (`dn > 0`).
    pub particle_particle: usize,
    /// Particle-wall contacts.
    pub particle_wall: usize,
    /// Largest overlap over the radius of the smaller body.
    pub max_overlap_ratio: f64,
}

impl ContactStats {
    pub fn total(&self) -> usize {
        self.particle_particle + self.particle_wall
    }
}

/// Everything a force evaluation reads and writes.
pub struct ForceInput<'a> {
    /// Spheres; `force` and `torque` are accumulated into (the caller zeroes them).
    pub particles: &'a mut Particles,
    pub neighbors: &'a NeighborList,
    /// Walls at their pose for this evaluation.
    pub walls: &'a [Wall],
    /// One per wall, accumulated into (the caller zeroes them).
    pub wall_loads: &'a mut [WallLoad],
    pub dt: f64,
}

/// The tangential displacement stored for one contact (diagnostics and tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StoredDisplacement {
    pub particle: usize,
    /// Partner particle index, or `None` for a wall contact.
    pub partner: Option<usize>,
    /// Wall index for a wall contact.
    pub wall: Option<usize>,
    pub displacement: Vec3,
}

/// A force kernel chosen once per scene.
pub trait ForceKernel: Send + Sync {
    /// Adds all contact forces and torques of the current state, and the wall loads.
    fn compute(&mut self, input: ForceInput<'_>) -> ContactStats;
    /// Moves particle-particle histories to the neighbour list's new build.
    fn carry_over(&mut self, neighbors: &NeighborList);
    /// Whether contacts produce torques (false when friction is zero everywhere).
    fn rotation(&self) -> bool;
    /// `normal + tangential + history`, for reports.
    fn describe(&self) -> String;
    /// The stored tangential displacement of every live contact.
    fn stored_displacements(&self, neighbors: &NeighborList) -> Vec<StoredDisplacement>;
}

/// History of one particle-wall contact, identified by particle, wall and body-frame point.
#[derive(Clone, Copy, Debug)]
struct WallContact<S> {
    particle: u32,
    wall: u16,
    body_point: Vec3,
    history: S,
}

/// Marks a previous wall contact whose history has been taken over.
const TAKEN: u16 = u16::MAX;

/// A previous-step wall contact hands its history to a new one of the same particle and wall
/// when their body-frame contact points are closer than this fraction of the radius (SPEC
/// section 7). A quarter radius is far more than a contact point moves in one step and less
/// than the separation of two genuine contacts of one sphere (about `R sqrt 2` in a right-angled
/// corner).
pub const WALL_MATCH_FRACTION: f64 = 0.25;

/// The generic kernel.
pub struct Kernel<N: NormalModel, T: TangentialModel, H: HistoryModel> {
    pairs: PairTable<PairModel<N, T>>,
    clip_tensile: bool,
    pair_history: Vec<H::State>,
    pair_history_scratch: Vec<H::State>,
    wall_contacts: Vec<WallContact<H::State>>,
    previous_wall_contacts: Vec<WallContact<H::State>>,
    hits: Vec<WallHit>,
    wall_scratch: WallScratch,
    /// Per mesh wall (indexed like the walls; empty for other walls), each particle's nearby
    /// triangles.
    near_triangles: Vec<Vec<NearTriangles>>,
}

impl<N: NormalModel, T: TangentialModel, H: HistoryModel> Kernel<N, T, H> {
    /// A kernel with the force laws of every material pair.
    pub fn new(pairs: PairTable<PairModel<N, T>>, clip_tensile: bool) -> Self {
        Self {
            pairs,
            clip_tensile,
            pair_history: Vec::new(),
            pair_history_scratch: Vec::new(),
            wall_contacts: Vec::new(),
            previous_wall_contacts: Vec::new(),
            hits: Vec::new(),
            wall_scratch: WallScratch::default(),
            near_triangles: Vec::new(),
        }
    }

    /// The force laws of material pair `(a, b)`.
    pub fn pair(&self, a: usize, b: usize) -> &PairModel<N, T> {
        self.pairs.get(a, b)
    }

    fn particle_particle(&mut self, input: &mut ForceInput<'_>, stats: &mut ContactStats) {
        let p = &mut *input.particles;
        let neighbors = input.neighbors;
        if self.pair_history.len() != neighbors.len() {
            self.pair_history
                .resize(neighbors.len(), H::State::default());
        }
        let rows = neighbors.rows().min(p.len());
        for i in 0..rows {
            let (first, row) = neighbors.row(i);
            let (xi, ri, mi) = (p.position[i], p.radius[i], p.mass[i]);
            let (vi, wi) = (p.velocity[i], p.angular_velocity[i]);
            let mat_i = p.material[i] as usize;
            for (k, &j) in row.iter().enumerate() {
                let j = j as usize;
                let slot = first + k;
                let delta = p.position[j] - xi;
                let rj = p.radius[j];
                let reach = ri + rj;
                let dist_sq = delta.length_squared();
                if dist_sq >= reach * reach {
                    self.pair_history[slot] = H::State::default();
                    continue;
                }
                let dist = dist_sq.sqrt();
                let n = delta / dist;
                let overlap = reach - dist;
                // SPEC section 2: branch lengths and relative velocity at the contact point.
                let a_i = ri - 0.5 * overlap;
                let a_j = rj - 0.5 * overlap;
                let mut v_r = vi - p.velocity[j];
                if T::ENABLED {
                    v_r += (a_i * wi + a_j * p.angular_velocity[j]).cross(n);
                }
                let c = ContactKinematics {
                    normal: n,
                    overlap,
                    relative_velocity: v_r,
                    r_eff: effective_radius(ri, rj),
                    m_eff: effective_mass(mi, p.mass[j]),
                };
                let pair = self.pairs.get(mat_i, p.material[j] as usize);
                let f = contact_force::<N, T, H>(
                    pair,
                    &c,
                    &mut self.pair_history[slot],
                    input.dt,
                    self.clip_tensile,
                );
                p.force[i] += f.force;
                p.force[j] -= f.force;
                if T::ENABLED {
                    let lever = n.cross(f.tangential);
                    p.torque[i] += a_i * lever;
                    p.torque[j] += a_j * lever;
                }
                stats.particle_particle += 1;
                stats.max_overlap_ratio = stats.max_overlap_ratio.max(overlap / ri.min(rj));
            }
        }
    }

    fn particle_wall(&mut self, input: &mut ForceInput<'_>, stats: &mut ContactStats) {
        let p = &mut *input.particles;
        let walls = input.walls;
        if walls.is_empty() {
            return;
        }
        std::mem::swap(&mut self.wall_contacts, &mut self.previous_wall_contacts);
        self.wall_contacts.clear();
        if self.near_triangles.len() != walls.len() {
            self.near_triangles = vec![Vec::new(); walls.len()];
        }
        for (w, wall) in walls.iter().enumerate() {
            let len = if matches!(wall.shape, Shape::Mesh(_)) {
                p.len()
            } else {
                0
            };
            if self.near_triangles[w].len() != len {
                self.near_triangles[w] = vec![NearTriangles::default(); len];
            }
        }
        let mut cursor = 0;
        for i in 0..p.len() {
            // The previous step's contacts of particle i (stored in particle order).
            let begin = cursor;
            while cursor < self.previous_wall_contacts.len()
                && self.previous_wall_contacts[cursor].particle as usize == i
            {
                cursor += 1;
            }
            let (xi, ri, mi) = (p.position[i], p.radius[i], p.mass[i]);
            let (vi, wi) = (p.velocity[i], p.angular_velocity[i]);
            let mat_i = p.material[i] as usize;
            for (w, wall) in walls.iter().enumerate() {
                self.hits.clear();
                match self.near_triangles[w].get_mut(i) {
                    Some(near) => {
                        wall.contacts_cached(xi, ri, near, &mut self.wall_scratch, &mut self.hits)
                    }
                    None => wall.contacts(xi, ri, &mut self.wall_scratch, &mut self.hits),
                }
                if self.hits.is_empty() {
                    continue;
                }
                let (axis_point, _) = wall.load_axis();
                let pair = *self.pairs.get(mat_i, wall.material as usize);
                for h in 0..self.hits.len() {
                    let hit = self.hits[h];
                    let mut history = H::State::default();
                    let limit = WALL_MATCH_FRACTION * ri;
                    let mut best = limit * limit;
                    let mut best_index = None;
                    for (k, old) in self.previous_wall_contacts[begin..cursor]
                        .iter()
                        .enumerate()
                    {
                        if old.wall as usize == w {
                            let d = (old.body_point - hit.body_point).length_squared();
                            if d < best {
                                best = d;
                                best_index = Some(begin + k);
                            }
                        }
                    }
                    if let Some(k) = best_index {
                        history = self.previous_wall_contacts[k].history;
                        self.previous_wall_contacts[k].wall = TAKEN;
                    }
                    let n = hit.normal;
                    // SPEC section 2, wall: a_i = R_i - dn, v_r = v_i + a_i w_i x n - u(x_c).
                    let a_i = ri - hit.overlap;
                    let mut v_r = vi - wall.velocity_at(hit.point);
                    if T::ENABLED {
                        v_r += a_i * wi.cross(n);
                    }
                    let c = ContactKinematics {
                        normal: n,
                        overlap: hit.overlap,
                        relative_velocity: v_r,
                        r_eff: ri,
                        m_eff: mi,
                    };
                    let f = contact_force::<N, T, H>(
                        &pair,
                        &c,
                        &mut history,
                        input.dt,
                        self.clip_tensile,
                    );
                    p.force[i] += f.force;
                    if T::ENABLED {
                        p.torque[i] += a_i * n.cross(f.tangential);
                    }
                    let load = &mut input.wall_loads[w];
                    load.force -= f.force;
                    load.moment += (hit.point - axis_point).cross(-f.force);
                    self.wall_contacts.push(WallContact {
                        particle: i as u32,
                        wall: w as u16,
                        body_point: hit.body_point,
                        history,
                    });
                    stats.particle_wall += 1;
                    stats.max_overlap_ratio = stats.max_overlap_ratio.max(hit.overlap / ri);
                }
            }
        }
    }
}

impl<N: NormalModel, T: TangentialModel, H: HistoryModel> ForceKernel for Kernel<N, T, H> {
    fn compute(&mut self, mut input: ForceInput<'_>) -> ContactStats {
        let mut stats = ContactStats::default();
        self.particle_particle(&mut input, &mut stats);
        self.particle_wall(&mut input, &mut stats);
        stats
    }

    fn carry_over(&mut self, neighbors: &NeighborList) {
        neighbors.carry_over(&self.pair_history, &mut self.pair_history_scratch);
        std::mem::swap(&mut self.pair_history, &mut self.pair_history_scratch);
    }

    fn rotation(&self) -> bool {
        T::ENABLED
    }

    fn describe(&self) -> String {
        if T::ENABLED {
            format!("{} + {} + {}", N::NAME, T::NAME, H::NAME)
        } else {
            format!("{} (frictionless)", N::NAME)
        }
    }

    fn stored_displacements(&self, neighbors: &NeighborList) -> Vec<StoredDisplacement> {
        let mut out = Vec::new();
        for i in 0..neighbors.rows() {
            let (first, row) = neighbors.row(i);
            for (k, &j) in row.iter().enumerate() {
                if let Some(state) = self.pair_history.get(first + k)
                    && *state != H::State::default()
                {
                    out.push(StoredDisplacement {
                        particle: i,
                        partner: Some(j as usize),
                        wall: None,
                        displacement: H::displacement(state),
                    });
                }
            }
        }
        out.extend(self.wall_contacts.iter().map(|c| StoredDisplacement {
            particle: c.particle as usize,
            partner: None,
            wall: Some(c.wall as usize),
            displacement: H::displacement(&c.history),
        }));
        out
    }
}
