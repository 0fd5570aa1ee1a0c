#!/usr/bin/env bash
# A big session in the page against the CLI (issue: big sessions). Makes the synthetic
# session with `synth` (default: 301 snapshots, 12 M faces, 165 MB), times the CLI's
# `summarize` on it (wall time and peak resident memory, /usr/bin/time), then opens it in
# headless Chromium (SwiftShader WebGL2) picked from disk and by ?url=: time to ready,
# wasm memory of page and worker, Chromium's memory at peak, the page's long tasks.
#   scripts/bench-big.sh [OUT_DIR] [SYNTH ARGS…]
#   (default /tmp/bench-big, --grid 200 --edits 300 --sculpt --seed 3)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-/tmp/bench-big}
shift || true
ARGS=("$@")
[ ${#ARGS[@]} -gt 0 ] || ARGS=(--grid 200 --edits 300 --sculpt --seed 3)
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$HOME/.cache/threedflow/target}
mkdir -p "$OUT"
cargo build --release --quiet --bin threedflow
CLI=$CARGO_TARGET_DIR/release/threedflow
NAME="synth-$(echo "${ARGS[*]}" | tr -c 'a-z0-9\n' '-' | tr -s '-' | sed 's/^-//;s/-$//').zip"
[ -f "$OUT/$NAME" ] || "$CLI" synth "${ARGS[@]}" -o "$OUT/$NAME"
echo "session: $OUT/$NAME ($(stat -c %s "$OUT/$NAME") bytes)"
for i in 1 2 3; do
  /usr/bin/time -f "cli summarize: %e s wall, %M KiB peak resident" "$CLI" summarize "$OUT/$NAME" -o "$OUT/summary.json" 2>&1 >/dev/null | grep "cli summarize"
done
[ -f dist/index.html ] || trunk build --release
PERF_BIG=1 PERF_DIR="$OUT" PERF_FILE="$NAME" ONLY="perf: a big session" node tests/browser/run.mjs dist
