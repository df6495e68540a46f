//! The force kernel: every contact of one step, particle-particle and particle-wall, with the
//! same contact law ([`ContactLaw`]: the parts of [`super::Laws`]).
//!
//! [`Kernel`] is generic over the law; the scene picks one once ([`super::hot`]) and talks to
//! it through the object-safe [`ForceKernel`] trait, one virtual call per step. The kernel
//! builds each contact's [`Contact`] data, calls the law, and applies the [`super::Loads`] it
//! returns: it knows no part and composes no force.

use super::{Contact, ContactLaw};
use crate::Vec3;
use crate::material::{PairTable, effective_mass, effective_radius};
use crate::neighbor::{NEW_PARTICLE, NeighborList};
use crate::parallel::ExactLoad;
use crate::particles::Particles;
use crate::wall::{NearTriangles, Shape, Wall, WallHit, WallLoad, WallScratch};
use rayon::prelude::*;

/// What a kernel is told besides its laws.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelSetup {
    /// Whether any pair that can meet produces torques (rotation is integrated).
    pub rotation: bool,
    /// `normal + tangential + history ...`, for reports and checkpoints.
    pub description: String,
}

/// Counts of one force evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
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

/// Wall-clock time of the two halves of a force evaluation, when timing is on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForceTimes {
    /// Particle-particle forces (both passes).
    pub pair: std::time::Duration,
    /// Particle-wall forces.
    pub wall: std::time::Duration,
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
    /// Run the chunks on rayon's threads (the results are the same either way).
    pub parallel: bool,
    /// When timing, where the particle-particle and particle-wall times are added.
    pub times: Option<&'a mut ForceTimes>,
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

/// Which body a contact of a [`ContactRecord`] joins its particle to.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Partner {
    /// Another particle (storage index).
    Particle(usize),
    /// A wall (index), touched at `point` (world frame).
    Wall { wall: usize, point: Vec3 },
}

/// One contact of the last force evaluation, for outputs (contact networks, coordination).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactRecord {
    /// Storage index of the particle.
    pub particle: usize,
    pub partner: Partner,
    /// Contact force on `particle`, normal plus tangential (SPEC section 4, eq. 1 with the
    /// chosen parts); the partner gets the opposite.
    pub force: Vec3,
}

/// One particle-wall contact of the last force evaluation, for outputs (liner loads).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallContactRecord {
    /// Storage index of the particle.
    pub particle: usize,
    pub wall: usize,
    /// The mesh triangle of the contact point ([`crate::wall::NO_TRIANGLE`] off meshes).
    pub triangle: u32,
    /// The contact point in the wall's body frame.
    pub body_point: Vec3,
    /// Force on the particle (the wall gets the opposite).
    pub force: Vec3,
    /// The contact began at this evaluation (no contact of the step before handed it its
    /// history, SPEC section 7).
    pub began: bool,
    /// Unit normal from the particle to the wall, overlap, and the velocity of the particle's
    /// contact point relative to the wall's, as the contact law saw them (SPEC section 2).
    pub normal: Vec3,
    pub overlap: f64,
    pub velocity: Vec3,
}

/// A particle-particle contact that began at the last force evaluation (the pair was apart at
/// the evaluation before), for outputs (collision-energy spectra).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairImpact {
    /// Storage indices of the pair's two particles.
    pub particle: usize,
    pub partner: usize,
    /// Unit normal from `particle` to `partner`.
    pub normal: Vec3,
    /// Normal approach speed `(v_i - v_j) . n` at the evaluation (positive when closing; the
    /// spins add nothing along `n`, SPEC section 2).
    pub normal_speed: f64,
}

/// A particle-particle contact of the last force evaluation as its law saw it, for outputs
/// and modifiers (the wear of grinding media).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairContactRecord {
    /// Storage indices of the pair's two particles.
    pub particle: usize,
    pub partner: usize,
    /// Unit normal from `particle` to `partner`, and the overlap.
    pub normal: Vec3,
    pub overlap: f64,
    /// Velocity of `particle`'s contact point relative to `partner`'s (SPEC section 2).
    pub velocity: Vec3,
    /// Force on `particle` (the partner gets the opposite).
    pub force: Vec3,
}

/// A force kernel chosen once per scene.
pub trait ForceKernel: Send + Sync {
    /// Sets every particle's force and torque to the sum of its contact loads in the current
    /// state (what they held before is overwritten), and adds the wall loads.
    fn compute(&mut self, input: ForceInput<'_>) -> ContactStats;
    /// Moves particle-particle histories to the neighbour list's new build.
    fn carry_over(&mut self, neighbors: &NeighborList);
    /// Follows a reordering of the particle storage (slot `k` now holds the particle that was
    /// in slot `new_to_old[k]`, or a new particle where it is
    /// [`crate::neighbor::NEW_PARTICLE`]; slots not named were removed) with the wall
    /// contacts' histories and triangle caches. The pair histories follow at the next
    /// [`ForceKernel::carry_over`].
    fn reorder(&mut self, new_to_old: &[u32]);
    /// Whether contacts produce torques (false when no part of a pair that can meet does).
    fn rotation(&self) -> bool;
    /// `normal + tangential + history`, for reports and checkpoints.
    fn describe(&self) -> String;
    /// The stored tangential displacement of every live contact.
    fn stored_displacements(&self, neighbors: &NeighborList) -> Vec<StoredDisplacement>;
    /// Every contact of the last force evaluation with its force, particle-particle pairs in
    /// neighbour-list order and then wall contacts in particle order; `None` when the particles
    /// or the list changed since (an insertion, a removal, a reordering, a restore), before
    /// the first evaluation, or when it kept no wall-contact records
    /// ([`ForceKernel::set_record`]).
    fn contacts(&self, neighbors: &NeighborList, walls: &[Wall]) -> Option<Vec<ContactRecord>>;
    /// Calls `f` with every particle-wall contact of the last force evaluation, in particle
    /// order; returns false (calling nothing) when the particles or the list changed since, or
    /// when that evaluation kept no records ([`ForceKernel::set_record`]).
    fn wall_contacts(&self, f: &mut dyn FnMut(&WallContactRecord)) -> bool;
    /// Calls `f` with every particle-particle contact that began at the last force evaluation,
    /// in neighbour-list order; false (calling nothing) as for [`ForceKernel::wall_contacts`].
    fn pair_impacts(&self, f: &mut dyn FnMut(&PairImpact)) -> bool;
    /// Calls `f` with every particle-particle contact of the last force evaluation, in
    /// neighbour-list order; false (calling nothing) as for [`ForceKernel::wall_contacts`].
    fn pair_contacts(&self, f: &mut dyn FnMut(&PairContactRecord)) -> bool;
    /// Drops every particle's triangle caches (the meshes' vertices moved); the next
    /// evaluation fills them again.
    fn forget_triangle_caches(&mut self);
    /// Whether the evaluations to come keep a record of each wall contact for
    /// [`ForceKernel::wall_contacts`] and [`ForceKernel::contacts`] (off by default: a run
    /// with no output that reads them does not pay for them).
    fn set_record(&mut self, on: bool);
    /// Whether the evaluations to come sum each wall's load exactly
    /// ([`crate::parallel::ExactLoad`]), so that the total does not depend on how the
    /// particles fall into chunks, threads or ranks (off by default: it costs about 9% of a
    /// drum's step, docs/parallel.md).
    fn set_exact_wall_loads(&mut self, on: bool);
    /// `(first, second)` storage slots of every pair touching at the last evaluation.
    fn touching(&self, neighbors: &NeighborList) -> Vec<(u32, u32)>;
    /// Marks the particles whose slots are set in `ghost` as ghosts, copies of particles that
    /// another rank owns: their wall contacts are neither evaluated nor booked (empty: none).
    fn set_ghosts(&mut self, ghost: Vec<bool>);
    /// The contact state keyed by particle ids `ids[slot]`, portable across storage orders
    /// and ranks (see [`PortableContacts`]).
    fn export_contacts(&self, neighbors: &NeighborList, ids: &[u64]) -> PortableContacts;
    /// Replaces the contact state by `contacts`, for particles `ids[slot]` and list
    /// `neighbors` (just built); each pair's first particle must have the smaller slot, as when
    /// it was exported. Pairs no longer in the list are dropped (they are apart).
    fn import_contacts(
        &mut self,
        neighbors: &NeighborList,
        ids: &[u64],
        walls: &[Wall],
        contacts: &PortableContacts,
    ) -> Result<(), String>;
    /// The exact wall loads of the last evaluation when they are on, for a reduction across
    /// ranks before the one rounding.
    fn exact_wall_loads(&self) -> Option<&[ExactLoad]>;
    /// The contact state for a checkpoint: pair histories by particle pair (storage slots),
    /// wall contacts with their histories, mesh triangle caches.
    fn save_contacts(&self, neighbors: &NeighborList) -> Vec<u8>;
    /// Restores what [`ForceKernel::save_contacts`] wrote into a kernel of the same models,
    /// for `neighbors` freshly built at the saved positions.
    fn restore_contacts(&mut self, neighbors: &NeighborList, bytes: &[u8]) -> Result<(), String>;
}

/// What [`ForceKernel::save_contacts`] writes.
#[derive(serde::Serialize, serde::Deserialize)]
struct ContactState<S> {
    /// `(owner, partner, history)` of every pair with a history (storage slots).
    pairs: Vec<(u32, u32, S)>,
    /// `(owner, partner)` of every pair touching at the last evaluation (version 5 on), so that
    /// a resumed run knows which contacts begin at its first step.
    touching: Vec<(u32, u32)>,
    walls: usize,
    chunks: Vec<SavedChunk<S>>,
}

/// Contact state keyed by particle ids, for moving particles between ranks (issue 26): each
/// history is serialised (postcard) so that the type does not depend on the contact law.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PortableContacts {
    /// `(first id, second id, history)` of every pair with a history; the first particle is
    /// the one with the smaller storage slot.
    pub pairs: Vec<(u64, u64, Vec<u8>)>,
    /// `(first id, second id)` of every pair touching at the last evaluation.
    pub touching: Vec<(u64, u64)>,
    /// `(particle id, contact)` of every wall contact, each particle's in their order.
    pub walls: Vec<(u64, Vec<u8>)>,
}

