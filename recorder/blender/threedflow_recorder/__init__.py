"""3DFlow session recorder for Blender.

Saves the mesh of the object that was active at Start after every edit (a registered
operator such as an extrude or a modifier apply, a sculpt stroke, an undo or redo) as the
next snapshot of a session that 3DFlow opens directly. Snapshots are binary PLY (positions
and faces in object space, with modifiers evaluated as the artist sees them), each with a
JSON sidecar: the undo step's name, the active tool and brush (radius, strength) when
sculpting, the view matrix, and for a stroke the points it passed over (traced from the
cursor while the stroke runs, since Blender 3.4 does not tell add-ons where it went).

Files are written on a thread of their own, each under a temporary name and renamed when
complete, so closing Blender mid-session never leaves a half-written snapshot; Stop (or
opening another file) bundles the folder into one zip.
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

import atexit
import collections
import json
import os
import queue
import threading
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
STROKE_WAIT_SECONDS = 10.0  # longest pause mid-stroke that still keeps it one stroke
MOVES_AFTER_STROKE = 3  # cursor moves that leave the mesh as it is: the stroke has ended
WATCH_SHARE = 0.03  # at most this share of Blender's main thread goes to watching sculpt strokes


class _State:
    """Recording state (one session at a time)."""

    folder = None
    object_name = None  # the recorded object: the one active at Start
    count = 0
    last_op = None
    last_len = 0
    dirty_at = None
    last_bytes = None
    sculpt_digest = None
    history = None  # "undo" / "redo" when the next change comes from undo history
    stroke = False  # the pending change was seen in the sculpted positions (a stroke)
    seconds = []  # main-thread cost of each saved snapshot (the files are written aside)
    watch_seconds = collections.deque(maxlen=10000)  # cost of the last looks at the positions in Sculpt mode
    writer = None  # the _Writer of the session being recorded
    trace_seconds = []  # cost of finding each traced stroke's points (part of its save)
    tracer = None  # "tracing" while a stroke tracer runs, "released" / "missed" once it ended
    trace = None  # the traced stroke: its 3D view's pixels, projection and cursor positions
    moves = collections.deque(maxlen=MOVES_AFTER_STROKE)  # when the tracer saw the cursor move
    tracer_cancel = False  # asks a running tracer to end at its next event


def _atomic_write(path, data):
    tmp = path + ".partial"
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class _Writer:
    """Writes snapshot files in order on a thread of its own, so that the disk (and its
    fsync) never holds up Blender's main thread. `close` waits for every queued file."""

    def __init__(self):
        self.queue = queue.Queue()
        self.error = None
        self.seconds = []
        # A daemon thread, so that quitting Blender mid-session never waits on it; the files
        # still queued are written by the exit hook below.
        self.thread = threading.Thread(target=self._run, name="3dflow-writer", daemon=True)
        self.thread.start()

    def _run(self):
        while True:
            item = self.queue.get()
            if item is None:
                return
            t0 = time.perf_counter()
            try:
                for path, data in item:
                    _atomic_write(path, data)
            except Exception as e:  # e.g. the disk is full: keep the session, say so
                self.error = f"{path}: {e}"
                print("3DFlow recorder: could not write", self.error)
            self.seconds.append(time.perf_counter() - t0)

    def put(self, files):
        self.queue.put(files)

    def close(self):
        self.queue.put(None)
        self.thread.join()


@atexit.register
def _on_exit():
    """Blender quits while recording: write what is queued; the folder stays a valid
    session (open it with the CLI, or zip it)."""
    if _State.folder is not None and _State.writer is not None:
        _State.writer.close()


