"""The recorder without a window, on any Blender: the bpy module from PyPI (a current
release) or `blender -b`. Strokes and input need a window (test_recorder.py); this checks
what does not: the add-on registers, Start refuses a non-mesh and saves the mesh, an
applied modifier and an edit in Sculpt mode become snapshots (an edit to another object
does not) with their sidecars (brush, radius, strength read through this release's API),
Stop writes a zip, and opening another file stops the recording (writing its zip). Exits
non-zero when a check fails.

    python test_background.py OUT_DIR          # with `pip install bpy`
    blender -b --factory-startup --python test_background.py -- OUT_DIR
"""

import json
import os
import sys
import zipfile

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import threedflow_recorder as rec  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
out = args[0] if args else "/tmp/3dflow-bg"


def fail(msg):
    print("BACKGROUND TEST FAILED:", msg, flush=True)
    sys.stdout.flush()
    os._exit(1)


def settle():
    """What the recorder's timer does once a change has settled (timers need a window)."""
    rec._poll()
    rec._State.dirty_at = 0.0 if rec._State.dirty_at is not None else None
    rec._poll()


rec.register()
bpy.context.view_layer.objects.active = bpy.data.objects["Camera"]
try:
    rec.start(os.path.join(out, "camera"))
    fail("Start with a camera active did not refuse")
except ValueError as e:
    print("BACKGROUND: Start with a camera active:", e, flush=True)
cube = bpy.data.objects["Cube"]
bpy.context.view_layer.objects.active = cube
rec.start(os.path.join(out, "session"))
m = cube.modifiers.new("sub", "SUBSURF")
m.levels = 4
bpy.ops.object.modifier_apply(modifier="sub")
settle()
# Another object edited mid-session is not the recorded one: no snapshot.
bpy.ops.mesh.primitive_uv_sphere_add()
sphere = bpy.context.view_layer.objects.active
sphere.data.vertices[0].co.z += 1.0
sphere.data.update()
settle()
bpy.context.view_layer.objects.active = cube
bpy.ops.object.mode_set(mode="SCULPT")
rec._poll()  # the first look at the positions in Sculpt mode
me = cube.data
for i in range(0, len(me.vertices), 7):
    me.vertices[i].co.z += 0.05
settle()
path = rec.stop()
# Opening another file while recording ends the session (its zip is written) and records
# nothing of the new file.
rec.start(os.path.join(out, "before-new-file"))
bpy.ops.wm.read_homefile()
if rec._State.folder is not None or not os.path.exists(os.path.join(out, "before-new-file.zip")):
    fail("opening another file did not stop the recording and write its zip")
rec.unregister()
with zipfile.ZipFile(path) as z:
    names = sorted(n for n in z.namelist() if n.endswith(".ply"))
    sides = [json.loads(z.read(n[:-4] + ".json")) for n in names]
tools = [s["tool"] for s in sides]
print(f"BACKGROUND: Blender {bpy.app.version_string}: {len(names)} snapshots, tools {tools}", flush=True)
if tools != ["start", "object.edit", "sculpt.brush_stroke"]:
    fail(f"tools {tools}")
s = sides[2]
for key in ("brush", "sculpt_tool", "radius", "radius_px", "strength"):
    if s.get(key) in (None, "", "UNKNOWN"):
        fail(f"the Sculpt-mode sidecar lacks {key}: {s}")
print("BACKGROUND sidecar:", {k: s[k] for k in ("brush", "sculpt_tool", "radius", "radius_px", "strength")}, flush=True)
print("BACKGROUND CHECKS PASSED", flush=True)
