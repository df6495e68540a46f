//! The Lacey mixing index of a two-colour bed (Lacey 1954).
//!
//! The bed's cross-section is cut into square cells; with `p` the overall share of colour 1,
//! `c_k` its share in cell `k` of `n_k` beads and `S^2 = sum n_k (c_k - p)^2 / sum n_k` the
//! occupancy-weighted variance over cells, `M = (s0^2 - S^2) / (s0^2 - sr^2)` where
//! `s0^2 = p (1 - p)` is the variance of the fully segregated bed and `sr^2 = s0^2 / n` that of
//! a random mixture with `n` the mean occupancy: 0 segregated, 1 randomly mixed.

/// Cells with fewer beads than this are left out (their share is mostly noise).
pub const MIN_CELL_BEADS: usize = 5;

/// Lacey's index of beads at `(h, v)` with colours `tag` (0 or anything else), on cells of
/// edge `cell`. `None` when one colour is missing or no cell has enough beads.
pub fn lacey_index(h: &[f64], v: &[f64], tag: &[u32], cell: f64) -> Option<f64> {
    let mut cells: std::collections::BTreeMap<(i64, i64), (usize, usize)> = Default::default();
    for i in 0..h.len() {
        let key = ((h[i] / cell).floor() as i64, (v[i] / cell).floor() as i64);
        let e = cells.entry(key).or_default();
        e.0 += 1;
        e.1 += usize::from(tag[i] != 0);
    }
    let used: Vec<(usize, usize)> = cells
        .into_values()
        .filter(|&(n, _)| n >= MIN_CELL_BEADS)
        .collect();
    let total: usize = used.iter().map(|c| c.0).sum();
    if used.is_empty() {
        return None;
    }
    let p = used.iter().map(|c| c.1).sum::<usize>() as f64 / total as f64;
    let s0 = p * (1.0 - p);
    if s0 == 0.0 {
        return None;
    }
    let n_mean = total as f64 / used.len() as f64;
    let sr = s0 / n_mean;
    let s2 = used
        .iter()
        .map(|&(n, k)| n as f64 * (k as f64 / n as f64 - p).powi(2))
        .sum::<f64>()
        / total as f64;
    Some((s0 - s2) / (s0 - sr))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::Rng;

    fn grid(n: usize) -> (Vec<f64>, Vec<f64>) {
        // n x n beads at spacing 1 (cells of edge 4 hold 16 each).
        let h = (0..n * n).map(|k| (k % n) as f64 + 0.5).collect();
        let v = (0..n * n).map(|k| (k / n) as f64 + 0.5).collect();
        (h, v)
    }

    #[test]
    fn segregated_bed_is_zero() {
        // Left half colour 0, right half colour 1, the cut on cell boundaries: every cell is
        // pure, S^2 = s0^2 and M = 0 exactly.
        let (h, v) = grid(32);
        let tag: Vec<u32> = h.iter().map(|&x| u32::from(x > 16.0)).collect();
        assert_eq!(lacey_index(&h, &v, &tag, 4.0), Some(0.0));
    }

    #[test]
    fn random_mixture_is_one() {
        // Independent colours with p = 1/2: E[S^2] = sr^2 (binomial variance of each cell's
        // share; estimating p from the bed lowers it by 1/64, moving M by +0.001), so M is 1 up
        // to the scatter of S^2 over 64 cells of 16 beads, each cell's term a scaled chi-square
        // of one degree: the standard deviation of M is sqrt(2 / 64) (1/16) / (15/16) = 0.012
        // per bed, 0.0012 averaged over 100 beds; the band is four of those plus the bias.
        let (h, v) = grid(32);
        let mut rng = Rng::new(1);
        let mean = (0..100)
            .map(|_| {
                let tag: Vec<u32> = h.iter().map(|_| u32::from(rng.uniform() < 0.5)).collect();
                lacey_index(&h, &v, &tag, 4.0).unwrap()
            })
            .sum::<f64>()
            / 100.0;
        assert!((mean - 1.0).abs() < 0.006, "mean Lacey index {mean}");
    }

    #[test]
    fn one_colour_has_no_index() {
        let (h, v) = grid(8);
        assert_eq!(lacey_index(&h, &v, &vec![1; 64], 4.0), None);
    }
}
