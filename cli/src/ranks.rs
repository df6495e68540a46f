//! The ranks of an `mpirun` launch (feature `mpi`; issue 26, docs/parallel.md).
//!
//! With the feature, MPI is initialised before any command runs and finalised when the
//! returned guard drops. A launch on more than one rank is refused until the spatial
//! decomposition exists: N ranks would otherwise each run the whole case and write the same
//! folder.

use std::process::ExitCode;

/// Holds MPI initialised (nothing without the feature).
pub struct Ranks {
    #[cfg(feature = "mpi")]
    _universe: mpi::environment::Universe,
}

/// Initialises MPI (with the feature) and checks the rank count.
pub fn start() -> Result<Ranks, ExitCode> {
    #[cfg(feature = "mpi")]
    {
        use mpi::traits::Communicator;
        let Some(universe) = mpi::initialize() else {
            eprintln!("error: MPI was initialised before tumble started");
            return Err(ExitCode::from(1));
        };
        let world = universe.world();
        if world.size() > 1 {
            if world.rank() == 0 {
                eprintln!(
                    "error: started on {} ranks, but this tumble runs a case on one rank only: \
                     the spatial decomposition across ranks is not built yet (docs/parallel.md, \
                     issue 26). Fix: run it with `mpirun -np 1`, or without mpirun, and use \
                     --threads for the cores of a node",
                    world.size()
                );
            }
            return Err(ExitCode::from(2));
        }
        Ok(Ranks {
            _universe: universe,
        })
    }
    #[cfg(not(feature = "mpi"))]
    Ok(Ranks {})
}
