//! Exact sums of `f64` terms: the result does not depend on the order of the terms or on how
//! they were split into partial sums, so a sum split across threads or ranks has the same
//! bits as on one (docs/parallel.md, "Reductions and outputs").
//!
//! Every finite double is an integer multiple of 2^-1074: x = m 2^(p-1074) with m < 2^53 and
//! 0 <= p <= 2045. [`ExactSum`] adds m, shifted by p, into an integer of 68 digits of 32 bits
//! (each held in an `i64`, so that carries can wait), and rounds the integer to the nearest
//! double, ties to even, once, when the value is read: the correctly rounded sum, as CPython's
//! `math.fsum` (Shewchuk 1997), by another route. Partial sums merge by adding digits, which is
//! exact; an MPI reduction sums the digits as integers (`MPI_SUM` over `i64`).

/// Digits of 32 bits: 2176 bits, the 2098 of the largest double's position plus room for the
/// carries of 2^64 terms.
pub const DIGITS: usize = 68;
const DIGIT_BITS: u32 = 32;
const DIGIT_MASK: i64 = (1 << DIGIT_BITS) - 1;
/// Terms between carry propagations: each adds under 2^32 to a digit, so digits stay under
/// 2^61 and two partial sums can be added without overflow.
const CARRY_EVERY: u32 = 1 << 29;

/// An exact sum of doubles.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactSum {
    digits: [i64; DIGITS],
    /// The digits that may be non-zero are `lo..=hi` (none when `lo > hi`): a sum of terms of
    /// similar size touches a few, and clearing or merging it costs only those.
    lo: usize,
    hi: usize,
    /// Terms added since the last carry propagation (a merge counts as their sum plus one):
    /// each digit's magnitude is below (pending + 1) 2^32.
    pending: u32,
    /// The sum of the non-finite terms (infinities, NaN), 0 when there are none: IEEE
    /// addition restricted to them is associative and commutative.
    special: f64,
}

impl Default for ExactSum {
    fn default() -> Self {
        Self {
            digits: [0; DIGITS],
            lo: DIGITS,
            hi: 0,
            pending: 0,
            special: 0.0,
        }
    }
}

impl ExactSum {
    /// The empty sum.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `x`, exactly.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let bits = x.to_bits();
        let exponent = ((bits >> 52) & 0x7ff) as u32;
        let fraction = bits & ((1u64 << 52) - 1);
        if exponent == 0x7ff {
            self.special += x;
            return;
        }
        // x = m 2^(p - 1074): subnormals have p = 0 and no hidden bit.
        let (m, p) = if exponent == 0 {
            (fraction, 0)
        } else {
            (fraction | (1u64 << 52), exponent - 1)
        };
        if m == 0 {
            return;
        }
        let (q, r) = ((p / DIGIT_BITS) as usize, p % DIGIT_BITS);
        let v = (m as u128) << r;
        let parts = [
            (v & DIGIT_MASK as u128) as i64,
            ((v >> 32) & DIGIT_MASK as u128) as i64,
            (v >> 64) as i64,
        ];
        let negative = bits >> 63 == 1;
        self.lo = self.lo.min(q);
        self.hi = self.hi.max(q + 2);
        for (d, part) in self.digits[q..q + 3].iter_mut().zip(parts) {
            if negative {
                *d -= part;
            } else {
                *d += part;
            }
        }
        self.pending += 1;
        if self.pending >= CARRY_EVERY {
            self.carry();
        }
    }

    /// Empties the sum, at the cost of the digits it touched.
    pub fn clear(&mut self) {
        if self.lo <= self.hi {
            self.digits[self.lo..=self.hi].fill(0);
        }
        (self.lo, self.hi, self.pending, self.special) = (DIGITS, 0, 0, 0.0);
    }

    /// Adds the terms of another sum, exactly, at the cost of the digits it touched.
    pub fn merge(&mut self, other: &ExactSum) {
        self.special += other.special;
        if other.lo > other.hi {
            return;
        }
        if self.pending as u64 + other.pending as u64 + 1 >= CARRY_EVERY as u64 {
            self.carry();
            let mut other = other.clone();
            other.carry();
            return self.merge(&other);
        }
        let range = other.lo..=other.hi;
        for (d, o) in self.digits[range.clone()]
            .iter_mut()
            .zip(&other.digits[range])
        {
            *d += o;
        }
        self.lo = self.lo.min(other.lo);
        self.hi = self.hi.max(other.hi);
        self.pending += other.pending + 1;
    }

    /// Propagates carries: digits 0..DIGITS-1 in [0, 2^32), the top one signed.
    fn carry(&mut self) {
        carry(&mut self.digits);
        self.pending = 0;
        if self.lo <= self.hi {
            self.hi = DIGITS - 1; // a negative sum's carries reach the top digit
        }
    }

    /// The digits with carries propagated and the sum of the non-finite terms, for a
    /// reduction across ranks: summing these (as integers, and as doubles) over partial sums,
    /// in any order, and passing the result to [`ExactSum::from_parts`] gives their total.
    pub fn parts(&self) -> ([i64; DIGITS], f64) {
        let mut s = self.clone();
        s.carry();
        (s.digits, s.special)
    }

    /// The sum whose digits and non-finite part are `digits` and `special` (see
    /// [`ExactSum::parts`]); `digits` may come from summing the parts of up to 2^31 sums.
    pub fn from_parts(digits: [i64; DIGITS], special: f64) -> Self {
        let mut s = Self {
            digits,
            lo: 0,
            hi: DIGITS - 1,
            pending: 0,
            special,
        };
        s.carry();
        s
    }

    /// The sum rounded to the nearest double, ties to even; +0 for an exact zero, and the
    /// IEEE sum of the non-finite terms when there are any.
    pub fn value(&self) -> f64 {
        if self.special != 0.0 || self.special.is_nan() {
            return self.special;
        }
        let mut d = self.digits;
        carry(&mut d);
        let negative = d[DIGITS - 1] < 0;
        if negative {
            d.iter_mut().for_each(|x| *x = -*x);
            carry(&mut d);
        }
        let magnitude = round_to_double(&d);
        if negative { -magnitude } else { magnitude }
    }
}

