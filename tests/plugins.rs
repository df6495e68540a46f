//! The plug-in registry (issue 39, item 1): a registered kind's case-file section is checked
//! against its declaration (keys, types, conditions) with the key and its line, and
//! `docs/case-file.md` shows the declarations.

mod common;
use common::*;

/// A bead resting on a floor, with `extra` appended.
fn case(extra: &str) -> String {
    format!(
        "[simulation]\ndt = 1e-5\nduration = 0.01\nimpact_velocity = 1\n\n\
         [model]\nnormal = \"hertz\"\nnormal_damping = \"tsuji\"\ntangential = \"mindlin\"\n\n{}{}{}\
         [[wall]]\nname = \"floor\"\nkind = \"plane\"\nmaterial = \"floor\"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n\
         [[particles]]\nmaterial = \"bead\"\nradius = 0.005\npositions = [[0, 0.005, 0]]\n\n{extra}",
        material("bead", 1e7, 0.3, 2500.0),
        rigid("floor", 0.3),
        pair("bead", "floor", 0.3, 0.8),
    )
}

/// The 1-based line of the first line of `text` that starts with `start`.
fn line_of(text: &str, start: &str) -> usize {
    1 + text
        .lines()
        .position(|l| l.starts_with(start))
        .unwrap_or_else(|| panic!("no line starts with {start}"))
}

#[test]
fn docs_case_file_lists_every_plugin_section_from_its_declaration() {
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/case-file.md")).unwrap();
    let begin = "<!-- tumble plugins: begin -->\n";
    let end = "<!-- tumble plugins: end -->";
    let (Some(a), Some(b)) = (docs.find(begin), docs.find(end)) else {
        panic!("docs/case-file.md lacks the `tumble plugins` section markers");
    };
    assert!(
        docs[a + begin.len()..b] == tumble::api::features::markdown(),
        "docs/case-file.md is out of date: paste the output of `tumble plugins` between its markers"
    );
}

#[test]
fn an_undeclared_key_is_refused_with_its_line_and_the_keys_the_section_reads() {
    let text = case("[impact_spectra]\nbins_per_decade = 5\nbins = 3\n");
    let e = rejection(&text);
    let p = &e.problems[0];
    assert_eq!(p.key, "impact_spectra.bins", "{e}");
    assert_eq!(p.line, Some(line_of(&text, "bins =")), "{e}");
    assert!(p.message.contains("unknown key `bins`"), "{e}");
    let fix = p.fix.as_deref().unwrap_or("");
    assert!(
        fix.contains("bins_per_decade") && fix.contains("from"),
        "{e}"
    );
    assert_eq!(e.problems.len(), 1, "{e}");
}

#[test]
fn a_value_of_the_wrong_type_or_outside_its_condition_is_refused_naming_both() {
    for (edit, key, says) in [
        (
            "bins_per_decade = \"five\"",
            "bins_per_decade",
            "a whole number from 1 to 100",
        ),
        ("bins_per_decade = 2.5", "bins_per_decade", "got 2.5"),
        ("bins_per_decade = 101", "bins_per_decade", "got 101"),
        ("from = -0.1", "from", "a number >= 0"),
        ("to = \"end\"", "to", "got \"end\""),
    ] {
        let text = case(&format!("[impact_spectra]\n{edit}\n"));
        let e = rejection(&text);
        let p = &e.problems[0];
        assert_eq!(p.key, format!("impact_spectra.{key}"), "{edit}: {e}");
        assert_eq!(p.line, Some(line_of(&text, key)), "{edit}: {e}");
        assert!(p.message.contains(says), "{edit}: {e}");
    }
}

#[test]
fn a_section_in_the_wrong_form_is_refused_with_the_form_to_write() {
    let text = case("[[impact_spectra]]\nbins_per_decade = 5\n");
    let e = rejection(&text);
    assert_eq!(e.problems[0].key, "impact_spectra", "{e}");
    assert!(e.problems[0].message.contains("must be a table"), "{e}");
    assert_eq!(
        e.problems[0].fix.as_deref(),
        Some("write the section as [impact_spectra]"),
        "{e}"
    );
}

