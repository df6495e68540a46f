//! The ranks' collective operations (src/engine/parallel/comm.rs) with ranks as threads: messages
//! reach the rank they are addressed to, and exact sums reduced over any number of ranks give
//! the correctly rounded sum of all their terms (fsum, tests/common), whatever the split.

mod common;

use common::fsum;
use tumble::Vec3;
use tumble::api::exact::ExactSum;
use tumble::api::parallel::{Communicator, ThreadRanks, sum_exactly, sum_loads};
use tumble::api::wall::ExactLoad;

/// Runs `f` on each of `n` thread ranks and returns their results by rank.
fn on_ranks<T: Send>(n: usize, f: impl Fn(ThreadRanks) -> T + Sync) -> Vec<T> {
    std::thread::scope(|s| {
        let handles: Vec<_> = ThreadRanks::group(n)
            .into_iter()
            .map(|rank| s.spawn(|| f(rank)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

#[test]
fn every_buffer_reaches_its_rank_from_its_source() {
    for n in 1..=4 {
        let received = on_ranks(n, |comm| {
            let me = comm.rank();
            // Two rounds, so that one call's mail cannot leak into the next.
            (0..2)
                .map(|round| {
                    let out = (0..n).map(|to| format!("{round}:{me}->{to}").into_bytes());
                    comm.all_to_all(out.collect())
                })
                .collect::<Vec<_>>()
        });
        for (me, rounds) in received.iter().enumerate() {
            for (round, buffers) in rounds.iter().enumerate() {
                let expected: Vec<Vec<u8>> = (0..n)
                    .map(|from| format!("{round}:{from}->{me}").into_bytes())
                    .collect();
                assert_eq!(buffers, &expected, "{n} ranks, rank {me}, round {round}");
            }
        }
    }
}

/// Terms that cancel over many magnitudes (a plain sum of them depends on its order).
fn terms() -> Vec<f64> {
    let mut x = 0.123_456_789_f64;
    (0..3000)
        .map(|k| {
            x = (x * 3.987_654_321).fract();
            let magnitude = 10f64.powi(k % 13 - 6);
            if k % 2 == 0 {
                x * magnitude
            } else {
                -x * magnitude * 0.999
            }
        })
        .collect()
}

#[test]
fn exact_sums_reduce_to_the_correctly_rounded_total_on_any_rank_count() {
    let all = terms();
    let expected = fsum(&all);
    for n in 1..=4 {
        // Rank r holds every n-th term from r: splits that differ with n.
        let values = on_ranks(n, |comm| {
            let mut s = ExactSum::new();
            all.iter()
                .skip(comm.rank())
                .step_by(n)
                .for_each(|&x| s.add(x));
            let mut inf = ExactSum::new();
            if comm.rank() == n - 1 {
                inf.add(f64::INFINITY);
            }
            sum_exactly(&comm, &[s, inf])
        });
        for v in &values {
            assert_eq!(v[0].to_bits(), expected.to_bits(), "{n} ranks");
            assert_eq!(v[1], f64::INFINITY, "{n} ranks");
        }
    }
}

#[test]
fn wall_loads_reduce_component_by_component() {
    let all = terms();
    let expected = [0, 1, 2].map(|k| fsum(&all[k * 1000..(k + 1) * 1000]));
    for n in 1..=3 {
        let loads = on_ranks(n, |comm| {
            let mut load = ExactLoad::default();
            for i in (comm.rank()..1000).step_by(n) {
                load.add_force(Vec3::new(all[i], all[1000 + i], all[2000 + i]));
                load.add_moment(Vec3::new(all[i], 0.0, -all[2000 + i]));
            }
            sum_loads(&comm, &[load])
        });
        for l in &loads {
            let f = l[0].force.to_array().map(f64::to_bits);
            assert_eq!(f, expected.map(f64::to_bits), "{n} ranks");
            let m = l[0].moment.to_array().map(f64::to_bits);
            assert_eq!(m, [expected[0], 0.0, -expected[2]].map(f64::to_bits));
        }
    }
}
