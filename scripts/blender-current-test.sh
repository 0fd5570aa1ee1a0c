#!/usr/bin/env bash
# Runs the recorder's windowless checks (recorder/blender/test_background.py) and installs
# the add-on zip (test_install.py) on a current Blender: the bpy module from PyPI, kept in
# a virtual environment under ~/.cache. Skips, saying so, where it cannot be installed (no
# network, or a Python the wheel is not for).
set -uo pipefail
cd "$(dirname "$0")/.."
BPY_VERSION=5.0.1  # the newest bpy with a wheel for Debian 12's Python 3.11
env="${XDG_CACHE_HOME:-$HOME/.cache}/threedflow/bpy-$BPY_VERSION"
skip() { echo "SKIPPED: the recorder on Blender $BPY_VERSION ($1)"; exit 0; }
if ! "$env/bin/python" -c "import bpy" >/dev/null 2>&1; then
  echo "[blender $BPY_VERSION] installing the bpy module into $env (once; about 1 GB)" >&2
  rm -rf "$env"
  python3 -m venv "$env" >/dev/null 2>&1 || skip "python3 -m venv is not available"
  "$env/bin/pip" install -q "bpy==$BPY_VERSION" >/dev/null 2>&1 || { rm -rf "$env"; skip "pip could not install bpy==$BPY_VERSION here"; }
fi
set -e
out=$(mktemp -d)
timeout 600 "$env/bin/python" recorder/blender/test_background.py "$out" > "$out/log" 2>&1 || {
  echo "the recorder failed on Blender $BPY_VERSION:"; tail -30 "$out/log"; exit 1; }
grep "BACKGROUND" "$out/log"
grep -q "BACKGROUND CHECKS PASSED" "$out/log" || { echo "the checks did not run"; tail -30 "$out/log"; exit 1; }
bash recorder/blender/build-addon.sh "$out/addon.zip" >/dev/null
BLENDER_USER_SCRIPTS="$out/user-scripts" timeout 300 "$env/bin/python" recorder/blender/test_install.py "$out/addon.zip" > "$out/install.log" 2>&1 || {
  echo "installing the add-on zip failed on Blender $BPY_VERSION:"; tail -30 "$out/install.log"; exit 1; }
grep "INSTALL" "$out/install.log"
grep -q "INSTALL CHECKS PASSED" "$out/install.log" || { echo "the install checks did not run"; exit 1; }
rm -rf "$out"
