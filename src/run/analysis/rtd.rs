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
    let [times] = read_columns(path, ["residence_time"])?;
    Ok(times)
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
    /// The distribution with those still inside counted as censored ([`censored`]), while
    /// any remain and some have left.
    pub censored: Option<Censored>,
}

/// The outflow of `dir/flow.csv`, `None` without one (or without a row inserting a sphere).
pub fn outflow(dir: &Path) -> Result<Option<Outflow>, AnalysisError> {
    let Some(rows) = flow_rows(&dir.join("flow.csv"))? else {
        return Ok(None);
    };
    let first = rows.iter().find(|r| r.inserted > 0.0).map(|r| r.t);
    Ok(rows.last().filter(|r| r.inserted > 0.0).map(|r| Outflow {
        inserted: r.inserted as u64,
        removed: r.removed as u64,
        in_system: r.in_system as u64,
        first_entry: first.unwrap_or(f64::NAN),
        end: r.t,
        censored: None,
    }))
}

/// One row of `flow.csv`, the factories' insertions and the outlets' removals summed.
struct FlowRow {
    t: f64,
    inserted: f64,
    removed: f64,
    in_system: f64,
}

/// The rows of the `flow.csv` at `path` (read as [`super::series::Series::read_csv`] reads
/// it), `None` without the file.
fn flow_rows(path: &Path) -> Result<Option<Vec<FlowRow>>, AnalysisError> {
    if !path.exists() {
        return Ok(None);
    }
    let series = super::series::Series::read_csv(path)?;
    let rows = series.time().len();
    let sum = |prefix: &str| -> Vec<f64> {
        let mut total = vec![0.0; rows];
        let named = series.names.iter().zip(&series.columns);
        for (_, column) in named.filter(|(n, _)| n.starts_with(prefix)) {
            total.iter_mut().zip(column).for_each(|(s, v)| *s += v);
        }
        total
    };
    let (inserted, removed) = (sum("inserted_"), sum("removed_"));
    let in_system = series
        .column("in_system")
        .map_or(vec![0.0; rows], <[f64]>::to_vec);
    let t = series.time();
    Ok(Some(
        (0..rows)
            .map(|k| FlowRow {
                t: t[k],
                inserted: inserted[k],
                removed: removed[k],
                in_system: in_system[k],
            })
            .collect(),
    ))
}

/// The residence-time distribution with the spheres still inside counted as censored: the
/// Kaplan-Meier product-limit estimate (Kaplan & Meier 1958, *J. Am. Stat. Assoc.* 53: 457-481)
/// of the survival `S(t) = 1 - F(t)`, the share of the feed still inside after a time `t` in
/// it, `S(t) = prod_{t_i <= t} (1 - d_i / n_i)` over the distinct residence times `t_i` of the
/// spheres that left (`d_i` of them at `t_i`, `n_i` at risk: those that left at `t_i` or later
/// or have been inside at least `t_i`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Censored {
    /// Spheres that left, and those still inside (censored at their time inside so far).
    pub events: usize,
    pub censored: usize,
    /// The longest residence time that left, s: the estimate holds up to it.
    pub horizon: f64,
    /// The time by which half the feed has left, s, when `S` falls to 0.5 by `horizon`.
    pub median: Option<f64>,
    /// The mean residence time restricted to `horizon`, `int_0^horizon S dt`, s: a lower bound
    /// of the mean while `S(horizon) > 0`.
    pub restricted_mean: f64,
    /// `S` just after `horizon`.
    pub surviving: f64,
}

/// The steps `(t_i, S(t_i))` of a Kaplan-Meier estimate.
pub type Steps = Vec<(f64, f64)>;

