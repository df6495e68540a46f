//! Quantities written with their unit: `radius = "4 mm"`, `rpm = "3.1 rad/s"`,
//! `dt = "2 us"`, `youngs_modulus = "55 GPa"`. Before the case file is read, every string
//! under a key that declares a unit (a schema key listed in [`schema_unit`], a wall shape's
//! or a plug-in's [`crate::base::section::SectionKey`], a contact part's
//! [`crate::engine::contact::part::Key`]) and that reads as a number and a unit of the key's
//! kind is replaced by the number in the key's own unit. A unit of another kind, or one not
//! known, is a problem naming the key, the kinds it takes and the fix; a string under a key
//! without a unit is left for the reader to refuse as before.

use crate::base::case_errors::{CaseProblem, KeySeg, key_string};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// What a unit measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Length,
    Time,
    Speed,
    Acceleration,
    AngularSpeed,
    Angle,
    Pressure,
    Mass,
    Density,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Length => "a length",
            Kind::Time => "a time",
            Kind::Speed => "a speed",
            Kind::Acceleration => "an acceleration",
            Kind::AngularSpeed => "an angular speed",
            Kind::Angle => "an angle",
            Kind::Pressure => "a pressure or modulus",
            Kind::Mass => "a mass",
            Kind::Density => "a density",
        }
    }
}

const PI: f64 = std::f64::consts::PI;

/// Every unit a value may be written in: its spellings, what it measures, and its size in
/// SI (m, s, rad, Pa, kg).
const UNITS: &[(&[&str], Kind, f64)] = &[
    (&["m"], Kind::Length, 1.0),
    (&["cm"], Kind::Length, 1e-2),
    (&["mm"], Kind::Length, 1e-3),
    (&["um", "µm", "micron"], Kind::Length, 1e-6),
    (&["s"], Kind::Time, 1.0),
    (&["ms"], Kind::Time, 1e-3),
    (&["us", "µs"], Kind::Time, 1e-6),
    (&["ns"], Kind::Time, 1e-9),
    (&["min"], Kind::Time, 60.0),
    (&["h"], Kind::Time, 3600.0),
    (&["m/s"], Kind::Speed, 1.0),
    (&["cm/s"], Kind::Speed, 1e-2),
    (&["mm/s"], Kind::Speed, 1e-3),
    (&["km/h"], Kind::Speed, 1.0 / 3.6),
    (&["m/s^2", "m/s2"], Kind::Acceleration, 1.0),
    (&["rad/s"], Kind::AngularSpeed, 1.0),
    (
        &["rpm", "RPM", "rev/min"],
        Kind::AngularSpeed,
        2.0 * PI / 60.0,
    ),
    (&["deg/s"], Kind::AngularSpeed, PI / 180.0),
    (&["rad"], Kind::Angle, 1.0),
    (&["deg", "degree", "degrees", "°"], Kind::Angle, PI / 180.0),
    (&["Pa"], Kind::Pressure, 1.0),
    (&["kPa"], Kind::Pressure, 1e3),
    (&["MPa"], Kind::Pressure, 1e6),
    (&["GPa"], Kind::Pressure, 1e9),
    (&["kg"], Kind::Mass, 1.0),
    (&["g"], Kind::Mass, 1e-3),
    (&["t"], Kind::Mass, 1e3),
    (&["kg/m^3", "kg/m3"], Kind::Density, 1.0),
    (&["g/cm^3", "g/cm3"], Kind::Density, 1e3),
];

/// The unit spelled `name`: what it measures and its size in SI.
fn unit(name: &str) -> Option<(Kind, f64)> {
    UNITS
        .iter()
        .find(|(names, _, _)| names.contains(&name))
        .map(|&(_, kind, size)| (kind, size))
}

/// The spellings of the units of `kind`, for messages.
fn spellings(kind: Kind) -> String {
    let names: Vec<&str> = UNITS
        .iter()
        .filter(|(_, k, _)| *k == kind)
        .map(|(names, _, _)| names[0])
        .collect();
    names.join(", ")
}

