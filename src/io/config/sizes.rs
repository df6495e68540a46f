//! A fill's or a factory's radii: `radius`, `radius_range` or `radius_distribution`.

use super::KeySeg;
use super::problems::Problems;
use super::schema::{BasisEntry, DistributionEntry, DistributionKind};
use crate::engine::psd::{Basis, SizeDistribution};

/// The sizes one of `radius`, `radius_range` or `radius_distribution` asks for, at the key
/// path `base` (`particles[0]`).
pub(super) fn size_distribution(
    pr: &mut Problems,
    base: Vec<KeySeg>,
    radius: Option<f64>,
    range: Option<[f64; 2]>,
    dist: Option<&DistributionEntry>,
) -> Option<SizeDistribution> {
    let key = |name: &str| super::child(&base, name);
    match (radius, range, dist) {
        (Some(r), None, None) => pr
            .positive(key("radius"), r, "radius")
            .then_some(SizeDistribution::Fixed(r)),
        (None, Some([a, b]), None) => {
            if a > 0.0 && b >= a && b.is_finite() {
                Some(SizeDistribution::Uniform(a, b))
            } else {
                pr.fix(
                    key("radius_range"),
                    format!("radius_range must be [min, max] with 0 < min <= max, got [{a}, {b}]"),
                    "radius_range = [0.004, 0.006]",
                );
                None
            }
        }
        (None, None, Some(d)) => distribution(pr, &key("radius_distribution"), d),
        _ => {
            pr.fix(
                base.to_vec(),
                "give exactly one of `radius`, `radius_range` or `radius_distribution`",
                "add radius = <m>",
            );
            None
        }
    }
}

/// `radius_distribution = { kind = ..., ... }`, every key of its kind present and sane, no
/// key of another kind.
fn distribution(
    pr: &mut Problems,
    base: &[KeySeg],
    d: &DistributionEntry,
) -> Option<SizeDistribution> {
    let key = |name: &str| super::child(base, name);
    let own: &[&str] = match d.kind {
        DistributionKind::Normal => &[
            "by",
            "mean_radius",
            "std_radius",
            "min_radius",
            "max_radius",
        ],
        DistributionKind::LogNormal => &[
            "by",
            "median_radius",
            "geometric_std",
            "min_radius",
            "max_radius",
        ],
        DistributionKind::Sieve => &["sieve_diameters", "mass_fractions"],
    };
    let given = [
        ("by", d.by.is_some()),
        ("mean_radius", d.mean_radius.is_some()),
        ("std_radius", d.std_radius.is_some()),
        ("median_radius", d.median_radius.is_some()),
        ("geometric_std", d.geometric_std.is_some()),
        ("min_radius", d.min_radius.is_some()),
        ("max_radius", d.max_radius.is_some()),
        ("sieve_diameters", d.sieve_diameters.is_some()),
        ("mass_fractions", d.mass_fractions.is_some()),
    ];
    let mut ok = true;
    for (name, is) in given {
        if is && !own.contains(&name) {
            pr.fix(
                key(name),
                format!("`{name}` does not belong to a {:?} distribution", d.kind),
                format!("remove it; a {:?} distribution takes {own:?}", d.kind),
            );
            ok = false;
        }
    }
    let built = match d.kind {
        DistributionKind::Sieve => sieve(pr, base, d),
        _ => parametric(pr, base, d),
    };
    built.filter(|_| ok)
}

