//! The verification table (terminal) and report (Markdown with PNG plots).

use super::{CaseResult, Check, Tolerance};
use std::fmt::Write;
use std::path::Path;

fn tolerance_text(c: &Check) -> String {
    match c.tolerance {
        Tolerance::Relative(x) => format!("rel {x:.1e}"),
        Tolerance::Absolute(x) => format!("abs {x:.1e}"),
        Tolerance::AtMost => "at most".into(),
        Tolerance::AtLeast => "at least".into(),
    }
}

fn error_text(c: &Check) -> String {
    match c.tolerance {
        Tolerance::AtMost | Tolerance::AtLeast => "-".into(),
        _ => format!("{:.2e}", c.error()),
    }
}

fn g(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 1e-3 && x.abs() < 1e5) {
        format!("{x:.6}")
    } else {
        format!("{x:.6e}")
    }
}

/// The table `tumble verify` prints.
pub fn table(results: &[CaseResult]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<16} {:<44} {:>14} {:>14} {:>10} {:>10}  result",
        "case", "quantity", "expected", "obtained", "error", "tolerance"
    );
    for r in results {
        for c in &r.checks {
            let _ = writeln!(
                s,
                "{:<16} {:<44} {:>14} {:>14} {:>10} {:>10}  {}",
                r.name,
                c.quantity,
                g(c.expected),
                g(c.obtained),
                error_text(c),
                tolerance_text(c),
                if c.passed() { "pass" } else { "FAIL" }
            );
        }
    }
    let (n, failed) = counts(results);
    let _ = writeln!(s, "\n{} checks, {} failed", n, failed);
    s
}

fn counts(results: &[CaseResult]) -> (usize, usize) {
    let n = results.iter().map(|r| r.checks.len()).sum();
    let failed = results
        .iter()
        .flat_map(|r| r.checks.iter())
        .filter(|c| !c.passed())
        .count();
    (n, failed)
}

/// Writes the Markdown report to `markdown` and its plots to `dir/<figure>.png`.
/// `plots_prefix` is how the report links to the plots (`""` when they sit beside it).
pub fn write(
    results: &[CaseResult],
    dir: &Path,
    markdown: &Path,
    plots_prefix: &str,
    heading: &str,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut md = String::new();
    let (n, failed) = counts(results);
    let _ = writeln!(md, "# {heading}\n");
    let _ = writeln!(
        md,
        "{n} checks in {} cases, {failed} failed. Expected values come from theory or from \
         `reference/chung_ooi.toml` (a verbatim copy of the project's external reference, \
         Chung & Ooi 2011 and the other sources it names), never from tumble itself. Each \
         check states its basis and why its tolerance is what it is.\n",
        results.len()
    );
    let _ = writeln!(md, "| case | checks | result |\n|---|---|---|");
    for r in results {
        let _ = writeln!(
            md,
            "| [{}](#{}) | {} | {} |",
            r.title,
            r.name,
            r.checks.len(),
            if r.passed() { "pass" } else { "**FAIL**" }
        );
    }
    for r in results {
        let _ = writeln!(
            md,
            "\n<a id=\"{}\"></a>\n## {} (`{}`)\n\n{}\n",
            r.name, r.title, r.name, r.description
        );
        if !r.checks.is_empty() {
            let _ = writeln!(
                md,
                "| quantity | expected | obtained | error | tolerance | result | basis |"
            );
            let _ = writeln!(md, "|---|---|---|---|---|---|---|");
            for c in &r.checks {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | {} | {} |",
                    c.quantity,
                    g(c.expected),
                    g(c.obtained),
                    error_text(c),
                    tolerance_text(c),
                    if c.passed() { "pass" } else { "**FAIL**" },
                    c.basis
                );
            }
        }
        for f in &r.figures {
            tumble::api::plot::render(f, dir)?;
            let _ = writeln!(md, "\n![{}]({plots_prefix}{}.png)", f.title, f.name);
        }
    }
    // The comparison with LIGGGHTS is made by a script (it needs LIGGGHTS), and its result
    // committed beside it; the report carries it so that regenerating the report keeps it.
    let _ = writeln!(md, "\n{LIGGGHTS_COMPARISON}");
    std::fs::write(markdown, md).map_err(|e| format!("cannot write {}: {e}", markdown.display()))
}

/// `bench/liggghts/hm-impacts.md`: Hertz-Mindlin trajectories against LIGGGHTS.
const LIGGGHTS_COMPARISON: &str = include_str!("../../../bench/liggghts/hm-impacts.md");
