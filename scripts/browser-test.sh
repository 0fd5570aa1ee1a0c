#!/usr/bin/env bash
# Builds the page with trunk and runs the browser tests in Debian's headless Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-tools.sh
trunk build --release
# A session bigger than the demo (301 snapshots), to cancel in every phase of opening it.
mkdir -p tests/browser/out
if [ ! -f tests/browser/out/big.zip ]; then
  cargo run --release --quiet --bin threedflow -- synth -o tests/browser/out/big.zip \
    --grid 40 --edits 300 --sculpt --seed 3
fi
# The demo summarized natively: the page's summary of it (read by its helper workers)
# must be the same file.
cargo run --release --quiet --bin threedflow -- summarize static/demo.zip \
  -o tests/browser/out/demo-summary.json
node tests/browser/run.mjs dist
