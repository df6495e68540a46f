//! The operations a decomposed run needs from its ranks (docs/parallel.md), behind one trait:
//! [`Single`] for one rank, [`ThreadRanks`] for ranks as threads of one process (so that the
//! decomposition is tested by `cargo test`), and MPI in the `tumble` binary's MPI build.

use crate::base::exact::{DIGITS, ExactSum};
use crate::engine::wall::ExactLoad;
use crate::engine::wall::WallLoad;
use std::sync::{Arc, Barrier, Mutex};

/// A group of ranks that every rank calls collectively, in the same order.
pub trait Communicator: Send {
    /// This rank, in `0..size()`.
    fn rank(&self) -> usize;
    /// The number of ranks.
    fn size(&self) -> usize;
    /// Sends `outgoing[r]` to rank `r` (one buffer per rank, this one's included) and returns
    /// the buffers the ranks sent to this one, by source rank.
    fn all_to_all(&self, outgoing: Vec<Vec<u8>>) -> Vec<Vec<u8>>;
    /// Replaces each element by its sum over the ranks (integers: exact in any order).
    fn sum_i64(&self, values: &mut [i64]);
}

/// One rank alone.
#[derive(Clone, Copy, Debug, Default)]
pub struct Single;

impl Communicator for Single {
    fn rank(&self) -> usize {
        0
    }
    fn size(&self) -> usize {
        1
    }
    fn all_to_all(&self, outgoing: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        outgoing
    }
    fn sum_i64(&self, _values: &mut [i64]) {}
}

/// What the threads of a [`ThreadRanks`] group share: a mailbox per (source, destination)
/// and a barrier between the phases of a collective call.
struct Shared {
    size: usize,
    barrier: Barrier,
    mail: Mutex<Vec<Option<Vec<u8>>>>,
}

/// One rank of ranks that are threads of one process; made by [`ThreadRanks::group`], one
/// per thread.
pub struct ThreadRanks {
    rank: usize,
    shared: Arc<Shared>,
}

impl ThreadRanks {
    /// `size` ranks, to be moved one to each thread.
    pub fn group(size: usize) -> Vec<ThreadRanks> {
        let shared = Arc::new(Shared {
            size,
            barrier: Barrier::new(size),
            mail: Mutex::new(vec![None; size * size]),
        });
        (0..size)
            .map(|rank| ThreadRanks {
                rank,
                shared: shared.clone(),
            })
            .collect()
    }

    fn mail(&self) -> std::sync::MutexGuard<'_, Vec<Option<Vec<u8>>>> {
        // A rank that panicked poisons the lock; the others' data are still whole.
        self.shared.mail.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Communicator for ThreadRanks {
    fn rank(&self) -> usize {
        self.rank
    }
    fn size(&self) -> usize {
        self.shared.size
    }
    fn all_to_all(&self, outgoing: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        let n = self.shared.size;
        assert_eq!(outgoing.len(), n, "all_to_all takes one buffer per rank");
        {
            let mut mail = self.mail();
            for (to, buffer) in outgoing.into_iter().enumerate() {
                mail[self.rank * n + to] = Some(buffer);
            }
        }
        self.shared.barrier.wait();
        let incoming = {
            let mut mail = self.mail();
            (0..n)
                .map(|from| mail[from * n + self.rank].take().unwrap_or_default())
                .collect()
        };
        // Nobody posts the next call's mail before everyone has taken this call's.
        self.shared.barrier.wait();
        incoming
    }
    fn sum_i64(&self, values: &mut [i64]) {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let all = self.all_to_all(vec![bytes; self.shared.size]);
        values.fill(0);
        for buffer in all {
            for (v, b) in values.iter_mut().zip(buffer.chunks_exact(8)) {
                let mut word = [0u8; 8];
                word.copy_from_slice(b);
                *v += i64::from_le_bytes(word);
            }
        }
    }
}

/// The sum over the ranks of exact sums, one per element of `sums`, each rounded once: the
/// same bits for any number of ranks and any split of the terms among them.
pub fn sum_exactly(comm: &dyn Communicator, sums: &[ExactSum]) -> Vec<f64> {
    // Digits, then counts of NaN, +inf and -inf terms' sums (non-finite parts reduce as flags).
    let width = DIGITS + 3;
    let mut words = vec![0i64; width * sums.len()];
    for (s, w) in sums.iter().zip(words.chunks_exact_mut(width)) {
        let (digits, special) = s.parts();
        w[..DIGITS].copy_from_slice(&digits);
        w[DIGITS] = special.is_nan() as i64;
        w[DIGITS + 1] = (special == f64::INFINITY) as i64;
        w[DIGITS + 2] = (special == f64::NEG_INFINITY) as i64;
    }
    comm.sum_i64(&mut words);
    words
        .chunks_exact(width)
        .map(|w| {
            let (nan, up, down) = (w[DIGITS] > 0, w[DIGITS + 1] > 0, w[DIGITS + 2] > 0);
            let special = match (nan || (up && down), up, down) {
                (true, _, _) => f64::NAN,
                (_, true, _) => f64::INFINITY,
                (_, _, true) => f64::NEG_INFINITY,
                _ => 0.0,
            };
            let mut digits = [0i64; DIGITS];
            digits.copy_from_slice(&w[..DIGITS]);
            ExactSum::from_parts(digits, special).value()
        })
        .collect()
}

/// Each wall's load summed over the ranks (see [`sum_exactly`]).
pub fn sum_loads(comm: &dyn Communicator, loads: &[ExactLoad]) -> Vec<WallLoad> {
    let sums: Vec<ExactSum> = loads.iter().flat_map(|l| l.components()).collect();
    let v = sum_exactly(comm, &sums);
    v.chunks_exact(6)
        .map(|c| WallLoad {
            force: glam::DVec3::new(c[0], c[1], c[2]),
            moment: glam::DVec3::new(c[3], c[4], c[5]),
        })
        .collect()
}
