//! The page ↔ worker protocol ([`protocol`]: one typed message each way, both ends) and,
//! on wasm32 with the `web` feature, how it crosses `postMessage` ([`wire`]) and the
//! worker's message loop ([`run`]), with the helper workers that inflate and parse a zip's
//! snapshots for it ([`helper_protocol`], [`helpers`], [`helper`]). Cancel is `Worker.terminate()` and
//! a fresh worker (its helpers go with it): the engine runs synchronously, so terminating
//! is the one way to stop it at once.

#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod blob;
pub mod budget;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod helper;
pub mod helper_protocol;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod helpers;
pub mod marks;
pub mod prefetch;
pub mod protocol;
pub mod quality;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod run;
pub mod steps;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod wire;
