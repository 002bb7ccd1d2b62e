# SPDX-License-Identifier: MIT
"""One object served by a worker process: its methods called over a pipe, in order.

For work that holds the GIL for milliseconds at a time (small_gicp's registration does, for
the whole of each call): in a process of its own it runs beside the mapper's reader and map
threads instead of stopping them. The child is a fresh interpreter (`python -c`), not a fork
(which would inherit the parent's OpenMP and torch thread pools in whatever state they were),
nor multiprocessing's spawn (which imports the caller's main script again).
"""

from __future__ import annotations

import importlib
import os
import signal
import socket
import subprocess
import sys
from multiprocessing.connection import Connection
from pathlib import Path

_CHILD = "import sys; from cnnslam.worker import serve; serve(int(sys.argv[1]))"


class WorkerError(RuntimeError):
    """The worker process ended without answering."""


class ProcessWorker:
    """factory ('module:name') called with kwargs in a child process; call() and post() run its
    methods there. post() does not wait: the next call() or wait() waits for it and carries
    any error it raised; wait() returns the answer of the last request posted."""

    def __init__(self, factory: str, kwargs: dict, name: str) -> None:
        self.name = name
        parent, child = socket.socketpair()
        env = dict(os.environ)
        # OpenMP threads that spin between calls would take the core the parent's threads need
        env.setdefault("OMP_WAIT_POLICY", "passive")
        root = str(Path(__file__).resolve().parents[1])  # cnnslam importable from a source tree
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
        self._proc = subprocess.Popen(
            [sys.executable, "-c", _CHILD, str(child.fileno())],
            pass_fds=(child.fileno(),),
            env=env,
            stdin=subprocess.DEVNULL,
        )
        child.close()
        self._conn = Connection(parent.detach())
        self._pending = 0  # requests sent whose answer has not been read
        self.post("__init__", factory, kwargs)

    def post(self, method: str, *args, after: tuple[str, ...] = ()) -> None:
        """Send a call without waiting for its answer."""
        if self._conn is None:
            raise WorkerError(f"the {self.name} process was closed")
        try:
            self._conn.send((method, args, after))
        except OSError as e:
            raise WorkerError(f"the {self.name} process ended unexpectedly") from e
        self._pending += 1

    def call(self, method: str, *args, after: tuple[str, ...] = ()):
        """The method's value, and the attributes named in after as they are once it returns."""
        self.post(method, *args, after=after)
        return self.wait()

    def wait(self):
        """The answer of the last request sent, once every one before it is done (the first
        error among them raised instead)."""
        answer = None
        while self._pending:
            try:
                ok, answer = self._conn.recv()
            except (EOFError, OSError) as e:
                self._pending = 0
                raise WorkerError(f"the {self.name} process ended unexpectedly") from e
            self._pending -= 1
            if not ok:
                self._drain()
                raise answer
        return answer

    def _drain(self) -> None:
        while self._pending:
            try:
                self._conn.recv()
            except (EOFError, OSError):
                return
            self._pending -= 1

    def close(self) -> None:
        """Wait for what was sent, then end the process."""
        if self._conn is None:
            return
        try:
            self.call("__close__")
        except WorkerError:
            pass
        finally:
            self._conn.close()
            self._conn = None
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()

    def __del__(self) -> None:
        proc = getattr(self, "_proc", None)
        if proc is not None and proc.poll() is None:
            proc.kill()


def serve(fd: int) -> None:
    """The child's loop: requests in, answers out, until closed or the parent is gone."""
    # Ctrl-C reaches the whole process group: the parent decides what it means (the mapper
    # finishes with the scans so far) and this process must go on answering until closed.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    conn = Connection(fd)
    obj = None
    while True:
        try:
            method, args, after = conn.recv()
        except (EOFError, OSError):
            return
        try:
            if method == "__close__":
                conn.send((True, None))
                return
            if method == "__init__":
                module, name = args[0].split(":")
                obj, value = getattr(importlib.import_module(module), name)(**args[1]), None
            else:
                value = getattr(obj, method)(*args)
            if after:
                value = (value, *(getattr(obj, a) for a in after))
            answer = (True, value)
        except Exception as e:  # raised in the parent, by the call that reads this answer
            answer = (False, e)
        try:
            conn.send(answer)
        except Exception as e:  # an answer or an error that does not pickle
            conn.send((False, WorkerError(f"{type(e).__name__}: {e}")))
