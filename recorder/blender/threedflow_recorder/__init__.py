"""3DFlow session recorder for Blender.

Saves the active object's mesh after every edit that lands on the undo stack (sculpt
strokes, edit-mode operators, modifier applies, ...) as the next snapshot of a session that
3DFlow opens directly. Snapshots are binary PLY (positions and faces in object space, with
modifiers evaluated as the artist sees them), each with a JSON sidecar: the undo step's
name, the active tool and brush (radius, strength) when sculpting, the view matrix, and the
stroke points when Blender exposes them.

Every file is written under a temporary name and renamed when complete, so closing Blender
mid-session never leaves a half-written snapshot; Stop bundles the folder into one zip.
"""

bl_info = {
    "name": "3DFlow session recorder",
    "author": "3DFlow",
    "version": (0, 2, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > 3DFlow",
    "description": "Record a modelling session as mesh snapshots for 3DFlow",
    "category": "System",
}

import json
import os
import time
import zipfile

import bpy

try:  # official Blender builds ship numpy; some distribution builds do not
    import numpy as np
except ImportError:  # pragma: no cover
    np = None
from array import array

POLL_SECONDS = 0.1  # how often the recorder looks for a finished edit
SETTLE_SECONDS = 0.25  # a geometry change with no further change for this long is one edit
WATCH_SHARE = 0.03  # at most this share of Blender's main thread goes to watching sculpt strokes


class _State:
    """Recording state (one session at a time)."""

    folder = None
    count = 0
    last_op = None
    last_len = 0
    dirty_at = None
    last_bytes = None
    sculpt_digest = None
    history = None  # "undo" / "redo" when the next change comes from undo history
    seconds = []  # cost of each saved snapshot
    watch_seconds = []  # cost of each look at the positions in Sculpt mode


def _atomic_write(path, data):
    tmp = path + ".partial"
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _sculpt_reads_original(obj):
    """In Sculpt mode without modifiers, strokes write the object's own mesh and Blender
    does not re-evaluate it (the viewport draws the sculpt data directly), so the evaluated
    mesh is stale until the mode is left: read the original, which is what the artist sees.
    With modifiers, Blender re-evaluates after each stroke and the evaluated mesh is right."""
    return obj.mode == "SCULPT" and not any(m.show_viewport for m in obj.modifiers)


def mesh_ply_bytes(obj, depsgraph):
    """Binary PLY of the mesh as the artist sees it, in object space: float x y z, faces as
    uint lists. Modifiers are evaluated, except in Sculpt mode (see above)."""
    if _sculpt_reads_original(obj):
        return _mesh_ply(obj.data)
    ob_eval = obj.evaluated_get(depsgraph)
    me = ob_eval.to_mesh()
    try:
        return _mesh_ply(me)
    finally:
        ob_eval.to_mesh_clear()


def _mesh_ply(me):
    if np is None:
        return _ply_without_numpy(me)
    nv, nl, nf = len(me.vertices), len(me.loops), len(me.polygons)
    co = np.empty(nv * 3, dtype="<f4")
    me.vertices.foreach_get("co", co)
    loops = np.empty(nl, dtype="<u4")
    me.loops.foreach_get("vertex_index", loops)
    starts = np.empty(nf, dtype="<u4")
    totals = np.empty(nf, dtype="<u4")
    me.polygons.foreach_get("loop_start", starts)
    me.polygons.foreach_get("loop_total", totals)
    faces = np.insert(loops, starts.astype(np.int64), totals).astype("<u4")
    return _ply_header(nv, nf) + co.tobytes() + faces.tobytes()


def _positions_digest(me):
    """A cheap fingerprint of the mesh's vertex positions (to notice sculpt strokes)."""
    n = len(me.vertices) * 3
    co = np.empty(n, dtype="<f4") if np is not None else array("f", [0.0]) * n
    me.vertices.foreach_get("co", co)
    return hash(co.tobytes())


def _ply_header(nv, nf):
    return (
        "ply\nformat binary_little_endian 1.0\ncomment 3DFlow recorder\n"
        f"element vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {nf}\nproperty list uint uint vertex_indices\nend_header\n"
    ).encode()


def _ply_without_numpy(me):
    import sys

    nv, nl, nf = len(me.vertices), len(me.loops), len(me.polygons)
    co = array("f", [0.0]) * (nv * 3)
    me.vertices.foreach_get("co", co)
    loops = array("I", [0]) * nl
    me.loops.foreach_get("vertex_index", loops)
    starts = array("I", [0]) * nf
    totals = array("I", [0]) * nf
    me.polygons.foreach_get("loop_start", starts)
    me.polygons.foreach_get("loop_total", totals)
    faces = array("I")
    for s, t in zip(starts, totals):
        faces.append(t)
        faces.extend(loops[s : s + t])
    if sys.byteorder != "little":
        co.byteswap()
        faces.byteswap()
    return _ply_header(nv, nf) + co.tobytes() + faces.tobytes()


def _view_matrix(context):
    for area in context.screen.areas if context.screen else []:
        if area.type == "VIEW_3D":
            r3d = area.spaces.active.region_3d
            return [list(row) for row in r3d.view_matrix]
    return None


def _first_attr(obj, *names):
    """The first of `names` that `obj` has (Blender renames brush and paint settings
    between releases, e.g. `sculpt_tool` became `sculpt_brush_type` in 4.3)."""
    for n in names:
        if obj is not None and hasattr(obj, n):
            return getattr(obj, n)
    return None


def _brush_info(context):
    """Brush name, kind, radius and strength in Sculpt mode, or None."""
    ts = context.tool_settings
    brush = getattr(getattr(ts, "sculpt", None), "brush", None)
    if brush is None:
        return None
    ups = _first_attr(ts, "unified_paint_settings") or _first_attr(ts.sculpt, "unified_paint_settings")
    unified_size = bool(_first_attr(ups, "use_unified_size"))
    unified_strength = bool(_first_attr(ups, "use_unified_strength"))
    kind = _first_attr(brush, "sculpt_tool", "sculpt_brush_type") or "UNKNOWN"
    return {
        "brush": brush.name,
        "sculpt_tool": kind,
        "radius": _first_attr(ups if unified_size else brush, "unprojected_radius"),
        "radius_px": _first_attr(ups if unified_size else brush, "size"),
        "strength": _first_attr(ups if unified_strength else brush, "strength"),
    }


def _stroke_points(op, obj):
    """The stroke's points in object space, when Blender lists the stroke operator with its
    points (`window_manager.operators`); an empty list when it does not."""
    points = []
    stroke = getattr(getattr(op, "properties", None), "stroke", None) if op else None
    if stroke is None:
        return points
    inv = obj.matrix_world.inverted()
    for el in stroke:
        p = inv @ el.location
        points.append([p.x, p.y, p.z])
    return points


def _sidecar(context, obj, op, label):
    """SPEC §1 sidecar: what produced this snapshot. `op` is the newly registered operator
    (None when the change came without one: a sculpt stroke, a scripted change); `label` is
    "undo"/"redo" when the change came from undo history."""
    mode = context.mode
    if _State.count == 0:
        tool, step = "start", "start"
    elif label:
        tool, step = label, label.capitalize()
    elif op is not None:
        tool, step = op.bl_idname, op.name
    elif mode == "SCULPT":
        tool, step = "sculpt.brush_stroke", None
    else:
        tool, step = f"{mode.lower()}.edit", None
    side = {"tool": tool, "mode": mode}
    try:
        t = context.workspace.tools.from_space_view3d_mode(mode, create=False)
        if t:
            side["active_tool"] = t.idname
    except Exception:
        pass
    if mode == "SCULPT":
        info = _brush_info(context)
        if info:
            side.update(info)
            if step is None:
                step = info["brush"]  # a stroke's undo step is named after its brush
            points = _stroke_points(op, obj) if op is not None and "brush_stroke" in op.bl_idname.lower() else []
            if points:
                scale = sum(obj.matrix_world.to_scale()) / 3 or 1.0
                radius = (info["radius"] or 0.0) / scale
                side["strokes"] = [{"brush": info["sculpt_tool"].lower(), "radius": radius, "points": points}]
    side["undo_step"] = step or tool
    vm = _view_matrix(context)
    if vm:
        side["view"] = vm
    return side


def save_snapshot(context, op=None, label=None):
    """Saves the active object's mesh as the next snapshot unless it is unchanged.
    Returns True when a snapshot was written."""
    obj = context.view_layer.objects.active
    if obj is None or obj.type != "MESH" or _State.folder is None:
        return False
    t0 = time.perf_counter()
    data = mesh_ply_bytes(obj, context.evaluated_depsgraph_get())
    if data == _State.last_bytes:
        return False  # nothing changed (a selection, a view change, a no-op operator)
    try:
        side = _sidecar(context, obj, op, label)
    except Exception as e:  # a sidecar is optional; the snapshot is not
        print("3DFlow recorder: sidecar incomplete:", e)
        side = {"tool": label or (op.bl_idname if op else "edit")}
    name = f"{_State.count:05d}"
    # The mesh first, then its sidecar: a snapshot is complete once its .ply exists.
    _atomic_write(os.path.join(_State.folder, name + ".ply"), data)
    _atomic_write(os.path.join(_State.folder, name + ".json"), json.dumps(side).encode())
    _State.last_bytes = data
    _State.seconds.append(time.perf_counter() - t0)
    _State.count += 1
    context.scene.threedflow_count = _State.count
    return True


def _on_depsgraph(scene, depsgraph):
    """Handler: the active object's geometry changed; save once it settles."""
    if _State.folder is None:
        return
    obj = bpy.context.view_layer.objects.active
    if obj is None:
        return
    for u in depsgraph.updates:
        if u.is_updated_geometry and getattr(u.id, "original", None) in (obj, obj.data):
            _State.dirty_at = time.perf_counter()
            return


def _on_undo(*_args):
    if _State.folder is not None:
        _State.history = "undo"


def _on_redo(*_args):
    if _State.folder is not None:
        _State.history = "redo"


HANDLERS = (
    ("depsgraph_update_post", _on_depsgraph),
    ("undo_post", _on_undo),
    ("redo_post", _on_redo),
)


def _poll():
    """Timer: save after a new registered operator (an undo step: extrude, modifier apply,
    ...), after undo/redo, or once a geometry change has settled (no further change for
    SETTLE_SECONDS: a sculpt stroke, a scripted edit). In Edit mode the mesh changes live
    while an operator is being dragged, so there only operators and undo/redo save."""
    if _State.folder is None:
        return None
    ctx = bpy.context
    ops = ctx.window_manager.operators
    last = ops[-1] if len(ops) else None
    key = last.as_pointer() if last else None
    new_op = key is not None and (key != _State.last_op or len(ops) != _State.last_len)
    obj = ctx.view_layer.objects.active
    now = time.perf_counter()
    if ctx.mode == "SCULPT" and obj is not None and obj.type == "MESH":
        # Strokes write the mesh without a depsgraph update: watch the positions.
        t0 = time.perf_counter()
        digest = _positions_digest(obj.data)
        _State.watch_seconds.append(time.perf_counter() - t0)
        if _State.sculpt_digest is not None and digest != _State.sculpt_digest:
            _State.dirty_at = now
        _State.sculpt_digest = digest
    else:
        _State.sculpt_digest = None
    label = _State.history
    settled = _State.dirty_at is not None and now - _State.dirty_at >= SETTLE_SECONDS
    if ctx.mode == "EDIT_MESH" and not (new_op or label):
        settled = False
    if new_op or settled or label:
        _State.last_op, _State.last_len = key, len(ops)
        _State.dirty_at = None
        _State.history = None
        try:
            save_snapshot(ctx, last if new_op else None, label)
        except Exception as e:  # never break the artist's session
            print("3DFlow recorder: could not save a snapshot:", e)
    if _State.sculpt_digest is not None and _State.watch_seconds:
        # Keep watching the positions under WATCH_SHARE of the main thread on big meshes.
        return max(POLL_SECONDS, _State.watch_seconds[-1] / WATCH_SHARE)
    return POLL_SECONDS


def start(folder):
    """Starts recording into `folder` (created) and saves the current mesh as snapshot 0."""
    os.makedirs(folder, exist_ok=True)
    _State.folder = folder
    _State.count = 0
    _State.seconds = []
    _State.watch_seconds = []
    ops = bpy.context.window_manager.operators
    _State.last_op = ops[-1].as_pointer() if len(ops) else None
    _State.last_len = len(ops)
    _State.last_bytes = None
    _State.dirty_at = None
    _State.history = None
    _State.sculpt_digest = None
    save_snapshot(bpy.context)
    for name, fn in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if fn not in handlers:
            handlers.append(fn)
    if not bpy.app.timers.is_registered(_poll):
        bpy.app.timers.register(_poll, first_interval=POLL_SECONDS, persistent=True)


def stop():
    """Stops and writes `<folder>.zip` next to the snapshots; returns its path."""
    if _State.folder is None:
        return None
    _State.dirty_at = 0.0  # save a pending change now
    _poll()
    folder = _State.folder
    _State.folder = None
    if bpy.app.timers.is_registered(_poll):
        bpy.app.timers.unregister(_poll)
    for name, fn in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if fn in handlers:
            handlers.remove(fn)
    out = folder.rstrip("/\\") + ".zip"
    tmp = out + ".partial"
    base = os.path.basename(folder.rstrip("/\\"))
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(os.listdir(folder)):
            if f.endswith((".ply", ".json")):
                z.write(os.path.join(folder, f), f"{base}/{f}")
    os.replace(tmp, out)
    return out


class THREEDFLOW_OT_start(bpy.types.Operator):
    """Start recording the active object's mesh after every edit"""

    bl_idname = "threedflow.start"
    bl_label = "Start recording"

    def execute(self, context):
        root = bpy.path.abspath(context.scene.threedflow_output or "//3dflow")
        folder = os.path.join(root, time.strftime("session-%Y%m%d-%H%M%S"))
        start(folder)
        self.report({"INFO"}, f"3DFlow: recording into {folder}")
        return {"FINISHED"}


class THREEDFLOW_OT_stop(bpy.types.Operator):
    """Stop recording and write one zip that 3DFlow opens directly"""

    bl_idname = "threedflow.stop"
    bl_label = "Stop"

    def execute(self, context):
        out = stop()
        self.report({"INFO"}, f"3DFlow: wrote {out}")
        return {"FINISHED"}


class THREEDFLOW_PT_panel(bpy.types.Panel):
    bl_label = "3DFlow recorder"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "3DFlow"

    def draw(self, context):
        col = self.layout.column()
        col.prop(context.scene, "threedflow_output", text="Output")
        if _State.folder is None:
            col.operator("threedflow.start", icon="REC")
        else:
            col.operator("threedflow.stop", icon="PAUSE")
            col.label(text=f"{context.scene.threedflow_count} snapshots")
            if _State.seconds:
                col.label(text=f"last save {_State.seconds[-1] * 1000:.0f} ms")


CLASSES = (THREEDFLOW_OT_start, THREEDFLOW_OT_stop, THREEDFLOW_PT_panel)


def register():
    bpy.types.Scene.threedflow_output = bpy.props.StringProperty(
        name="Output", subtype="DIR_PATH", default="//3dflow", description="Folder for recorded sessions"
    )
    bpy.types.Scene.threedflow_count = bpy.props.IntProperty(name="Snapshots", default=0)
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    stop()
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
    del bpy.types.Scene.threedflow_output
    del bpy.types.Scene.threedflow_count
