//! The base layer: what every other layer uses and which uses none of them. Exact sums of
//! `f64` terms, atomic writes of files, numbers with their significant digits, the
//! reproducible random numbers, PNG charts, and the typed declaration of case-file keys
//! (sections, keys with units and ranges) with the errors that locate a key in its file.

pub mod case_errors;
pub mod exact;
pub mod files;
pub mod format;
pub mod plot;
pub mod rng;
pub mod saved;
pub mod section;
