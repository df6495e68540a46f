//! What a `TumbleSimulation` steps: one whole simulation, or (feature `mpi`) this rank's part
//! of one split across the ranks of an MPI communicator (`tumble_create_*_mpi`).

#[cfg(feature = "mpi")]
use crate::invalid;
use crate::{Failure, TumbleStatus};
use tumble::api::Coupled;
use tumble::api::Simulation;

pub(crate) enum Engine {
    Whole(Box<Simulation>),
    #[cfg(feature = "mpi")]
    Split(Box<Split>),
}

/// This rank's part of a split simulation.
#[cfg(feature = "mpi")]
pub(crate) struct Split {
    pub ranks: tumble::api::Decomposed<tumble::api::MpiRanks>,
    /// The scene, to rebuild the simulation from a checkpoint, and (rank 0) a simulation to
    /// gather checkpoints into.
    pub scene: tumble::api::Scene,
    pub template: Option<Simulation>,
}

impl Engine {
    /// This rank's simulation (on a split one: the owned particles and the ghosts).
    pub fn sim(&self) -> &Simulation {
        match self {
            Engine::Whole(s) => s,
            #[cfg(feature = "mpi")]
            Engine::Split(s) => s.ranks.simulation(),
        }
    }

    /// The whole simulation, for what a split one cannot do yet (`what` names the call).
    #[cfg_attr(not(feature = "mpi"), allow(unused_variables))]
    pub fn whole(&self, what: &str) -> Result<&Simulation, Failure> {
        match self {
            Engine::Whole(s) => Ok(s),
            #[cfg(feature = "mpi")]
            Engine::Split(_) => Err(not_split(what)),
        }
    }

    pub fn coupled(&self) -> &dyn Coupled {
        match self {
            Engine::Whole(s) => &**s,
            #[cfg(feature = "mpi")]
            Engine::Split(s) => &s.ranks,
        }
    }

    pub fn coupled_mut(&mut self) -> &mut dyn Coupled {
        match self {
            Engine::Whole(s) => &mut **s,
            #[cfg(feature = "mpi")]
            Engine::Split(s) => &mut s.ranks,
        }
    }

    /// The slots of the particles this caller reads and loads, in ascending id: all of them,
    /// or those this rank owns.
    pub fn order(&self) -> Vec<usize> {
        match self {
            Engine::Whole(s) => s.particles().by_id(),
            #[cfg(feature = "mpi")]
            Engine::Split(s) => s.ranks.owned_slots(),
        }
    }

    /// The number of particles of [`Engine::order`].
    pub fn count(&self) -> usize {
        match self {
            Engine::Whole(s) => s.particles().len(),
            #[cfg(feature = "mpi")]
            Engine::Split(_) => self.order().len(),
        }
    }

    /// The complete state, for a checkpoint (collective on a split simulation: `None` on the
    /// ranks other than 0, which write nothing).
    pub fn save_state(&mut self) -> Result<Option<tumble::api::SimulationState>, Failure> {
        match self {
            Engine::Whole(s) => Ok(Some(s.save_state())),
            #[cfg(feature = "mpi")]
            Engine::Split(s) => s
                .ranks
                .checkpoint(s.template.as_mut())
                .map_err(|e| (TumbleStatus::Run, e.to_string())),
        }
    }

    /// Continues from `state` (collective on a split simulation).
    pub fn restore_state(&mut self, state: tumble::api::SimulationState) -> Result<(), Failure> {
        let case = |e: &dyn std::fmt::Display| (TumbleStatus::Case, e.to_string());
        match self {
            Engine::Whole(s) => s.restore_state(state).map_err(|e| case(&e)),
            #[cfg(feature = "mpi")]
            Engine::Split(s) => {
                let mut sim = s.scene.simulation().map_err(|e| case(&e))?;
                sim.set_threads(s.ranks.simulation().threads())
                    .map_err(|e| (TumbleStatus::Run, e.to_string()))?;
                sim.restore_state(state).map_err(|e| case(&e))?;
                let comm = tumble::api::MpiRanks::duplicate(s.ranks.communicator().communicator());
                s.ranks = tumble::api::Decomposed::new(sim, comm)
                    .map_err(|e| (TumbleStatus::Run, e.to_string()))?;
                Ok(())
            }
        }
    }

    pub fn set_threads(&mut self, threads: usize) -> Result<(), Failure> {
        let run = |e: &dyn std::fmt::Display| (TumbleStatus::Run, e.to_string());
        match self {
            Engine::Whole(s) => s.set_threads(threads).map_err(|e| run(&e)),
            #[cfg(feature = "mpi")]
            Engine::Split(s) => {
                if threads > 1 && !tumble::api::threads_allowed() {
                    return Err(invalid(
                        "MPI was initialised below MPI_THREAD_SERIALIZED, so each rank steps \
                         on one thread. Fix: MPI_Init_thread(..., MPI_THREAD_SERIALIZED, ...)",
                    ));
                }
                s.ranks.set_threads(threads).map_err(|e| run(&e))
            }
        }
    }
}

#[cfg(feature = "mpi")]
fn not_split(what: &str) -> Failure {
    invalid(format!(
        "{what} needs the whole simulation, and this one is split across MPI ranks. Fix: \
         write a checkpoint (tumble_write_checkpoint gathers it on rank 0) and open it \
         undivided, or read each rank's particles with tumble_get"
    ))
}
