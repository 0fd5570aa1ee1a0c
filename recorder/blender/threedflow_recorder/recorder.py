"""What becomes a snapshot: operators, strokes, undo and redo, watched from a timer and Blender's handlers; Start and Stop."""

import collections
import json
import os
import time
import zipfile

import bpy

from .ply import _positions_digest, mesh_ply_bytes
from .sidecar import _sidecar
from .state import MOVES_AFTER_STROKE, POLL_SECONDS, SETTLE_SECONDS, STROKE_WAIT_SECONDS, WATCH_SHARE, _State
from .tracer import _start_tracer, traced_points
from .writer import _Writer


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
