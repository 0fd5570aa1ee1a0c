"""The sidebar panel and its Start and Stop operators."""

import os
import time

import bpy

from .recorder import recorded_object, start, stop
from .state import _State
from .tracer import THREEDFLOW_OT_trace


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