/// The Kaplan-Meier estimate from the residence times `events` of the spheres that left and
/// the times inside so far `censored` of those still inside, with its steps `(t_i, S(t_i))`;
/// `None` without any event.
pub fn kaplan_meier(events: &[f64], censored: &[f64]) -> Option<(Censored, Steps)> {
    let mut times: Vec<f64> = events.to_vec();
    times.sort_by(f64::total_cmp);
    let mut lasting: Vec<f64> = censored.to_vec();
    lasting.sort_by(f64::total_cmp);
    let horizon = *times.last()?;
    let (mut steps, mut s, mut area, mut before) = (Vec::new(), 1.0, 0.0, 0.0);
    let mut i = 0;
    while i < times.len() {
        let t = times[i];
        let d = times[i..].iter().take_while(|&&x| x == t).count();
        // At risk at t: the events at t or later and the censored times at t or later (a
        // sphere inside for exactly t had not left before t).
        let at_risk = (times.len() - i) + lasting.len() - lasting.partition_point(|&c| c < t);
        area += s * (t - before);
        s *= 1.0 - d as f64 / at_risk as f64;
        steps.push((t, s));
        before = t;
        i += d;
    }
    let median = steps.iter().find(|&&(_, v)| v <= 0.5).map(|&(t, _)| t);
    let summary = Censored {
        events: times.len(),
        censored: lasting.len(),
        horizon,
        median,
        restricted_mean: area,
        surviving: s,
    };
    Some((summary, steps))
}

/// The censored distribution of run `dir`: the residence times of `residence.csv`, and the times
/// inside of the spheres still in the drum at the last row of `flow.csv` (each entered at the
/// first row counting it, the initial bed at 0; those that left are matched to the entries at
/// or after their own entry time). `None` without both files or without anyone inside.
pub fn censored(dir: &Path) -> Result<Option<(Censored, Steps)>, AnalysisError> {
    let (flow, residence) = (dir.join("flow.csv"), dir.join("residence.csv"));
    if !flow.exists() || !residence.exists() {
        return Ok(None);
    }
    let rows = flow_rows(&flow)?.unwrap_or_default();
    let Some(end) = rows.last().map(|r| r.t) else {
        return Ok(None);
    };
    let mut entries = Vec::new();
    let mut counted = 0.0;
    for (k, r) in rows.iter().enumerate() {
        if k == 0 {
            // The initial bed: inside at the first row and not inserted.
            let bed = (r.in_system - r.inserted).max(0.0) as usize;
            entries.extend(std::iter::repeat_n(0.0, bed));
        }
        let new = (r.inserted - counted).max(0.0) as usize;
        entries.extend(std::iter::repeat_n(r.t, new));
        counted = r.inserted.max(counted);
    }
    let [mut left, times] = read_columns(&residence, ["entry_time", "residence_time"])?;
    left.sort_by(f64::total_cmp);
    let mut taken = vec![false; entries.len()];
    let mut from = 0;
    for e in left {
        // The first entry row at or after the sphere's own entry (entries are in time order).
        while from < entries.len() && (taken[from] || entries[from] < e - 1e-9 * end.max(1.0)) {
            from += 1;
        }
        if from < entries.len() {
            taken[from] = true;
        }
    }
    let inside: Vec<f64> = entries
        .iter()
        .zip(&taken)
        .filter(|(_, t)| !**t)
        .map(|(&e, _)| end - e)
        .collect();
    if inside.is_empty() {
        return Ok(None);
    }
    Ok(kaplan_meier(&times, &inside))
}

/// The columns `names` of the CSV file `path` (which may hold other columns of text), every
/// row a number in each, read in one pass.
fn read_columns<const N: usize>(
    path: &Path,
    names: [&str; N],
) -> Result<[Vec<f64>; N], AnalysisError> {
    let text = std::fs::read_to_string(path).map_err(|e| AnalysisError::io(path, e))?;
    let mut lines = text.lines().enumerate();
    let header: Vec<&str> = lines.next().map_or(vec![], |(_, h)| h.split(',').collect());
    let mut at = [0; N];
    for (slot, name) in at.iter_mut().zip(names) {
        *slot = header
            .iter()
            .position(|c| *c == name)
            .ok_or_else(|| AnalysisError::Format {
                file: path.to_path_buf(),
                line: 1,
                problem: format!(
                    "no {name} column: not a {} of tumble run",
                    path.file_name().map_or("".into(), |f| f.to_string_lossy())
                ),
            })?;
    }
    let mut out: [Vec<f64>; N] = std::array::from_fn(|_| Vec::new());
    for (i, l) in lines.filter(|(_, l)| !l.trim().is_empty()) {
        let values: Vec<&str> = l.split(',').collect();
        for ((column, &c), name) in out.iter_mut().zip(&at).zip(names) {
            let v = values.get(c).and_then(|v| v.trim().parse::<f64>().ok());
            let v = v
                .filter(|v| v.is_finite())
                .ok_or_else(|| AnalysisError::Format {
                    file: path.to_path_buf(),
                    line: i + 1,
                    problem: format!("the {name} is missing or not a number"),
                })?;
            column.push(v);
        }
    }
    Ok(out)
}

