"""Scripted session for the recorder test: run inside Blender with a window (Xvfb), with
simulated input so that strokes and operators go through Blender's own event handling, as
an artist's do:

    xvfb-run -a blender --factory-startup --enable-event-simulate \
        --python recorder/blender/test_recorder.py -- OUT_DIR

Records: a subdivision to ~98k faces, three sculpt strokes (mouse drags in the viewport,
with pauses), a quick dab, a stroke undone at once with Ctrl+Z, and an edit-mode extrude
(E, drag, click); then stops (writing OUT_DIR/session.zip),
checks the snapshots and sidecars, and prints the cost per snapshot. Each step runs from a
timer so that the recorder's own timer runs in between, as it does while an artist works.
Exits with status 1 when a check fails.
"""

import json
import os
import sys
import traceback
import zipfile

import bpy

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import threedflow_recorder as rec  # noqa: E402

out = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "/tmp/3dflow-rec"
rec.register()
STROKES = 3


def fail(msg):
    print("RECORDER TEST FAILED:", msg, flush=True)
    os._exit(1)


def view3d():
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return win, region


def events(*evs):
    """Simulated input, in pixels from the viewport's centre."""
    win, region = view3d()
    cx, cy = region.x + region.width // 2, region.y + region.height // 2
    for kind, value, dx, dy, mods in evs:
        win.event_simulate(type=kind, value=value, x=cx + dx, y=cy + dy, **mods)


def move(dx, dy):
    return ("MOUSEMOVE", "NOTHING", dx, dy, {})


def stroke_start(k):
    return lambda: events(move(-60, -40 + 40 * k))


def stroke(k):
    """A left-button drag across the mesh, spread over several steps (with the recorder's
    timer running between them, as during a real stroke, including pauses longer than the
    recorder's settle time while the button is held)."""
    y = -40 + 40 * k
    xs = list(range(-60, 41, 5))  # stays on the cube's faces in the default view
    parts = [xs[:3], xs[3:9], xs[9:15], xs[15:]]
    run = [lambda: events(("LEFTMOUSE", "PRESS", xs[0], y, {}), *[move(x, y) for x in parts[0]])]
    run += [lambda p=p: events(*[move(x, y) for x in p]) for p in parts[1:]]
    run += [lambda: events(("LEFTMOUSE", "RELEASE", xs[-1], y, {}))]
    return run


cube_corners = []


def step_setup():
    cube = bpy.data.objects["Cube"]
    cube_corners.extend(tuple(v.co) for v in cube.data.vertices)
    bpy.context.view_layer.objects.active = cube
    cube.select_set(True)
    # The sidebar open, so that the panel is drawn (and its code run) all along.
    win, region = view3d()
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    area.spaces.active.show_region_ui = True
    # Simulated input cannot switch sidebar tabs in 3.4: show the panel on the open tab.
    bpy.utils.unregister_class(rec.THREEDFLOW_PT_panel)
    rec.THREEDFLOW_PT_panel.bl_category = "Item"
    bpy.utils.register_class(rec.THREEDFLOW_PT_panel)
    rec.start(os.path.join(out, "session"))


def step_screenshot():
    """The panel while recording, for a person to look at (OUT_DIR/recording.png)."""
    win, region = view3d()
    with bpy.context.temp_override(window=win):
        bpy.ops.screen.screenshot(filepath=os.path.join(out, "recording.png"))


def step_subdivide():
    cube = bpy.context.view_layer.objects.active
    m = cube.modifiers.new("sub", "SUBSURF")
    m.levels = 7
    m.subdivision_type = "SIMPLE"
    bpy.ops.object.modifier_apply(modifier="sub")
    bpy.ops.ed.undo_push(message="Apply Modifier")  # scripted operators push no undo step


def step_sculpt_mode():
    bpy.ops.object.mode_set(mode="SCULPT")
    bpy.ops.ed.undo_push(message="Sculpt Mode")


def step_stroke_then_undo():
    """A quick stroke and Ctrl+Z at once, before the recorder's timer runs again: the stroke
    must be saved (before the undo takes it back), then the undo."""
    if rec._State.count != 2 + STROKES + 1:
        fail(f"{rec._State.count} snapshots before the stroke and undo, expected {2 + STROKES + 1}: "
             "the quick dab was not saved once the cursor moved on")
    events(("LEFTMOUSE", "PRESS", -20, 20, {}), move(-10, 20), move(0, 20), ("LEFTMOUSE", "RELEASE", 0, 20, {}),
           ("LEFT_CTRL", "PRESS", 0, 20, {}), ("Z", "PRESS", 0, 20, {"ctrl": True}),
           ("Z", "RELEASE", 0, 20, {"ctrl": True}), ("LEFT_CTRL", "RELEASE", 0, 20, {}))


