"""Installs the add-on zip the way an artist does (Preferences > Add-ons > Install, then
enable) and checks that its operators and panel are there. Run with BLENDER_USER_SCRIPTS
pointing at a scratch folder so that the user's own Blender setup is left alone:

    BLENDER_USER_SCRIPTS=$(mktemp -d) blender -b --factory-startup --python test_install.py -- ZIP
    BLENDER_USER_SCRIPTS=$(mktemp -d) python test_install.py ZIP      # the bpy module
"""

import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
zip_path = os.path.abspath(args[0])
if not os.environ.get("BLENDER_USER_SCRIPTS"):
    print("INSTALL TEST FAILED: set BLENDER_USER_SCRIPTS to a scratch folder", flush=True)
    os._exit(1)
bpy.ops.preferences.addon_install(filepath=zip_path)
bpy.ops.preferences.addon_enable(module="threedflow_recorder")
ok = hasattr(bpy.types, "THREEDFLOW_PT_panel") and hasattr(bpy.ops.threedflow, "start") and hasattr(bpy.ops.threedflow, "stop")
print(f"INSTALL: Blender {bpy.app.version_string}: add-on installed from {os.path.basename(zip_path)}, enabled: {ok}", flush=True)
if not ok:
    print("INSTALL TEST FAILED: the add-on's panel or operators are missing", flush=True)
    os._exit(1)
bpy.ops.preferences.addon_disable(module="threedflow_recorder")
print("INSTALL CHECKS PASSED", flush=True)
