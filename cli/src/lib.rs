//! The command-line tooling of tumble: the verification suite, the benchmarks, the plain-drum
//! validation and `tumble check`'s report. The `tumble` binary (`src/main.rs`) is its front
//! end; the physics and I/O are the `tumble` library's, which builds without any of this.

pub mod bench;
pub mod lifter_power;
pub mod progress;
pub mod ranks;
pub mod report;
pub mod validate;
pub mod validation_report;
pub mod verify;
