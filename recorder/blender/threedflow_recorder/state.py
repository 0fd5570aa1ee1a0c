"""The recording's settings and its state (one session at a time)."""

import collections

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
