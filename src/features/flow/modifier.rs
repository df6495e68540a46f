//! Factories and outlets ([`crate::features::flow`]) as a modifier: after every step they insert and
//! remove what is due, and `residence.csv` and `flow.csv` are written at each checkpoint and
//! at the run's end.

use crate::base::saved::SavedState;
use crate::engine::error::RunError;
use crate::engine::sim::Simulation;
use crate::features::flow::{Flow, FlowState};
use crate::features::modifier::{Modifier, Ranks};
use crate::features::observer::StepInfo;
use std::path::{Path, PathBuf};

/// The layout of the flow's saved state ([`FlowState`]).
const FLOW_STATE: u32 = 1;

/// The scene's factories and outlets, running.
pub struct FlowModifier {
    flow: Flow,
    out: PathBuf,
}

impl FlowModifier {
    pub fn new(flow: Flow, out: &Path) -> Self {
        Self {
            flow,
            out: out.to_path_buf(),
        }
    }

    fn write(&self) -> Result<(), RunError> {
        self.flow
            .write(&self.out)
            .map_err(|e| RunError::io(self.out.join("residence.csv"), e))
    }
}

impl Modifier for FlowModifier {
    fn name(&self) -> &'static str {
        "flow"
    }

    fn ranks(&self) -> Ranks {
        Ranks::Undivided {
            why: "the case inserts or removes particles ([[factory]] or [[outlet]]), which a run \
                  across ranks does not do yet",
        }
    }

    fn begin(&mut self, _: &Simulation, saved: Option<&SavedState>) -> Result<(), RunError> {
        let state = match saved {
            Some(s) => s.get::<FlowState>(self.name(), FLOW_STATE)?,
            None => None,
        };
        if let Some(state) = state {
            self.flow.state = state;
        }
        Ok(())
    }

    fn end_of_step(&mut self, sim: &mut Simulation, info: &StepInfo<'_>) -> Result<(), RunError> {
        self.flow.apply(sim, info.step, info.sample.is_some())
    }

    fn save(&mut self, state: &mut SavedState) -> Result<(), RunError> {
        state.put(self.name(), FLOW_STATE, &self.flow.state)?;
        Ok(())
    }

    fn checkpointed(&mut self) -> Result<(), RunError> {
        self.write()
    }

    fn end(&mut self, _: &Simulation) -> Result<(), RunError> {
        self.write()
    }

    fn report(&self) -> Vec<String> {
        self.flow.report()
    }
}
