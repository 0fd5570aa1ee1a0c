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

The add-on is a package: `state` (settings and the recording's state), `writer` (files on a
thread of their own), `ply` (meshes as binary PLY), `sidecar` (what made each
snapshot), `tracer` (stroke points from the cursor), `recorder` (what becomes a snapshot;
Start and Stop), `panel` (the sidebar).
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

import bpy

from .panel import CLASSES, THREEDFLOW_PT_panel
from .recorder import _poll, recorded_object, save_snapshot, start, stop
from .state import POLL_SECONDS, _State

# What scripts and the tests use of the add-on, besides Blender's register/unregister.
__all__ = [
    "POLL_SECONDS",
    "THREEDFLOW_PT_panel",
    "_State",
    "_poll",
    "recorded_object",
    "register",
    "save_snapshot",
    "start",
    "stop",
    "unregister",
]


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
