#!/usr/bin/env bash
# Packs the add-on as one zip to install from Blender's Preferences > Add-ons > Install.
set -euo pipefail
cd "$(dirname "$0")"
out="${1:-threedflow_recorder.zip}"
rm -f "$out"
python3 -c "
import zipfile, os, sys
with zipfile.ZipFile(sys.argv[1], 'w', zipfile.ZIP_DEFLATED) as z:
    for f in sorted(os.listdir('threedflow_recorder')):
        if f.endswith('.py'):
            z.write(os.path.join('threedflow_recorder', f), 'threedflow_recorder/' + f)
" "$out"
echo "wrote $(pwd)/$out"
