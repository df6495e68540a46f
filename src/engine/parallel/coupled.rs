//! Coupling under a decomposition (issue 26, item 5; docs/coupling.md, "On many ranks"): a
//! [`Decomposed`] simulation is a [`Coupled`] DEM whose every call is collective. Each rank
//! reads and loads the particles it owns, in ascending id ([`Decomposed::owned_ids`]), so a
//! coupled solver decomposed in its own way exchanges with each DEM rank only that rank's
//! particles. A load stays on its particle for the whole coupling step, also when the
//! particle moves to another rank at a rebuild, and the run keeps the bits of one rank.

use super::comm::{Communicator, sum_exactly};
use super::decomp::{Decomposed, HeldLoad};
use crate::Vec3;
use crate::engine::error::{EditError, RunError};
use crate::engine::particles::ParticleInit;
use crate::run::coupling::{
    Coupled, CouplingError, CouplingReport, ExternalLoads, NewParticle, ParticleState,
    checked_loads, impulses, state_of, substeps,
};
use nalgebra::Vector3;

impl<C: Communicator> Decomposed<C> {
    /// The ids of the particles this rank owns, ascending: the order of this rank's
    /// [`Coupled::particle_state`] and of the loads it passes. They change only within the
    /// collective calls (a coupling step moves particles between ranks at its rebuilds).
    pub fn owned_ids(&self) -> Vec<u64> {
        let p = self.sim.particles();
        self.owned_slots().into_iter().map(|i| p.id[i]).collect()
    }

    /// The storage slots of this rank's owned particles (in [`Decomposed::simulation`]), in
    /// ascending id: the order of [`Decomposed::owned_ids`].
    pub fn owned_slots(&self) -> Vec<usize> {
        let p = self.sim.particles();
        let mut slots: Vec<usize> = (0..p.len()).filter(|&i| self.owns(i)).collect();
        slots.sort_unstable_by_key(|&i| p.id[i]);
        slots
    }

    /// Sends every rank `mine` and returns all ranks' values, by rank (a collective call).
    fn share<T>(&self, mine: &T) -> Result<Vec<T>, String>
    where
        T: serde::Serialize + serde::de::DeserializeOwned,
    {
        let comm = self.communicator();
        let bytes = postcard::to_stdvec(mine).map_err(|e| e.to_string())?;
        let all = comm.all_to_all(vec![bytes; comm.size()]);
        all.iter()
            .map(|b| postcard::from_bytes(b).map_err(|e| format!("a message from a rank: {e}")))
            .collect()
    }

    /// `local` on this rank if it failed; else the first failing rank's message, so that
    /// every rank stops together (a collective call).
    fn agree<T, E: std::fmt::Display>(&self, local: Result<T, E>) -> Result<T, Agreed<E>> {
        let message = local.as_ref().err().map(ToString::to_string);
        let all = self.share(&message).map_err(Agreed::Exchange)?;
        let value = local.map_err(Agreed::Here)?;
        match all.into_iter().enumerate().find_map(|(r, m)| Some((r, m?))) {
            Some((rank, message)) => Err(Agreed::Elsewhere(format!("rank {rank}: {message}"))),
            None => Ok(value),
        }
    }

    /// The run's contact count (particle-particle plus particle-wall; a collective call).
    fn total_contacts(&self) -> usize {
        let s = self.local_stats();
        let mut n = [(s.particle_particle + s.particle_wall) as i64];
        self.communicator().sum_i64(&mut n);
        n[0] as usize
    }

    /// Installs the particles after an edit: this rank's own are those marked in `authority`,
    /// in the run's order by `keys` (a collective call).
    fn redistribute(&mut self, authority: &[bool], keys: &[u64]) -> Result<(), String> {
        let mut loads = Vec::new();
        let layout = &mut self.layout;
        layout
            .exchange(&mut self.sim, authority, &mut loads, keys)
            .map_err(|e| e.to_string())
    }
}

/// A collective check's outcome on one rank.
enum Agreed<E> {
    /// This rank failed.
    Here(E),
    /// Another rank failed: its rank and message.
    Elsewhere(String),
    /// The ranks could not exchange their outcomes.
    Exchange(String),
}

impl From<Agreed<CouplingError>> for CouplingError {
    fn from(a: Agreed<CouplingError>) -> Self {
        match a {
            Agreed::Here(e) => e,
            Agreed::Elsewhere(m) | Agreed::Exchange(m) => CouplingError::Run(RunError::Ranks(m)),
        }
    }
}

impl From<Agreed<EditError>> for EditError {
    fn from(a: Agreed<EditError>) -> Self {
        match a {
            Agreed::Here(e) => e,
            Agreed::Elsewhere(m) | Agreed::Exchange(m) => EditError::Ranks(m),
        }
    }
}

impl From<Agreed<RunError>> for CouplingError {
    fn from(a: Agreed<RunError>) -> Self {
        CouplingError::Run(match a {
            Agreed::Here(e) => e,
            Agreed::Elsewhere(m) | Agreed::Exchange(m) => RunError::Ranks(m),
        })
    }
}

/// A new particle as the ranks send it to one another.
#[derive(serde::Serialize, serde::Deserialize)]
struct Wire {
    vectors: [Vec3; 3],
    radius: f64,
    material: u16,
    tag: u32,
}

impl<C: Communicator> Coupled for Decomposed<C> {
    fn dem_dt(&self) -> f64 {
        self.sim.dt()
    }

    /// The particles this rank owns, in ascending id ([`Decomposed::owned_ids`]).
    fn particle_state(&self) -> ParticleState {
        state_of(self.sim.particles(), &self.owned_slots())
    }