/// A normal or log-normal distribution with its bounds.
fn parametric(
    pr: &mut Problems,
    base: &[KeySeg],
    d: &DistributionEntry,
) -> Option<SizeDistribution> {
    let key = |name: &str| super::child(base, name);
    let need = |pr: &mut Problems, name: &str, v: Option<f64>| -> Option<f64> {
        let v = pr.required(key(name), v, name)?;
        pr.positive(key(name), v, name).then_some(v)
    };
    let by = pr.required(key("by"), d.by, "by (\"number\" or \"mass\")");
    let min = need(pr, "min_radius", d.min_radius);
    let max = need(pr, "max_radius", d.max_radius);
    let dist = match d.kind {
        DistributionKind::Normal => {
            let mean = need(pr, "mean_radius", d.mean_radius);
            let std = need(pr, "std_radius", d.std_radius);
            let (mean, std, min, max, by) = (mean?, std?, min?, max?, by?);
            SizeDistribution::Normal {
                mean,
                std,
                min,
                max,
                basis: basis(by),
            }
        }
        _ => {
            let median = need(pr, "median_radius", d.median_radius);
            let gs = need(pr, "geometric_std", d.geometric_std);
            let (median, gs, min, max, by) = (median?, gs?, min?, max?, by?);
            if gs <= 1.0 {
                pr.fix(
                    key("geometric_std"),
                    format!("geometric_std must exceed 1 (it is exp of the std of ln r), got {gs}"),
                    "geometric_std = 1.2 spreads radii by about 20%",
                );
                return None;
            }
            SizeDistribution::LogNormal {
                median,
                geometric_std: gs,
                min,
                max,
                basis: basis(by),
            }
        }
    };
    let (min, max) = (dist.min(), dist.max());
    if min >= max {
        pr.fix(
            key("max_radius"),
            format!("max_radius ({max}) must exceed min_radius ({min})"),
            "give the truncation bounds as min_radius < max_radius",
        );
        return None;
    }
    // Rejection sampling keeps this share of draws; below it the bounds miss the distribution.
    let kept = dist.kept_share();
    if kept < 1e-3 {
        pr.fix(
            base.to_vec(),
            format!(
                "the bounds [{min}, {max}] hold {} of the distribution",
                if kept > 0.0 {
                    format!("only {kept:.1e}")
                } else {
                    "none".to_string()
                }
            ),
            "widen min_radius/max_radius or move the distribution's centre between them",
        );
        return None;
    }
    Some(dist)
}

fn basis(b: BasisEntry) -> Basis {
    match b {
        BasisEntry::Number => Basis::Number,
        BasisEntry::Mass => Basis::Mass,
    }
}

/// A sieve table: ascending aperture diameters and one mass fraction per class.
fn sieve(pr: &mut Problems, base: &[KeySeg], d: &DistributionEntry) -> Option<SizeDistribution> {
    let key = |name: &str| super::child(base, name);
    let diameters = pr.required(
        key("sieve_diameters"),
        d.sieve_diameters.as_ref(),
        "sieve_diameters (class edges, m)",
    );
    let fractions = pr.required(
        key("mass_fractions"),
        d.mass_fractions.as_ref(),
        "mass_fractions (one per class)",
    );
    let (diameters, fractions) = (diameters?, fractions?);
    let ascending = diameters.len() >= 2
        && diameters[0] > 0.0
        && diameters.windows(2).all(|w| w[1] > w[0])
        && diameters.iter().all(|d| d.is_finite());
    if !ascending {
        pr.fix(
            key("sieve_diameters"),
            format!("sieve_diameters must be at least two positive, strictly ascending diameters, got {diameters:?}"),
            "sieve_diameters = [0.002, 0.004, 0.008] gives the classes 2-4 mm and 4-8 mm",
        );
        return None;
    }
    if fractions.len() + 1 != diameters.len() {
        pr.fix(
            key("mass_fractions"),
            format!(
                "{} mass fractions for {} classes ({} sieve diameters)",
                fractions.len(),
                diameters.len() - 1,
                diameters.len()
            ),
            "give one mass fraction per class: one fewer than the diameters",
        );
        return None;
    }
    let sum: f64 = fractions.iter().sum();
    if fractions.iter().any(|f| f.is_nan() || *f < 0.0) || (sum - 1.0).abs() > 1e-6 {
        pr.fix(
            key("mass_fractions"),
            format!("mass fractions must be >= 0 and sum to 1, got {fractions:?} (sum {sum})"),
            "give each class's share of the mass, summing to 1",
        );
        return None;
    }
    Some(SizeDistribution::Sieve {
        edges: diameters.iter().map(|d| 0.5 * d).collect(),
        mass_fractions: fractions.clone(),
    })
}
