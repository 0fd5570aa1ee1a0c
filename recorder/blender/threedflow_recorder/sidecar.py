"""The JSON sidecar of a snapshot: operator or brush, view, and the stroke's points."""

from .state import _State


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
