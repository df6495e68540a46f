//! What the run loop calls as the simulation advances: observers (LAMMPS' computes). An
//! output, a watch or an analysis is one [`Observer`]; the loop steps the simulation, hands
//! every observer each step and owns nothing else, so a new output (liner loads, impact
//! spectra) is a new observer and no change to the loop. An observer reads the state; what
//! changes it is a [`crate::features::modifier::Modifier`].

use crate::base::saved::SavedState;
use crate::engine::error::RunError;
use crate::engine::kinematics::Pose;
use crate::engine::sim::Simulation;
use crate::engine::wall::mesh::CellArray;
use crate::features::observe::Sample;
use std::any::Any;
use std::sync::Arc;

/// One step as the observers see it.
#[derive(Clone, Copy, Debug)]
pub struct StepInfo<'a> {
    pub step: u64,
    /// The run's last step.
    pub steps: u64,
    /// The step this invocation started from (0, or a resumed checkpoint's).
    pub first_step: u64,
    /// Wall-clock seconds since this invocation started.
    pub elapsed: f64,
    /// The observables of SPEC section 9, at the output steps (`[simulation] output_every`
    /// and the last step) only; sampled once and shared.
    pub sample: Option<&'a Sample>,
}

/// Whether step `step` of length `dt`, covering `((step - 1) dt, step dt]`, counts for the
/// window `(from, to]`: its middle lies in it. The one rule of the windowed observers (liner
/// loads, collision spectra), both for asking the step to keep its contacts and for summing
/// them.
pub fn in_window(step: u64, dt: f64, (from, to): (f64, f64)) -> bool {
    let middle = (step as f64 - 0.5) * dt;
    middle > from && middle <= to
}

impl StepInfo<'_> {
    pub fn last(&self) -> bool {
        self.step == self.steps
    }
}

/// Something the run loop calls as the simulation advances.
pub trait Observer {
    /// Its name: the key of its state in a checkpoint ([`SavedState`]), unique in a run.
    fn name(&self) -> &'static str;

    /// Before the first step of this invocation. `resumed` holds the plug-ins' states at the
    /// checkpoint the run continues from (`None` for a fresh run): this observer reads its own
    /// ([`SavedState::get`] under its name), where its outputs stood.
    fn begin(&mut self, sim: &Simulation, resumed: Option<&SavedState>) -> Result<(), RunError>;

    /// After every step.
    fn after_step(&mut self, sim: &Simulation, info: &StepInfo<'_>) -> Result<(), RunError>;

    /// Whether it reads the contacts after step `step` ([`Simulation::contacts`],
    /// [`Simulation::wall_contacts`]): the loop then has that step keep their records.
    fn needs_contacts(&self, _step: u64) -> bool {
        false
    }

    /// Whether it reads the particles or the contact counts after step `step` (beyond the
    /// step's `sample`, its time and wall loads): a run split across ranks then gathers them
    /// to rank 0 for that step (the output steps, the steps that keep contacts and the last
    /// are gathered anyway). True unless an observer says otherwise, so that one written
    /// without ranks in mind never reads stale particles.
    fn needs_state(&self, _step: u64) -> bool {
        true
    }

    /// Its part of a checkpoint, written into `state` under its name ([`SavedState::put`]).
    fn save(&mut self, _state: &mut SavedState) -> Result<(), RunError> {
        Ok(())
    }

    /// After the last step, or when the run stops, for whatever reason (a blow-up too: what it
    /// holds must reach its files).
    fn end(&mut self, _sim: &Simulation) -> Result<(), RunError> {
        Ok(())
    }

    /// What it lends the other plug-ins and the caller of the run in memory, if anything
    /// ([`Lent`]): the snapshots draw the cell data it offers on the mesh walls, a wear
    /// campaign reads the liner loads' sums after each interval.
    fn lends(&self) -> Option<Arc<dyn Lent>> {
        None
    }
}

/// What an observer shares while the run goes ([`Observer::lends`]): the snapshots ask every
/// lender for its arrays of each mesh wall; a reader that knows the lender's type finds it
/// by downcasting (`&dyn Lent` is a `&dyn Any`).
pub trait Lent: Any + Send + Sync {
    /// Arrays of one value per triangle of mesh wall `wall` (a scene index) at `pose`, as the
    /// snapshots write them; none by default.
    fn wall_cells(&self, _wall: usize, _pose: &Pose) -> Vec<CellArray> {
        Vec::new()
    }
}