def mesh_ply_bytes(obj, depsgraph):
    """Binary PLY of the mesh as the artist sees it, in object space (float x y z, faces as
    uint lists), or None while Blender does not hand it to add-ons. Modifiers are evaluated,
    but in Sculpt mode:
    - without modifiers, strokes write the object's own mesh and Blender does not
      re-evaluate it (the viewport draws the sculpt data directly), so the evaluated mesh
      is stale until the mode is left: read the original, which is what the artist sees
      (with modifiers, Blender re-evaluates after each stroke);
    - with a multiresolution modifier, strokes live in its grids and the evaluated mesh is
      empty until the mode is left: None, so that the strokes are saved on leaving it."""
    if obj.mode == "SCULPT":
        if any(m.type == "MULTIRES" and m.show_viewport for m in obj.modifiers):
            return None
        if not any(m.show_viewport for m in obj.modifiers):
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
    """Brush name, kind, radius and strength in Sculpt mode, or None. Blender 5 keeps the
    unified settings under `tool_settings.sculpt` and gives the brush's size as a diameter
    (`size`, `unprojected_size`); earlier releases give a radius (`size`,
    `unprojected_radius`). The sidecar holds radii either way."""
    ts = context.tool_settings
    sculpt = getattr(ts, "sculpt", None)
    brush = getattr(sculpt, "brush", None)
    if brush is None:
        return None
    ups = _first_attr(ts, "unified_paint_settings") or _first_attr(sculpt, "unified_paint_settings")
    size_from = ups if _first_attr(ups, "use_unified_size") else brush
    strength_from = ups if _first_attr(ups, "use_unified_strength") else brush
    if hasattr(size_from, "unprojected_radius"):
        radius, radius_px = size_from.unprojected_radius, _first_attr(size_from, "size")
    else:
        diameter, px = _first_attr(size_from, "unprojected_size"), _first_attr(size_from, "size")
        radius = diameter / 2 if diameter is not None else None
        radius_px = px / 2 if px is not None else None
    return {
        "brush": brush.name,
        "sculpt_tool": _first_attr(brush, "sculpt_tool", "sculpt_brush_type") or "UNKNOWN",
        "radius": radius,
        "radius_px": radius_px,
        "strength": _first_attr(strength_from, "strength"),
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


def _ply_positions(data):
    """Vertex positions (n × 3 float32) of a PLY written by `_mesh_ply`."""
    end = data.index(b"end_header\n") + len(b"end_header\n")
    nv = int(data[:end].split(b"element vertex ")[1].split()[0])
    return np.frombuffer(data, dtype="<f4", count=nv * 3, offset=end).reshape(nv, 3)


def traced_points(obj, before, after, trace):
    """Stroke points from the traced cursor: for each cursor position that lies over the
    mesh (a vertex projects within a few pixels of it), the vertex under the cursor nearest
    the eye (the front surface, not one behind it), kept when the stroke moved it; in object
    space, in stroke order, consecutive repeats dropped. One projection of the mesh per
    stroke, then only the vertices inside the stroke's screen rectangle are looked at."""
    if np is None or trace is None or not trace["cursor"] or before is None:
        return []
    a, b = _ply_positions(before), _ply_positions(after)
    if a.shape != b.shape or len(b) == 0:
        return []
    moved = np.any(a != b, axis=1)
    if not moved.any():
        return []
    m = np.array(trace["persp"] @ obj.matrix_world, dtype=np.float64)
    pos = b.astype(np.float64)
    clip = pos @ m[:, :3].T + m[:, 3]
    w = clip[:, 3]
    front = w > 1e-9
    w = np.where(front, w, 1.0)
    px = (clip[:, 0] / w + 1.0) * (trace["width"] / 2.0)
    py = (clip[:, 1] / w + 1.0) * (trace["height"] / 2.0)
    depth = clip[:, 2] / w
    cur = np.array(trace["cursor"], dtype=np.float64)
    reach = 4.0  # pixels: a cursor farther than this from every vertex is off the mesh
    lo, hi = cur.min(axis=0) - reach, cur.max(axis=0) + reach
    sub = np.flatnonzero(front & (px >= lo[0]) & (px <= hi[0]) & (py >= lo[1]) & (py <= hi[1]))
    if len(sub) == 0:
        return []
    spx, spy, sdepth = px[sub], py[sub], depth[sub]
    points = []
    for x, y in cur:
        d2 = (spx - x) ** 2 + (spy - y) ** 2
        nearest = float(d2.min())
        if nearest > reach * reach:
            continue
        near = np.flatnonzero(d2 <= max(4.0 * nearest, 4.0))
        i = int(sub[near[np.argmin(sdepth[near])]])
        if moved[i]:
            p = [float(c) for c in pos[i]]
            if not points or points[-1] != p:
                points.append(p)
    return points


def _view3d_under(window, x, y):
    """The 3D view's main region under window pixel (x, y), with its view, or None."""
    for area in window.screen.areas if window.screen else []:
        if area.type != "VIEW_3D":
            continue
        for region in area.regions:
            if region.type == "WINDOW" and region.x <= x < region.x + region.width and region.y <= y < region.y + region.height:
                return region, area.spaces.active.region_3d
    return None


class THREEDFLOW_OT_trace(bpy.types.Operator):
    """Follows the cursor during a sculpt stroke (internal to the recorder). Started while
    a stroke is running, it sits above the stroke's own handler, notes where the cursor
    points and passes every event on untouched. It ends at the button's release (the stroke
    is complete), at a new press (the stroke it was started for had already ended) or when
    the recorder asks."""

    bl_idname = "threedflow.trace"
    bl_label = "3DFlow stroke tracer"
    bl_options = {"INTERNAL"}

    def invoke(self, context, event):
        if _State.folder is None or _State.tracer == "tracing":
            return {"CANCELLED"}
        _State.tracer, _State.trace, _State.tracer_cancel = "tracing", None, False
        self._note(context, event)
        context.window_manager.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def _note(self, context, event):
        """Notes the cursor, in the pixels of the 3D view the stroke is in."""
        t = _State.trace
        if t is None:
            hit = _view3d_under(context.window, event.mouse_x, event.mouse_y)
            if hit is None:
                return
            region, rv3d = hit
            t = _State.trace = {
                "x": region.x,
                "y": region.y,
                "width": region.width,
                "height": region.height,
                "persp": rv3d.perspective_matrix.copy(),
                "cursor": [],
            }
        t["cursor"].append((event.mouse_x - t["x"], event.mouse_y - t["y"]))

    def modal(self, context, event):
        if _State.folder is None or _State.tracer_cancel:
            _State.tracer = "missed"
            return {"FINISHED", "PASS_THROUGH"}
        if event.type in {"LEFTMOUSE", "PEN", "RIGHTMOUSE", "MIDDLEMOUSE"} or event.type == "ESC":
            if event.value == "RELEASE" and event.type in {"LEFTMOUSE", "PEN"}:
                self._note(context, event)
                _State.tracer = "released"
            else:  # a new press, a cancel: this is not the stroke we were started for
                _State.tracer = "missed"
            return {"FINISHED", "PASS_THROUGH"}
        if event.type in {"MOUSEMOVE", "INBETWEEN_MOUSEMOVE"}:
            self._note(context, event)
            _State.moves.append(time.perf_counter())
        return {"PASS_THROUGH"}


def _start_tracer():
    """Starts the tracer in the window with a 3D view (a stroke just changed the mesh)."""
    if np is None or _State.tracer == "tracing" or bpy.app.background:
        return
    for win in bpy.context.window_manager.windows:
        for area in win.screen.areas:
            if area.type == "VIEW_3D":
                region = next((r for r in area.regions if r.type == "WINDOW"), None)
                try:
                    with bpy.context.temp_override(window=win, area=area, region=region):
                        bpy.ops.threedflow.trace("INVOKE_DEFAULT")
                except Exception as e:  # the snapshot is still saved, without points
                    print("3DFlow recorder: cannot follow the stroke:", e)
                return


def _sidecar(context, obj, op, label, traced=None, stroke=False):
    """ALGORITHM.md §1 sidecar: what produced this snapshot. `op` is the newly registered operator
    (None when the change came without one: a sculpt stroke, a scripted change); `label` is
    "undo"/"redo" when the change came from undo history; `traced` the points of the
    stroke the tracer followed, if any."""
    mode = context.mode
    if _State.count == 0:
        tool, step = "start", "start"
    elif label:
        tool, step = label, label.capitalize()
    elif op is not None:
        tool, step = op.bl_idname, op.name
    elif mode == "SCULPT" and stroke:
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
            if step is None and stroke:
                step = info["brush"]  # a stroke's undo step is named after its brush
            if op is not None and "brush_stroke" in op.bl_idname.lower():
                points = _stroke_points(op, obj)
            elif not label and traced is not None:
                points = traced
            else:
                points = []
            if points:
                scale = sum(obj.matrix_world.to_scale()) / 3 or 1.0
                radius = (info["radius"] or 0.0) / scale
                side["strokes"] = [{"brush": info["sculpt_tool"].lower(), "radius": radius, "points": points}]
    side["undo_step"] = step or tool
    vm = _view_matrix(context)
    if vm:
        side["view"] = vm
    return side


def _redraw_panels(context):
    """The live count lives in the add-on, not in the file (where undo would roll it back):
    ask the 3D views' sidebars to redraw."""
    wm = context.window_manager
    for win in wm.windows if wm else []:
        for area in win.screen.areas:
            if area.type == "VIEW_3D":
                for region in area.regions:
                    if region.type == "UI":
                        region.tag_redraw()


def save_snapshot(context, op=None, label=None, stroke=False):
    """Saves the active object's mesh as the next snapshot unless it is unchanged; `stroke`
    when the change was seen in the sculpted positions. Returns True when one was written."""
    obj = recorded_object()
    if obj is None or _State.folder is None:
        return False
    t0 = time.perf_counter()
    data = mesh_ply_bytes(obj, context.evaluated_depsgraph_get())
    if data is None or data == _State.last_bytes:
        return False  # not readable now, or nothing changed (a selection, a view change…)
    traced = None
    if _State.tracer == "released" and _State.trace:
        t1 = time.perf_counter()
        try:
            traced = traced_points(obj, _State.last_bytes, data, _State.trace)
        except Exception as e:
            print("3DFlow recorder: stroke points not found:", e)
        _State.trace_seconds.append(time.perf_counter() - t1)
    _State.trace = None
    if _State.tracer == "tracing":
        _State.tracer_cancel = True  # what it follows from now on belongs to no snapshot
    else:
        _State.tracer = None
    try:
        side = _sidecar(context, obj, op, label, traced, stroke)
    except Exception as e:  # a sidecar is optional; the snapshot is not
        print("3DFlow recorder: sidecar incomplete:", e)
        side = {"tool": label or (op.bl_idname if op else "edit")}
    name = f"{_State.count:05d}"
    # The mesh first, then its sidecar: a snapshot is complete once its .ply exists.
    _State.writer.put([
        (os.path.join(_State.folder, name + ".ply"), data),
        (os.path.join(_State.folder, name + ".json"), json.dumps(side).encode()),
    ])
    _State.last_bytes = data
    _State.seconds.append(time.perf_counter() - t0)
    _State.count += 1
    _redraw_panels(context)
    return True


def _on_depsgraph(scene, depsgraph):
    """Handler: the active object's geometry changed; save once it settles."""
    if _State.folder is None:
        return
    obj = recorded_object()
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


def _before_history(*_args):
    """Handler, before undo/redo: an edit not saved yet (a stroke still settling, an
    operator the timer has not seen) is saved now, before the undo takes it back."""
    if _State.folder is None:
        return
    ctx = bpy.context
    new_op, last, key, n = _new_operator(ctx)
    _watch_positions(time.perf_counter(), trace=False)
    if new_op or _State.dirty_at is not None:
        _save(ctx, last if new_op else None, None, key, n)


HANDLERS = (
    ("depsgraph_update_post", _on_depsgraph),
    ("undo_pre", _before_history),
    ("redo_pre", _before_history),
    ("undo_post", _on_undo),
    ("redo_post", _on_redo),
)


def _new_operator(ctx):
    """(is there an operator registered since the last save, it, its key, how many)."""
    ops = ctx.window_manager.operators
    last = ops[-1] if len(ops) else None
    key = last.as_pointer() if last else None
    new_op = key is not None and (key != _State.last_op or len(ops) != _State.last_len)
    return new_op, last, key, len(ops)


def _watch_positions(now, trace=True):
    """In Sculpt mode, strokes write the mesh without a depsgraph update: look at the
    positions, and note a change (starting the tracer for it when `trace`)."""
    obj = recorded_object()
    if obj is None or obj.mode != "SCULPT":
        _State.sculpt_digest = None
        return
    t0 = time.perf_counter()
    digest = _positions_digest(obj.data)
    _State.watch_seconds.append(time.perf_counter() - t0)
    if _State.sculpt_digest is not None and digest != _State.sculpt_digest:
        _State.dirty_at = now
        _State.stroke = True
        if trace and not _State.history:
            _start_tracer()
    _State.sculpt_digest = digest


def _save(ctx, op, label, key, n_ops):
    """Saves what is pending, and marks it handled."""
    _State.last_op, _State.last_len = key, n_ops
    _State.dirty_at = None
    _State.history = None
    stroke, _State.stroke = _State.stroke, False
    try:
        save_snapshot(ctx, op, label, stroke)
    except Exception as e:  # never break the artist's session
        print("3DFlow recorder: could not save a snapshot:", e)


def _poll():
    """Timer: save after a new registered operator (an undo step: extrude, modifier apply,
    ...), after undo/redo, or once a geometry change has settled (no further change for
    SETTLE_SECONDS: a sculpt stroke, a scripted edit). In Edit mode the mesh changes live
    while an operator is being dragged, so there only operators and undo/redo save."""
    if _State.folder is None:
        return None
    ctx = bpy.context
    new_op, last, key, n_ops = _new_operator(ctx)
    obj = recorded_object()
    now = time.perf_counter()
    _watch_positions(now)
    label = _State.history
    settled = _State.dirty_at is not None and now - _State.dirty_at >= SETTLE_SECONDS
    if obj is not None and obj.mode == "EDIT" and not (new_op or label):
        settled = False
    if settled and _State.tracer == "tracing":
        # The tracer has not seen the button go up. Either the stroke goes on (a pause with
        # the button held: wait), or it ended before the tracer started (a quick dab): then
        # the cursor moves on without changing the mesh, and the stroke is over.
        moved_on = sum(1 for t in _State.moves if t > _State.dirty_at) >= MOVES_AFTER_STROKE
        if moved_on or now - _State.dirty_at >= STROKE_WAIT_SECONDS:
            _State.tracer_cancel = True
        else:
            settled = False
    if new_op or settled or label:
        _save(ctx, last if new_op else None, label, key, n_ops)
    if _State.sculpt_digest is not None and _State.watch_seconds:
        # Keep watching the positions under WATCH_SHARE of the main thread on big meshes.
        return max(POLL_SECONDS, _State.watch_seconds[-1] / WATCH_SHARE)
    return POLL_SECONDS


def recorded_object():
    """The mesh object being recorded (the one active at Start), or None if it is gone."""
    obj = bpy.data.objects.get(_State.object_name) if _State.object_name else None
    return obj if obj is not None and obj.type == "MESH" else None


def start(folder, obj=None):
    """Starts recording `obj` (the active object by default; it must be a mesh) into
    `folder` (created) and saves its mesh as snapshot 0. Raises ValueError otherwise."""
    obj = obj or bpy.context.view_layer.objects.active
    if obj is None or obj.type != "MESH":
        raise ValueError("select a mesh object to record first")
    _State.object_name = obj.name
    os.makedirs(folder, exist_ok=True)
    _State.folder = folder
    _State.count = 0
    _State.seconds = []
    _State.watch_seconds = collections.deque(maxlen=10000)
    ops = bpy.context.window_manager.operators
    _State.last_op = ops[-1].as_pointer() if len(ops) else None
    _State.last_len = len(ops)
    _State.last_bytes = None
    _State.dirty_at = None
    _State.history = None
    _State.stroke = False
    _State.sculpt_digest = None
    _State.tracer, _State.trace, _State.tracer_cancel = None, None, False
    _State.trace_seconds = []
    _State.writer = _Writer()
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
    _State.writer.close()  # every snapshot is on disk before the zip is made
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
        try:
            start(folder)
        except (ValueError, OSError) as e:
            self.report({"ERROR"}, f"3DFlow: cannot start recording: {e}")
            return {"CANCELLED"}
        self.report({"INFO"}, f"3DFlow: recording {_State.object_name} into {folder}")
        return {"FINISHED"}


class THREEDFLOW_OT_stop(bpy.types.Operator):
    """Stop recording and write one zip that 3DFlow opens directly"""

    bl_idname = "threedflow.stop"
    bl_label = "Stop"

    def execute(self, context):
        writer = _State.writer
        out = stop()
        if writer is not None and writer.error:
            self.report({"WARNING"}, f"3DFlow: wrote {out}, but a snapshot could not be written: {writer.error}")
        else:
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
            if recorded_object() is None:
                col.label(text=f"{_State.object_name} is gone (renamed or deleted)", icon="ERROR")
            else:
                col.label(text=f"Recording {_State.object_name}")
            col.operator("threedflow.stop", icon="PAUSE")
            col.label(text=f"{_State.count} snapshots")
            if _State.seconds:
                col.label(text=f"last save {_State.seconds[-1] * 1000:.0f} ms")


CLASSES = (THREEDFLOW_OT_start, THREEDFLOW_OT_stop, THREEDFLOW_OT_trace, THREEDFLOW_PT_panel)


@bpy.app.handlers.persistent
def _on_load_pre(*_args):
    """Another file is being opened (or File > New): the session being recorded is over.
    Stop writes its zip, as the Stop button would; nothing of the next file is recorded."""
    if _State.folder is not None:
        out = stop()
        print("3DFlow recorder: another file was opened; recording stopped, wrote", out)


def register():
    if _on_load_pre not in bpy.app.handlers.load_pre:
        bpy.app.handlers.load_pre.append(_on_load_pre)
    bpy.types.Scene.threedflow_output = bpy.props.StringProperty(
        name="Output", subtype="DIR_PATH", default="//3dflow", description="Folder for recorded sessions"
    )
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    stop()
    if _on_load_pre in bpy.app.handlers.load_pre:
        bpy.app.handlers.load_pre.remove(_on_load_pre)
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
    del bpy.types.Scene.threedflow_output
