//! A plug-in as a validated scene holds it: what its case-file section asked for, checked,
//! and the observer or modifier it makes for a run ([`crate::features`] registers the kinds).

use crate::features::modifier::Modifier;
use crate::features::observer::Observer;
use std::path::Path;
use std::sync::Arc;

/// A plug-in of a scene, read from its section of the case file.
pub trait Configured: Send + Sync + std::fmt::Debug {
    /// What it will do, one line, for `tumble check`.
    fn describe(&self) -> String;

    /// The same plug-in counting over the window `(from, to]` only (a wear campaign's
    /// interval), if it has a window; `None` when it has none and runs unchanged.
    fn in_window(&self, _from: f64, _to: f64) -> Option<Arc<dyn Configured>> {
        None
    }

    /// Its observer for a run writing into `out`, if it is one.
    fn observer(&self, _out: &Path) -> Option<Box<dyn Observer + Send>> {
        None
    }

    /// Its modifier for a run writing into `out`, if it is one.
    fn modifier(&self, _out: &Path) -> Option<Box<dyn Modifier + Send>> {
        None
    }
}