/// `"4 mm"` as `(4, "mm")`: a number, then a unit (a space between them optional).
fn split(text: &str) -> Option<(f64, &str)> {
    let t = text.trim();
    let end = t
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || ((c == '-' || c == '+')
                    && (i == 0 || matches!(t.as_bytes()[i - 1], b'e' | b'E')))
                || ((c == 'e' || c == 'E')
                    && i > 0
                    && t[i + 1..]
                        .starts_with(|d: char| d.is_ascii_digit() || d == '-' || d == '+')))
        })
        .map_or(t.len(), |(i, _)| i);
    let number: f64 = t[..end].parse().ok()?;
    let name = t[end..].trim();
    (!name.is_empty() && number.is_finite()).then_some((number, name))
}

/// The unit the schema's own key at `path` (its names, list indices left out) is read in.
fn schema_unit(path: &[&str]) -> Option<&'static str> {
    Some(match path {
        ["simulation", "dt" | "duration"] => "s",
        ["simulation", "impact_velocity"] => "m/s",
        ["simulation", "gravity"] => "m/s^2",
        ["simulation", "domain", "min" | "max"] => "m",
        ["neighbor", "skin" | "cell_size"] => "m",
        ["material", "youngs_modulus"] => "Pa",
        ["material", "density"] => "kg/m^3",
        [
            "particles",
            "radius" | "radius_range" | "radii" | "positions",
        ] => "m",
        ["particles", "velocity" | "velocities"] => "m/s",
        ["particles", "angular_velocities"] => "rad/s",
        ["particles", "mass"] => "kg",
        ["particles", "radius_distribution", key] if key.ends_with("radius") => "m",
        ["particles", "radius_distribution", "sieve_diameters"] => "m",
        [
            "particles",
            "region",
            "min" | "max" | "centre" | "radius" | "length",
        ] => "m",
        ["particles", "split", "point"] => "m",
        ["wall", "rotation", "rpm"] => "rpm",
        ["wall", "rotation", "start" | "ramp"] => "s",
        ["wall", "rotation", "axis_point"] => "m",
        ["wall", "rotate", "degrees"] => "degree",
        ["wear_campaign", "interval" | "from"] => "s",
        _ => return None,
    })
}

/// The unit of the key at `path`, from the schema or the declarations; `wall_kind` is the
/// `kind` of the `[[wall]]` the path is in.
fn declared_unit(path: &[&str], wall_kind: Option<&str>) -> Option<&'static str> {
    if let Some(u) = schema_unit(path) {
        return Some(u);
    }
    let declared = match path {
        ["wall", key] => wall_kind
            .and_then(crate::engine::wall::shape_kind)
            .and_then(|k| k.keys.keys.iter().find(|s| s.name == *key))
            .map(|s| s.unit),
        ["model" | "pair", key] => part_key_unit(key),
        // The regions of the observers that count in them (features::zones).
        [_, "regions", key] => Some(match *key {
            "min" | "max" | "centre" | "radius" | "length" => "m",
            "angle" => "degree",
            _ => return None,
        }),
        [section, key] => crate::features::sections()
            .into_iter()
            .find(|s| s.name == *section)
            .and_then(|s| s.keys.iter().find(|k| k.name == *key))
            .map(|k| k.unit),
        _ => None,
    };
    declared.filter(|u| unit(u).is_some())
}

/// The unit of contact-part key `name`.
fn part_key_unit(name: &str) -> Option<&'static str> {
    use crate::engine::contact::part::Axis;
    let parts = Axis::ALL
        .iter()
        .flat_map(|&a| crate::engine::contact::parts::infos(a))
        .flat_map(|p| p.model_keys.iter().chain(p.pair_keys));
    let wear = crate::features::wear::INFOS
        .iter()
        .flat_map(|w| w.pair_keys);
    parts.chain(wear).find(|k| k.name == name).map(|k| k.unit)
}

