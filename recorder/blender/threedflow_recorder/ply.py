"""A mesh as binary PLY (positions and faces in object space), with numpy where Blender has it."""

try:  # official Blender builds ship numpy; some distribution builds do not
    import numpy as np
except ImportError:  # pragma: no cover
    np = None
from array import array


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


def _ply_positions(data):
    """Vertex positions (n × 3 float32) of a PLY written by `_mesh_ply`."""
    end = data.index(b"end_header\n") + len(b"end_header\n")
    nv = int(data[:end].split(b"element vertex ")[1].split()[0])
    return np.frombuffer(data, dtype="<f4", count=nv * 3, offset=end).reshape(nv, 3)
