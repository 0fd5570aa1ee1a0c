#!/usr/bin/env bash
# Builds the page (installing the wasm32 target, trunk and wasm-bindgen-cli when missing)
# and serves it with the bundled demo session at http://127.0.0.1:8080/.
#
# The served build goes to target/serve/ (it holds trunk's live-reload script, which only
# works under `trunk serve`). The folder to put on a static host is dist/, made by
# `trunk build --release`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-tools.sh --no-browser
echo "3DFlow: building and serving at http://127.0.0.1:${PORT:-8080}/ (Ctrl-C stops)" >&2
exec trunk serve --release --dist target/serve --address 127.0.0.1 --port "${PORT:-8080}"
