//! The ranks of an MPI communicator as a [`Communicator`] (feature `mpi`; docs/parallel.md).
//!
//! tumble works on its own duplicate of the communicator it is given (`MPI_Comm_dup`), so
//! that its messages never meet the caller's, and frees it when dropped (unless MPI has been
//! finalised by then). Its collective calls come from one thread at a time, though not always
//! the one that initialised MPI: initialise MPI at `MPI_THREAD_SERIALIZED` to give a rank
//! more than one thread ([`threads_allowed`]).

use super::comm::Communicator;
use mpi::topology::SimpleCommunicator;
use mpi::traits::{AsRaw, Communicator as _, CommunicatorCollectives as _, FromRaw};
use std::mem::ManuallyDrop;

/// A group of MPI ranks.
pub struct MpiRanks {
    comm: ManuallyDrop<SimpleCommunicator>,
}

// SAFETY: a rank makes its collective calls one at a time: a decomposed step calls them from
// whichever thread runs the step, never from two at once. MPI must be initialised at
// MPI_THREAD_SERIALIZED for that thread to be another than the main one (`threads_allowed`).
unsafe impl Send for MpiRanks {}

/// Whether MPI's thread level lets a rank run its steps on several threads (at least
/// `MPI_THREAD_SERIALIZED`); at a lower level, give each rank one thread.
pub fn threads_allowed() -> bool {
    mpi::environment::threading_support() >= mpi::Threading::Serialized
}

impl MpiRanks {
    /// The ranks of `MPI_COMM_WORLD` (MPI initialised, for example by
    /// `mpi::initialize_with_threading`).
    pub fn world() -> Self {
        Self::duplicate(&SimpleCommunicator::world())
    }

    /// The ranks of `comm`, through a duplicate of it.
    pub fn duplicate(comm: &impl mpi::traits::Communicator) -> Self {
        Self {
            comm: ManuallyDrop::new(comm.duplicate()),
        }
    }

    /// The ranks of the communicator whose Fortran handle is `handle` (`MPI_Comm_c2f` of a C
    /// `MPI_Comm`), through a duplicate of it: the C ABI's way in, free of any MPI's
    /// definition of `MPI_Comm`.
    ///
    /// # Safety
    /// `handle` must be a valid Fortran handle of a live intra-communicator.
    pub unsafe fn from_fortran(handle: i32) -> Result<Self, String> {
        if !mpi::environment::is_initialized() || mpi::environment::is_finalized() {
            return Err("MPI is not initialised. Fix: call MPI_Init_thread first".into());
        }
        // SAFETY: MPI is initialised, and the caller passes a valid handle.
        let raw = unsafe { mpi::ffi::MPI_Comm_f2c(handle) };
        // SAFETY: a constant of the MPI library, read after MPI_Init.
        if raw == unsafe { mpi::ffi::RSMPI_COMM_NULL } {
            return Err(format!(
                "Fortran handle {handle} is MPI_COMM_NULL. Fix: pass MPI_Comm_c2f(comm)"
            ));
        }
        let mut copy = std::mem::MaybeUninit::uninit();
        // SAFETY: `raw` is a live communicator; MPI_Comm_dup writes `copy` when it succeeds.
        let code = unsafe { mpi::ffi::MPI_Comm_dup(raw, copy.as_mut_ptr()) };
        if code != 0 {
            return Err(format!("MPI_Comm_dup failed (error {code})"));
        }
        // SAFETY: the duplicate is a live user intra-communicator that only this value uses.
        let comm = unsafe { SimpleCommunicator::from_raw(copy.assume_init()) };
        Ok(Self {
            comm: ManuallyDrop::new(comm),
        })
    }

    /// The underlying (duplicated) communicator.
    pub fn communicator(&self) -> &SimpleCommunicator {
        &self.comm
    }
}

impl Drop for MpiRanks {
    fn drop(&mut self) {
        // Freeing a communicator after MPI_Finalize is an error: leave it to MPI then.
        if !mpi::environment::is_finalized() {
            // SAFETY: dropped once, here, and not used again.
            unsafe { ManuallyDrop::drop(&mut self.comm) };
        }
    }
}

impl std::fmt::Debug for MpiRanks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MpiRanks({:?})", self.comm.as_raw())
    }
}

impl Communicator for MpiRanks {
    fn rank(&self) -> usize {
        self.comm.rank() as usize
    }

    fn size(&self) -> usize {
        self.comm.size() as usize
    }

    fn all_to_all(&self, outgoing: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        use mpi::Count;
        use mpi::datatype::{Partition, PartitionMut};
        let send_counts: Vec<Count> = outgoing.iter().map(|b| b.len() as Count).collect();
        let mut recv_counts = vec![0 as Count; outgoing.len()];
        self.comm
            .all_to_all_into(&send_counts[..], &mut recv_counts[..]);
        let offsets = |c: &[Count]| -> Vec<Count> {
            c.iter()
                .scan(0, |at, &n| {
                    let here = *at;
                    *at += n;
                    Some(here)
                })
                .collect()
        };
        let (send_at, recv_at) = (offsets(&send_counts), offsets(&recv_counts));
        // One byte more than counted in each buffer: two empty vectors share a dangling
        // address, which MPI takes for a send buffer aliasing the receive one.
        let mut send: Vec<u8> = outgoing.concat();
        send.push(0);
        let total: usize = recv_counts.iter().map(|&n| n as usize).sum();
        let mut recv = vec![0u8; total + 1];
        {
            let s = Partition::new(&send[..], &send_counts[..], &send_at[..]);
            let mut r = PartitionMut::new(&mut recv[..], &recv_counts[..], &recv_at[..]);
            self.comm.all_to_all_varcount_into(&s, &mut r);
        }
        recv_at
            .iter()
            .zip(&recv_counts)
            .map(|(&at, &n)| recv[at as usize..(at + n) as usize].to_vec())
            .collect()
    }

    fn sum_i64(&self, values: &mut [i64]) {
        use mpi::collective::SystemOperation;
        let send = values.to_vec();
        self.comm
            .all_reduce_into(&send[..], values, SystemOperation::sum());
    }
}