/// A wall chunk in a checkpoint: its particle count, contacts and per-wall triangle caches.
type SavedChunk<S> = (usize, Vec<WallContact<S>>, Vec<Vec<NearTriangles>>);

/// History of one particle-wall contact, identified by particle, wall and body-frame point.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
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

/// [`match_previous`]: a hit that continues no previous contact.
const UNMATCHED: u32 = u32::MAX;

/// Which of the previous step's contacts of one particle (`previous`, those on other walls
/// or already taken skipped) each of its hits on wall `wall` continues (SPEC section 7): the
/// closest pair within `limit_sq` (squared body-frame distance) first, then the closest of the
/// rest, so that a new contact beside an old one cannot take the old one's history from the
/// hit that continues it. Writes per hit an index into `previous` or [`UNMATCHED`], and marks
/// the previous contacts taken.
fn match_previous<S>(
    hits: &[WallHit],
    previous: &mut [WallContact<S>],
    wall: usize,
    limit_sq: f64,
    matched: &mut Vec<u32>,
) {
    matched.clear();
    matched.resize(hits.len(), UNMATCHED);
    if let [hit] = hits {
        // One hit (every analytic wall's, most mesh contacts): the nearest previous contact.
        if let Some((_, q)) = nearest_previous(hit, previous, wall, limit_sq) {
            matched[0] = q as u32;
            previous[q].wall = TAKEN;
        }
        return;
    }
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for (h, hit) in hits.iter().enumerate() {
            if matched[h] != UNMATCHED {
                continue;
            }
            let within = best.map_or(limit_sq, |b| b.0);
            if let Some((d, q)) = nearest_previous(hit, previous, wall, within) {
                best = Some((d, h, q));
            }
        }
        let Some((_, h, q)) = best else {
            return;
        };
        matched[h] = q as u32;
        previous[q].wall = TAKEN;
    }
}

/// The previous contact on `wall` (not yet taken) nearest to `hit` in the body frame, closer
/// than `within` (squared), with its squared distance; the first of equals.
fn nearest_previous<S>(
    hit: &WallHit,
    previous: &[WallContact<S>],
    wall: usize,
    within: f64,
) -> Option<(f64, usize)> {
    let mut best = None;
    let mut limit = within;
    for (q, old) in previous.iter().enumerate() {
        let d = (old.body_point - hit.body_point).length_squared();
        if old.wall as usize == wall && d < limit {
            (best, limit) = (Some((d, q)), d);
        }
    }
    best
}

/// The history hit `h` starts its step from, and whether it is a contact that begins: the
/// history of the previous contact it continues; else, for a contact that appears across a
/// concave crease from a contact that continues ([`WallHit::partner`],
/// [`crate::wall::zones`]), a copy of that one's, as the same patch of the sphere moving
/// across; else a fresh one. Of two new contacts sharing a crease only the first begins, so
/// a landing on a crease is one impact.
fn starting_history<S: Copy + Default>(
    h: usize,
    hits: &[WallHit],
    matched: &[u32],
    previous: &[WallContact<S>],
) -> (S, bool) {
    if let Some(old) = previous.get(matched[h] as usize) {
        return (old.history, false);
    }
    let partner = hits[h].partner as usize;
    match matched.get(partner) {
        Some(&q) if q != UNMATCHED => (previous[q as usize].history, false),
        Some(_) => (S::default(), partner > h),
        None => (S::default(), true),
    }
}

/// Particles per work unit of the wall forces and of pass 2 of the pair forces. Fixed, so that
/// every sum is done in the same order whatever the number of threads (pass 1's tasks follow
/// the thread count, but each particle's sums do not): results are bit-identical at any thread
/// count.
pub const CHUNK: usize = 128;

/// A chunk's index, its wall state, and its particles' forces and torques.
type WallTask<'a, S> = (
    usize,
    (&'a mut WallChunk<S>, (&'a mut [Vec3], &'a mut [Vec3])),
);

/// One work unit of particle-wall contacts: its particles' contact histories and scratch.
#[derive(Clone, Debug)]
struct WallChunk<S> {
    /// How many particles the chunk covers.
    particles: usize,
    contacts: Vec<WallContact<S>>,
    previous: Vec<WallContact<S>>,
    /// Per wall, each of the chunk's particles' nearby mesh triangles (empty for other walls).
    near: Vec<Vec<NearTriangles>>,
    /// Per particle, bit `w` set when wall `w` must be queried until the next neighbour list
    /// build (walls from 32 on always are): see [`Kernel::particle_wall`]. Empty in scenes
    /// without a wall that stays in place.
    must_test: Vec<u32>,
    hits: Vec<WallHit>,
    /// Per hit of the wall in hand, the previous contact it continues ([`match_previous`]).
    matched: Vec<u32>,
    /// The contacts of the last evaluation as outputs see them, when recording.
    records: Vec<WallContactRecord>,
    scratch: WallScratch,
    /// This chunk's share of each wall's load.
    loads: Vec<WallLoad>,
    /// The same, summed exactly, when the kernel sums wall loads exactly (else empty).
    exact: Vec<ExactLoad>,
    stats: ContactStats,
}

/// Books the reaction `reaction` on wall `w`, its moment `arm` about the load axis and a
/// contact couple: into the exact sums when `exact`, else into the plain ones.
#[inline(always)]
fn book(
    loads: &mut [WallLoad],
    exact_loads: &mut [ExactLoad],
    w: usize,
    exact: bool,
    reaction: Vec3,
    arm: Vec3,
    couple: Option<Vec3>,
) {
    if exact {
        let load = &mut exact_loads[w];
        load.add_force(reaction);
        load.add_moment(arm);
        if let Some(c) = couple {
            load.add_moment(c);
        }
    } else {
        let load = &mut loads[w];
        load.force += reaction;
        load.moment += arm;
        if let Some(c) = couple {
            load.moment += c;
        }
    }
}

impl<S> WallChunk<S> {
    fn new(walls: &[Wall], particles: usize) -> Self {
        let mesh: Vec<bool> = walls
            .iter()
            .map(|w| matches!(w.shape, Shape::Mesh(_)))
            .collect();
        Self::with_layout(&mesh, particles)
    }

    /// A chunk of `particles` particles for walls of which those flagged in `mesh` are meshes
    /// (they get a triangle cache per particle).
    fn with_layout(mesh: &[bool], particles: usize) -> Self {
        Self {
            particles,
            contacts: Vec::new(),
            previous: Vec::new(),
            near: mesh
                .iter()
                .map(|&m| vec![NearTriangles::default(); if m { particles } else { 0 }])
                .collect(),
            must_test: Vec::new(),
            hits: Vec::new(),
            matched: Vec::new(),
            records: Vec::new(),
            scratch: WallScratch::default(),
            loads: vec![WallLoad::default(); mesh.len()],
            exact: Vec::new(),
            stats: ContactStats::default(),
        }
    }
}

