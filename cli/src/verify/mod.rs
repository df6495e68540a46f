//! The verification suite behind `tumble verify`: external impact benchmarks (Chung & Ooi
//! 2011, Thornton et al. 2013), history corrections, integrator convergence and hard cases,
//! each compared with theory or the reference data in `reference/chung_ooi.toml` (a
//! verbatim copy of the project's external reference), never with numbers tumble produced.
//!
//! Every case is also a case file under `cases/verify/`; the suite loads it and sweeps the
//! parameters the benchmark varies.

pub mod cases;
pub mod measure;
pub mod microslip;
pub mod oblique;
pub mod report;
pub mod sphere_pair;

use std::path::Path;
use tumble::api::Scene;

/// How a check compares its obtained value with the expected one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// `|obtained / expected - 1| <= x`.
    Relative(f64),
    /// `|obtained - expected| <= x`.
    Absolute(f64),
    /// `obtained <= expected` (an upper bound).
    AtMost,
    /// `obtained >= expected` (a lower bound).
    AtLeast,
}

/// One comparison of an obtained value with an expected one.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    pub quantity: String,
    pub expected: f64,
    pub obtained: f64,
    pub tolerance: Tolerance,
    /// Where the expected value comes from, and why the tolerance is what it is.
    pub basis: String,
}

impl Check {
    pub fn new(
        quantity: impl Into<String>,
        expected: f64,
        obtained: f64,
        tolerance: Tolerance,
        basis: impl Into<String>,
    ) -> Self {
        Self {
            quantity: quantity.into(),
            expected,
            obtained,
            tolerance,
            basis: basis.into(),
        }
    }

    /// The error in the tolerance's own terms (relative or absolute).
    pub fn error(&self) -> f64 {
        match self.tolerance {
            Tolerance::Relative(_) => (self.obtained / self.expected - 1.0).abs(),
            Tolerance::Absolute(_) => (self.obtained - self.expected).abs(),
            Tolerance::AtMost | Tolerance::AtLeast => self.obtained - self.expected,
        }
    }

    pub fn passed(&self) -> bool {
        if !self.obtained.is_finite() {
            return false;
        }
        match self.tolerance {
            Tolerance::Relative(x) | Tolerance::Absolute(x) => self.error() <= x,
            Tolerance::AtMost => self.obtained <= self.expected,
            Tolerance::AtLeast => self.obtained >= self.expected,
        }
    }
}

/// What one case found: its checks and its figures.
#[derive(Clone, Debug, Default)]
pub struct CaseResult {
    /// Short name (`t1`, `t4-oblique`, ...), as `--only` takes it.
    pub name: String,
    pub title: String,
    /// What was done and what the theory says, for the report (Markdown).
    pub description: String,
    pub checks: Vec<Check>,
    pub figures: Vec<tumble::api::plot::Figure>,
}

impl CaseResult {
    pub fn new(name: &str, title: &str, description: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            title: title.into(),
            description: description.into(),
            ..Default::default()
        }
    }

    pub fn passed(&self) -> bool {
        self.checks.iter().all(Check::passed)
    }

    pub fn check(&mut self, c: Check) {
        self.checks.push(c);
    }

    /// Records that the run meant to give `quantity` gave nothing (no contact ended, or the
    /// scene did not build): a failed check, so that no check is dropped silently.
    pub fn missing(&mut self, quantity: impl Into<String>, why: impl Into<String>) {
        self.checks.push(Check::new(
            quantity,
            f64::NAN,
            f64::NAN,
            Tolerance::Absolute(0.0),
            format!("FAILED TO RUN: {}", why.into()),
        ));
    }
}

/// Why a verification run gave nothing, for [`CaseResult::missing`].
pub const NO_CONTACT: &str = "the run ended without a complete contact";

/// How much of each case to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Effort {
    /// Fewer sweep points: the whole suite in under two minutes (part of `cargo test`).
    Quick,
    /// Every sweep point of the benchmarks.
    Full,
}

/// The files the verification cases read besides their own text, embedded so that
/// `tumble verify` runs from any directory.
const CASE_FILES: [(&str, &[u8]); 1] = [(
    "thin-wall.stl",
    include_bytes!("../../../cases/verify/thin-wall.stl"),
)];

