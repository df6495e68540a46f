//! What runs on many ranks needs (issue 26, docs/parallel.md): sums that do not depend on how
//! the terms are split, and the ranks' collective operations.

pub mod comm;
mod coupled;
pub mod decomp;
#[cfg(feature = "mpi")]
pub mod mpi;

pub use comm::{Communicator, Single, ThreadRanks, sum_exactly, sum_loads};
pub use decomp::{DecompError, Decomposed, Slabs, Traffic};
#[cfg(feature = "mpi")]
pub use mpi::MpiRanks;