/// The walls a sphere at `x` of radius `radius` must be queried against while it stays within
/// `reach` of `x`: bit `w` for wall `w`, clear only for a wall that stays in place and whose
/// gap bound exceeds `reach`. With `reach` the skin and `x` taken at most half a skin from the
/// list's build positions (the kernel takes it at the first evaluation after a build, at the
/// build positions), no sphere moves that far before the next build.
fn must_test(walls: &[Wall], x: Vec3, radius: f64, reach: f64) -> u32 {
    walls
        .iter()
        .take(32)
        .enumerate()
        .fold(0, |mask, (w, wall)| match wall.static_gap(x, radius) {
            Some(gap) if gap > reach => mask,
            _ => mask | 1 << w,
        })
}

/// What pass 1 leaves in one pair slot of the Verlet list.
#[derive(Clone, Copy, Debug, Default)]
struct Slot {
    /// Force on the owner `i` (the partner `j` gets the opposite).
    force: Vec3,
    /// Torque on the partner, `a_j n x F_t` (SPEC section 4).
    partner_torque: Vec3,
}

/// The generic kernel.
///
/// Particle-particle forces are computed in two passes: each pair slot of the Verlet list gets
/// its force and the partner's torque, and each owner sums its own row (pass 1); then
/// each particle adds the slots in which it is the partner, in ascending order of the owner
/// (pass 2). Pass 2 of a chunk of particles follows pass 1 of the same chunk at once wherever
/// the slots it reads are done, while they are still in cache (see [`pass_one`]).
/// Particle-wall forces are computed per chunk of particles, each chunk keeping its own contact
/// histories and its share of the wall loads, which are summed in chunk order.
/// Nothing depends on how many threads run the chunks.
pub struct Kernel<M: ContactLaw> {
    pairs: PairTable<M>,
    setup: KernelSetup,
    pair_history: Vec<M::State>,
    pair_history_scratch: Vec<M::State>,
    slots: Vec<Slot>,
    /// Per slot: 1 if its pair touches (its slot is valid) after a force evaluation; between
    /// evaluations, 0 promises that the pair's history is clear. A byte per pair, so that the
    /// pairs apart, most of a Verlet list, cost a byte of memory traffic instead of a slot and
    /// a history.
    touching: Vec<u8>,
    /// `touching` before the last evaluation, when it kept records (a contact began where this
    /// is 0 and `touching` is not).
    touching_before: Vec<u8>,
    /// The particle-particle contacts that began at the last evaluation, when it kept records.
    impacts: Vec<PairImpact>,
    /// The particle-particle contacts of the last evaluation, when it kept records.
    pair_records: Vec<PairContactRecord>,
    /// Per particle: 1 if its pass 2 was done in pass 1 at the last force evaluation.
    gathered: Vec<u8>,
    wall_chunks: Vec<WallChunk<M::State>>,
    /// Whether wall loads are summed exactly ([`ForceKernel::set_exact_wall_loads`]).
    exact_wall_loads: bool,
    /// Per slot, whether the particle is a ghost ([`ForceKernel::set_ghosts`]; empty: none).
    ghost: Vec<bool>,
    /// Per wall, the exact sum of the chunks' loads of the last evaluation, when on.
    wall_totals: Vec<ExactLoad>,
    /// The neighbour list build for which the chunks' `must_test` masks were made (the
    /// masks of chunks made since are empty).
    walls_pruned_for: Option<u64>,
    /// Pass 1 prefetches partners when the list's mean reach exceeds this
    /// ([`PREFETCH_REACH`]; the tests move it to run both paths on one scene).
    prefetch_reach: f64,
    /// The slots and wall contacts hold the loads of the current particles and list: set by
    /// an evaluation, cleared by a rebuild, a reordering or a restore.
    evaluated: bool,
    /// Keep each wall contact's record ([`WallContactRecord`]) at the evaluations to come, and
    /// whether the last evaluation did.
    record: bool,
    recorded: bool,
}

/// The owner's state, loaded once per row.
#[derive(Clone, Copy)]
struct Owner {
    x: Vec3,
    v: Vec3,
    w: Vec3,
    r: f64,
    m: f64,
    material: usize,
}

/// Pass 1 for one pair slot: the contact's loads and the history update; for a pair that
/// overlaps, its slot and the torque on the owner.
#[inline(always)]
fn pair_slot<M: ContactLaw>(
    ctx: &PassOne<'_, M>,
    i: &Owner,
    j: usize,
    history: &mut M::State,
    stats: &mut ContactStats,
) -> Option<(Slot, Vec3)> {
    let delta = ctx.position[j] - i.x;
    let rj = ctx.radius[j];
    let reach = i.r + rj;
    let dist_sq = delta.length_squared();
    if dist_sq >= reach * reach {
        return None;
    }
    let dist = dist_sq.sqrt();
    let overlap = reach - dist;
    // The square root can round a distance just under the reach up to it: no contact.
    if overlap <= 0.0 {
        return None;
    }
    let n = delta / dist;
    let pair = ctx.pairs.get(i.material, ctx.material[j] as usize);
    // SPEC section 2: branch lengths and relative velocity at the contact point.
    let (a_i, a_j) = (i.r - 0.5 * overlap, rj - 0.5 * overlap);
    let (wj, mj) = (ctx.angular_velocity[j], ctx.mass[j]);
    let mut v_r = i.v - ctx.velocity[j];
    if M::TORQUES && pair.spins() {
        v_r += (a_i * i.w + a_j * wj).cross(n);
    }
    let c = Contact {
        normal: n,
        overlap,
        r_eff: effective_radius(i.r, rj),
        m_eff: effective_mass(i.m, mj),
        velocity: v_r,
        normal_speed: v_r.dot(n),
        branch: (a_i, a_j),
        radii: (i.r, rj),
        masses: (i.m, mj),
        distance: dist,
        spin: i.w - wj,
        wall: false,
        dt: ctx.dt,
    };
    let loads = pair.contact(&c, history);
    stats.particle_particle += 1;
    stats.max_overlap_ratio = stats.max_overlap_ratio.max(overlap / i.r.min(rj));
    let slot = Slot {
        force: loads.force,
        partner_torque: loads.torque_j,
    };
    Some((slot, loads.torque_i))
}

/// What pass 1 reads.
struct PassOne<'a, M> {
    pairs: &'a PairTable<M>,
    position: &'a [Vec3],
    velocity: &'a [Vec3],
    angular_velocity: &'a [Vec3],
    radius: &'a [f64],
    mass: &'a [f64],
    material: &'a [u16],
    neighbors: &'a NeighborList,
    dt: f64,
    /// Prefetch partners (the list reaches past the caches: [`PREFETCH_REACH`]).
    prefetch: bool,
}

/// What pass 1 writes for a range of rows: their slots, and the owners' force and torque from
/// their own rows.
struct PassOneOut<'a, S> {
    slots: &'a mut [Slot],
    touching: &'a mut [u8],
    history: &'a mut [S],
    force: &'a mut [Vec3],
    torque: &'a mut [Vec3],
    /// Per row: 1 if pass 2 was done for it in pass 1 (see [`pass_one`]).
    gathered: &'a mut [u8],
}

