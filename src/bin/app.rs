//! The page's wasm entry (trunk builds it with `--features web`).

#[cfg(target_arch = "wasm32")]
fn main() {
    threedflow::app::web::start();
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    eprintln!("the app runs only in the browser: use `trunk serve` (see README)");
}
