#!/usr/bin/env bash
# Coverage-guided fuzzing of every reader (cargo-fuzz + libFuzzer on the nightly toolchain).
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     (default: 1200 s, every target)
#
# Installs cargo-fuzz from crates.io when missing, builds the targets in fuzz/ (address
# sanitizer, debug assertions), seeds each corpus from the project's own sessions (the
# demo, the shared sessions when present, bundles and summaries the CLI writes, the
# regression inputs in tests/fuzz/), and runs JOBS (2) targets at a time. A run that takes
# longer than TIMEOUT (10) s on one input (a hang) or allocates more than 1 GiB at once counts as a
# finding. Leak detection is off: the readers' second thread (inflate and parse beside
# the diff) leaves glibc's 32-byte thread-exit record, which LeakSanitizer reports as a
# leak on every input; leaks are not what is looked for here. On a loaded machine raise
# TIMEOUT (e.g. TIMEOUT=30): the sanitizer build is some 100× slower than a release one,
# and a seed as big as the demo's bundle then passes 10 s when the cores are shared. Logs, corpora and findings live under ~/.cache/threedflow/fuzz; the last
# lines of each log (executions, coverage) are printed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
SECS=${1:-1200}
shift || true
ALL=(zip files obj ply stl gltf sidecar summary bundle wire)
TARGETS=("${@:-${ALL[@]}}")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL[@]}")
JOBS=${JOBS:-2}
WORK=${FUZZ_DIR:-$HOME/.cache/threedflow/fuzz}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$HOME/.cache/threedflow/target}
FUZZ_TARGET_DIR=$HOME/.cache/threedflow/fuzz-target
mkdir -p "$WORK"/{corpus,seeds,logs,artifacts}

command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --version 0.13.2 --locked
for t in "${TARGETS[@]}"; do
  cargo +nightly fuzz build --target-dir "$FUZZ_TARGET_DIR" "$t" >/dev/null 2>&1 || {
    echo "fuzz target $t does not build"; exit 1; }
done

# Seeds.
cargo build --release --quiet --bin threedflow
CLI=$CARGO_TARGET_DIR/release/threedflow
S=$WORK/seeds
mkdir -p "$S"/{zip,files,obj,ply,stl,gltf,sidecar,summary,bundle,wire}
ZIPS=(static/demo.zip)
for z in ../shared/data/*.zip ../shared/data/blender_exports/*.zip; do [ -f "$z" ] && ZIPS+=("$z"); done
"$CLI" synth --grid 6 --edits 8 --seed 7 -o "$S/zip/synth-small.zip" 2>/dev/null
for z in "${ZIPS[@]}"; do
  b=$(basename "$z" .zip)
  # Small zips whole; from every zip a few entries of each kind, smallest first.
  # Zips under 300 kB whole: a bigger one takes longer than the 10 s timeout to read
  # under the sanitizer, which libFuzzer would report as a hang.
  [ "$(stat -c %s "$z")" -lt 300000 ] && cp "$z" "$S/zip/$b.zip"
  python3 - "$z" "$S" "$b" <<'PY'
import sys, zipfile, os
z, S, b = sys.argv[1:]
kinds = {'.obj': 'obj', '.ply': 'ply', '.stl': 'stl', '.glb': 'gltf', '.gltf': 'gltf', '.json': 'sidecar'}
with zipfile.ZipFile(z) as f:
    infos = sorted(f.infolist(), key=lambda i: i.file_size)
    taken = {}
    for i in infos:
        ext = os.path.splitext(i.filename)[1].lower()
        k = kinds.get(ext)
        if not k or taken.get(k, 0) >= 4 or i.file_size > 400_000:
            continue
        taken[k] = taken.get(k, 0) + 1
        data = f.read(i)
        name = f"{b}-{os.path.basename(i.filename)}"
        open(os.path.join(S, k, name), 'wb').write(data)
        sel = {'obj': 0, 'ply': 1, 'stl': 2, 'gltf': 3, 'sidecar': 5}[k]
        open(os.path.join(S, 'files', name), 'wb').write(bytes([sel]) + data)
PY
done
for z in static/demo.zip "$S/zip/synth-small.zip"; do
  b=$(basename "$z" .zip)
  "$CLI" bundle "$z" -o "$S/bundle/$b.3dflow" 2>/dev/null
  "$CLI" bundle "$z" --exact --view "level=3&step=1" -o "$S/bundle/$b-exact.3dflow" 2>/dev/null
  "$CLI" summarize "$z" -o "$S/summary/$b.json" 2>/dev/null
done
printf '\x01{"kind":"summarize","weights":[2,1,4,14],"cost":"paper"}' > "$S/wire/summarize"
printf '\x04{"kind":"open","name":"a.zip","weights":[2,1,4,14]}' > "$S/wire/open"
printf '\x02{"kind":"progress","phase":"graph","done":1,"total":2}' > "$S/wire/progress"
printf '\x05{"kind":"session","info":{"snapshots":2,"skipped":[],"seconds":0.1}}' > "$S/wire/session"
for t in "${TARGETS[@]}"; do
  mkdir -p "$WORK/corpus/$t" "$WORK/artifacts/$t"
  [ -d "tests/fuzz/$t" ] && cp -n tests/fuzz/"$t"/* "$S/$t/" 2>/dev/null || true
done

run() {
  local t=$1
  cargo +nightly fuzz run --target-dir "$FUZZ_TARGET_DIR" "$t" "$WORK/corpus/$t" "$S/$t" -- \
    -max_total_time="$SECS" -timeout="${TIMEOUT:-10}" -rss_limit_mb=2560 -malloc_limit_mb=1024 \
    -max_len=1048576 -detect_leaks=0 -artifact_prefix="$WORK/artifacts/$t/" -print_final_stats=1 \
    > "$WORK/logs/$t.log" 2>&1 && echo "$t: done" || echo "$t: FINDING (see $WORK/logs/$t.log, $WORK/artifacts/$t/)"
}
running=0
for t in "${TARGETS[@]}"; do
  run "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then wait -n; running=$((running - 1)); fi
done
wait
for t in "${TARGETS[@]}"; do
  echo "== $t"
  grep -E "^#[0-9]+.*(DONE|cov:)" "$WORK/logs/$t.log" | tail -1 || true
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$WORK/logs/$t.log" || true
  ls "$WORK/artifacts/$t" 2>/dev/null | head -5
done
