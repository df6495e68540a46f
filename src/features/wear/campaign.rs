//! A wear campaign (`[wear_campaign]`): the run cut into intervals, after each of which the
//! worn walls' vertices move by the interval's wear depth times an acceleration factor
//! ([`super::profile`]), the next interval going on from the current particle state with the
//! new geometry (`crate::run::campaign` runs it).

/// What `[wear_campaign]` asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignSpec {
    pub intervals: u32,
    /// Each interval's length, s.
    pub interval: f64,
    /// The factor on the wear depth that the geometry takes.
    pub acceleration: f64,
    /// When the first interval's wear starts counting, s (the run before is a lead-in).
    pub from: f64,
}

impl CampaignSpec {
    /// The end of interval `k - 1` (the start of interval `k`): `from + k T`.
    pub fn end(&self, k: u32) -> f64 {
        self.from + k as f64 * self.interval
    }

    /// Interval `k`'s window of wear, `(from + k T, from + (k + 1) T]`.
    pub fn window(&self, k: u32) -> (f64, f64) {
        (self.end(k), self.end(k + 1))
    }

    /// The wear time interval `k`'s end stands for: its simulated time of wear times the
    /// acceleration, s.
    pub fn campaign_time(&self, k: u32) -> f64 {
        (k + 1) as f64 * self.interval * self.acceleration
    }
}
