//! The page ↔ worker protocol (plain data, both ends) and, on wasm32 with the `web`
//! feature, the worker's message loop.
//!
//! Page → worker: `{kind:"open", name, data: ArrayBuffer, weights}` (a zip),
//! `{kind:"files", name, files:[{name, data}], weights}` (loose snapshots),
//! `{kind:"summarize", weights}`, `{kind:"adopt", data}` (a fresh worker takes the page's
//! session after a cancel). Worker → page: `{kind:"ready"}` first (messages sent
//! before it would be lost), `{kind:"progress", phase, done, total}`,
//! `{kind:"session", data, info}` once read, `{kind:"summary", json, seconds}`,
//! `{kind:"error", message}`. Cancel is `Worker.terminate()` and a fresh worker: the
//! engine runs synchronously, so terminating is the one way to stop it at once.

#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod run;

/// Parses `"2,1,4,14"`-style weights sent as four numbers.
pub fn weights_from(v: &[f64]) -> Option<crate::flow::Weights> {
    let w: [f64; 4] = v.try_into().ok()?;
    let w = crate::flow::Weights(w);
    w.validate().ok().map(|_| w)
}
