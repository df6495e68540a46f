//! The features as plug-ins: observers and modifiers that a case file asks for by a section
//! of their own. A kind is its file here plus its line in [`KINDS`]: it declares its section
//! ([`SectionInfo`]: keys, units, conditions, docs), reads it from the validated scene into a
//! [`Configured`] plug-in that the scene holds, and makes its observer or modifier for each
//! run. The case-file parser, `tumble check` and the plug-in tables of `docs/case-file.md`
//! follow from the declarations; the kernel, the run loop and the checkpoint code name no
//! kind. See `docs/extending.md`.

pub mod flow;
pub mod liner;
pub mod modifier;
pub mod observe;
pub mod observer;
pub mod plugin;
pub mod wear;
pub mod zones;

pub use plugin::Configured;

use crate::base::case_errors::{CaseError, CaseProblem, KeySeg, locate};
use crate::base::section::{Section, SectionInfo};
use crate::io::scene::Scene;
use std::path::Path;
use std::sync::Arc;

/// A kind of plug-in: its section and how it reads it.
pub struct Kind {
    pub section: SectionInfo,
    /// Reads its section against the scene; `None` when something is wrong, with the
    /// problems in `section` (or when nothing is to be done, with a note).
    pub read: fn(&mut Section<'_>, &Scene) -> Option<Arc<dyn Configured>>,
}

/// Declares each kind's module (its file here, which defines `KIND`) and lists the kinds in
/// [`KINDS`], in the order their plug-ins run.
macro_rules! register_kinds {
    ($($module:ident),* $(,)?) => {
        $(pub mod $module;)*

        /// The registered kinds, in the order their plug-ins run.
        pub const KINDS: &[&Kind] = &[$(&$module::KIND),*];
    };
}

// The registration list: one line per kind.
register_kinds! {
    spectra,
    region_stats,
    residence,
    media_wear,
}

/// Whether `name` is a registered plug-in's section (the case-file schema leaves those to
/// [`read_sections`]).
pub fn is_section(name: &str) -> bool {
    KINDS.iter().any(|k| k.section.name == name)
}

/// The sections of every kind, for the docs.
pub fn sections() -> Vec<&'static SectionInfo> {
    KINDS.iter().map(|k| &k.section).collect()
}

/// Reads the plug-in sections of the case text `text` into `scene.plugins`, after the rest of
/// the scene is built: each section is checked against its kind's declaration and read by its
/// kind. Every problem of every section is reported at once.
pub fn read_sections(mut scene: Scene, text: &str, file: &Path) -> Result<Scene, CaseError> {
    let doc: toml::Table = toml::from_str(text)
        .map_err(|e| CaseError::single(file, format!("cannot read the case file: {e}")))?;
    let mut problems = Vec::new();
    for kind in KINDS {
        let name = kind.section.name;
        let Some(value) = doc.get(name) else { continue };
        let Some(table) = value.as_table() else {
            let path = [KeySeg::Key(name.into())];
            problems.push(CaseProblem {
                key: name.into(),
                line: locate(text, &path),
                message: format!("`{name}` must be a table"),
                fix: Some(format!("write the section as [{name}]")),
            });
            continue;
        };
        let path = vec![KeySeg::Key(name.into())];
        let mut section = Section::new(&kind.section, path, table, text, scene.duration);
        let plugin = if section.failed() {
            None
        } else {
            (kind.read)(&mut section, &scene)
        };
        let (found, notes) = section.finish();
        problems.extend(found);
        scene.notes.extend(notes);
        scene.plugins.extend(plugin);
    }
    if problems.is_empty() {
        Ok(scene)
    } else {
        Err(CaseError {
            file: file.to_path_buf(),
            problems,
        })
    }
}

/// The plug-in sections and their keys as Markdown, for `docs/case-file.md` (a test keeps
/// them equal).
pub fn markdown() -> String {
    crate::base::section::markdown(&sections())
}
