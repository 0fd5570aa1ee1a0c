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
    "version": (0, 1, 0),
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

POLL_SECONDS = 0.1
SETTLE_SECONDS = 0.25


class _State:
    """Recording state (one session at a time)."""

    folder = None
    count = 0
    last_op = None
    last_len = 0
    dirty_at = None
    last_bytes = None
    sculpt_digest = None
    seconds = []


def _atomic_write(path, data):
    tmp = path + ".partial"
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def mesh_ply_bytes(obj, depsgraph):
    """Binary PLY of the evaluated mesh in object space: float x y z, faces as uint lists."""
    ob_eval = obj.evaluated_get(depsgraph)
    me = ob_eval.to_mesh()
    if np is None:
        try:
            return _ply_without_numpy(me)
        finally:
            ob_eval.to_mesh_clear()
    try:
        nv, nl, nf = len(me.vertices), len(me.loops), len(me.polygons)
        co = np.empty(nv * 3, dtype="<f4")
        me.vertices.foreach_get("co", co)
        loops = np.empty(nl, dtype="<u4")
        me.loops.foreach_get("vertex_index", loops)
        starts = np.empty(nf, dtype="<u4")
        totals = np.empty(nf, dtype="<u4")
        me.polygons.foreach_get("loop_start", starts)
        me.polygons.foreach_get("loop_total", totals)
    finally:
        ob_eval.to_mesh_clear()
    faces = np.insert(loops, starts.astype(np.int64), totals).astype("<u4")
    return _ply_header(nv, nf) + co.tobytes() + faces.tobytes()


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


def _sidecar(context, op):
    first = _State.count == 0
    name = "start" if first else (op.bl_idname if op else f"{context.mode.lower()}.edit")
    side = {"tool": name, "undo_step": "start" if first else (op.name if op else name)}
    mode = context.mode
    side["mode"] = mode
    try:
        tool = context.workspace.tools.from_space_view3d_mode(mode, create=False)
        if tool:
            side["active_tool"] = tool.idname
    except Exception:
        pass
    if mode == "SCULPT" and context.tool_settings.sculpt and context.tool_settings.sculpt.brush:
        brush = context.tool_settings.sculpt.brush
        ups = context.tool_settings.unified_paint_settings
        radius = ups.unprojected_radius if ups.use_unified_size else brush.unprojected_radius
        strength = ups.strength if ups.use_unified_strength else brush.strength
        side.update({"brush": brush.name, "sculpt_tool": brush.sculpt_tool, "radius": radius, "strength": strength})
        points = []
        try:
            for el in op.properties.stroke:
                points.append(list(el.location))
        except Exception:
            pass
        side["strokes"] = [{"brush": brush.sculpt_tool.lower(), "radius": radius, "points": points}]
    vm = _view_matrix(context)
    if vm:
        side["view"] = vm
    return side


def save_snapshot(context, op):
    obj = context.view_layer.objects.active
    if obj is None or obj.type != "MESH" or _State.folder is None:
        return False
    t0 = time.perf_counter()
    data = mesh_ply_bytes(obj, context.evaluated_depsgraph_get())
    if data == _State.last_bytes:
        return False  # nothing changed (a selection, a view change, a no-op operator)
    _State.last_bytes = data
    name = f"{_State.count:05d}"
    side = _sidecar(context, op)
    _atomic_write(os.path.join(_State.folder, name + ".ply"), data)
    _atomic_write(os.path.join(_State.folder, name + ".json"), json.dumps(side).encode())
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


def _poll():
    """Timer: save after a new undo step (a new registered operator), or once a geometry
    change has settled (no update for SETTLE_SECONDS, e.g. after a sculpt stroke)."""
    if _State.folder is None:
        return None
    ctx = bpy.context
    ops = ctx.window_manager.operators
    last = ops[-1] if len(ops) else None
    key = last.as_pointer() if last else None
    new_op = key is not None and (key != _State.last_op or len(ops) != _State.last_len)
    # Sculpt mode writes positions without tagging the depsgraph: watch them directly.
    obj = ctx.view_layer.objects.active
    if ctx.mode == "SCULPT" and obj is not None and obj.type == "MESH":
        me = obj.data
        co = array("f", [0.0]) * (len(me.vertices) * 3)
        me.vertices.foreach_get("co", co)
        digest = hash(co.tobytes())
        if _State.sculpt_digest is not None and digest != _State.sculpt_digest:
            _State.dirty_at = time.perf_counter()
        _State.sculpt_digest = digest
    else:
        _State.sculpt_digest = None
    settled = _State.dirty_at is not None and time.perf_counter() - _State.dirty_at >= SETTLE_SECONDS
    if new_op or settled:
        _State.last_op, _State.last_len = key, len(ops)
        _State.dirty_at = None
        try:
            save_snapshot(ctx, last)
        except Exception as e:  # never break the artist's session
            print("3DFlow recorder: could not save a snapshot:", e)
    return POLL_SECONDS


def start(folder):
    os.makedirs(folder, exist_ok=True)
    _State.folder = folder
    _State.count = 0
    _State.seconds = []
    ops = bpy.context.window_manager.operators
    _State.last_op = ops[-1].as_pointer() if len(ops) else None
    _State.last_len = len(ops)
    _State.last_bytes = None
    _State.dirty_at = None
    save_snapshot(bpy.context, None)
    if _on_depsgraph not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(_on_depsgraph)
    if not bpy.app.timers.is_registered(_poll):
        bpy.app.timers.register(_poll, first_interval=POLL_SECONDS, persistent=True)


def stop():
    """Stops and writes `session.zip` next to the snapshots; returns its path."""
    if _State.folder is None:
        return None
    _State.dirty_at = 0.0  # save a pending change now
    _poll()
    folder = _State.folder
    _State.folder = None
    if bpy.app.timers.is_registered(_poll):
        bpy.app.timers.unregister(_poll)
    if _on_depsgraph in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(_on_depsgraph)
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
