//! When a run writes its checkpoints (`[output] checkpoint_every`): every so many steps, every
//! so much wall-clock time, automatically (the default), or never.
//!
//! The cadence decides only *when* a checkpoint is written, never what a step computes: a
//! checkpoint reads the state and leaves it as it was, so a run's outputs are the same bytes
//! whatever its checkpoints' steps (`tests/checkpoint.rs`).

/// `[output] checkpoint_every`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cadence {
    /// None (`checkpoint_every = 0`).
    Off,
    /// Every this many steps (`checkpoint_every = 100000`).
    Steps(u64),
    /// Every this many seconds of wall-clock time (`checkpoint_every = "10 min"`).
    Wall(f64),
    /// The default (`checkpoint_every` absent or `"auto"`): a tenth of the run's expected
    /// wall-clock time apart, within [`Cadence::AUTO_MIN`] and [`Cadence::AUTO_MAX`], and only
    /// while the checkpoints written, with one more costing as much as the last, have taken at
    /// most [`Cadence::MAX_COST`] of the time run (so from the second checkpoint on; the
    /// first's cost is not known before it is written).
    Auto,
}

impl Cadence {
    /// The automatic cadence's shortest interval, s: a run killed before it has lost at most
    /// this much, which is quicker to run again than to checkpoint.
    pub const AUTO_MIN: f64 = 10.0;
    /// The automatic cadence's longest interval, s: what a kill -9 of a long run loses at most.
    pub const AUTO_MAX: f64 = 600.0;
    /// The automatic cadence's share of the run's expected wall-clock time.
    pub const AUTO_FRACTION: f64 = 0.1;
    /// The largest share of the run's time the automatic checkpoints take.
    pub const MAX_COST: f64 = 0.01;

    /// Reads a `checkpoint_every` text: `"auto"`, or a wall-clock interval, a positive number
    /// with a unit of `s`, `min` or `h` (`"30 s"`, `"10 min"`, `"1.5h"`), or a whole number of
    /// steps (`"0"`: none).
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        if t.eq_ignore_ascii_case("auto") {
            return Ok(Self::Auto);
        }
        if let Ok(steps) = t.parse::<u64>() {
            return Ok(Self::steps(steps));
        }
        // The unit is the trailing letters ("1e3 s": the number may hold an exponent).
        let number = t.trim_end_matches(|c: char| c.is_ascii_alphabetic());
        let (number, unit) = (number.trim(), &t[number.len()..]);
        let scale = match unit {
            "s" => 1.0,
            "min" => 60.0,
            "h" => 3600.0,
            _ => return Err(format!("\"{text}\" has no unit of s, min or h")),
        };
        match number.parse::<f64>() {
            Ok(x) if x.is_finite() && x > 0.0 => Ok(Self::Wall(x * scale)),
            _ => Err(format!(
                "\"{text}\" is not a positive number of {unit} before its unit"
            )),
        }
    }

    /// `Steps(n)`, or `Off` for 0.
    pub fn steps(n: u64) -> Self {
        match n {
            0 => Self::Off,
            n => Self::Steps(n),
        }
    }

    /// What the cadence is, in words (for `tumble check`).
    pub fn describe(&self) -> String {
        match self {
            Self::Off => "none (checkpoint_every = 0)".into(),
            Self::Steps(n) => format!("every {n} steps"),
            Self::Wall(s) => format!("every {} of wall-clock time", seconds_text(*s)),
            Self::Auto => format!(
                "automatic: a tenth of the run's expected time apart, {} to {}",
                seconds_text(Self::AUTO_MIN),
                seconds_text(Self::AUTO_MAX)
            ),
        }
    }
}

/// `s` seconds as "10 s", "10 min" or "1.5 h".
fn seconds_text(s: f64) -> String {
    match s {
        s if s >= 3600.0 => format!("{} h", s / 3600.0),
        s if s >= 60.0 => format!("{} min", s / 60.0),
        s => format!("{s} s"),
    }
}

/// Decides, step by step, whether a checkpoint is due, and keeps what they cost.
#[derive(Clone, Debug)]
pub struct CheckpointClock {
    cadence: Cadence,
    /// The run's wall-clock seconds when the last checkpoint was written (or when it started).
    last: f64,
    /// Seconds the last checkpoint took.
    cost: f64,
    /// Checkpoints written.
    pub written: u64,
    /// Seconds spent writing them.
    pub seconds: f64,
}

impl CheckpointClock {
    pub fn new(cadence: Cadence) -> Self {
        Self {
            cadence,
            last: 0.0,
            cost: 0.0,
            written: 0,
            seconds: 0.0,
        }
    }

    /// The wall-clock interval, s, of a run that has done `done` steps in `elapsed` seconds and
    /// has `left` to do; `None` for a cadence in steps or none.
    pub fn interval(&self, elapsed: f64, done: u64, left: u64) -> Option<f64> {
        match self.cadence {
            Cadence::Off | Cadence::Steps(_) => None,
            Cadence::Wall(s) => Some(s),
            Cadence::Auto => {
                let expected = match done {
                    0 => 0.0,
                    d => elapsed * (d + left) as f64 / d as f64,
                };
                let share =
                    (Cadence::AUTO_FRACTION * expected).clamp(Cadence::AUTO_MIN, Cadence::AUTO_MAX);
                // The time by which one more checkpoint keeps them at MAX_COST of the run.
                let budget = (self.seconds + self.cost) / Cadence::MAX_COST;
                Some(share.max(budget - self.last))
            }
        }
    }

