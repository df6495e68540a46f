//! What runs on many ranks needs (issue 26, docs/parallel.md): sums that do not depend on how
//! the terms are split.

pub mod exact;

pub use exact::{ExactLoad, ExactSum};
