"""Scripted session for the recorder test: run inside Blender with a window (Xvfb):

    xvfb-run -a blender --factory-startup --python recorder/blender/test_recorder.py -- OUT_DIR

Builds a ~98k-face cube, records: the subdivision, sculpt strokes, an object move and an
edit-mode extrude, then stops (writing OUT_DIR/session.zip) and prints the cost per
snapshot. Each step runs from a timer so the recorder's own timer runs in between, as it
does while an artist works.
"""

import os
import sys

import bpy

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import threedflow_recorder as rec  # noqa: E402

out = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "/tmp/3dflow-rec"
rec.register()


def view3d():
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return win, area, region


def stroke(k):
    win, area, region = view3d()
    cx, cy = region.width / 2, region.height / 2
    pts = []
    for i in range(12):
        mx = cx - 120 + 20 * i
        my = cy - 60 + 30 * k
        loc = (-0.6 + 0.1 * i, -0.3 + 0.2 * k, 1.0)  # on the top face (the brush acts there)
        pts.append({"name": "", "location": loc, "mouse": (mx, my), "mouse_event": (mx, my), "pressure": 1.0,
                    "size": 60.0, "pen_flip": False, "time": i * 0.01, "is_start": i == 0, "x_tilt": 0.0, "y_tilt": 0.0})
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.sculpt.brush_stroke(stroke=pts, mode="NORMAL")


def step_setup():
    cube = bpy.data.objects.get("Cube")
    bpy.context.view_layer.objects.active = cube
    cube.select_set(True)
    root = os.path.join(out, "session")
    rec.start(root)
    return None


def step_subdivide():
    cube = bpy.context.view_layer.objects.active
    m = cube.modifiers.new("sub", "SUBSURF")
    m.levels = 7
    m.subdivision_type = "SIMPLE"
    bpy.ops.object.modifier_apply(modifier="sub")


def step_sculpt_mode():
    bpy.ops.object.mode_set(mode="SCULPT")


def step_object_mode():
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.ops.transform.translate(value=(0.3, 0, 0))


def step_extrude():
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="DESELECT")
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.context.view_layer.objects.active.data.polygons[0].select = True
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.extrude_region_shrink_fatten(TRANSFORM_OT_shrink_fatten={"value": 0.2})
    bpy.ops.object.mode_set(mode="OBJECT")


def step_stop():
    path = rec.stop()
    secs = rec._State.seconds
    mean = sum(secs[1:]) / max(1, len(secs) - 1)
    faces = len(bpy.context.view_layer.objects.active.data.polygons)
    print(f"RECORDER: {rec._State.count} snapshots, {faces} faces, mean save {mean * 1000:.1f} ms, max {max(secs) * 1000:.1f} ms -> {path}")
    bpy.ops.wm.quit_blender()


steps = [step_setup, step_subdivide, step_sculpt_mode] + [lambda k=k: stroke(k) for k in range(4)] + [step_object_mode, step_extrude, step_stop]


def run_next():
    if not steps:
        return None
    f = steps.pop(0)
    try:
        f()
    except Exception as e:
        print("RECORDER TEST STEP FAILED:", getattr(f, "__name__", f), e)
        import traceback
        traceback.print_exc()
        bpy.ops.wm.quit_blender()
        return None
    return 1.0


bpy.app.timers.register(run_next, first_interval=1.0)
