//! The residence-time distribution of a run with outlets, from its `residence.csv`
//! (`crate::features::flow`): moments, and the density `E(t)` and cumulative `F(t)` of the times
//! (Levenspiel, *Chemical Reaction Engineering*, 3rd ed., chapter 11: `E(t) dt` is the share of
//! the outflow whose residence time lies in `[t, t + dt]`, `F(t) = int_0^t E`).

use super::AnalysisError;
use std::path::Path;

/// Moments and histogram of the residence times.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rtd {
    /// Spheres that left.
    pub count: usize,
    /// Mean residence time, s.
    pub mean: f64,
    /// Variance (n - 1 in the denominator), s^2.
    pub variance: f64,
    pub min: f64,
    pub max: f64,
    /// Histogram bins `(t_start, t_end, E, F at t_end)`, E in 1/s.
    pub curve: Vec<(f64, f64, f64, f64)>,
}

/// The residence times in `path` (`residence.csv`), or an error naming the file and line.
pub fn read_times(path: &Path) -> Result<Vec<f64>, AnalysisError> {
    let text = std::fs::read_to_string(path).map_err(|e| AnalysisError::io(path, e))?;
    let mut lines = text.lines().enumerate();
    let column = lines
        .next()
        .and_then(|(_, h)| h.split(',').position(|c| c == "residence_time"))
        .ok_or_else(|| AnalysisError::Format {
            file: path.to_path_buf(),
            line: 1,
            problem: "no residence_time column: not a residence.csv of tumble run".into(),
        })?;
    lines
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            l.split(',')
                .nth(column)
                .and_then(|v| v.trim().parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| AnalysisError::Format {
                    file: path.to_path_buf(),
                    line: i + 1,
                    problem: "the residence_time is missing or not a number".into(),
                })
        })
        .collect()
}

/// The distribution of the residence times in `path`; `None` when fewer than two spheres
/// left (no variance to give).
pub fn analyse(path: &Path) -> Result<Option<Rtd>, AnalysisError> {
    Ok(of(&read_times(path)?))
}

/// The distribution of `times`; `None` for fewer than two.
pub fn of(times: &[f64]) -> Option<Rtd> {
    let n = times.len();
    if n < 2 {
        return None;
    }
    let mean = times.iter().sum::<f64>() / n as f64;
    let variance = times.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let min = times.iter().copied().fold(f64::INFINITY, f64::min);
    let max = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // Bins: the square-root rule, at most 50, over [min, max] (one bin when all are equal).
    let bins = ((n as f64).sqrt().ceil() as usize).clamp(1, 50);
    let width = if max > min {
        (max - min) / bins as f64
    } else {
        1.0
    };
    let mut counts = vec![0usize; bins];
    for &t in times {
        let k = (((t - min) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let mut cumulative = 0usize;
    let curve = counts
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            cumulative += c;
            let a = min + k as f64 * width;
            (
                a,
                a + width,
                c as f64 / (n as f64 * width),
                cumulative as f64 / n as f64,
            )
        })
        .collect();
    Some(Rtd {
        count: n,
        mean,
        variance,
        min,
        max,
        curve,
    })
}

/// `dir/rtd.csv`: the histogram.
pub fn write_csv(dir: &Path, rtd: &Rtd) -> Result<(), AnalysisError> {
    use std::fmt::Write;
    let mut s = String::from("t_start_s,t_end_s,E_per_s,F\n");
    for (a, b, e, f) in &rtd.curve {
        let _ = writeln!(s, "{a:e},{b:e},{e:e},{f:e}");
    }
    let path = dir.join("rtd.csv");
    crate::base::files::write_atomic(&path, s.as_bytes()).map_err(|e| AnalysisError::io(&path, e))
}

/// How far a run's outflow got: from the last row of its `flow.csv`, the spheres inserted and
/// removed, those still in the drum, and when the first entered and the row was written. The
/// residence times of those still inside are cut off (censored) at their time in the drum so
/// far: while any remain, the distribution of those that left is of the early leavers only.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outflow {
    pub inserted: u64,
    pub removed: u64,
    pub in_system: u64,
    /// The first row with a sphere inserted, and the last row, s.
    pub first_entry: f64,
    pub end: f64,
}

/// The outflow of `dir/flow.csv`, `None` without one (or without a row inserting a sphere).
pub fn outflow(dir: &Path) -> Result<Option<Outflow>, AnalysisError> {
    let path = dir.join("flow.csv");
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(AnalysisError::io(&path, e)),
    };
    let mut lines = text.lines();
    let Some(header) = lines.next() else {
        return Ok(None);
    };
    let names: Vec<&str> = header.split(',').collect();
    let bad = |line: usize| AnalysisError::Format {
        file: path.clone(),
        line,
        problem: "a value is not a number".into(),
    };
    let (mut first, mut last) = (None, None);
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let values: Vec<f64> = line
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad(k + 2))?;
        let sum = |prefix: &str| -> f64 {
            names
                .iter()
                .zip(&values)
                .filter(|(n, _)| n.starts_with(prefix))
                .map(|(_, v)| v)
                .sum()
        };
        let at = |name: &str| names.iter().position(|n| *n == name).map(|i| values[i]);
        let (t, inserted) = (at("t").unwrap_or(f64::NAN), sum("inserted_"));
        if first.is_none() && inserted > 0.0 {
            first = Some(t);
        }
        last = Some(Outflow {
            inserted: inserted as u64,
            removed: sum("removed_") as u64,
            in_system: at("in_system").unwrap_or(0.0) as u64,
            first_entry: first.unwrap_or(f64::NAN),
            end: t,
        });
    }
    Ok(last.filter(|o| o.inserted > 0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_and_histogram_of_known_times() {
        // 1, 2, 3, 4: mean 2.5, sample variance 5/3; two bins of width 1.5.
        let r = of(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(r.mean, 2.5);
        assert!((r.variance - 5.0 / 3.0).abs() < 1e-15);
        assert_eq!(r.curve.len(), 2);
        // Each bin holds two of four over 1.5 s: E = 0.5 / 1.5; E integrates to 1.
        assert!((r.curve[0].2 - 1.0 / 3.0).abs() < 1e-15);
        let area: f64 = r.curve.iter().map(|(a, b, e, _)| (b - a) * e).sum();
        assert!((area - 1.0).abs() < 1e-12);
        assert_eq!(r.curve[1].3, 1.0);
        assert!(of(&[1.0]).is_none());
    }

    #[test]
    fn the_outflow_is_read_from_the_last_row_of_flow_csv() {
        let dir = std::env::temp_dir().join(format!("tumble-outflow-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("flow.csv"),
            "t,inserted_a,inserted_b,mass_kg_a,removed_out,in_system\n\
             0.5,0,0,0,0,0\n1.0,3,1,0.1,0,4\n16.0,900,704,2.0,26,1578\n",
        )
        .unwrap();
        let o = outflow(&dir).unwrap().unwrap();
        assert_eq!((o.inserted, o.removed, o.in_system), (1604, 26, 1578));
        assert_eq!((o.first_entry, o.end), (1.0, 16.0));
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(outflow(&dir).unwrap(), None);
    }
}