/// Pass 1 over the rows `rows`: every slot's force, and each owner's sum over its own row (in
/// row order). With `tasks > 1` it splits the rows recursively (at pair boundaries) into
/// `tasks` tasks of about equal numbers of pairs and at least `CHUNK` rows, run in parallel.
/// Large tasks leave few particles to [`gather_left_over`] (those within a layer of cells of a
/// task's first row); the results do not depend on the split.
///
/// Within a task, each chunk of `CHUNK` rows is followed at once by pass 2 for those of its
/// particles whose incoming slots all belong to the task's rows: their owners come before
/// them, so those slots are done, and were written so recently that they are still in cache.
/// The other particles (those near the task's first row, of which some owners belong to the
/// task before) are left to [`gather_left_over`]. Either way each particle adds its own row
/// and then its incoming slots in ascending order, so every result is the same at any thread
/// count; on one thread the task is every row and nothing is left over.
fn pass_one<M: ContactLaw>(
    ctx: &PassOne<'_, M>,
    rows: std::ops::Range<usize>,
    mut out: PassOneOut<'_, M::State>,
    tasks: usize,
) -> ContactStats {
    let nb = ctx.neighbors;
    let task_slots = nb.row_slots(rows.start).start..nb.row_slots(rows.end - 1).end;
    if tasks > 1 && rows.len() > 2 * CHUNK {
        let left = tasks / 2;
        let middle = nb.first_row_from(task_slots.start + task_slots.len() * left / tasks);
        let mid = middle.clamp(rows.start + CHUNK, rows.end - CHUNK);
        let at = nb.row_slots(mid).start - task_slots.start;
        let half = mid - rows.start;
        let (s1, s2) = out.slots.split_at_mut(at);
        let (c1, c2) = out.touching.split_at_mut(at);
        let (h1, h2) = out.history.split_at_mut(at);
        let (f1, f2) = out.force.split_at_mut(half);
        let (t1, t2) = out.torque.split_at_mut(half);
        let (g1, g2) = out.gathered.split_at_mut(half);
        let (a, b) = rayon::join(
            || {
                pass_one::<M>(
                    ctx,
                    rows.start..mid,
                    PassOneOut {
                        slots: s1,
                        touching: c1,
                        history: h1,
                        force: f1,
                        torque: t1,
                        gathered: g1,
                    },
                    left,
                )
            },
            || {
                pass_one::<M>(
                    ctx,
                    mid..rows.end,
                    PassOneOut {
                        slots: s2,
                        touching: c2,
                        history: h2,
                        force: f2,
                        torque: t2,
                        gathered: g2,
                    },
                    tasks - left,
                )
            },
        );
        return combine(a, b);
    }
    let mut stats = ContactStats::default();
    let mut k = 0;
    let first = rows.start;
    let first_slot = task_slots.start;
    for chunk_start in rows.clone().step_by(CHUNK) {
        let chunk = chunk_start..(chunk_start + CHUNK).min(rows.end);
        if ctx.prefetch {
            pass_one_rows::<M, true>(ctx, chunk.clone(), first, &mut k, &mut out, &mut stats);
        } else {
            pass_one_rows::<M, false>(ctx, chunk.clone(), first, &mut k, &mut out, &mut stats);
        }
        // Pass 2 for the chunk's particles whose incoming slots are all this task's.
        for j in chunk {
            let incoming = nb.incoming(j);
            let ready = incoming.first().is_none_or(|&s| s as usize >= first_slot);
            out.gathered[j - first] = ready as u8;
            if ready {
                let (f, t) = gather_partner::<M>(incoming, first_slot, out.slots, out.touching);
                out.force[j - first] += f;
                if M::TORQUES {
                    out.torque[j - first] += t;
                }
            }
        }
    }
    stats
}

/// How many rows ahead pass 1 prefetches a row's farthest partner.
const PREFETCH_ROWS: usize = 8;

/// Pass 1 prefetches partners when a row's farthest partner is on average more than this many
/// spheres ahead in the storage ([`NeighborList::mean_reach`]): then the spheres of a layer of
/// cells, a few hundred bytes of traffic each, no longer fit the core's own cache between a
/// sphere's first read as a partner and its turn as an owner.
const PREFETCH_REACH: f64 = 1024.0;

/// Asks the core to fetch `data[index]` into its caches (a no-op off x86-64 or out of range).
#[inline(always)]
fn prefetch<T>(data: &[T], index: usize) {
    #[cfg(target_arch = "x86_64")]
    if index < data.len() {
        // SAFETY: a prefetch is a hint that never faults; the address is inside `data`.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                data.as_ptr().add(index).cast::<i8>(),
            )
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (data, index);
}

/// Pass 1 for the rows `rows` of a task whose rows begin at `first`; `next` is the task's slot
/// of the rows' first pair (and is left after their last).
#[inline(always)]
fn pass_one_rows<M: ContactLaw, const PREFETCH: bool>(
    ctx: &PassOne<'_, M>,
    rows: std::ops::Range<usize>,
    first: usize,
    next: &mut usize,
    out: &mut PassOneOut<'_, M::State>,
    stats: &mut ContactStats,
) {
    for i in rows {
        // The farthest partner of a row a few rows on is, in a list ordered by cells, usually
        // a sphere of the next layer of cells read for the first time this step: the one read
        // that misses all caches in a large scene. Its nearer partners were the farthest of
        // earlier rows.
        if PREFETCH
            && i + PREFETCH_ROWS < ctx.neighbors.rows()
            && let Some(&j) = ctx.neighbors.row(i + PREFETCH_ROWS).1.last()
        {
            prefetch(ctx.position, j as usize);
            prefetch(ctx.velocity, j as usize);
            prefetch(ctx.angular_velocity, j as usize);
        }
        let owner = Owner {
            x: ctx.position[i],
            v: ctx.velocity[i],
            w: ctx.angular_velocity[i],
            r: ctx.radius[i],
            m: ctx.mass[i],
            material: ctx.material[i] as usize,
        };
        let (mut f, mut t) = (Vec3::ZERO, Vec3::ZERO);
        let (_, row) = ctx.neighbors.row(i);
        for &j in row {
            let k = std::mem::replace(next, *next + 1);
            let contact = pair_slot::<M>(ctx, &owner, j as usize, &mut out.history[k], stats);
            if let Some((slot, owner_torque)) = contact {
                f += slot.force;
                if M::TORQUES {
                    t += owner_torque;
                }
                out.slots[k] = slot;
                out.touching[k] = 1;
            } else if out.touching[k] != 0 {
                // Apart after touching (or after a rebuild): the history is forgotten. A pair
                // that stays apart reads only its flag.
                if out.history[k] != M::State::default() {
                    out.history[k] = M::State::default();
                }
                out.touching[k] = 0;
            }
        }
        // A row is its owner's first load of the evaluation: it replaces the last one. `0 + f`
        // rather than `f` keeps the bits of a sum started from zero (a zero of either sign
        // becomes +0), and saves clearing the arrays in a pass of their own.
        out.force[i - first] = Vec3::ZERO + f;
        out.torque[i - first] = Vec3::ZERO + t;
    }
}

/// Pass 2 for one particle whose incoming slots are `incoming`: the sum of minus the forces and
/// of the partner torques of those that touch, in order. Slot `s` is at `s - base` in `slots`
/// and `touching`.
#[inline(always)]
fn gather_partner<M: ContactLaw>(
    incoming: &[u32],
    base: usize,
    slots: &[Slot],
    touching: &[u8],
) -> (Vec3, Vec3) {
    let (mut f, mut t) = (Vec3::ZERO, Vec3::ZERO);
    for &s in incoming {
        let s = s as usize - base;
        if touching[s] != 0 {
            let s = &slots[s];
            f -= s.force;
            if M::TORQUES {
                t += s.partner_torque;
            }
        }
    }
    (f, t)
}

/// Pass 2 for the particles [`pass_one`]'s tasks left over (those with an incoming slot
/// before their task's first row), in chunks of `CHUNK` particles.
fn gather_left_over<M: ContactLaw>(
    neighbors: &NeighborList,
    slots: &[Slot],
    touching: &[u8],
    gathered: &[u8],
    (c, (force, torque)): (usize, (&mut [Vec3], &mut [Vec3])),
) {
    for k in 0..force.len() {
        let j = c * CHUNK + k;
        if gathered[j] == 0 {
            let incoming = neighbors.incoming(j);
            let (f, t) = gather_partner::<M>(incoming, 0, slots, touching);
            force[k] += f;
            if M::TORQUES {
                torque[k] += t;
            }
        }
    }
}

/// Keeps the record of wall contact `hit` of particle `i` with wall `w` (`(i, w)`), out of
/// the hot loop (it runs only for the steps whose outputs read contacts).
#[cold]
#[inline(never)]
fn push_record(
    records: &mut Vec<WallContactRecord>,
    (i, w): (usize, usize),
    hit: &WallHit,
    force: Vec3,
    velocity: Vec3,
    began: bool,
) {
    records.push(WallContactRecord {
        particle: i,
        wall: w,
        triangle: hit.triangle,
        body_point: hit.body_point,
        force,
        began,
        normal: hit.normal,
        overlap: hit.overlap,
        velocity,
    });
}

/// The slot of pair `(i, j)` in `neighbors` (`None` when it is not listed); an error when `i`
/// is beyond the particles (a checkpoint that does not fit).
fn slot_of(neighbors: &NeighborList, i: u32, j: u32) -> Result<Option<usize>, String> {
    if i as usize >= neighbors.rows() {
        return Err(format!(
            "contact state: pair owner {i} beyond the particles"
        ));
    }
    let (first, row) = neighbors.row(i as usize);
    Ok(row.binary_search(&j).ok().map(|k| first + k))
}

/// Postcard bytes of `x`: serialising plain numbers into memory cannot fail.
fn to_bytes<T: serde::Serialize>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap_or_default()
}

