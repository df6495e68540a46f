//! Writers of run outputs: the observable time series and particle tables (CSV), particle
//! snapshots and contact networks (VTK XML PolyData with ParaView `.pvd` series).

pub mod cadence;
pub mod checkpoint;
pub mod contacts;
pub mod csv;
pub mod vtk;