/// A registered section never reaches the built-in schema (which would call it an unknown
/// table): each, written empty, is accepted or refused by its own reader only.
#[test]
fn every_registered_section_is_read_by_its_kind_alone() {
    for info in tumble::api::features::sections() {
        let section = format!("[{}]\n", info.name);
        if let Err(e) = tumble::api::load_str(&case(&section), "tests/inline.toml".as_ref()) {
            for p in &e.problems {
                assert!(p.key.starts_with(info.name), "{}: {e}", info.name);
            }
        }
    }
}

#[test]
fn the_plugin_says_what_it_will_do_and_an_unknown_table_is_still_refused() {
    let s = scene(&case("[impact_spectra]\nto = 0.005\n"));
    let lines: Vec<String> = s.plugins.iter().map(|p| p.describe()).collect();
    assert_eq!(
        lines,
        ["collision spectra: t in (0, 0.005] s, 5 bins per decade"]
    );
    let e = rejection(&case("[impact_spectrum]\nto = 0.005\n"));
    assert!(e.mentions("impact_spectrum"), "{e}");
    assert!(
        e.mentions("or a plug-in's: `factory`, `outlet`, `liner_loads`, `impact_spectra`"),
        "{e}"
    );
}

#[test]
fn docs_case_file_lists_every_wall_shape_from_its_declaration() {
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/case-file.md")).unwrap();
    let begin = "<!-- tumble walls: begin -->\n";
    let end = "<!-- tumble walls: end -->";
    let (Some(a), Some(b)) = (docs.find(begin), docs.find(end)) else {
        panic!("docs/case-file.md lacks the `tumble walls` section markers");
    };
    assert!(
        docs[a + begin.len()..b] == tumble::api::wall::markdown(),
        "docs/case-file.md is out of date: paste the output of `tumble walls` between its markers"
    );
}

/// A wall shape's keys are checked against its kind's declaration (issue 39, item 1): an
/// unknown kind names the registered ones; a value of the wrong type and a key of another kind
/// are refused with their key and line.
#[test]
fn a_wall_is_checked_against_its_shapes_declaration() {
    let text = case("").replace("kind = \"plane\"", "kind = \"torus\"");
    let e = rejection(&text);
    let p = &e.problems[0];
    assert_eq!(p.key, "wall[0].kind", "{e}");
    assert_eq!(p.line, Some(line_of(&text, "kind = \"torus\"")), "{e}");
    assert!(p.message.contains("unknown wall kind \"torus\""), "{e}");
    let fix = p.fix.as_deref().unwrap_or("");
    for kind in ["plane", "cylinder", "disc", "mesh"] {
        assert!(fix.contains(kind), "{e}");
    }
    for (edit, key, says) in [
        (
            "normal = [0, 1]",
            "normal",
            "three numbers `[x, y, z]`, got a list of 2",
        ),
        ("normal = \"up\"", "normal", "got \"up\""),
        ("normal = [0, 0, 0]", "normal", "non-zero length"),
        (
            "normal = [0, 1, 0]\nradius = 1",
            "radius",
            "unknown key `radius` in the plane wall",
        ),
    ] {
        let text = case("").replace("normal = [0, 1, 0]", edit);
        let e = rejection(&text);
        let p = &e.problems[0];
        assert_eq!(p.key, format!("wall[0].{key}"), "{edit}: {e}");
        let line = edit.lines().find(|l| l.starts_with(key)).unwrap_or(edit);
        assert_eq!(p.line, Some(line_of(&text, line)), "{edit}: {e}");
        assert!(p.message.contains(says), "{edit}: {e}");
        assert_eq!(e.problems.len(), 1, "{edit}: {e}");
    }
}