def step_edit_mode():
    bpy.ops.object.mode_set(mode="OBJECT")
    me = bpy.context.view_layer.objects.active.data
    for elems in (me.vertices, me.edges, me.polygons):
        elems.foreach_set("select", [False] * len(elems))
    # The face nearest the top of the cube's +z side: in view, so the extrude is visible.
    top = max(me.polygons, key=lambda p: p.center.z * 10 - abs(p.center.x) - abs(p.center.y))
    top.select = True
    for v in top.vertices:
        me.vertices[v].select = True
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.ed.undo_push(message="Edit Mode")
    events(move(0, 0))


def step_extrude_start():
    events(("E", "PRESS", 0, 0, {}), ("E", "RELEASE", 0, 0, {}))


def step_extrude_drag():
    events(move(0, 20), move(0, 40), move(0, 60))


def step_extrude_click():
    events(("LEFTMOUSE", "PRESS", 0, 60, {}), ("LEFTMOUSE", "RELEASE", 0, 60, {}))


def positions(ply):
    import struct

    end = ply.index(b"end_header\n") + len(b"end_header\n")
    nv = int(ply[:end].decode().split("element vertex ")[1].split()[0])
    return set(struct.iter_unpack("<3f", ply[end : end + 12 * nv]))


def face_count(ply):
    head = ply[: ply.index(b"end_header\n")].decode()
    return int(head.split("element face ")[1].split()[0])


def step_stop():
    writer = rec._State.writer
    path = rec.stop()
    if writer.error:
        fail(f"a snapshot was not written: {writer.error}")
    wmean_disk = sum(writer.seconds) / max(1, len(writer.seconds))
    secs, watch = rec._State.seconds, rec._State.watch_seconds
    bpy.ops.object.mode_set(mode="OBJECT")
    faces = len(bpy.context.view_layer.objects.active.data.polygons)
    mean = sum(secs[1:]) / max(1, len(secs) - 1)
    wmean = sum(watch) / max(1, len(watch))
    trace = rec._State.trace_seconds
    tmean = sum(trace) / max(1, len(trace))
    print(f"RECORDER: {rec._State.count} snapshots, {faces} faces, save mean {mean * 1000:.1f} ms, "
          f"max {max(secs) * 1000:.1f} ms (of which stroke points {tmean * 1000:.1f} ms per stroke); "
          f"Sculpt-mode watch mean {wmean * 1000:.1f} ms every {rec.POLL_SECONDS * 1000:.0f} ms; "
          f"writing aside {wmean_disk * 1000:.1f} ms per snapshot -> {path}", flush=True)
    with zipfile.ZipFile(path) as z:
        names = sorted(n for n in z.namelist() if n.endswith(".ply"))
        plys = [z.read(n) for n in names]
        sides = [json.loads(z.read(n[:-4] + ".json")) for n in names]
    tools = [s["tool"] for s in sides]
    print("RECORDER sidecars:", [(s["tool"], s.get("undo_step")) for s in sides], flush=True)
    # The quick dab is a snapshot of its own (not merged into what follows), without points;
    # so is the stroke undone at once.
    expect = ["start", "object.edit"] + ["sculpt.brush_stroke"] * (STROKES + 2) + ["undo", "MESH_OT_extrude_region_move"]
    if tools != expect:
        fail(f"snapshot tools {tools}, expected {expect}")
    for i in range(1, len(plys)):
        if plys[i] == plys[i - 1]:
            fail(f"snapshot {i} repeats snapshot {i - 1}")
    undo = tools.index("undo")
    if plys[undo] != plys[undo - 2]:
        fail("Ctrl+Z did not restore the mesh from before the last stroke")
    lo, hi = [min(c) for c in zip(*cube_corners)], [max(c) for c in zip(*cube_corners)]
    for s in sides[2 : 2 + STROKES]:
        if s.get("sculpt_tool") != "DRAW" or not s.get("radius") or s.get("undo_step") != s.get("brush"):
            fail(f"sculpt sidecar lacks brush, radius or undo step: {s}")
        pts = (s.get("strokes") or [{}])[0].get("points", [])
        # The tracer starts once the stroke has changed the mesh, so the first few cursor
        # positions are not seen; the rest of the drag is.
        if len(pts) < 5:
            fail(f"a stroke has {len(pts)} points, expected the traced drag (5 or more): {s}")
        far = [sum((p[i] - pts[0][i]) ** 2 for i in range(3)) ** 0.5 for p in pts]
        if far[-1] < 0.3 or far[-1] < 0.9 * max(far):
            fail(f"stroke points do not follow the drag: {pts}")
        if any(not (lo[i] - 0.5 <= p[i] <= hi[i] + 0.5) for p in pts for i in range(3)):
            fail(f"stroke points outside the mesh: {pts}")
    print("RECORDER stroke points:", [len(s["strokes"][0]["points"]) for s in sides[2 : 2 + STROKES]], flush=True)
    ext = sides[-1]
    if ext.get("undo_step") != "Extrude Region and Move" or face_count(plys[-1]) != face_count(plys[-2]) + 4:
        fail(f"extrude snapshot wrong: {ext.get('undo_step')}, faces {face_count(plys[-2])} -> {face_count(plys[-1])}")
    if len(positions(plys[-1]) - positions(plys[-2])) < 4:
        fail("the extrude did not move its face (no new vertex positions)")
    if not all(len(s.get("view", [])) == 4 for s in sides):
        fail("a sidecar lacks the view matrix")
    print("RECORDER CHECKS PASSED", flush=True)


