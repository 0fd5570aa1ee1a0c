//! The viewer. Everything here but `web` is plain Rust, tested natively: [`state`]
//! (timeline rows, selection, playback), [`layout`] (where things go on the page),
//! [`weights`] (the settings' weight fields), [`theme`] (colours and their contrast).
//! The egui/web layer (`web` feature, wasm32) reads them and pushes commands.

pub mod layout;
pub mod state;
pub mod theme;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod web;
pub mod weights;
