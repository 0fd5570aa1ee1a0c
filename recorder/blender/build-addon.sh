#!/usr/bin/env bash
# Packs the add-on as one zip to install from Blender's Preferences > Add-ons > Install.
# Usage: build-addon.sh [OUT.zip]   (default: recorder/blender/threedflow_recorder.zip)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(realpath -m "${1:-$here/threedflow_recorder.zip}")"
rm -f "$out"
cd "$here"
python3 -c "
import zipfile, os, sys
with zipfile.ZipFile(sys.argv[1], 'w', zipfile.ZIP_DEFLATED) as z:
    for f in sorted(os.listdir('threedflow_recorder')):
        if f.endswith('.py'):
            z.write(os.path.join('threedflow_recorder', f), 'threedflow_recorder/' + f)
" "$out"
echo "wrote $out"
