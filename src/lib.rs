//! 3DFlow: turns a recorded 3D-modelling session (a zip or folder of mesh snapshots) into
//! a continuously zoomable summary.
//!
//! - [`flow`]: the algorithm of docs/ALGORITHM.md, pure Rust (no I/O, no UI, no web).
//! - [`io`]: bytes ↔ sessions: archives and folders, mesh readers, sidecars, summary.json.
//! - [`render`]: the mesh to draw for a step and the camera; wgpu pipelines on the web.
//! - [`app`]: the viewer state; the egui page on the web.
//! - [`synth`]: seeded synthetic sessions for tests and benchmarks.
//! - [`words`]: counts with the right plural, for messages.

pub mod app;
pub mod flow;
pub mod io;
pub mod render;
pub mod synth;
pub mod words;
pub mod worker;