/// Counts add, the largest overlap is the largest: exact in any order.
fn combine(a: ContactStats, b: ContactStats) -> ContactStats {
    ContactStats {
        particle_particle: a.particle_particle + b.particle_particle,
        particle_wall: a.particle_wall + b.particle_wall,
        max_overlap_ratio: a.max_overlap_ratio.max(b.max_overlap_ratio),
    }
}

impl<M: ContactLaw> Kernel<M> {
    /// A kernel with the contact laws of every material pair.
    pub fn new(pairs: PairTable<M>, setup: KernelSetup) -> Self {
        Self {
            pairs,
            setup,
            pair_history: Vec::new(),
            pair_history_scratch: Vec::new(),
            slots: Vec::new(),
            touching: Vec::new(),
            touching_before: Vec::new(),
            impacts: Vec::new(),
            pair_records: Vec::new(),
            gathered: Vec::new(),
            wall_chunks: Vec::new(),
            exact_wall_loads: false,
            ghost: Vec::new(),
            wall_totals: Vec::new(),
            walls_pruned_for: None,
            prefetch_reach: PREFETCH_REACH,
            evaluated: false,
            record: false,
            recorded: false,
        }
    }

    /// `(owner, partner, history)` of every pair of the list with a non-default history.
    /// Replaces the pair state for `neighbors` (just built) by the pairs `touching` at the
    /// last evaluation and the `histories` of pairs, by storage slots (the row's owner first).
    /// A pair no longer in the list is apart: the next evaluation would forget it.
    fn set_pairs(
        &mut self,
        neighbors: &NeighborList,
        touching: &[(u32, u32)],
        histories: Vec<(u32, u32, M::State)>,
    ) -> Result<(), String> {
        self.evaluated = false;
        self.pair_history = vec![M::State::default(); neighbors.len()];
        self.slots = vec![Slot::default(); neighbors.len()];
        self.touching = vec![0; neighbors.len()];
        for &(i, j) in touching {
            if let Some(k) = slot_of(neighbors, i, j)? {
                self.touching[k] = 1;
            }
        }
        for (i, j, s) in histories {
            if let Some(k) = slot_of(neighbors, i, j)? {
                self.pair_history[k] = s;
                self.touching[k] = 1;
            }
        }
        Ok(())
    }

