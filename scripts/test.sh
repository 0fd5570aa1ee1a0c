#!/usr/bin/env bash
# Runs every test: lints, native tests, the engine tests on wasm32, and (once the web app
# is built) the browser tests. Installs what is missing first. Used by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n=== %s\n' "$*" >&2; }

step "tools"
bash scripts/install-tools.sh

step "format"
cargo fmt --all -- --check

step "Python lint of the Blender add-on and its tests (pyflakes from PyPI)"
if ! python3 -m pyflakes --version 2>/dev/null | grep -q '^4\.1\.0'; then
  python3 -m pip install --quiet --disable-pip-version-check pyflakes==4.1.0
fi
python3 -m pyflakes recorder/blender

step "clippy (native and wasm32)"
cargo clippy --release --all-targets -- -D warnings
cargo clippy --release --target wasm32-unknown-unknown --features web --lib --bins -- -D warnings

step "native tests"
cargo test --release

step "engine tests on wasm32 (Node.js, wasm-bindgen-test-runner)"
cargo test --release --target wasm32-unknown-unknown --test wasm

step "Blender recorder (skipped, with a note, where Blender cannot be installed)"
bash scripts/blender-test.sh

step "Blender recorder on a current Blender (bpy module; skipped, with a note, where it cannot be installed)"
bash scripts/blender-current-test.sh

if [ -x scripts/browser-test.sh ]; then
  step "web app in headless Chromium"
  bash scripts/browser-test.sh
fi
step "all tests passed"
