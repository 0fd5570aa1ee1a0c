#!/usr/bin/env bash
# A big session in the page against the CLI (issue: big sessions). Makes the synthetic
# session with `synth` (default: 301 snapshots, 12 M faces, 165 MB), times the CLI's
# `summarize` on it (wall time and peak resident memory, /usr/bin/time) and opens it in
# headless Chromium (SwiftShader WebGL2) picked from disk and by ?url= (PERF_HOW picks
# one), in turn, three times (RUNS): time to ready, and the median of ready over the
# CLI's (the mean of its runs just before and just after). Then once more: wasm memory
# of page and worker, Chromium's memory at peak, the page's long tasks. Ready ends at
# the page's first animation frame that finds the new session's first step drawn.
# PERF_CHOOSER_MS=1500: that long in the file chooser before the pick, as a visitor
# takes (else the pick comes at once, while the page still draws the click's frames).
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
[ -f dist/index.html ] || trunk build --release
# Timing: the CLI and the page in turn, RUNS times (3 unless given). The page's runs
# sample no memory (PERF_SAMPLE=0): reading every Chromium process's smaps_rollup every
# 100 ms costs the driver a fifth of a core, which a 2-core machine takes from the page.
# The CLI runs before the first page run and after each one; each page's ready is
# divided by the mean of the CLI's wall times just before and just after it: this
# machine's speed changes from one minute to the next (the same build measured 1.8x in a
# quiet half hour and 3.0x in a busy one), so the median of those ratios is printed.
cli_run() {
  /usr/bin/time -f "cli summarize: %e s wall, %M KiB peak resident" "$CLI" summarize "$OUT/$NAME" \
    -o "$OUT/summary.json" 2>&1 >/dev/null | grep "cli summarize"
}
wall() { echo "$1" | sed -E 's/.*: ([0-9.]+) s wall.*/\1/'; }
RATIOS=()
cli=$(cli_run)
echo "$cli"
for i in $(seq "${RUNS:-3}"); do
  page=$(PERF_SAMPLE=0 PERF_BIG=1 PERF_DIR="$OUT" PERF_FILE="$NAME" ONLY="perf: a big session" node tests/browser/run.mjs dist | grep -E "ready in|error after|drew")
  echo "$page"
  after=$(cli_run)
  echo "$after"
  c=$(awk -v a="$(wall "$cli")" -v b="$(wall "$after")" 'BEGIN { print (a + b) / 2 }')
  for r in $(echo "$page" | sed -nE 's/.*ready in ([0-9.]+) s.*/\1/p'); do
    RATIOS+=("$(awk -v r="$r" -v c="$c" 'BEGIN { printf "%.2f", r / c }')")
  done
  cli=$after
done
if [ ${#RATIOS[@]} -gt 0 ]; then
  echo "ready / the mean of the CLI's just before and after: ${RATIOS[*]}; median $(printf '%s\n' "${RATIOS[@]}" | sort -n | awk '{ v[NR] = $1 } END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }')"
fi
# Memory: once more, sampled every 100 ms.
PERF_BIG=1 PERF_DIR="$OUT" PERF_FILE="$NAME" ONLY="perf: a big session" node tests/browser/run.mjs dist
