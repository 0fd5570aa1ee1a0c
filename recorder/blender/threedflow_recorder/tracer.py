"""Traces a sculpt stroke: follows the cursor while the button is down and puts each position on the surface the stroke moved."""

import time

import bpy

try:  # official Blender builds ship numpy; some distribution builds do not
    import numpy as np
except ImportError:  # pragma: no cover
    np = None

from .ply import _ply_positions
from .state import _State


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
