#!/usr/bin/env bash
# Builds of the page in turn on one big session, the CLI's `summarize` before each page
# run: for telling two builds apart on a machine whose speed changes from one minute to
# the next (BENCHMARKS.md). Each DIST is a `trunk build --release --dist DIR` output.
#   scripts/bench-turns.sh ROUNDS FILE DIST...
#   (FILE in PERF_DIR, default /tmp/bench-big, as scripts/bench-big.sh makes it;
#   PERF_CHOOSER_MS=1500 passes through: that long in the file chooser)
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=$1
FILE=$2
shift 2
DIR=${PERF_DIR:-/tmp/bench-big}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$HOME/.cache/threedflow/target}
cargo build --release --quiet --bin threedflow
CLI=$CARGO_TARGET_DIR/release/threedflow
for _ in $(seq "$ROUNDS"); do
  for dist in "$@"; do
    /usr/bin/time -f "CLI %e s wall" "$CLI" summarize "$DIR/$FILE" -o /tmp/bench-turns-summary.json 2>&1 | tail -1
    echo "== $dist"
    PERF_LONG=1 PERF_SAMPLE=0 PERF_HOW=picked PERF_BIG=1 PERF_DIR="$DIR" PERF_FILE="$FILE" \
      ONLY="perf: a big session" node tests/browser/run.mjs "$(realpath "$dist")" 2>&1 \
      | grep -E "ready in|error after|FAIL" || true
  done
done
