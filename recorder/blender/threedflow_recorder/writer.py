"""Writes snapshot files on a thread of their own, each under a temporary name renamed when complete."""

import atexit
import os
import queue
import threading
import time

from .state import _State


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
