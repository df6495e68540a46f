//! The case file's readers of regions and sizes, lent to the kinds read with the bodies
//! ([`crate::features::Shapes`]: the flow's factories and outlets), so that a factory's
//! `region` and `radius_distribution` are read as a fill's are.

use super::KeySeg;
use super::problems::Problems;
use super::regions::fill_region;
use super::schema::{CaseFile, DistributionEntry, RegionEntry};
use super::sizes::size_distribution;
use crate::base::section::Section;
use crate::engine::insert::Region;
use crate::engine::psd::SizeDistribution;
use crate::engine::wall::Wall;
use std::collections::HashMap;

/// The readers, over the case's walls.
pub(super) struct CaseShapes<'a> {
    pub text: &'a str,
    pub case: &'a CaseFile,
    pub walls: &'a [Wall],
    pub wall_index: &'a HashMap<&'a str, usize>,
}

/// The table under `key` of `section` as a `T` (the schema's entry), or a problem with what
/// the schema found wrong.
fn entry<T: serde::de::DeserializeOwned>(section: &mut Section<'_>, key: &str) -> Option<T> {
    let table = section.table(key)?.clone();
    match toml::Value::Table(table).try_into::<T>() {
        Ok(t) => Some(t),
        Err(e) => {
            let message = crate::base::case_errors::toml_type_message(e.message());
            section.problem(
                &[KeySeg::from(key)],
                format!("{key}: {message}"),
                "see docs/case-file.md for its keys",
            );
            None
        }
    }
}

impl CaseShapes<'_> {
    /// Runs `read` with a problem list of its own, whose problems go to `section`.
    fn with<T>(&self, section: &mut Section<'_>, read: impl FnOnce(&mut Problems) -> T) -> T {
        let mut pr = Problems::new(self.text);
        let value = read(&mut pr);
        for p in pr.list {
            section.push(p);
        }
        value
    }
}

impl crate::features::Shapes for CaseShapes<'_> {
    fn region(&self, section: &mut Section<'_>, key: &str, inlet: Option<f64>) -> Option<Region> {
        let r: RegionEntry = entry(section, key)?;
        let path = section.path(&[KeySeg::from(key)]);
        let cx = (self.walls, self.wall_index, self.case);
        self.with(section, |pr| fill_region(pr, path, &r, cx, inlet))
    }

    fn sizes(&self, section: &mut Section<'_>) -> Option<SizeDistribution> {
        let dist: Option<DistributionEntry> = match section.has("radius_distribution") {
            true => Some(entry(section, "radius_distribution")?),
            false => None,
        };
        let radius = section.number("radius");
        let range = section.pair("radius_range");
        let path = section.path(&[]);
        self.with(section, |pr| {
            size_distribution(pr, path, radius, range, dist.as_ref())
        })
    }
}