    fn live_pair_histories<'a>(
        &'a self,
        neighbors: &'a NeighborList,
    ) -> impl Iterator<Item = (usize, u32, &'a M::State)> + 'a {
        (0..neighbors.rows()).flat_map(move |i| {
            let (first, row) = neighbors.row(i);
            row.iter().enumerate().filter_map(move |(k, &j)| {
                self.pair_history
                    .get(first + k)
                    .filter(|s| **s != M::State::default())
                    .map(|s| (i, j, s))
            })
        })
    }

    /// Keeps the particle-particle contacts that began at the evaluation just done (touching
    /// now, apart before), with their approach speed: out of the hot loop, on the steps whose
    /// outputs read contacts only, and while the velocities are still the evaluation's.
    #[cold]
    #[inline(never)]
    fn record_impacts(&mut self, neighbors: &NeighborList, p: &Particles) {
        self.impacts.clear();
        let (now, before) = (&self.touching, &self.touching_before);
        if now.len() != neighbors.len() || before.len() != neighbors.len() {
            return;
        }
        // The flags are 0 or 1: eight at a time, a word with no flag set now and clear before
        // is skipped (nearly all of them: few contacts begin in a step).
        let word = |f: &[u8], k: usize| {
            let mut w = [0u8; 8];
            w.copy_from_slice(&f[8 * k..8 * k + 8]);
            u64::from_ne_bytes(w)
        };
        let words = now.len() / 8;
        let begun = (0..words)
            .filter(|&k| word(now, k) & !word(before, k) != 0)
            .flat_map(|k| 8 * k..8 * k + 8)
            .chain(8 * words..now.len())
            .filter(|&s| now[s] != 0 && before[s] == 0);
        for s in begun {
            let i = neighbors.owner_of(s);
            let (first, row) = neighbors.row(i);
            let j = row[s - first] as usize;
            let n = (p.position[j] - p.position[i]).normalize();
            self.impacts.push(PairImpact {
                particle: i,
                partner: j,
                normal: n,
                normal_speed: (p.velocity[i] - p.velocity[j]).dot(n),
            });
        }
    }

    /// Keeps every particle-particle contact of the evaluation just done as its law saw it:
    /// out of the hot loop, on the steps whose plug-ins read contacts only, while the
    /// positions and velocities are still the evaluation's.
    #[cold]
    #[inline(never)]
    fn record_pairs(&mut self, neighbors: &NeighborList, p: &Particles) {
        self.pair_records.clear();
        if self.touching.len() != neighbors.len() {
            return;
        }
        for i in 0..neighbors.rows() {
            let (first, row) = neighbors.row(i);
            for (k, &j) in row.iter().enumerate() {
                let j = j as usize;
                if self.touching[first + k] == 0 {
                    continue;
                }
                let delta = p.position[j] - p.position[i];
                let dist = delta.length();
                let overlap = p.radius[i] + p.radius[j] - dist;
                if overlap <= 0.0 {
                    continue; // a flag kept for a history, not a contact
                }
                let n = delta / dist;
                let (a_i, a_j) = (p.radius[i] - 0.5 * overlap, p.radius[j] - 0.5 * overlap);
                let pair = self
                    .pairs
                    .get(p.material[i] as usize, p.material[j] as usize);
                let mut velocity = p.velocity[i] - p.velocity[j];
                if M::TORQUES && pair.spins() {
                    velocity +=
                        (a_i * p.angular_velocity[i] + a_j * p.angular_velocity[j]).cross(n);
                }
                self.pair_records.push(PairContactRecord {
                    particle: i,
                    partner: j,
                    normal: n,
                    overlap,
                    velocity,
                    force: self.slots[first + k].force,
                });
            }
        }
    }

    /// `(owner, partner)` of every pair whose flag is set (storage slots).
    fn touching_pairs(&self, neighbors: &NeighborList) -> Vec<(u32, u32)> {
        if self.touching.len() != neighbors.len() {
            return Vec::new();
        }
        (0..neighbors.rows())
            .flat_map(|i| {
                let (first, row) = neighbors.row(i);
                row.iter()
                    .enumerate()
                    .filter(move |&(k, _)| self.touching[first + k] != 0)
                    .map(move |(_, &j)| (i as u32, j))
            })
            .collect()
    }

    /// The contact law of material pair `(a, b)`.
    pub fn pair(&self, a: usize, b: usize) -> &M {
        self.pairs.get(a, b)
    }

    fn particle_particle(&mut self, input: &mut ForceInput<'_>) -> ContactStats {
        let neighbors = input.neighbors;
        let n_slots = neighbors.len();
        if neighbors.rows() != input.particles.len() || n_slots == 0 {
            input.particles.clear_loads();
            return ContactStats::default();
        }
        self.pair_history.resize(n_slots, M::State::default());
        self.slots.resize(n_slots, Slot::default());
        self.touching.resize(n_slots, 1);
        self.gathered.resize(neighbors.rows(), 0);
        let p = &mut *input.particles;
        // Pass 1 (every slot, each owner's own row) with pass 2 inline wherever it can be.
        let ctx = PassOne {
            pairs: &self.pairs,
            position: &p.position,
            velocity: &p.velocity,
            angular_velocity: &p.angular_velocity,
            radius: &p.radius,
            mass: &p.mass,
            material: &p.material,
            neighbors,
            dt: input.dt,
            prefetch: neighbors.mean_reach() > self.prefetch_reach,
        };
        let out = PassOneOut {
            slots: &mut self.slots,
            touching: &mut self.touching,
            history: &mut self.pair_history,
            force: &mut p.force,
            torque: &mut p.torque,
            gathered: &mut self.gathered,
        };
        let n = neighbors.rows();
        if !input.parallel {
            return pass_one::<M>(&ctx, 0..n, out, 1);
        }
        // Two tasks per thread, of about equal numbers of pairs.
        let tasks = 2 * rayon::current_num_threads();
        let stats = pass_one::<M>(&ctx, 0..n, out, tasks);
        let (slots, touching) = (&self.slots, &self.touching);
        let gathered = &self.gathered;
        p.force
            .par_chunks_mut(CHUNK)
            .zip(p.torque.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|task| gather_left_over::<M>(neighbors, slots, touching, gathered, task));
        stats
    }

    fn particle_wall(&mut self, input: &mut ForceInput<'_>) -> ContactStats {
        let walls = input.walls;
        if walls.is_empty() {
            return ContactStats::default();
        }
        let p = &mut *input.particles;
        let n = p.len();
        let chunks = n.div_ceil(CHUNK);
        if self.wall_chunks.len() != chunks
            || self
                .wall_chunks
                .iter()
                .any(|c| c.loads.len() != walls.len())
        {
            self.wall_chunks = (0..chunks)
                .map(|c| WallChunk::new(walls, CHUNK.min(n - c * CHUNK)))
                .collect();
        }
        // Walls that stay in place (fixed, or turning about their own axis) are queried only
        // for the particles that were within a skin of them at the neighbour list's build:
        // until the next build no particle moves more than half the skin, and each shape's
        // gap bound shrinks by at most the distance moved (`Shape::gap`). A skipped query is
        // one that would have found nothing, so the results are the same as without it.
        // (`tests/scenes.rs` checks that a drum's trajectories do not depend on the skin.)
        let list = input.neighbors;
        let static_walls = walls
            .iter()
            .any(|w| w.static_gap(Vec3::ZERO, 0.0).is_some());
        let prune = static_walls && list.rows() == n && list.builds() > 0;
        // New chunks (first evaluation, a new particle count, a reordering, a restart; all
        // chunks are replaced together) have no masks yet.
        let unmasked = self
            .wall_chunks
            .first()
            .is_some_and(|c| c.must_test.is_empty());
        let refresh = prune && (unmasked || self.walls_pruned_for != Some(list.builds()));
        self.walls_pruned_for = prune.then_some(list.builds());
        let reach = list.settings().skin;
        let record = self.record;
        let (exact, force_walls) = (self.exact_wall_loads, walls.len());
        let ghost = (!self.ghost.is_empty()).then_some(&self.ghost[..]);
        let pairs = &self.pairs;
        let dt = input.dt;
        let (position, velocity, angular_velocity) =
            (&p.position, &p.velocity, &p.angular_velocity);
        let (radius, mass, material) = (&p.radius, &p.mass, &p.material);
        let work = |(c, (chunk, (force, torque))): WallTask<'_, M::State>| {
            std::mem::swap(&mut chunk.contacts, &mut chunk.previous);
            if refresh {
                chunk.must_test.resize(force.len(), u32::MAX);
            }
            chunk.contacts.clear();
            chunk.records.clear();
            chunk.loads.fill(WallLoad::default());
            if exact {
                // (Built only here: an ExactLoad is 3 KB of digits to zero.)
                chunk.exact.resize_with(force_walls, ExactLoad::default);
                chunk.exact.iter_mut().for_each(ExactLoad::clear);
            }
            chunk.stats = ContactStats::default();
            let mut cursor = 0;
            for k in 0..force.len() {
                let i = c * CHUNK + k;
                // The previous step's contacts of particle i (stored in particle order).
                let begin = cursor;
                while cursor < chunk.previous.len() && chunk.previous[cursor].particle as usize == i
                {
                    cursor += 1;
                }
                if let Some(g) = ghost
                    && g[i]
                {
                    continue;
                }
                let (xi, ri, mi) = (position[i], radius[i], mass[i]);
                let (vi, wi) = (velocity[i], angular_velocity[i]);
                let mat_i = material[i] as usize;
                if refresh {
                    chunk.must_test[k] = must_test(walls, xi, ri, reach);
                }
                let must = if prune { chunk.must_test[k] } else { u32::MAX };
                for (w, wall) in walls.iter().enumerate() {
                    if w < 32 && must & (1 << w) == 0 {
                        continue;
                    }
                    chunk.hits.clear();
                    match chunk.near[w].get_mut(k) {
                        Some(near) => {
                            wall.contacts_cached(xi, ri, near, &mut chunk.scratch, &mut chunk.hits)
                        }
                        None => wall.contacts(xi, ri, &mut chunk.scratch, &mut chunk.hits),
                    }
                    if chunk.hits.is_empty() {
                        continue;
                    }
                    let (axis_point, _) = wall.load_axis();
                    let pair = pairs.get(mat_i, wall.material as usize);
                    let limit = WALL_MATCH_FRACTION * ri;
                    let previous = &mut chunk.previous[begin..cursor];
                    match_previous(&chunk.hits, previous, w, limit * limit, &mut chunk.matched);
                    for h in 0..chunk.hits.len() {
                        let hit = chunk.hits[h];
                        let (mut history, began) =
                            starting_history(h, &chunk.hits, &chunk.matched, previous);
                        let n = hit.normal;
                        // SPEC section 2, wall: a_i = R_i - dn, v_r = v_i + a_i w_i x n - u(x_c).
                        let a_i = ri - hit.overlap;
                        let mut v_r = vi - wall.velocity_at(hit.point);
                        if M::TORQUES && pair.spins() {
                            v_r += a_i * wi.cross(n);
                        }
                        let c = Contact {
                            normal: n,
                            overlap: hit.overlap,
                            r_eff: ri,
                            m_eff: mi,
                            velocity: v_r,
                            normal_speed: v_r.dot(n),
                            branch: (a_i, 0.0),
                            radii: (ri, f64::INFINITY),
                            masses: (mi, f64::INFINITY),
                            distance: ri - hit.overlap,
                            spin: wi - wall.pose().angular_velocity,
                            wall: true,
                            dt,
                        };
                        let mut loads = pair.contact(&c, &mut history);
                        if hit.share != 1.0 {
                            loads.scale(hit.share);
                        }
                        force[k] += loads.force;
                        if M::TORQUES {
                            torque[k] += loads.torque_i;
                        }
                        let reaction = -loads.force;
                        let arm = (hit.point - axis_point).cross(reaction);
                        let couple = (M::COUPLES && pair.spins()).then_some(loads.torque_j);
                        book(
                            &mut chunk.loads,
                            &mut chunk.exact,
                            w,
                            exact,
                            reaction,
                            arm,
                            couple,
                        );
                        if record {
                            push_record(
                                &mut chunk.records,
                                (i, w),
                                &hit,
                                loads.force,
                                c.velocity,
                                began,
                            );
                        }
                        chunk.contacts.push(WallContact {
                            particle: i as u32,
                            wall: w as u16,
                            body_point: hit.body_point,
                            history,
                        });
                        chunk.stats.particle_wall += 1;
                        chunk.stats.max_overlap_ratio =
                            chunk.stats.max_overlap_ratio.max(hit.overlap / ri);
                    }
                }
            }
        };
        if input.parallel {
            self.wall_chunks
                .par_iter_mut()
                .zip(
                    p.force
                        .par_chunks_mut(CHUNK)
                        .zip(p.torque.par_chunks_mut(CHUNK)),
                )
                .enumerate()
                .for_each(work);
        } else {
            self.wall_chunks
                .iter_mut()
                .zip(p.force.chunks_mut(CHUNK).zip(p.torque.chunks_mut(CHUNK)))
                .enumerate()
                .for_each(work);
        }
        let mut stats = ContactStats::default();
        for chunk in &self.wall_chunks {
            stats = combine(stats, chunk.stats);
        }
        if self.exact_wall_loads {
            self.sum_exactly(input.wall_loads);
        } else {
            // The loads, summed in chunk order.
            for chunk in &self.wall_chunks {
                for (total, part) in input.wall_loads.iter_mut().zip(&chunk.loads) {
                    total.force += part.force;
                    total.moment += part.moment;
                }
            }
        }
        stats
    }

    /// Adds the chunks' exact loads, each wall's total rounded once, to `wall_loads`.
    fn sum_exactly(&mut self, wall_loads: &mut [WallLoad]) {
        let totals = &mut self.wall_totals;
        totals.resize(wall_loads.len(), ExactLoad::default());
        totals.iter_mut().for_each(ExactLoad::clear);
        for chunk in &self.wall_chunks {
            for (total, part) in totals.iter_mut().zip(&chunk.exact) {
                total.merge(part);
            }
        }
        for (load, total) in wall_loads.iter_mut().zip(totals.iter()) {
            let part = total.value();
            load.force += part.force;
            load.moment += part.moment;
        }
    }
}

impl<M: ContactLaw> ForceKernel for Kernel<M> {
    fn compute(&mut self, mut input: ForceInput<'_>) -> ContactStats {
        let start = input.times.is_some().then(std::time::Instant::now);
        if self.record {
            self.touching_before.clone_from(&self.touching);
        }
        let pp = self.particle_particle(&mut input);
        if self.record {
            self.record_impacts(input.neighbors, input.particles);
            self.record_pairs(input.neighbors, input.particles);
        }
        let middle = start.map(|s| (s.elapsed(), std::time::Instant::now()));
        let pw = self.particle_wall(&mut input);
        if let (Some(t), Some((pair, wall_start))) = (input.times.as_deref_mut(), middle) {
            t.pair += pair;
            t.wall += wall_start.elapsed();
        }
        self.evaluated = true;
        self.recorded = self.record;
        combine(pp, pw)
    }

