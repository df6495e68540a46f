//! Summary statistics of a sampled observable (SPEC section 9): boxplot statistics, the
//! standard error of an autocorrelated series by batch means, and the moving average.

use serde::{Deserialize, Serialize};

/// Samples per window of the paper's moving average (SPEC section 9).
pub const MOVING_AVERAGE_WINDOW: usize = 50;

/// Batches of the batch-means error estimate. Twenty batches give the error of the error
/// about `1/sqrt(2 (20 - 1))`, 16%, while each batch stays long against the correlation time
/// of a drum observable (a few hundred 1 ms samples in a 10 s window each hold 500).
pub const BATCHES: usize = 20;

/// Boxplot statistics and errors of one observable over a window (Tukey's boxplot: whiskers at
/// the most extreme samples within 1.5 IQR of the quartiles).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxStats {
    pub samples: usize,
    pub mean: f64,
    /// `None` for a single sample.
    pub std_dev: Option<f64>,
    pub median: f64,
    pub q1: f64,
    pub q3: f64,
    pub whisker_low: f64,
    pub whisker_high: f64,
    pub outliers: usize,
    /// Standard error of the mean, by batch means (accounts for autocorrelation); `None` with
    /// fewer than `2 BATCHES` samples.
    pub mean_std_error: Option<f64>,
    /// Standard error of the median, from the spread of the batches' medians.
    pub median_std_error: Option<f64>,
}

/// The `q`-quantile of sorted samples, linearly interpolated between order statistics
/// (Hyndman and Fan's type 7, the default of R and NumPy).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

fn sorted(x: &[f64]) -> Vec<f64> {
    let mut s: Vec<f64> = x.iter().copied().filter(|v| !v.is_nan()).collect();
    s.sort_by(f64::total_cmp);
    s
}

/// Mean and sample standard deviation.
pub fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    if x.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// Standard error of a statistic of a correlated series by batch means: the series cut into
/// `batches` consecutive batches, the statistic taken in each, and the standard deviation of
/// those over `sqrt(batches)`. Valid when a batch is long against the correlation time.
/// `None` for fewer than two samples per batch.
pub fn batch_error(x: &[f64], batches: usize, statistic: impl Fn(&[f64]) -> f64) -> Option<f64> {
    if batches < 2 || x.len() < 2 * batches {
        return None;
    }
    let len = x.len() / batches;
    let values: Vec<f64> = (0..batches)
        .map(|b| statistic(&x[b * len..(b + 1) * len]))
        .collect();
    Some(mean_std(&values).1 / (batches as f64).sqrt())
}

impl BoxStats {
    /// The statistics of `x` (in time order; NaN samples are left out). `None` when empty.
    pub fn of(x: &[f64]) -> Option<Self> {
        let x: Vec<f64> = x.iter().copied().filter(|v| !v.is_nan()).collect();
        let s = sorted(&x);
        if s.is_empty() {
            return None;
        }
        let (q1, median, q3) = (
            quantile_sorted(&s, 0.25),
            quantile_sorted(&s, 0.5),
            quantile_sorted(&s, 0.75),
        );
        let iqr = q3 - q1;
        let (lo, hi) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
        let inside = || s.iter().copied().filter(|v| (lo..=hi).contains(v));
        let (mean, std_dev) = mean_std(&x);
        let std_dev = (x.len() > 1).then_some(std_dev);
        Some(Self {
            samples: s.len(),
            mean,
            std_dev,
            median,
            q1,
            q3,
            whisker_low: inside().fold(f64::INFINITY, f64::min),
            whisker_high: inside().fold(f64::NEG_INFINITY, f64::max),
            outliers: s.iter().filter(|v| !(lo..=hi).contains(*v)).count(),
            mean_std_error: batch_error(&x, BATCHES, |b| mean_std(b).0),
            median_std_error: batch_error(&x, BATCHES, |b| quantile_sorted(&sorted(b), 0.5)),
        })
    }
}

impl BoxStats {
    /// Tukey's fences, 1.5 interquartile ranges beyond the quartiles: samples outside them
    /// are the outliers.
    pub fn fences(&self) -> (f64, f64) {
        let iqr = self.q3 - self.q1;
        (self.q1 - 1.5 * iqr, self.q3 + 1.5 * iqr)
    }

    /// The samples of `x` (those these statistics are of) outside the fences, in order.
    pub fn outliers_of(&self, x: &[f64]) -> Vec<f64> {
        let (lo, hi) = self.fences();
        x.iter()
            .copied()
            .filter(|v| !v.is_nan() && !(lo..=hi).contains(v))
            .collect()
    }
}

