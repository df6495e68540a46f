//! The kernel's contact store: the pair and wall histories that outlive a step, carried over
//! a neighbour-list rebuild, renumbered with the particles, saved to and restored from a
//! checkpoint, and exported to and imported from another rank by particle id.

use super::pair::{PairPass, Slot};
use super::wall::{CHUNK, WallChunk, WallContact, WallPass};
use crate::Vec3;
use crate::engine::contact::{ContactLaw, ContactState as History};
use crate::engine::neighbor::{NEW_PARTICLE, NeighborList};
use crate::engine::wall::{NearTriangles, Wall};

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

/// What [`ForceKernel::save_contacts`] writes.
#[derive(serde::Serialize, serde::Deserialize)]
pub(super) struct ContactState<S> {
    /// `(owner, partner, history)` of every pair with a history (storage slots).
    pub(super) pairs: Vec<(u32, u32, S)>,
    /// `(owner, partner)` of every pair touching at the last evaluation (version 5 on), so that
    /// a resumed run knows which contacts begin at its first step.
    pub(super) touching: Vec<(u32, u32)>,
    pub(super) walls: usize,
    pub(super) chunks: Vec<SavedChunk<S>>,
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
pub(super) type SavedChunk<S> = (usize, Vec<WallContact<S>>, Vec<Vec<NearTriangles>>);

/// The slot of pair `(i, j)` in `neighbors` (`None` when it is not listed); an error when `i`
/// is beyond the particles (a checkpoint that does not fit).
pub(super) fn slot_of(neighbors: &NeighborList, i: u32, j: u32) -> Result<Option<usize>, String> {
    if i as usize >= neighbors.rows() {
        return Err(format!(
            "contact state: pair owner {i} beyond the particles"
        ));
    }
    let (first, row) = neighbors.row(i as usize);
    Ok(row.binary_search(&j).ok().map(|k| first + k))
}

/// Postcard bytes of `x`: serialising plain numbers into memory cannot fail.
pub(super) fn to_bytes<T: serde::Serialize>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap_or_default()
}

/// The contacts that outlive an evaluation: the pair pass's and the wall pass's state.
pub(super) struct ContactStore<S> {
    pub(super) pair: PairPass<S>,
    pub(super) wall: WallPass<S>,
    /// The slots and wall contacts hold the loads of the current particles and list: set by
    /// an evaluation, cleared by a rebuild, a reordering or a restore.
    pub(super) evaluated: bool,
}

impl<S: History> ContactStore<S> {
    pub(super) fn new() -> Self {
        Self {
            pair: PairPass::new(),
            wall: WallPass::new(),
            evaluated: false,
        }
    }

    /// Replaces the pair state for `neighbors` (just built) by the pairs `touching` at the
    /// last evaluation and the `histories` of pairs, by storage slots (the row's owner first).
    /// A pair no longer in the list is apart: the next evaluation would forget it.
    pub(super) fn set_pairs(
        &mut self,
        neighbors: &NeighborList,
        touching: &[(u32, u32)],
        histories: Vec<(u32, u32, S)>,
    ) -> Result<(), String> {
        self.evaluated = false;
        self.pair.history = vec![S::default(); neighbors.len()];
        self.pair.slots = vec![Slot::default(); neighbors.len()];
        self.pair.touching = vec![0; neighbors.len()];
        for &(i, j) in touching {
            if let Some(k) = slot_of(neighbors, i, j)? {
                self.pair.touching[k] = 1;
            }
        }
        for (i, j, s) in histories {
            if let Some(k) = slot_of(neighbors, i, j)? {
                self.pair.history[k] = s;
                self.pair.touching[k] = 1;
            }
        }
        Ok(())
    }

