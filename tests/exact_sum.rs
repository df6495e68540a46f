//! `parallel::ExactSum` against a second implementation written apart from it: Shewchuk's
//! exact partials with CPython's final correctly rounded step (`math_fsum` in CPython's
//! Modules/mathmodule.c; J. R. Shewchuk, "Adaptive precision floating-point arithmetic and
//! fast robust geometric predicates", 1997). Both give the correctly rounded sum, so they must
//! agree bit for bit; and the sum must not depend on the order or the split of its terms.

mod common;

use common::fsum;
use proptest::prelude::*;
use tumble::api::exact::ExactSum;

fn exact(terms: &[f64]) -> f64 {
    let mut s = ExactSum::new();
    terms.iter().for_each(|&x| s.add(x));
    s.value()
}

/// A double of any sign, significand and exponent in [-1074, 1000]: wide enough for the
/// partial sums of a few hundred terms to stay finite (fsum above does not handle overflow).
fn term() -> impl Strategy<Value = f64> {
    (any::<bool>(), 0u64..(1 << 52), 0u64..2024).prop_map(|(negative, fraction, exponent)| {
        f64::from_bits((negative as u64) << 63 | exponent << 52 | fraction)
    })
}

/// Terms that cancel: values of a few magnitudes and their near-negatives, where a plain sum
/// loses everything and the rounding of the result is often close to a tie.
fn cancelling() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((term(), -3i32..3), 1..60).prop_map(|pairs| {
        pairs
            .into_iter()
            .flat_map(|(x, k)| {
                let y = -(x + x * f64::EPSILON * k as f64);
                [x, if y.is_finite() { y } else { -x }]
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn agrees_with_shewchuk_on_any_terms(terms in prop::collection::vec(term(), 0..200)) {
        prop_assert_eq!(exact(&terms).to_bits(), fsum(&terms).to_bits(), "{:?}", terms);
    }

    #[test]
    fn agrees_with_shewchuk_when_terms_cancel(terms in cancelling()) {
        prop_assert_eq!(exact(&terms).to_bits(), fsum(&terms).to_bits(), "{:?}", terms);
    }

    #[test]
    fn neither_order_nor_split_changes_a_bit(
        terms in prop::collection::vec(term(), 1..100),
        seed in any::<u64>(),
        cut in any::<prop::sample::Index>(),
    ) {
        let whole = exact(&terms);
        // A permutation from the seed (a linear congruential shuffle: any will do).
        let mut shuffled = terms.clone();
        let mut state = seed;
        for i in (1..shuffled.len()).rev() {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            shuffled.swap(i, (state >> 33) as usize % (i + 1));
        }
        prop_assert_eq!(exact(&shuffled).to_bits(), whole.to_bits());
        // Two partial sums, merged; and the same through the parts a reduction would send.
        let at = cut.index(shuffled.len() + 1);
        let (a, b) = shuffled.split_at(at);
        let (mut sa, mut sb) = (ExactSum::new(), ExactSum::new());
        a.iter().for_each(|&x| sa.add(x));
        b.iter().for_each(|&x| sb.add(x));
        let (pa, pb) = (sa.parts(), sb.parts());
        sa.merge(&sb);
        prop_assert_eq!(sa.value().to_bits(), whole.to_bits());
        let mut digits = pa.0;
        digits.iter_mut().zip(pb.0).for_each(|(d, e)| *d += e);
        let reduced = ExactSum::from_parts(digits, pa.1 + pb.1);
        prop_assert_eq!(reduced.value().to_bits(), whole.to_bits());
        // A cleared sum is an empty one: reused for the second part alone.
        sa.clear();
        b.iter().for_each(|&x| sa.add(x));
        prop_assert_eq!(sa.value().to_bits(), exact(b).to_bits());
    }
}

#[test]
fn digits_carry_without_overflow_past_the_carry_interval() {
    // 2^29 + 3 terms of an all-ones significand push every digit they touch past the carry
    // interval (2^29 terms). Their exact sum n x rounds as the one correctly rounded product
    // (n as f64) * x does, n being exact in a double.
    let x = f64::from_bits(0x3fff_ffff_ffff_ffff) * 2f64.powi(700);
    let n: u64 = (1 << 29) + 3;
    let mut s = ExactSum::new();
    (0..n).for_each(|_| s.add(x));
    assert_eq!(s.value(), n as f64 * x);
}
