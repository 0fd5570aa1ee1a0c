#!/usr/bin/env bash
# The .3dflow bundle against the session zip: size, and time to ready in the page (headless
# Chromium, SwiftShader WebGL2) opening each by ?url= from loopback, for the shared
# sessions (when present), the demo and a 100-snapshot × 100 k-face synthetic session.
#   scripts/bench-bundle.sh [OUT_DIR]       (default /tmp/bench-bundle)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-/tmp/bench-bundle}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$HOME/.cache/threedflow/target}
mkdir -p "$OUT"
cargo build --release --quiet --bin threedflow
CLI=$CARGO_TARGET_DIR/release/threedflow
cp static/demo.zip "$OUT/demo.zip"
for z in ../shared/data/*.zip; do [ -f "$z" ] && cp "$z" "$OUT/"; done
[ -f "$OUT/synth-100k.zip" ] || "$CLI" synth --grid 316 --edits 99 --sculpt --seed 1 -o "$OUT/synth-100k.zip"
printf '%-40s %12s %12s %8s %10s\n' session zip_bytes bundle_bytes ratio cli_bundle_s
for z in "$OUT"/*.zip; do
  b="${z%.zip}.3dflow"
  t0=$(date +%s.%N)
  "$CLI" bundle "$z" -o "$b" 2>/dev/null
  t1=$(date +%s.%N)
  zs=$(stat -c %s "$z"); bs=$(stat -c %s "$b")
  printf '%-40s %12d %12d %7.1f%% %10.2f\n' "$(basename "$z")" "$zs" "$bs" "$(echo "100*$bs/$zs" | bc -l)" "$(echo "$t1-$t0" | bc -l)"
done
[ -f dist/index.html ] || trunk build --release
PERF_BUNDLE=1 PERF_DIR="$OUT" ONLY="perf: bundle" node tests/browser/run.mjs dist