/// `text` with every quantity written with its unit replaced by its value in the key's unit
/// (on the same line: line numbers stay those of `text`), and the problems (a unit of the
/// wrong kind or not known) with their lines. `text` as it is when it does not parse.
pub fn convert(text: &str) -> (std::borrow::Cow<'_, str>, Vec<CaseProblem>) {
    let Ok(root) = DeTable::parse(text) else {
        return (text.into(), Vec::new());
    };
    let mut walk = Walk {
        text,
        path: Vec::new(),
        wall_kind: None,
        problems: Vec::new(),
        edits: Vec::new(),
    };
    walk.table(root.get_ref());
    walk.problems.sort_by_key(|p| p.line);
    if walk.edits.is_empty() {
        return (text.into(), walk.problems);
    }
    let mut out = text.to_string();
    walk.edits
        .sort_by_key(|(span, _)| std::cmp::Reverse(span.start));
    for (span, number) in &walk.edits {
        out.replace_range(span.clone(), number);
    }
    (out.into(), walk.problems)
}

struct Walk<'a> {
    text: &'a str,
    path: Vec<KeySeg>,
    wall_kind: Option<String>,
    problems: Vec<CaseProblem>,
    /// The span of each quantity's string and its number as TOML reads it back exactly
    /// (`{:?}` is the shortest round-trip form of an f64).
    edits: Vec<(std::ops::Range<usize>, String)>,
}

impl Walk<'_> {
    fn table(&mut self, table: &DeTable<'_>) {
        if self.path.len() == 2 && matches!(&self.path[0], KeySeg::Key(k) if k == "wall") {
            self.wall_kind = table
                .get("kind")
                .and_then(|v| v.get_ref().as_str())
                .map(str::to_string);
        }
        for (key, value) in table.iter() {
            self.path.push(KeySeg::Key(key.get_ref().to_string()));
            self.value(value);
            self.path.pop();
        }
    }

    fn value(&mut self, value: &Spanned<DeValue<'_>>) {
        match value.get_ref() {
            DeValue::Table(t) => self.table(t),
            DeValue::Array(a) => {
                for (i, item) in a.iter().enumerate() {
                    self.path.push(KeySeg::Index(i));
                    self.value(item);
                    self.path.pop();
                }
            }
            DeValue::String(s) => {
                if let Some(number) = self.quantity(s, value.span().start) {
                    self.edits.push((value.span(), format!("{number:?}")));
                }
            }
            _ => {}
        }
    }

    /// `written` in the unit of the key at the current path, or none (a problem kept when it
    /// is a quantity in the wrong or an unknown unit).
    fn quantity(&mut self, written: &str, at: usize) -> Option<f64> {
        let names: Vec<&str> = self
            .path
            .iter()
            .filter_map(|s| match s {
                KeySeg::Key(k) => Some(k.as_str()),
                KeySeg::Index(_) => None,
            })
            .collect();
        let target = declared_unit(&names, self.wall_kind.as_deref())?;
        let (kind, size) = unit(target)?;
        let (number, name) = split(written)?;
        let key = key_string(&self.path);
        let line = Some(self.text[..at.min(self.text.len())].matches('\n').count() + 1);
        match unit(name) {
            Some((k, from)) if k == kind => Some(number * (from / size)),
            found => {
                let what = match found {
                    Some((k, _)) => format!("\"{written}\" is {}", k.name()),
                    None => format!("\"{written}\": `{name}` is not a unit tumble knows"),
                };
                self.problems.push(CaseProblem {
                    key,
                    line,
                    message: format!(
                        "{what}; this key is {} in {target}",
                        kind.name()
                    ),
                    fix: Some(format!(
                        "write it in one of {} (\"{number} {target}\"), or as a bare number in {target}",
                        spellings(kind)
                    )),
                });
                None
            }
        }
    }
}

