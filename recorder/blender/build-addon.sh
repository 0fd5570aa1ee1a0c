#!/usr/bin/env bash
# Packs the add-on as one zip to install from Blender's Preferences > Add-ons > Install:
# the same zip as `threedflow addon` and the page's "Blender recorder add-on" button.
# Usage: build-addon.sh [OUT.zip]   (default: recorder/blender/threedflow_recorder.zip)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(realpath -m "${1:-$here/threedflow_recorder.zip}")"
cd "$here/../.."
cargo run --release --quiet --bin threedflow -- addon -o "$out"