    /// `(owner, partner, history)` of every pair of the list with a non-default history.
    pub(super) fn live_pair_histories<'a>(
        &'a self,
        neighbors: &'a NeighborList,
    ) -> impl Iterator<Item = (usize, u32, &'a S)> + 'a {
        (0..neighbors.rows()).flat_map(move |i| {
            let (first, row) = neighbors.row(i);
            row.iter().enumerate().filter_map(move |(k, &j)| {
                self.pair
                    .history
                    .get(first + k)
                    .filter(|s| **s != S::default())
                    .map(|s| (i, j, s))
            })
        })
    }

    /// `(owner, partner)` of every pair whose flag is set (storage slots).
    pub(super) fn touching_pairs(&self, neighbors: &NeighborList) -> Vec<(u32, u32)> {
        if self.pair.touching.len() != neighbors.len() {
            return Vec::new();
        }
        (0..neighbors.rows())
            .flat_map(|i| {
                let (first, row) = neighbors.row(i);
                row.iter()
                    .enumerate()
                    .filter(move |&(k, _)| self.pair.touching[first + k] != 0)
                    .map(move |(_, &j)| (i as u32, j))
            })
            .collect()
    }

    /// [`super::ForceKernel::carry_over`]; `record`: the evaluations keep records.
    pub(super) fn carry_over<M: ContactLaw<State = S>>(
        &mut self,
        neighbors: &NeighborList,
        record: bool,
    ) {
        neighbors.carry_over(
            &self.pair.history,
            &mut self.pair.history_scratch,
            M::reversed,
        );
        std::mem::swap(&mut self.pair.history, &mut self.pair.history_scratch);
        self.evaluated = false;
        // Slots are rewritten by every force evaluation. When it keeps records the flags go
        // with their pairs (a pair new to the list was apart), so that the evaluation can tell
        // the contacts that begin; otherwise they say that any pair of the new list may have a
        // history, and the evaluation sets them.
        self.pair.slots.resize(neighbors.len(), Slot::default());
        if record && self.pair.touching.len() == neighbors.previous_len() {
            let mut carried = Vec::new();
            neighbors.carry_over(&self.pair.touching, &mut carried, |t| t);
            self.pair.touching = carried;
        } else {
            self.pair.touching.clear();
            self.pair.touching.resize(neighbors.len(), 1);
        }
    }

    /// [`super::ForceKernel::reorder`].
    pub(super) fn reorder(&mut self, new_to_old: &[u32]) {
        self.evaluated = false;
        let Some(first) = self.wall.chunks.first() else {
            return; // No force evaluated yet: nothing stored to follow.
        };
        let mesh: Vec<bool> = first.near.iter().map(|v| !v.is_empty()).collect();
        let walls = first.loads.len();
        let old_n: usize = self.wall.chunks.iter().map(|c| c.particles).sum();
        let n = new_to_old.len();
        let mut old_to_new = vec![NEW_PARTICLE; old_n];
        for (new, &old) in new_to_old.iter().enumerate() {
            if old != NEW_PARTICLE {
                old_to_new[old as usize] = new as u32;
            }
        }
        // Contacts of the particles that remain, renumbered and regrouped by particle (each
        // particle's in their old order).
        let mut contacts: Vec<WallContact<S>> = self
            .wall
            .chunks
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
                self.wall
                    .chunks
                    .iter_mut()
                    .flat_map(|c| std::mem::take(&mut c.near[w]))
                    .collect()
            })
            .collect();
        let mut chunks: Vec<WallChunk<S>> = (0..n.div_ceil(CHUNK))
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
        self.wall.chunks = chunks;
    }

    /// [`super::ForceKernel::save_contacts`].
    pub(super) fn save(&self, neighbors: &NeighborList) -> Vec<u8> {
        let state = ContactState {
            pairs: self
                .live_pair_histories(neighbors)
                .map(|(i, j, s)| (i as u32, j, *s))
                .collect(),
            touching: self.touching_pairs(neighbors),
            walls: self.wall.chunks.first().map_or(0, |c| c.loads.len()),
            chunks: self
                .wall
                .chunks
                .iter()
                .map(|c| (c.particles, c.contacts.clone(), c.near.clone()))
                .collect(),
        };
        // Serialising plain numbers and vectors into memory cannot fail.
        postcard::to_stdvec(&state).unwrap_or_default()
    }

    /// [`super::ForceKernel::restore_contacts`].
    pub(super) fn restore(&mut self, neighbors: &NeighborList, bytes: &[u8]) -> Result<(), String> {
        let state: ContactState<S> =
            postcard::from_bytes(bytes).map_err(|e| format!("contact state: {e}"))?;
        self.set_pairs(neighbors, &state.touching, state.pairs)?;
        self.wall.chunks = state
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

    /// [`super::ForceKernel::export_contacts`].
    pub(super) fn export(&self, neighbors: &NeighborList, ids: &[u64]) -> PortableContacts {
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
                .wall
                .chunks
                .iter()
                .flat_map(|c| &c.contacts)
                .map(|c| (ids[c.particle as usize], to_bytes(c)))
                .collect(),
        }
    }

    /// [`super::ForceKernel::import_contacts`].
    pub(super) fn import<M: ContactLaw<State = S>>(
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
        self.wall.pruned_for = None;
        let n = ids.len();
        self.wall.chunks = (0..n.div_ceil(CHUNK))
            .map(|c| WallChunk::new(walls, CHUNK.min(n - c * CHUNK)))
            .collect();
        let mut by_slot = Vec::with_capacity(contacts.walls.len());
        for (id, bytes) in &contacts.walls {
            let mut c: WallContact<S> =
                postcard::from_bytes(bytes).map_err(|e| format!("contact state: {e}"))?;
            c.particle = slot(*id)?;
            by_slot.push(c);
        }
        // Stable: each particle's contacts keep their order.
        by_slot.sort_by_key(|c| c.particle);
        for c in by_slot {
            self.wall.chunks[c.particle as usize / CHUNK]
                .contacts
                .push(c);
        }
        Ok(())
    }

    /// [`super::ForceKernel::forget_triangle_caches`].
    pub(super) fn forget_caches(&mut self) {
        for near in self.wall.chunks.iter_mut().flat_map(|c| c.near.iter_mut()) {
            near.iter_mut().for_each(|n| *n = NearTriangles::default());
        }
        self.wall.pruned_for = None;
    }

    /// [`super::ForceKernel::stored_displacements`].
    pub(super) fn displacements<M: ContactLaw<State = S>>(
        &self,
        neighbors: &NeighborList,
    ) -> Vec<StoredDisplacement> {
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
            self.wall
                .chunks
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