/// `dir/rtd-censored.csv`: the Kaplan-Meier steps.
pub fn write_censored_csv(dir: &Path, steps: &[(f64, f64)]) -> Result<(), AnalysisError> {
    use std::fmt::Write;
    let mut s = String::from("t_s,S,F\n");
    for (t, v) in steps {
        let _ = writeln!(s, "{t:e},{v:e},{:e}", 1.0 - v);
    }
    let path = dir.join("rtd-censored.csv");
    crate::base::files::write_atomic(&path, s.as_bytes()).map_err(|e| AnalysisError::io(&path, e))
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
    fn the_product_limit_estimate_of_a_worked_example() {
        // Left at 3, 5, 6, 6 and 8; still inside after 4, 6 and 9. At risk: all 8 at 3; 6 at 5
        // (the 4 censored before); 5 at 6 (6, 6, 8 and the censored 6 and 9: inside for 6 it
        // had not left before 6); 2 at 8 (8 and 9). S = 7/8, * 5/6, * 3/5, * 1/2.
        let (c, steps) = kaplan_meier(&[3.0, 5.0, 6.0, 6.0, 8.0], &[4.0, 6.0, 9.0]).unwrap();
        let s = [
            7.0 / 8.0,
            7.0 / 8.0 * 5.0 / 6.0,
            7.0 / 8.0 * 5.0 / 6.0 * 3.0 / 5.0,
        ];
        let at8 = s[2] * 0.5;
        let expected = [(3.0, s[0]), (5.0, s[1]), (6.0, s[2]), (8.0, at8)];
        for ((t, v), (te, ve)) in steps.iter().zip(expected) {
            assert_eq!(*t, te);
            assert!((v - ve).abs() < 1e-15, "S({t}) = {v}, expected {ve}");
        }
        assert_eq!((c.events, c.censored, c.horizon), (5, 3, 8.0));
        assert_eq!(c.median, Some(6.0));
        // int_0^8 S dt: 3 * 1 + 2 * s0 + 1 * s1 + 2 * s2.
        let mean = 3.0 + 2.0 * s[0] + s[1] + 2.0 * s[2];
        assert!((c.restricted_mean - mean).abs() < 1e-14);
        assert!((c.surviving - at8).abs() < 1e-15);
        // Nobody censored: S falls to 0 at the last time and the restricted mean is the mean.
        let (c, _) = kaplan_meier(&[1.0, 2.0, 3.0, 4.0], &[]).unwrap();
        assert_eq!((c.surviving, c.restricted_mean), (0.0, 2.5));
        assert!(kaplan_meier(&[], &[1.0]).is_none());
    }

    #[test]
    fn the_spheres_still_inside_are_censored_at_their_time_inside() {
        // A bed of 2 at t = 0, 3 inserted by 1 s and 1 more by 2 s; at 4 s one of the bed (entry
        // 0, residence 3.5) and one inserted at 1 s (residence 2) have left: inside for 4, 3, 3
        // and 2 s are the other four.
        let dir = std::env::temp_dir().join(format!("tumble-censored-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("flow.csv"),
            "t,inserted_a,removed_out,in_system\n0,0,0,2\n1,3,0,5\n2,4,0,6\n4,4,2,4\n",
        )
        .unwrap();
        std::fs::write(
            dir.join("residence.csv"),
            "id,tag,material,radius,outlet,entry_time,exit_time,residence_time\n\
             0,0,0,1e-3,out,0,3.5,3.5\n3,0,0,1e-3,out,0.99,2.99,2\n",
        )
        .unwrap();
        let (c, steps) = censored(&dir).unwrap().unwrap();
        // At 2 s: all 6 at risk (inside 4, 3, 3, 2 count at 2); at 3.5: the event and the one
        // inside 4 s.
        assert_eq!((c.events, c.censored), (2, 4));
        assert_eq!(steps, vec![(2.0, 5.0 / 6.0), (3.5, 5.0 / 6.0 * 0.5)]);
        std::fs::remove_dir_all(&dir).unwrap();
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