/// The trailing moving average over `window` samples: element `k` is the mean of samples
/// `k + 1 - window ..= k` (fewer at the start).
pub fn moving_average(x: &[f64], window: usize) -> Vec<f64> {
    let window = window.max(1);
    let mut out = Vec::with_capacity(x.len());
    let mut sum = 0.0;
    for (k, v) in x.iter().enumerate() {
        sum += v;
        if k >= window {
            sum -= x[k - window];
        }
        out.push(sum / (k + 1).min(window) as f64);
    }
    out
}

/// The paper's discrepancy of two medians, `|a - b| / |b|` (b the reference).
pub fn relative_discrepancy(a: f64, reference: f64) -> f64 {
    (a - reference).abs() / reference.abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::Rng;

    /// Batch means of a series whose batches have means 1 and 3 alternately: the standard
    /// error is sqrt(var / B) with the sample variance of the batch means.
    #[test]
    fn batch_error_of_a_known_series() {
        let values: Vec<f64> = (0..40)
            .map(|k| if (k / 4) % 2 == 0 { 1.0 } else { 3.0 })
            .collect();
        assert!((mean_std(&values).0 - 2.0).abs() < 1e-15);
        let se = batch_error(&values, 10, |b| mean_std(b).0).expect("enough samples");
        let var: f64 = 10.0 / 9.0; // ten batch means of +-1 about the mean
        assert!((se - (var / 10.0).sqrt()).abs() < 1e-15);
    }

    /// A standard normal sample (Box-Muller).
    fn normal(rng: &mut Rng) -> f64 {
        let (u, v) = (1.0 - rng.uniform(), rng.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    #[test]
    fn boxplot_of_a_known_sample() {
        // 1..=9 and one far value: type-7 quartiles of 1..=10 with 10 replaced by 100 are
        // 3.25 and 7.75 (h = 9 q); the IQR 4.5 puts the upper fence at 14.5, so 100 is the one
        // outlier and the upper whisker is 9.
        let mut x: Vec<f64> = (1..=9).map(f64::from).collect();
        x.push(100.0);
        let b = BoxStats::of(&x).unwrap();
        assert_eq!((b.q1, b.median, b.q3), (3.25, 5.5, 7.75));
        assert_eq!((b.whisker_low, b.whisker_high, b.outliers), (1.0, 9.0, 1));
        assert_eq!(b.mean, 14.5);
        assert!(
            b.mean_std_error.is_none(),
            "10 samples are too few for batches"
        );
        // The fences are 3.25 - 6.75 and 7.75 + 6.75.
        assert_eq!(b.fences(), (-3.5, 14.5));
        assert_eq!(b.outliers_of(&x), [100.0]);
    }

    #[test]
    fn moving_average_is_trailing() {
        let m = moving_average(&[1.0, 2.0, 3.0, 4.0, 5.0], 2);
        assert_eq!(m, vec![1.0, 1.5, 2.5, 3.5, 4.5]);
        assert_eq!(moving_average(&[2.0; 60], 50), vec![2.0; 60]);
    }

    #[test]
    fn batch_means_error_of_correlated_series() {
        // AR(1) x_k = rho x_(k-1) + e_k with unit-variance noise: the variance of the mean of n
        // samples tends to (1 / (1 - rho)^2) / n. Over 400 independent series the batch-means
        // error estimate must match it on average within the estimate's own scatter (16% per
        // series, so about 1% over 400, plus the O(tau/len) bias of batches of 1000 samples
        // against a correlation time of 19: a 10% band).
        let (rho, n) = (0.9_f64, 20_000);
        let exact = (1.0 / (1.0 - rho).powi(2) / n as f64).sqrt();
        let mut rng = Rng::new(11);
        let mut ratio = 0.0;
        for _ in 0..400 {
            let mut v = 0.0;
            let x: Vec<f64> = (0..n)
                .map(|_| {
                    v = rho * v + normal(&mut rng);
                    v
                })
                .collect();
            ratio += BoxStats::of(&x).unwrap().mean_std_error.unwrap() / exact;
        }
        ratio /= 400.0;
        assert!((ratio - 1.0).abs() < 0.1, "batch error / exact = {ratio}");
    }

    #[test]
    fn median_error_of_independent_normals() {
        // The median of n independent normals has standard error sqrt(pi / 2) / sqrt(n) in the
        // large-n limit; with batches of 250 the batch medians scatter by that law. Averaged over
        // 200 series, within 10% (the estimate's scatter is 16% per series, 1.1% averaged).
        let n = 5000;
        let exact = (std::f64::consts::FRAC_PI_2 / n as f64).sqrt();
        let mut rng = Rng::new(5);
        let mut ratio = 0.0;
        for _ in 0..200 {
            let x: Vec<f64> = (0..n).map(|_| normal(&mut rng)).collect();
            ratio += BoxStats::of(&x).unwrap().median_std_error.unwrap() / exact;
        }
        ratio /= 200.0;
        assert!((ratio - 1.0).abs() < 0.1, "median error / exact = {ratio}");
    }
}