    fn carry_over(&mut self, neighbors: &NeighborList) {
        neighbors.carry_over(
            &self.pair_history,
            &mut self.pair_history_scratch,
            M::reversed,
        );
        std::mem::swap(&mut self.pair_history, &mut self.pair_history_scratch);
        self.evaluated = false;
        // Slots are rewritten by every force evaluation. When it keeps records the flags go
        // with their pairs (a pair new to the list was apart), so that the evaluation can tell
        // the contacts that begin; otherwise they say that any pair of the new list may have a
        // history, and the evaluation sets them.
        self.slots.resize(neighbors.len(), Slot::default());
        if self.record && self.touching.len() == neighbors.previous_len() {
            let mut carried = Vec::new();
            neighbors.carry_over(&self.touching, &mut carried, |t| t);
            self.touching = carried;
        } else {
            self.touching.clear();
            self.touching.resize(neighbors.len(), 1);
        }
    }

    fn reorder(&mut self, new_to_old: &[u32]) {
        self.evaluated = false;
        let Some(first) = self.wall_chunks.first() else {
            return; // No force evaluated yet: nothing stored to follow.
        };
        let mesh: Vec<bool> = first.near.iter().map(|v| !v.is_empty()).collect();
        let walls = first.loads.len();
        let old_n: usize = self.wall_chunks.iter().map(|c| c.particles).sum();
        let n = new_to_old.len();
        let mut old_to_new = vec![NEW_PARTICLE; old_n];
        for (new, &old) in new_to_old.iter().enumerate() {
            if old != NEW_PARTICLE {
                old_to_new[old as usize] = new as u32;
            }
        }
        // Contacts of the particles that remain, renumbered and regrouped by particle (each
        // particle's in their old order).
        let mut contacts: Vec<WallContact<M::State>> = self
            .wall_chunks
            .iter_mut()
            .flat_map(|c| c.contacts.drain(..))
            .filter_map(|mut c| {
                c.particle = old_to_new[c.particle as usize];
                (c.particle != NEW_PARTICLE).then_some(c)
            })
            .collect();
        contacts.sort_by_key(|c| c.particle);
        // Triangle caches, per mesh wall, indexed by old slot.
        let mut old_near: Vec<Vec<NearTriangles>> = (0..walls)
            .map(|w| {
                self.wall_chunks
                    .iter_mut()
                    .flat_map(|c| std::mem::take(&mut c.near[w]))
                    .collect()
            })
            .collect();
        let mut chunks: Vec<WallChunk<M::State>> = (0..n.div_ceil(CHUNK))
            .map(|c| WallChunk::with_layout(&mesh, CHUNK.min(n - c * CHUNK)))
            .collect();
        let mut rest = contacts.as_slice();
        for (c, chunk) in chunks.iter_mut().enumerate() {
            let end = rest.partition_point(|x| (x.particle as usize) < (c + 1) * CHUNK);
            chunk.contacts.extend_from_slice(&rest[..end]);
            rest = &rest[end..];
            let range = c * CHUNK..((c + 1) * CHUNK).min(n);
            for (w, old) in old_near.iter_mut().enumerate() {
                if !mesh[w] {
                    continue;
                }
                // Moved, not copied; a new particle starts with an empty (invalid) cache.
                chunk.near[w] = new_to_old[range.clone()]
                    .iter()
                    .map(|&k| {
                        if k == NEW_PARTICLE {
                            NearTriangles::default()
                        } else {
                            std::mem::take(&mut old[k as usize])
                        }
                    })
                    .collect();
            }
        }
        self.wall_chunks = chunks;
    }

    fn rotation(&self) -> bool {
        self.setup.rotation
    }

    fn describe(&self) -> String {
        self.setup.description.clone()
    }

    fn save_contacts(&self, neighbors: &NeighborList) -> Vec<u8> {
        let state = ContactState {
            pairs: self
                .live_pair_histories(neighbors)
                .map(|(i, j, s)| (i as u32, j, *s))
                .collect(),
            touching: self.touching_pairs(neighbors),
            walls: self.wall_chunks.first().map_or(0, |c| c.loads.len()),
            chunks: self
                .wall_chunks
                .iter()
                .map(|c| (c.particles, c.contacts.clone(), c.near.clone()))
                .collect(),
        };
        // Serialising plain numbers and vectors into memory cannot fail.
        postcard::to_stdvec(&state).unwrap_or_default()
    }

    fn restore_contacts(&mut self, neighbors: &NeighborList, bytes: &[u8]) -> Result<(), String> {
        let state: ContactState<M::State> =
            postcard::from_bytes(bytes).map_err(|e| format!("contact state: {e}"))?;
        self.set_pairs(neighbors, &state.touching, state.pairs)?;
        self.wall_chunks = state
            .chunks
            .into_iter()
            .map(|(particles, contacts, near)| WallChunk {
                contacts,
                near,
                ..WallChunk::with_layout(&vec![false; state.walls], particles)
            })
            .collect();
        Ok(())
    }

    fn contacts(&self, neighbors: &NeighborList, walls: &[Wall]) -> Option<Vec<ContactRecord>> {
        if !(self.evaluated && self.recorded) {
            return None;
        }
        let mut out = Vec::new();
        if self.touching.len() == neighbors.len() {
            for i in 0..neighbors.rows() {
                let (first, row) = neighbors.row(i);
                for (k, &j) in row.iter().enumerate() {
                    if self.touching[first + k] != 0 {
                        out.push(ContactRecord {
                            particle: i,
                            partner: Partner::Particle(j as usize),
                            force: self.slots[first + k].force,
                        });
                    }
                }
            }
        }
        self.wall_contacts(&mut |c| {
            out.push(ContactRecord {
                particle: c.particle,
                partner: Partner::Wall {
                    wall: c.wall,
                    point: walls[c.wall].pose().to_world(c.body_point),
                },
                force: c.force,
            })
        });
        Some(out)
    }

    fn wall_contacts(&self, f: &mut dyn FnMut(&WallContactRecord)) -> bool {
        if !(self.evaluated && self.recorded) {
            return false;
        }
        for r in self.wall_chunks.iter().flat_map(|c| c.records.iter()) {
            f(r);
        }
        true
    }

    fn pair_contacts(&self, f: &mut dyn FnMut(&PairContactRecord)) -> bool {
        if !(self.evaluated && self.recorded) {
            return false;
        }
        self.pair_records.iter().for_each(f);
        true
    }

    fn pair_impacts(&self, f: &mut dyn FnMut(&PairImpact)) -> bool {
        if !(self.evaluated && self.recorded) {
            return false;
        }
        self.impacts.iter().for_each(f);
        true
    }

    fn set_record(&mut self, on: bool) {
        self.record = on;
    }

    fn set_exact_wall_loads(&mut self, on: bool) {
        self.exact_wall_loads = on;
        self.wall_totals.clear();
    }

    fn exact_wall_loads(&self) -> Option<&[ExactLoad]> {
        self.exact_wall_loads.then_some(&self.wall_totals[..])
    }

    fn touching(&self, neighbors: &NeighborList) -> Vec<(u32, u32)> {
        self.touching_pairs(neighbors)
    }

    fn set_ghosts(&mut self, ghost: Vec<bool>) {
        self.ghost = ghost;
    }

    fn export_contacts(&self, neighbors: &NeighborList, ids: &[u64]) -> PortableContacts {
        PortableContacts {
            pairs: self
                .live_pair_histories(neighbors)
                .map(|(i, j, h)| (ids[i], ids[j as usize], to_bytes(h)))
                .collect(),
            touching: self
                .touching_pairs(neighbors)
                .into_iter()
                .map(|(i, j)| (ids[i as usize], ids[j as usize]))
                .collect(),
            walls: self
                .wall_chunks
                .iter()
                .flat_map(|c| &c.contacts)
                .map(|c| (ids[c.particle as usize], to_bytes(c)))
                .collect(),
        }
    }

