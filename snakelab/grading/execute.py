"""Run notebooks with ``nbclient`` without the missed-wake-up stalls of asyncio ZeroMQ.

:func:`notebook_client` returns an ``nbclient.NotebookClient`` whose kernel client reads the
shell and IOPub channels in short polls (:data:`POLL_SLICE` seconds) instead of one poll that
lasts the whole cell time-out.

Why: ``zmq.asyncio`` watches a socket through ZeroMQ's edge-triggered file descriptor. Now and
then the wake-up for a message that has already arrived is lost; the poll then sleeps until its
time-out and only its final check finds the message. With nbclient the time-out is the per-cell
limit, so a cell that ran in a second looks like it took the whole limit. Measured on this
project's 2-core machine with pyzmq 27.3, jupyter_client 8.10 and nbclient 0.11: notebook 05
normally runs in 10–13 s, but 4 of 41 runs stalled, by 57 s and by 120 s (cell limits 60 and
120 s), twice by 300 s in one run (limit 300 s), and for good under ``jupyter nbconvert
--execute``, which has no limit by default. A message log of one stall shows the kernel idle
after 0.4 s and its ``execute_reply`` read by the client exactly one cell limit (40 s) after
the request: the reply had been waiting on the shell socket all along. With the sliced polls
below: no stall in 45 runs, 40 of them beside a CPU burner (8 stalls in 56 runs before). A fresh poll looks at the socket's pending events before it
waits, so re-polling every :data:`POLL_SLICE` seconds bounds a lost wake-up to that slice and
changes nothing else: the total wait per call is still the caller's time-out.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import weakref
from pathlib import Path
from queue import Empty
from time import monotonic
from typing import Any

from jupyter_client.asynchronous.client import AsyncKernelClient
from jupyter_client.channels import AsyncZMQSocketChannel
from jupyter_client.manager import AsyncKernelManager
from traitlets import DottedObjectName, Type

#: s, longest single wait on a kernel socket.
POLL_SLICE = 0.5


class SlicedPollChannel(AsyncZMQSocketChannel):
    """An asyncio kernel channel that waits in slices of at most :data:`POLL_SLICE` seconds."""

    async def get_msg(self, timeout: float | None = None) -> dict[str, Any]:  # type: ignore[override]
        """The next message; ``queue.Empty`` if none arrives within ``timeout`` s (None: wait)."""
        assert self.socket is not None
        deadline = None if timeout is None else monotonic() + max(float(timeout), 0.0)
        while True:
            wait = POLL_SLICE if deadline is None else min(POLL_SLICE, max(deadline - monotonic(), 0.0))
            if await self.socket.poll(int(wait * 1000)):
                return await self._recv()
            if deadline is not None and monotonic() >= deadline:
                raise Empty


class SlicedPollKernelClient(AsyncKernelClient):
    """Kernel client whose shell, IOPub, stdin and control channels poll in slices."""

    shell_channel_class = Type(SlicedPollChannel)  # type: ignore[assignment]
    iopub_channel_class = Type(SlicedPollChannel)  # type: ignore[assignment]
    stdin_channel_class = Type(SlicedPollChannel)  # type: ignore[assignment]
    control_channel_class = Type(SlicedPollChannel)  # type: ignore[assignment]


def use_ipc(manager) -> None:
    """Switch a kernel manager that has not started its kernel to IPC transport (Unix sockets
    in a fresh private temporary folder, removed with the manager), where the platform has it.

    A grading kernel always runs on the grader's machine, so it needs no TCP port: IPC keeps
    other users of a shared machine off its sockets, and ipykernel no longer warns that the
    kernel "is running over TCP without encryption". The socket path must be absolute:
    jupyter_client's default IPC name is relative, and kernel and client would resolve it
    against different working directories.
    """
    if os.name != "posix" or manager.transport != "tcp":
        return
    folder = tempfile.mkdtemp(prefix="snakelab-kernel-")
    manager.transport = "ipc"
    manager.ip = os.path.join(folder, "k")
    weakref.finalize(manager, shutil.rmtree, folder, ignore_errors=True)


class SlicedPollKernelManager(AsyncKernelManager):
    """Kernel manager that hands out :class:`SlicedPollKernelClient` clients, over IPC
    (:func:`use_ipc`)."""

    client_class = DottedObjectName("snakelab.grading.execute.SlicedPollKernelClient")
    # the async manager's factory does not follow client_class; set both
    client_factory = Type(SlicedPollKernelClient, klass=AsyncKernelClient)

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        use_ipc(self)


def notebook_client(nb, *, timeout: float, cwd: str | Path, kernel_name: str = "python3",
                    **kwargs):
    """An ``nbclient.NotebookClient`` for ``nb`` on a :class:`SlicedPollKernelManager`.

    Args:
        nb: the notebook (an ``nbformat`` node); executed in place by ``.execute()``.
        timeout: seconds allowed per cell.
        cwd: the kernel's working directory.
        kernel_name: Jupyter kernel to start.
        **kwargs: further ``NotebookClient`` options (``allow_errors``, hooks, …).
    """
    from nbclient import NotebookClient

    return NotebookClient(nb, timeout=timeout, kernel_name=kernel_name,
                          kernel_manager_class=SlicedPollKernelManager,
                          resources={"metadata": {"path": str(Path(cwd).resolve())}}, **kwargs)


__all__ = ["POLL_SLICE", "SlicedPollChannel", "SlicedPollKernelClient", "SlicedPollKernelManager",
           "notebook_client", "use_ipc"]
