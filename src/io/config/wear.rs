//! `[model] wear` and `[wear_campaign]`: the wear parts a case selects, and its campaign
//! (`crate::features::wear`; the liner loads build the parts' laws for their walls).

use super::KeySeg;
use super::problems::Problems;
use super::schema::CaseFile;
use crate::features::wear::campaign::CampaignSpec;

/// The wear parts `[model] wear` selects (indices into [`crate::features::wear::INFOS`]).
pub(super) fn wear_parts(pr: &mut Problems, model: &super::schema::ModelSection) -> Vec<usize> {
    let Some(names) = &model.wear else {
        return Vec::new();
    };
    let known = || {
        crate::features::wear::INFOS
            .iter()
            .map(|i| format!("\"{}\"", i.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut parts = Vec::new();
    for name in names.list() {
        match crate::features::wear::INFOS
            .iter()
            .position(|i| i.name == name)
        {
            Some(k) if parts.contains(&k) => pr.fix(
                k!["model", "wear"],
                format!("wear part \"{name}\" is named twice"),
                "name each wear part once",
            ),
            Some(k) => parts.push(k),
            None if name == "none" => {}
            None => pr.fix(
                k!["model", "wear"],
                format!("wear = \"{name}\" is not a registered wear part"),
                format!("use one or more of {} (a list for several)", known()),
            ),
        }
    }
    parts
}

/// The wear campaign the case asks for, if any: it needs wear (`wear`: `[model] wear` selects
/// parts), and the run's duration must be its end. The liner loads check their walls and
/// windows for it (`crate::features::liner`).
pub(super) fn build_campaign(
    pr: &mut Problems,
    case: &CaseFile,
    wear: bool,
) -> Option<CampaignSpec> {
    let entry = case.wear_campaign.as_ref()?;
    if !wear {
        pr.fix(
            k!["wear_campaign"],
            "a wear campaign wears the liner-loads walls, and the case has no wear",
            "select wear parts with [model] wear (and give their keys in the [[pair]] tables)",
        );
    }
    let intervals = entry.intervals;
    if !(1..=100_000).contains(&intervals) {
        pr.fix(
            k!["wear_campaign", "intervals"],
            format!("{intervals} intervals"),
            "give a whole number of intervals >= 1",
        );
    }
    pr.positive(k!["wear_campaign", "interval"], entry.interval, "interval");
    pr.positive(
        k!["wear_campaign", "acceleration"],
        entry.acceleration,
        "acceleration",
    );
    let from = entry.from.unwrap_or(0.0);
    if !(from.is_finite() && from >= 0.0) {
        pr.fix(
            k!["wear_campaign", "from"],
            "must be a time >= 0 s",
            "give the time the first interval's wear starts counting",
        );
    }
    let spec = CampaignSpec {
        intervals: intervals.max(1) as u32,
        interval: entry.interval,
        acceleration: entry.acceleration,
        from,
    };
    let end = spec.end(spec.intervals);
    let duration = case.simulation.duration;
    if (duration - end).abs() > 1e-9 * end.max(1.0) && end.is_finite() {
        pr.fix(
            k!["simulation", "duration"],
            format!(
                "the campaign ends at from + intervals x interval = {end} s, not at the run's \
                 duration {duration} s"
            ),
            format!("set duration = {end}"),
        );
    }
    Some(spec)
}