    /// Collective: every rank passes the loads of the particles it owns, in the order of
    /// [`Decomposed::owned_ids`]. The report is the whole run's, the same on every rank and
    /// for any number of ranks: the impulses are exact sums over all ranks' loads, the wall
    /// impulse sums the wall loads reduced over the ranks.
    fn step_with_external_forces(
        &mut self,
        loads: &ExternalLoads,
        dt_coupling: f64,
    ) -> Result<CouplingReport, CouplingError> {
        let dt = self.sim.dt();
        let slots = self.owned_slots();
        let ids: Vec<u64> = slots.iter().map(|&i| self.sim.particles().id[i]).collect();
        let checked = substeps(dt, dt_coupling)
            .and_then(|n| Ok((n, checked_loads(&ids, loads, self.sim.rotation_enabled())?)));
        let (substeps, (force, torque)) = self.agree(checked)?;
        self.loads = ids
            .iter()
            .enumerate()
            .map(|(k, &id)| HeldLoad {
                id,
                slot: slots[k] as u32,
                force: force[k],
                torque: torque.as_ref().map(|t| t[k]),
            })
            .collect();
        let mut wall_impulse = Vec3::ZERO;
        for _ in 0..substeps {
            let stepped = self.step();
            if let Err(e) = stepped {
                self.loads.clear();
                return Err(RunError::Ranks(e.to_string()).into());
            }
            wall_impulse -= self.sim.wall_loads().iter().map(|l| l.force).sum::<Vec3>() * dt;
        }
        self.loads.clear();
        self.agree(self.sim.check_health())?;
        let comm = self.communicator();
        let [impulse, angular_impulse] = impulses(&force, torque.as_deref(), dt_coupling, |s| {
            sum_exactly(comm, s)
        });
        Ok(CouplingReport {
            substeps,
            contacts: self.total_contacts(),
            impulse,
            angular_impulse,
            wall_impulse: Vector3::from(wall_impulse),
        })
    }

    /// Collective: every rank passes the particles it adds (possibly none) and gets their
    /// ids. Ids are given in rank order, then in each rank's order, as one simulation would
    /// give them to the ranks' lists one after the other; each particle goes to the rank
    /// whose slab holds it.
    fn add_particles(&mut self, new: &[NewParticle]) -> Result<Vec<u64>, EditError> {
        let wire: Vec<Wire> = new
            .iter()
            .map(|p| {
                let i = p.init();
                Wire {
                    vectors: [i.position, i.velocity, i.angular_velocity],
                    radius: i.radius,
                    material: i.material,
                    tag: i.tag,
                }
            })
            .collect();
        let all = self.share(&wire).map_err(EditError::Ranks)?;
        let me = self.communicator().rank();
        let first = all[..me].iter().map(Vec::len).sum::<usize>();
        let inits: Vec<ParticleInit> = all
            .into_iter()
            .flatten()
            .map(|w| ParticleInit {
                position: w.vectors[0],
                velocity: w.vectors[1],
                angular_velocity: w.vectors[2],
                radius: w.radius,
                material: w.material,
                tag: w.tag,
            })
            .collect();
        // Every rank checks and numbers the same list, so all agree on the outcome and ids.
        let old = self.sim.particles().len();
        let ids = self.sim.add_particles(&inits)?;
        let slabs = self.slabs().clone();
        let p = self.sim.particles();
        let authority: Vec<bool> = (0..p.len())
            .map(|i| match i < old {
                true => self.owns(i),
                false => slabs.owner(p.position[i]) == me,
            })
            .collect();
        // The new particles come after all others in the run's order until the next rebuild,
        // in id order, as undivided.
        let mut keys = self.layout.keys().to_vec();
        keys.resize(p.len(), u64::MAX);
        self.redistribute(&authority, &keys)
            .map_err(EditError::Ranks)?;
        Ok(ids[first..first + new.len()].to_vec())
    }

    /// Collective: every rank passes ids to remove (any particle of the run, owned here or
    /// not; possibly none). All are removed or none: an id that no rank owns is an error on
    /// every rank.
    fn remove_particles(&mut self, ids: &[u64]) -> Result<(), EditError> {
        let all = self.share(&ids.to_vec()).map_err(EditError::Ranks)?;
        let mut doomed: Vec<u64> = all.into_iter().flatten().collect();
        doomed.sort_unstable();
        doomed.dedup();
        let owned = self.owned_ids();
        let mut found: Vec<i64> = doomed
            .iter()
            .map(|id| owned.binary_search(id).is_ok() as i64)
            .collect();
        self.communicator().sum_i64(&mut found);
        if let Some(k) = found.iter().position(|&n| n == 0) {
            return Err(EditError::UnknownId { id: doomed[k] });
        }
        let p = self.sim.particles();
        let key_of: std::collections::HashMap<u64, u64> =
            p.id.iter()
                .copied()
                .zip(self.layout.keys().iter().copied())
                .collect();
        let here: Vec<u64> = doomed
            .iter()
            .copied()
            .filter(|id| key_of.contains_key(id))
            .collect();
        self.sim.remove_particles(&here)?;
        let p = self.sim.particles();
        let authority: Vec<bool> =
            p.id.iter()
                .map(|id| owned.binary_search(id).is_ok())
                .collect();
        let keys: Vec<u64> = p.id.iter().map(|id| key_of[id]).collect();
        self.redistribute(&authority, &keys)
            .map_err(EditError::Ranks)
    }
}
