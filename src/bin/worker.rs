//! The web worker entry (trunk builds it with `data-type="worker"`).

#[cfg(target_arch = "wasm32")]
fn main() {
    threedflow::worker::run::start();
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    eprintln!("the worker runs only in the browser (wasm32)");
}