/// A folder holding [`CASE_FILES`], where the embedded case files are taken to live (their
/// relative paths resolve against it): `cases/verify` when the run starts in the repository,
/// else a folder in the system's temporary directory, written once per process.
fn case_dir() -> &'static Path {
    static DIR: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let local = Path::new("cases/verify");
        if CASE_FILES
            .iter()
            .all(|(name, bytes)| std::fs::read(local.join(name)).is_ok_and(|b| b == *bytes))
        {
            return local.to_path_buf();
        }
        let dir = std::env::temp_dir().join(format!("tumble-verify-{}", std::process::id()));
        // If the folder cannot be written, the case that reads the file reports it (a
        // validation error naming the path), and its check fails.
        let _ = std::fs::create_dir_all(&dir);
        for (name, bytes) in CASE_FILES {
            let _ = std::fs::write(dir.join(name), bytes);
        }
        dir
    })
}

/// Loads an embedded verification case file.
pub fn load_case(name: &str, text: &str) -> Scene {
    match tumble::api::load_str(text, &case_dir().join(name)) {
        Ok(s) => s,
        Err(e) => panic!("the verification case {name} is invalid:\n{e}"),
    }
}

/// The path an embedded verification case file is loaded as (see [`load_case`]).
pub fn case_path(name: &str) -> std::path::PathBuf {
    case_dir().join(name)
}

/// The reference data (`reference/chung_ooi.toml`).
pub fn reference() -> toml::Value {
    toml::from_str(include_str!("../../../reference/chung_ooi.toml"))
        .expect("the embedded reference file parses")
}

/// The `[[case]]` of the reference file with this id.
pub fn reference_case(reference: &toml::Value, id: &str) -> toml::Value {
    reference
        .get("case")
        .and_then(|c| c.as_array())
        .and_then(|cases| {
            cases
                .iter()
                .find(|c| c.get("id").and_then(|i| i.as_str()) == Some(id))
        })
        .cloned()
        .unwrap_or_else(|| panic!("reference case {id} is missing"))
}

/// A number at a dotted path of a reference case (`expected.max_overlap`).
pub fn number(case: &toml::Value, path: &str) -> f64 {
    let mut v = case;
    for key in path.split('.') {
        v = v
            .get(key)
            .unwrap_or_else(|| panic!("reference key {path} is missing"));
    }
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .unwrap_or_else(|| panic!("reference key {path} is not a number"))
}

/// A list of numbers (`e_target`).
pub fn numbers(case: &toml::Value, path: &str) -> Vec<f64> {
    let mut v = case;
    for key in path.split('.') {
        v = v
            .get(key)
            .unwrap_or_else(|| panic!("reference key {path} is missing"));
    }
    v.as_array()
        .unwrap_or_else(|| panic!("reference key {path} is not a list"))
        .iter()
        .map(|x| {
            x.as_float()
                .or_else(|| x.as_integer().map(|i| i as f64))
                .unwrap_or(f64::NAN)
        })
        .collect()
}

/// A list of `[x, y]` pairs (`sliding_limit_et`).
pub fn pairs(case: &toml::Value, path: &str) -> Vec<(f64, f64)> {
    let mut v = case;
    for key in path.split('.') {
        v = v
            .get(key)
            .unwrap_or_else(|| panic!("reference key {path} is missing"));
    }
    v.as_array()
        .unwrap_or_else(|| panic!("reference key {path} is not a list"))
        .iter()
        .map(|p| {
            let a = p.as_array().cloned().unwrap_or_default();
            let f = |x: Option<&toml::Value>| {
                x.and_then(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                    .unwrap_or(f64::NAN)
            };
            (f(a.first()), f(a.get(1)))
        })
        .collect()
}

/// A case: its name and how to run it.
pub type Case = (&'static str, fn(Effort) -> CaseResult);

/// Every case, in report order (the list lives here, above the cases' files, so that the
/// microslip case may use the other cases' scenes without a circle of imports).
pub const ALL: [Case; 14] = [
    ("t1", cases::t1),
    ("t2", cases::t2),
    ("t3", cases::t3),
    ("t4", cases::t4),
    ("t5", cases::t5),
    ("t6", cases::t6),
    ("t7", cases::t7),
    ("t8", cases::t8),
    ("thornton", cases::thornton),
    ("microslip", microslip::microslip),
    ("history", cases::history),
    ("convergence", cases::convergence),
    ("energy", cases::energy),
    ("hard", cases::hard),
];

/// Runs the cases selected by `only` (all when empty).
pub fn suite(effort: Effort, only: &[String]) -> Vec<CaseResult> {
    let results = ALL
        .iter()
        .filter(|(name, _)| only.is_empty() || only.iter().any(|o| o == name))
        .map(|(_, run)| run(effort))
        .collect();
    // The folder of embedded files, when one was written for this run.
    let dir = case_dir();
    if dir != Path::new("cases/verify") {
        let _ = std::fs::remove_dir_all(dir);
    }
    results
}
