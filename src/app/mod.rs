//! The viewer. [`state`] is plain Rust (timeline rows, selection, playback) and is tested
//! natively; the egui/web layer (`web` feature, wasm32) reads it and pushes commands.

pub mod state;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod web;
