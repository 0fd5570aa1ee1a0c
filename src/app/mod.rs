//! The viewer. Everything here but `web` builds and is tested natively: [`command`]
//! (what the page can be asked to do), [`describe`] (a step in words), [`filter`] (the spatial filter), [`state`] (timeline rows, selection, playback),
//! [`status`] (what `threedflow.status()` returns), [`step_cache`] (the selected step as
//! drawn, cached per step and display, with its from-scratch twin),
//! [`panels`] (the top bar, settings and timeline in plain egui, sending commands),
//! [`layout`] (where things go on the page), [`weights`] (the settings' weight fields),
//! [`theme`] (colours and their contrast). The web layer (`web` feature, wasm32) holds
//! the app, lays the panels out, runs their commands and talks to the browser.

pub mod command;
pub mod compare;
pub mod describe;
pub mod export;
pub mod filter;
pub mod layout;
pub mod link;
pub mod panels;
pub mod state;
pub mod status;
pub mod step_cache;
pub mod theme;
pub mod video;
pub mod warp;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod web;
pub mod weights;
