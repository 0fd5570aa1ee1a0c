//! 3DFlow: turns a recorded 3D-modelling session (a zip or folder of mesh snapshots) into
//! a continuously zoomable summary.
//!
//! - [`flow`]: the algorithm of SPEC.md, pure Rust (no I/O, no UI, no web).
//! - [`io`]: bytes ↔ sessions: archives and folders, mesh readers, sidecars, summary.json.
//! - [`synth`]: seeded synthetic sessions for tests and benchmarks.

pub mod flow;
pub mod io;
pub mod synth;
