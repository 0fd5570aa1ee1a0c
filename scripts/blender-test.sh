#!/usr/bin/env bash
# Records a scripted session with the Blender add-on (Blender with a window, under Xvfb, with
# simulated mouse and keyboard input), checks its snapshots and sidecars, then summarizes
# the zip with the CLI. Skips, saying so, when Blender cannot be installed.
set -uo pipefail
cd "$(dirname "$0")/.."
SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
if ! command -v blender >/dev/null || ! command -v xvfb-run >/dev/null; then
  echo "[blender] installing Debian's blender, xvfb and python3-numpy" >&2
  if ! { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq blender xvfb python3-numpy >/dev/null; }; then
    echo "SKIPPED: the Blender recorder test (Blender could not be installed here)"
    rm -f tests/browser/out/blender-session.zip
    exit 0
  fi
fi
set -e
out=$(mktemp -d)
# Time limits guard against a hang; a busy 2-core machine with software GL needs minutes.
rc=0
timeout 900 xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate --python-exit-code 1 \
  --python recorder/blender/test_recorder.py -- "$out" > "$out/blender.log" 2>&1 || rc=$?
if [ "$rc" != 0 ]; then
  if [ "$rc" = 124 ]; then echo "blender run timed out after 900 s:"; else echo "blender run failed (exit $rc):"; fi
  tail -40 "$out/blender.log"; exit 1
fi
grep "RECORDER" "$out/blender.log"
grep -q "RECORDER CHECKS PASSED" "$out/blender.log" || { echo "the recorder's checks did not run:"; tail -40 "$out/blender.log"; exit 1; }
if grep -q "^Traceback" "$out/blender.log"; then echo "Python raised in Blender:"; grep -A12 "^Traceback" "$out/blender.log" | head -40; exit 1; fi
timeout 300 blender -b --factory-startup --python-exit-code 1 --python recorder/blender/test_background.py -- "$out/bg" > "$out/bg.log" 2>&1 || {
  echo "windowless recorder checks failed:"; tail -30 "$out/bg.log"; exit 1; }
grep "BACKGROUND" "$out/bg.log"
bash recorder/blender/build-addon.sh "$out/addon.zip" >/dev/null
BLENDER_USER_SCRIPTS="$out/user-scripts" timeout 300 blender -b --factory-startup --python-exit-code 1 \
  --python recorder/blender/test_install.py -- "$out/addon.zip" > "$out/install.log" 2>&1 || {
  echo "installing the add-on zip failed:"; tail -30 "$out/install.log"; exit 1; }
grep "INSTALL" "$out/install.log"
test -f "$out/session.zip" || { echo "no session.zip written"; exit 1; }
if ls "$out"/session/*.partial >/dev/null 2>&1; then echo "a half-written snapshot was left"; exit 1; fi
cargo run --release --quiet --bin threedflow -- summarize "$out/session.zip" -o "$out/summary.json"
# Blender quit in the middle of the second recording: the folder is a complete session.
if ls "$out"/quit-mid-session/*.partial >/dev/null 2>&1; then echo "quitting left a half-written snapshot"; exit 1; fi
q=$(cargo run --release --quiet --bin threedflow -- info "$out/quit-mid-session" | head -1)
echo "after quitting mid-session: $q"
case "$q" in *": 2 snapshots"*) ;; *) echo "expected the 2 snapshots saved before quitting"; exit 1;; esac
n=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['snapshots']))" "$out/summary.json")
if [ "$n" -lt 9 ]; then echo "expected at least 9 snapshots, got $n"; exit 1; fi
echo "blender recorder: $n snapshots summarized"
# Kept for the browser tests, which open it in the page when it is there.
mkdir -p tests/browser/out && cp "$out/session.zip" tests/browser/out/blender-session.zip
cp "$out/recording.png" tests/browser/out/blender-recording.png  # the panel while recording
rm -rf "$out"