def step_multires_start():
    """A multiresolution sculpt, recorded from Sculpt mode: nothing is saved while in it
    (Blender hands add-ons an empty mesh there), the strokes arrive on leaving it."""
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.ops.mesh.primitive_cube_add()
    obj = bpy.context.view_layer.objects.active
    obj.modifiers.new("mr", "MULTIRES")
    for _ in range(4):
        bpy.ops.object.multires_subdivide(modifier="mr", mode="CATMULL_CLARK")
    bpy.ops.object.mode_set(mode="SCULPT")
    bpy.ops.ed.undo_push(message="Multires")
    rec.start(os.path.join(out, "multires"))
    events(move(-60, 0))


def step_multires_stroke():
    events(("LEFTMOUSE", "PRESS", -60, 0, {}), *[move(x, 0) for x in range(-60, 41, 5)], ("LEFTMOUSE", "RELEASE", 40, 0, {}))


def step_multires_stop():
    if rec._State.count != 0:
        fail(f"{rec._State.count} snapshots saved in multires Sculpt mode, expected none")
    bpy.ops.object.mode_set(mode="OBJECT")


def step_multires_check():
    path = rec.stop()
    with zipfile.ZipFile(path) as z:
        plys = [z.read(n) for n in sorted(z.namelist()) if n.endswith(".ply")]
    if len(plys) != 1 or face_count(plys[0]) == 0:
        fail(f"multires: expected one non-empty snapshot, got {[face_count(p) for p in plys]}")
    print(f"RECORDER multires: 1 snapshot of {face_count(plys[0])} faces on leaving Sculpt mode", flush=True)
    # Then a recording that Blender quits in the middle of (no Stop):
    # scripts/blender-test.sh checks that what it wrote is complete and opens.
    rec.start(os.path.join(out, "quit-mid-session"))


def step_edit_and_quit():
    me = bpy.context.view_layer.objects.active.data
    me.vertices[0].co.x += 0.25
    me.update()
    rec.save_snapshot(bpy.context)  # queued for the writer, then Blender quits at once
    bpy.ops.wm.quit_blender()


def step_background_click():
    # The first simulated press after entering Sculpt mode is not taken as a stroke; spend it
    # on the empty background, where a stroke would not change anything anyway.
    win, region = view3d()
    dx, dy = region.width // 2 - 20, region.height // 2 - 20
    events(move(dx, dy), ("LEFTMOUSE", "PRESS", dx, dy, {}), move(dx - 5, dy), ("LEFTMOUSE", "RELEASE", dx - 5, dy, {}))


steps = [step_setup, step_subdivide, lambda: None, step_sculpt_mode, lambda: events(move(0, 0)), step_background_click, lambda: None]
for k in range(STROKES):
    steps += [stroke_start(k), *stroke(k), lambda: None]


def quick_dab():
    """A stroke over before the recorder's next look: press, a short drag, release."""
    events(("LEFTMOUSE", "PRESS", -20, -20, {}), move(-10, -20), move(0, -20), ("LEFTMOUSE", "RELEASE", 0, -20, {}))


def move_on():
    events(*[move(10 * i, -20) for i in range(6)])


steps += [lambda: events(move(-20, -20)), quick_dab, move_on, lambda: None]
steps += [lambda: events(move(-20, 20)), step_stroke_then_undo, lambda: None, step_screenshot, step_edit_mode, step_extrude_start, step_extrude_drag, step_extrude_click, lambda: None, step_stop, step_multires_start, step_multires_stroke, lambda: None, step_multires_stop, step_multires_check, step_edit_and_quit]


def run_next():
    if not steps:
        return None
    f = steps.pop(0)
    try:
        f()
    except Exception as e:
        traceback.print_exc()
        fail(f"step {getattr(f, '__name__', f)}: {e}")
    return 0.7


bpy.app.timers.register(run_next, first_interval=1.0)
