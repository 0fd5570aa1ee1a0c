#!/usr/bin/env bash
# Builds the page with trunk and runs the browser tests in Debian's headless Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-tools.sh
trunk build --release
node tests/browser/run.mjs dist