    fn import_contacts(
        &mut self,
        neighbors: &NeighborList,
        ids: &[u64],
        walls: &[Wall],
        contacts: &PortableContacts,
    ) -> Result<(), String> {
        let slot_of_id: std::collections::HashMap<u64, u32> = ids
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k as u32))
            .collect();
        let slot = |id: u64| {
            slot_of_id
                .get(&id)
                .copied()
                .ok_or_else(|| format!("contact state: particle {id} is not here"))
        };
        // Storage slots, the first particle first, and whether the storage now holds the pair
        // the other way round (the particles were reordered since the export): then the history
        // is seen from the other particle, as a reordering undivided does.
        let pair = |a: u64, b: u64| -> Result<(u32, u32, bool), String> {
            let (i, j) = (slot(a)?, slot(b)?);
            match i.cmp(&j) {
                std::cmp::Ordering::Less => Ok((i, j, false)),
                std::cmp::Ordering::Greater => Ok((j, i, true)),
                std::cmp::Ordering::Equal => {
                    Err(format!("contact state: pair ({a}, {b}) of one slot"))
                }
            }
        };
        let touching = contacts
            .touching
            .iter()
            .map(|&(a, b)| pair(a, b).map(|(i, j, _)| (i, j)))
            .collect::<Result<Vec<_>, _>>()?;
        let mut histories = Vec::with_capacity(contacts.pairs.len());
        for (a, b, h) in &contacts.pairs {
            let (i, j, reversed) = pair(*a, *b)?;
            let h = postcard::from_bytes(h).map_err(|e| format!("contact state: {e}"))?;
            histories.push((i, j, if reversed { M::reversed(h) } else { h }));
        }
        self.set_pairs(neighbors, &touching, histories)?;
        self.walls_pruned_for = None;
        let n = ids.len();
        self.wall_chunks = (0..n.div_ceil(CHUNK))
            .map(|c| WallChunk::new(walls, CHUNK.min(n - c * CHUNK)))
            .collect();
        let mut by_slot = Vec::with_capacity(contacts.walls.len());
        for (id, bytes) in &contacts.walls {
            let mut c: WallContact<M::State> =
                postcard::from_bytes(bytes).map_err(|e| format!("contact state: {e}"))?;
            c.particle = slot(*id)?;
            by_slot.push(c);
        }
        // Stable: each particle's contacts keep their order.
        by_slot.sort_by_key(|c| c.particle);
        for c in by_slot {
            self.wall_chunks[c.particle as usize / CHUNK]
                .contacts
                .push(c);
        }
        Ok(())
    }

    fn forget_triangle_caches(&mut self) {
        for near in self.wall_chunks.iter_mut().flat_map(|c| c.near.iter_mut()) {
            near.iter_mut().for_each(|n| *n = NearTriangles::default());
        }
        self.walls_pruned_for = None;
    }

    fn stored_displacements(&self, neighbors: &NeighborList) -> Vec<StoredDisplacement> {
        let mut out: Vec<StoredDisplacement> = self
            .live_pair_histories(neighbors)
            .map(|(i, j, state)| StoredDisplacement {
                particle: i,
                partner: Some(j as usize),
                wall: None,
                displacement: M::displacement(state),
            })
            .collect();
        out.extend(
            self.wall_chunks
                .iter()
                .flat_map(|c| c.contacts.iter())
                .map(|c| StoredDisplacement {
                    particle: c.particle as usize,
                    partner: None,
                    wall: Some(c.wall as usize),
                    displacement: M::displacement(&c.history),
                }),
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::parts::{
        LinearSpring, LinearTangential, NoAdhesion, NoRolling, VectorCorrection, ViscousDashpot,
    };
    use crate::contact::{Laws, NormalLaw};
    use crate::neighbor::NeighborSettings;
    use crate::particles::ParticleInit;

    /// 4000 spheres of radius about 1 mm, moving and spinning, on a jittered 40 x 20 x 5
    /// lattice of pitch `spacing` diameters: below 1 most pairs touch and rows have several
    /// partners, at 2 no pair is within the skin.
    fn jittered_lattice(spacing: f64) -> Particles {
        let mut particles = Particles::default();
        let mut rng = crate::rng::Rng::new(7);
        let mut random = move || rng.range(-0.5, 0.5);
        for k in 0..4000 {
            let (x, y, z) = ((k % 40) as f64, (k / 40 % 20) as f64, (k / 800) as f64);
            let jitter = Vec3::new(random(), random(), random()) * 0.2e-3;
            particles.push(
                &ParticleInit {
                    position: Vec3::new(x, y, z) * spacing * 2e-3 + jitter,
                    velocity: Vec3::new(random(), random(), random()),
                    angular_velocity: Vec3::new(random(), random(), random()) * 100.0,
                    radius: 1e-3 + 0.05e-3 * random(),
                    material: 0,
                    tag: 0,
                },
                2500.0,
            );
        }
        particles
    }

    type SpringDashpot = Laws<
        LinearSpring,
        ViscousDashpot,
        LinearTangential,
        VectorCorrection,
        NoRolling,
        NoAdhesion,
    >;

    fn spring_dashpot_kernel() -> Kernel<SpringDashpot> {
        let pair = Laws {
            normal: NormalLaw {
                elastic: LinearSpring { k_n: 1e4 },
                damping: ViscousDashpot { beta: 0.3 },
                clip_tensile: false,
            },
            tangential: LinearTangential {
                k_t: 5e3,
                eta_t: 0.01,
                mu: 0.4,
            },
            history: VectorCorrection,
            rolling: NoRolling,
            adhesion: NoAdhesion,
        };
        let setup = KernelSetup {
            rotation: true,
            description: String::new(),
        };
        Kernel::new(PairTable::new(1, pair), setup)
    }

    /// Three evaluations of the kernel on `particles` (so that the second and third start
    /// from stored histories), each on loads set to `stale` before it: the loads and counts
    /// of the last.
    fn evaluate(
        kernel: &mut Kernel<SpringDashpot>,
        particles: &Particles,
        neighbors: &NeighborList,
        parallel: bool,
        stale: Vec3,
    ) -> (Vec<Vec3>, Vec<Vec3>, ContactStats) {
        let mut p = particles.clone();
        let mut stats = ContactStats::default();
        for _ in 0..3 {
            p.force.fill(stale);
            p.torque.fill(stale);
            stats = kernel.compute(ForceInput {
                particles: &mut p,
                neighbors,
                walls: &[],
                wall_loads: &mut [],
                dt: 1e-6,
                parallel,
                times: None,
            });
        }
        (p.force, p.torque, stats)
    }

    /// Prefetching is a hint to the memory system: the forces are the same bits with and
    /// without it, on one thread and on several (tasks with left-over gathers).
    #[test]
    fn prefetching_partners_changes_no_force() {
        let particles = jittered_lattice(0.95);
        let mut neighbors = NeighborList::new(NeighborSettings::with_skin(0.5e-3));
        neighbors.build(&particles.position, &particles.radius);
        let forces = |reach: f64, parallel: bool| {
            let mut kernel = spring_dashpot_kernel();
            kernel.prefetch_reach = reach;
            evaluate(&mut kernel, &particles, &neighbors, parallel, Vec3::ZERO)
        };
        let plain = forces(f64::INFINITY, false);
        assert!(plain.2.particle_particle > 8000, "{:?}", plain.2);
        for parallel in [false, true] {
            let prefetched = forces(0.0, parallel);
            assert!(prefetched.0 == plain.0, "forces, parallel {parallel}");
            assert!(prefetched.1 == plain.1, "torques, parallel {parallel}");
            assert_eq!(prefetched.2, plain.2);
        }
    }

    /// An evaluation sets the loads, whatever they held: the same bits from stale loads (NaN,
    /// which would survive any sum) as from cleared ones, on one thread and on several, with
    /// pairs in the list and without.
    #[test]
    fn an_evaluation_replaces_the_loads_before_it() {
        for spacing in [0.95, 2.0] {
            let particles = jittered_lattice(spacing);
            let mut neighbors = NeighborList::new(NeighborSettings::with_skin(0.5e-3));
            neighbors.build(&particles.position, &particles.radius);
            assert_eq!(neighbors.is_empty(), spacing > 1.5);
            for parallel in [false, true] {
                let run = |stale| {
                    evaluate(
                        &mut spring_dashpot_kernel(),
                        &particles,
                        &neighbors,
                        parallel,
                        stale,
                    )
                };
                let (cleared, stale) = (run(Vec3::ZERO), run(Vec3::splat(f64::NAN)));
                assert!(
                    stale.0 == cleared.0,
                    "forces, spacing {spacing}, parallel {parallel}"
                );
                assert!(
                    stale.1 == cleared.1,
                    "torques, spacing {spacing}, parallel {parallel}"
                );
                assert_eq!(stale.2, cleared.2);
                if spacing > 1.5 {
                    assert!(stale.0.iter().chain(&stale.1).all(|&l| l == Vec3::ZERO));
                }
            }
        }
    }
}