/// Carry propagation from the lowest digit up.
fn carry(d: &mut [i64; DIGITS]) {
    for k in 0..DIGITS - 1 {
        let c = d[k] >> DIGIT_BITS;
        d[k] -= c << DIGIT_BITS;
        d[k + 1] += c;
    }
}

/// 2^k for -1022 <= k <= 1023.
fn pow2(k: i64) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// The non-negative integer of digits `d` (each in [0, 2^32)) times 2^-1074, rounded to
/// nearest, ties to even.
fn round_to_double(d: &[i64; DIGITS]) -> f64 {
    let Some(h) = d.iter().rposition(|&x| x != 0) else {
        return 0.0;
    };
    if h <= 1 {
        // Under 2^64 units of 2^-1074: one rounding of the integer; the scaling is exact
        // (a product of at least 2^-1022 is normal, one below is the integer itself).
        let integer = ((d[1] as u64) << 32) | d[0] as u64;
        return integer as f64 * f64::from_bits(1);
    }
    // The top 64 bits, from `low` up, and whether any bit below them is set.
    let top_bit = 32 * h as i64 + 31 - (d[h] as u32).leading_zeros() as i64;
    let low = top_bit - 63;
    let (mut top, mut sticky) = (0u64, false);
    for (k, &digit) in d.iter().enumerate().take(h + 1) {
        let shift = 32 * k as i64 - low;
        let digit = digit as u64;
        if shift >= 0 {
            top |= digit << shift;
        } else if shift > -32 {
            top |= digit >> -shift;
            sticky |= digit & ((1u64 << -shift) - 1) != 0;
        } else {
            sticky |= digit != 0;
        }
    }
    // The 11 bits below the 53 kept: the sticky bit in the lowest decides a tie correctly.
    let f = (top | sticky as u64) as f64;
    let e = low - 1074;
    if e > 1023 {
        f64::INFINITY
    } else if e >= -1022 {
        f * pow2(e)
    } else {
        // Two exact scalings: f is at least 2^63, so the result is normal.
        f * pow2(e + 100) * pow2(-100)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cancellation_leaves_the_small_terms() {
        let mut s = ExactSum::new();
        for x in [1e100, 1.0, -1e100, 1e-300, 2.0, -1e-300] {
            s.add(x);
        }
        assert_eq!(s.value(), 3.0);
    }

    #[test]
    fn subnormals_and_the_largest_doubles_are_exact() {
        let tiny = f64::from_bits(1);
        let mut s = ExactSum::new();
        (0..3).for_each(|_| s.add(tiny));
        assert_eq!(s.value(), f64::from_bits(3));
        let mut s = ExactSum::new();
        s.add(f64::MAX);
        s.add(f64::MAX);
        assert_eq!(s.value(), f64::INFINITY);
        s.add(-f64::MAX);
        assert_eq!(s.value(), f64::MAX);
    }

    #[test]
    fn a_tie_rounds_to_even_and_anything_above_it_rounds_up() {
        // 1 + 2^-53 is halfway between 1 and its successor: to even, 1.
        let half_ulp = 2f64.powi(-53);
        let mut s = ExactSum::new();
        s.add(1.0);
        s.add(half_ulp);
        assert_eq!(s.value(), 1.0);
        // A term far below the tie breaks it.
        s.add(1e-300);
        assert_eq!(s.value(), 1.0 + 2.0 * half_ulp);
    }

    #[test]
    fn non_finite_terms_sum_as_ieee() {
        let mut s = ExactSum::new();
        s.add(1.0);
        s.add(f64::INFINITY);
        assert_eq!(s.value(), f64::INFINITY);
        s.add(f64::NEG_INFINITY);
        assert!(s.value().is_nan());
    }
}
