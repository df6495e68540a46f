//! `tumble validate ... --report`: one Markdown file with its figures beside it, gathering what
//! the validation sets wrote (the drum against Table 6 with each speed's flowing layer, the
//! lifter drum's power against Morrell's C-model, and the LIGGGHTS same-state comparison when
//! its result file is given).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tumble::api::analysis::AnalysisError;

/// One part of the report: Markdown text and the figures shown under it.
#[derive(Clone, Debug, Default)]
pub struct Section {
    pub title: String,
    pub text: String,
    /// `(PNG file, caption)`; a figure that is not there is named as missing, not skipped.
    pub figures: Vec<(PathBuf, String)>,
}

/// The commit the working folder is at (`git rev-parse --short HEAD`), marked when tracked
/// files differ from it; "unknown" outside a git checkout.
fn commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "--short", "HEAD"]) {
        None => "unknown".into(),
        Some(head) => match git(&["status", "--porcelain", "--untracked-files=no"]) {
            Some(changes) if !changes.is_empty() => format!("{head} (with uncommitted changes)"),
            _ => head,
        },
    }
}

/// Demotes the Markdown headings of a set's own report by `levels`, so that its title sits
/// under the section's.
fn demote(text: &str, levels: usize) -> String {
    let extra = "#".repeat(levels);
    text.lines()
        .map(|l| {
            if l.starts_with('#') {
                format!("{extra}{l}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect()
}

/// Writes `dir/report.md` and copies each section's figures into `dir/figures/`, named by
/// section and file so that no two collide. Returns the report's path.
pub fn write(dir: &Path, command: &str, sections: &[Section]) -> Result<PathBuf, AnalysisError> {
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| AnalysisError::io(&figures, e))?;
    let mut s = String::new();
    let _ = writeln!(s, "# tumble validation report\n");
    let _ = writeln!(
        s,
        "Written by `{command}` at commit {}, tumble {}. Each section is the set's own \
         report, with its figures.\n",
        commit(),
        env!("CARGO_PKG_VERSION")
    );
    for (k, section) in sections.iter().enumerate() {
        let _ = writeln!(s, "## {}\n", section.title);
        s.push_str(&demote(&section.text, 2));
        s.push('\n');
        for (png, caption) in &section.figures {
            // The last three path components: run folder, `plots`, file.
            let parts: Vec<_> = png.iter().map(|c| c.to_string_lossy()).collect();
            let tail = parts[parts.len().saturating_sub(3)..].join("-");
            let name = format!("{}-{tail}", k + 1);
            match std::fs::copy(png, figures.join(&name)) {
                Ok(_) => {
                    let _ = writeln!(s, "![{caption}](figures/{name})\n");
                }
                Err(e) => {
                    let _ = writeln!(s, "*{caption}: missing ({}: {e})*\n", png.display());
                }
            }
        }
    }
    let path = dir.join("report.md");
    tumble::api::files::write_atomic(&path, s.as_bytes())
        .map_err(|e| AnalysisError::io(&path, e))?;
    Ok(path)
}

/// The drum against Table 6 (the set's `compare/validation.md`), with each speed's flowing
/// layer, surface velocity and cross-section.
pub fn xu2010_section(out: &Path, runs: &[(u32, String)], title: &str) -> Section {
    let text = std::fs::read_to_string(out.join("compare").join("validation.md"))
        .unwrap_or_else(|e| format!("*{}: {e}*\n", out.join("compare/validation.md").display()));
    let mut figures = Vec::new();
    for (rpm, name) in runs {
        let plots = out.join(name).join("plots");
        figures.push((
            plots.join("flowing-layer.png"),
            format!("{rpm} RPM: flowing layer"),
        ));
        figures.push((
            plots.join("surface-velocity.png"),
            format!("{rpm} RPM: velocity along the free surface"),
        ));
        figures.push((
            plots.join("section.png"),
            format!("{rpm} RPM: cross-section"),
        ));
    }
    Section {
        title: title.into(),
        text,
        figures,
    }
}

/// The lifter drum's power curve (`lifter-power.md` and `.png`).
pub fn lifter_section(out: &Path) -> Section {
    let md = out.join("lifter-power.md");
    Section {
        title: "Lifter drum power against Morrell's C-model".into(),
        text: std::fs::read_to_string(&md).unwrap_or_else(|e| format!("*{}: {e}*\n", md.display())),
        figures: vec![(
            out.join("lifter-power.png"),
            "net power against speed".into(),
        )],
    }
}

/// The LIGGGHTS same-state comparison: the file `bench/liggghts/same-state.py compare --out`
/// wrote (LIGGGHTS is an outside program, so its runs are the script's, not tumble's).
pub fn liggghts_section(file: &Path) -> Section {
    Section {
        title: "tumble against LIGGGHTS 3.8 from the same state".into(),
        text: std::fs::read_to_string(file)
            .unwrap_or_else(|e| format!("*{}: {e}*\n", file.display())),
        figures: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Headings go down a level per `levels`; other lines are kept as they are.
    #[test]
    fn demotes_headings_only() {
        assert_eq!(
            demote("# A\ntext # not\n## B\n", 2),
            "### A\ntext # not\n#### B\n"
        );
    }

    /// A report with one present and one missing figure: the present one is copied and
    /// linked, the missing one named.
    #[test]
    fn copies_figures_and_names_the_missing() {
        let dir = std::env::temp_dir().join(format!("tumble-report-test-{}", std::process::id()));
        let src = dir.join("run").join("plots");
        std::fs::create_dir_all(&src).expect("temp dir");
        std::fs::write(src.join("a.png"), b"png").expect("write");
        let section = Section {
            title: "Set".into(),
            text: "# Own title\nbody\n".into(),
            figures: vec![
                (src.join("a.png"), "present".into()),
                (src.join("b.png"), "absent".into()),
            ],
        };
        let out = dir.join("out");
        let path = write(&out, "tumble validate test", &[section]).expect("report");
        let text = std::fs::read_to_string(path).expect("read");
        assert!(text.contains("## Set\n\n### Own title\nbody\n"));
        assert!(text.contains("![present](figures/1-run-plots-a.png)"));
        assert!(text.contains("*absent: missing ("));
        assert_eq!(
            std::fs::read(out.join("figures/1-run-plots-a.png")).expect("copy"),
            b"png"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