    /// Whether the end of `step` writes a checkpoint, `elapsed` seconds into a run that has
    /// done `done` steps and has `left` to do.
    pub fn due(&self, step: u64, elapsed: f64, done: u64, left: u64) -> bool {
        match self.cadence {
            Cadence::Off => false,
            Cadence::Steps(n) => step.is_multiple_of(n),
            _ => self
                .interval(elapsed, done, left)
                .is_some_and(|i| elapsed - self.last >= i),
        }
    }

    /// A checkpoint was written, from `started` to `finished` seconds into the run.
    pub fn wrote(&mut self, started: f64, finished: f64) {
        self.last = finished;
        self.cost = finished - started;
        self.written += 1;
        self.seconds += self.cost;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texts_read_as_their_cadence() {
        for (text, cadence) in [
            ("auto", Cadence::Auto),
            ("AUTO", Cadence::Auto),
            ("0", Cadence::Off),
            ("250000", Cadence::Steps(250_000)),
            ("30 s", Cadence::Wall(30.0)),
            ("10 min", Cadence::Wall(600.0)),
            ("1.5h", Cadence::Wall(5400.0)),
            (" 0.25 s ", Cadence::Wall(0.25)),
            ("1e3 s", Cadence::Wall(1000.0)),
        ] {
            assert_eq!(Cadence::parse(text), Ok(cadence), "{text:?}");
        }
        for bad in [
            "",
            "ten min",
            "10 minutes",
            "10 m in",
            "1 e s",
            "-5 s",
            "0 s",
            "inf s",
            "5 d",
            "s",
        ] {
            assert!(Cadence::parse(bad).is_err(), "{bad:?} was accepted");
        }
    }

    /// A run of `steps` steps taking `step_seconds` each and `write` seconds per checkpoint:
    /// the wall-clock times of its checkpoints.
    fn timeline(cadence: Cadence, steps: u64, step_seconds: f64, write: f64) -> Vec<f64> {
        let mut clock = CheckpointClock::new(cadence);
        let (mut now, mut times) = (0.0, Vec::new());
        for step in 1..=steps {
            now += step_seconds;
            if clock.due(step, now, step, steps - step) {
                clock.wrote(now, now + write);
                now += write;
                times.push(now);
            }
        }
        times
    }

    /// The largest wall-clock time between checkpoints (and from the start to the first): what
    /// a kill -9 at the worst moment loses.
    fn largest_gap(times: &[f64]) -> f64 {
        let mut last = 0.0;
        let mut gap: f64 = 0.0;
        for &t in times {
            gap = gap.max(t - last);
            last = t;
        }
        gap
    }

    #[test]
    fn a_paper_case_checkpoints_every_ten_minutes() {
        // 12 million steps at 1 ms each: 3.3 h, a tenth of which is over the 10 min cap. The
        // gap is the interval plus at most one step and one write.
        let times = timeline(Cadence::Auto, 12_000_000, 1e-3, 0.05);
        let gap = largest_gap(&times);
        assert!(
            gap <= Cadence::AUTO_MAX + 1e-3 + 0.05 + 1e-6,
            "largest gap {gap} s"
        );
        assert!(gap >= Cadence::AUTO_MAX, "largest gap {gap} s");
        assert_eq!(times.len(), 19, "{times:?}"); // 12000 s / 600 s, less the run's end
    }

    #[test]
    fn a_two_minute_run_checkpoints_at_tenths_of_it() {
        // 120 s: every 12 s, the first after 12 s.
        let times = timeline(Cadence::Auto, 120_000, 1e-3, 1e-3);
        assert!((times[0] - 12.0).abs() < 2e-3, "{:?}", &times[..3]);
        assert_eq!(times.len(), 9, "{times:?}");
        assert!(largest_gap(&times) <= 12.0 + 3e-3);
    }

    #[test]
    fn a_short_run_checkpoints_at_most_every_ten_seconds() {
        // The quickstart: 18 s. A tenth is 1.8 s, below the shortest interval: at 10 s only.
        let times = timeline(Cadence::Auto, 60_000, 18.0 / 60_000.0, 1e-3);
        assert_eq!(times.len(), 1, "{times:?}");
        assert!((times[0] - 10.0).abs() < 2e-3, "{times:?}");
        // 5 s: none.
        assert!(timeline(Cadence::Auto, 5000, 1e-3, 1e-3).is_empty());
    }

    #[test]
    fn automatic_checkpoints_take_at_most_a_hundredth_of_the_run() {
        // A state so large that a checkpoint takes 30 s: after the first (at 600 s), the next
        // wait until the writes are 1% of the time run (6000 s, 9000 s).
        let (steps, step_seconds, write) = (100_000, 0.1, 30.0);
        let times = timeline(Cadence::Auto, steps, step_seconds, write);
        let total = steps as f64 * step_seconds + write * times.len() as f64;
        let share = write * times.len() as f64 / total;
        assert!(share <= Cadence::MAX_COST, "{share}");
        assert_eq!(times.len(), 3, "{times:?}");
    }

    #[test]
    fn a_wall_clock_cadence_is_kept_whatever_the_run() {
        let times = timeline(Cadence::Wall(1.0), 10_500, 1e-3, 0.0);
        assert_eq!(times.len(), 10, "{times:?}");
        assert!(largest_gap(&times) <= 1.0 + 1e-3 + 1e-9);
    }

    #[test]
    fn a_cadence_in_steps_ignores_the_clock() {
        let mut clock = CheckpointClock::new(Cadence::Steps(1000));
        assert!(clock.due(2000, 1e6, 2000, 0));
        assert!(!clock.due(2001, 1e6, 2001, 0));
        clock.wrote(0.0, 1e6);
        assert!(clock.due(3000, 0.0, 3000, 0));
        assert!(!CheckpointClock::new(Cadence::Off).due(1000, 1e9, 1000, 0));
    }
}
