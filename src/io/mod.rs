//! Input and output: case files read into a validated [`scene::Scene`] ([`config`]), and the
//! writers of a run's outputs and checkpoints ([`output`]).

pub mod config;
pub mod output;
pub mod scene;