/// A sphere's radius from which a bare number is more likely millimetres than metres: a
/// sphere a metre across, beyond the largest mill balls and rocks (about 0.15 m in radius).
pub const LIKELY_MILLIMETRES: f64 = 0.5;

/// The particle sizes of `case` that look like millimetres written as metres (a radius of
/// [`LIKELY_MILLIMETRES`] or more), each as a problem naming the key, with its line in `text`.
/// [`super::build_scene`] reports them first when the case is refused (the refusal they
/// cause, a fill beyond packing or a step too large, would otherwise be blamed first) and as
/// warnings when it is not.
pub fn millimetre_hints(case: &super::CaseFile, text: &str) -> Vec<CaseProblem> {
    let mut out = Vec::new();
    for (g, group) in case.particles.iter().enumerate() {
        let d = group.radius_distribution.as_ref();
        let sieve = d.and_then(|d| d.sieve_diameters.as_ref());
        let sizes = [
            ("radius", group.radius.into_iter().collect::<Vec<_>>(), 1.0),
            (
                "radius_range",
                group.radius_range.map_or(vec![], |r| r.to_vec()),
                1.0,
            ),
            ("radii", group.radii.clone().unwrap_or_default(), 1.0),
            ("sieve_diameters", sieve.cloned().unwrap_or_default(), 0.5),
        ];
        let distribution = d.map_or(vec![], |d| {
            [d.mean_radius, d.median_radius, d.min_radius, d.max_radius]
                .into_iter()
                .flatten()
                .collect()
        });
        let all = sizes
            .into_iter()
            .chain([("radius_distribution", distribution, 1.0)]);
        for (key, values, to_radius) in all {
            let Some(&big) = values
                .iter()
                .find(|&&v| v * to_radius >= LIKELY_MILLIMETRES)
            else {
                continue;
            };
            let path = [
                KeySeg::Key("particles".into()),
                KeySeg::Index(g),
                KeySeg::Key(key.into()),
            ];
            out.push(CaseProblem {
                key: key_string(&path),
                line: crate::base::case_errors::locate(text, &path),
                message: format!(
                    "{} is {} m: lengths are in metres, and a sphere a metre across is larger \
                     than any mill's balls or rocks",
                    crate::base::format::sig(big),
                    crate::base::format::sig(big)
                ),
                fix: Some(format!(
                    "if you meant millimetres write \"{} mm\" (or {})",
                    crate::base::format::sig(big),
                    crate::base::format::sig(big * 1e-3)
                )),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn converted(text: &str) -> (toml::Table, Vec<CaseProblem>) {
        let (new, problems) = convert(text);
        assert_eq!(new.lines().count(), text.lines().count());
        (toml::from_str(&new).unwrap(), problems)
    }

    #[test]
    fn quantities_become_numbers_in_the_keys_units() {
        let (t, problems) = converted(
            "[simulation]\ndt = \"2 us\"\nduration = \"1.5 min\"\n\
             [[particles]]\nradius = \"4 mm\"\nvelocity = [\"10 cm/s\", 0, \"-2e-1 m/s\"]\n\
             [[material]]\nyoungs_modulus = \"55 GPa\"\ndensity = \"7.8 g/cm^3\"\n\
             [[wall]]\nkind = \"cylinder\"\nradius = \"150mm\"\nrotation = { rpm = \"3.2 rad/s\" }\n\
             [[wall]]\nkind = \"mesh\"\nrotate = { axis = [0, 0, 1], degrees = \"0.5 rad\" }\n",
        );
        assert!(problems.is_empty(), "{problems:?}");
        let num = |v: &toml::Value| v.as_float().unwrap();
        assert_eq!(num(&t["simulation"]["dt"]), 2.0 * 1e-6);
        assert_eq!(num(&t["simulation"]["duration"]), 90.0);
        let p = &t["particles"][0];
        assert_eq!(num(&p["radius"]), 4.0 * 1e-3);
        assert_eq!(num(&p["velocity"][0]), 10.0 * 1e-2);
        assert_eq!(p["velocity"][1].as_integer(), Some(0));
        assert_eq!(num(&p["velocity"][2]), -0.2);
        assert_eq!(num(&t["material"][0]["youngs_modulus"]), 55e9);
        assert_eq!(num(&t["material"][0]["density"]), 7.8 * 1e3);
        let w = &t["wall"][0];
        assert_eq!(num(&w["radius"]), 150.0 * 1e-3);
        // 3.2 rad/s in rpm.
        let rpm = num(&w["rotation"]["rpm"]);
        assert!((rpm - 3.2 * (60.0 / (2.0 * PI))).abs() < 1e-12, "{rpm}");
        // A mesh's rotation is in degrees.
        let degrees = num(&t["wall"][1]["rotate"]["degrees"]);
        assert_eq!(degrees, 0.5 * (1.0 / (PI / 180.0)));
    }

    #[test]
    fn the_regions_of_an_observer_take_units_too() {
        let (t, problems) = converted(
            "[region_statistics]\nregions = [{ name = \"toe\", kind = \"sector\", \
             centre = [0, 0, \"1 cm\"], radius = [\"50 mm\", 0.1], angle = [\"0.5 rad\", 90], \
             length = \"64 mm\" }]\n",
        );
        assert!(problems.is_empty(), "{problems:?}");
        let r = &t["region_statistics"]["regions"][0];
        let num = |v: &toml::Value| v.as_float().unwrap();
        assert_eq!(num(&r["centre"][2]), 1.0 * 1e-2);
        assert_eq!(num(&r["radius"][0]), 50.0 * 1e-3);
        assert_eq!(num(&r["angle"][0]), 0.5 * (1.0 / (PI / 180.0)));
        assert_eq!(num(&r["length"]), 64.0 * 1e-3);
        assert_eq!(r["name"].as_str(), Some("toe"));
    }

    #[test]
    fn a_unit_of_another_kind_or_unknown_is_a_problem_and_other_strings_are_left() {
        let text = "[simulation]\ndt = \"2 mm\"\n[[particles]]\nmaterial = \"4 mm\"\n\
                    radius = \"4 furlongs\"\n";
        let (t, problems) = converted(text);
        assert_eq!(problems.len(), 2, "{problems:?}");
        assert_eq!(problems[0].key, "simulation.dt");
        assert_eq!(problems[0].line, Some(2));
        assert!(
            problems[0].message.contains("\"2 mm\" is a length"),
            "{problems:?}"
        );
        assert!(problems[0].message.contains("a time in s"), "{problems:?}");
        let fix = problems[0].fix.as_deref().unwrap_or("");
        assert!(fix.contains("ms") && fix.contains("\"2 s\""), "{fix}");
        assert_eq!(problems[1].key, "particles[0].radius");
        assert!(problems[1].message.contains("`furlongs`"), "{problems:?}");
        // A name is not a quantity: left as written.
        assert_eq!(t["particles"][0]["material"].as_str(), Some("4 mm"));
    }

    #[test]
    fn numbers_and_units_split_where_the_number_ends() {
        assert_eq!(split("4 mm"), Some((4.0, "mm")));
        assert_eq!(split("4mm"), Some((4.0, "mm")));
        assert_eq!(split(" -1.5e-3 m/s "), Some((-1.5e-3, "m/s")));
        assert_eq!(split("2e3 kg/m^3"), Some((2e3, "kg/m^3")));
        assert_eq!(split("10 min"), Some((10.0, "min")));
        assert_eq!(split("3 rpm"), Some((3.0, "rpm")));
        assert_eq!(split("1e9Pa"), Some((1e9, "Pa")));
        assert_eq!(split("4"), None);
        assert_eq!(split("mm"), None);
        assert_eq!(split("steel"), None);
    }
}
