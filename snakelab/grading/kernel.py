"""A learner's Jupyter kernel under the grader's control: run code with a hard time limit.

:class:`KernelSession` starts a ``python3`` kernel in its own process and runs code in it with
:meth:`KernelSession.run`. The limit is enforced from outside: when it passes, or when the
kernel dies (``os._exit``, a segfault), the kernel process is killed (SIGKILL) and the run is
reported as ``"timeout"`` or ``"died"``; nothing inside the kernel can catch that. The caller
may then :meth:`~KernelSession.restart`.

The channels are jupyter_client's blocking ones, polled in slices of
:data:`snakelab.grading.execute.POLL_SLICE` seconds, so the kernel's liveness is checked while
waiting (see :mod:`snakelab.grading.execute` for why waits are sliced).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from queue import Empty
from typing import Any

from snakelab.grading.execute import POLL_SLICE

#: Characters of a run's stdout/stderr kept (the rest is counted, not stored).
KEEP_CHARS = 4000


@dataclass
class RunResult:
    """Outcome of :meth:`KernelSession.run`.

    Attributes:
        status: ``"ok"``, ``"error"`` (the code raised), ``"timeout"`` (killed at the limit) or
            ``"died"`` (the kernel process ended by itself).
        elapsed: s, wall time of the run.
        error: ``(ename, evalue)`` when ``status == "error"``.
        stdout: the first :data:`KEEP_CHARS` characters printed.
        displays: the data of every ``display_data`` message of a MIME type in ``mimes``.
    """

    status: str
    elapsed: float
    error: tuple[str, str] | None = None
    stdout: str = ""
    displays: list[dict] = field(default_factory=list)


class KernelSession:
    """One kernel process; :meth:`run` code in it with a time limit enforced by killing.

    Args:
        cwd: the kernel's working directory.
        kernel_name: the Jupyter kernel spec.
        env: the kernel's environment (None: the grader's).
        startup_timeout: s to wait for a new kernel.
    """

    def __init__(self, cwd: str | Path, kernel_name: str = "python3",
                 env: dict[str, str] | None = None, startup_timeout: float = 60.0):
        self.cwd = str(Path(cwd).resolve())
        self.kernel_name = kernel_name
        self.env = env
        self.startup_timeout = startup_timeout
        self.km: Any = None
        self.kc: Any = None
        self.starts = 0

    # -- life cycle --------------------------------------------------------------------------
    def start(self) -> None:
        from jupyter_client import KernelManager

        from snakelab.grading.execute import use_ipc

        self.km = KernelManager(kernel_name=self.kernel_name)
        use_ipc(self.km)
        kwargs: dict[str, Any] = {"cwd": self.cwd}
        if self.env is not None:
            kwargs["env"] = self.env
        self.km.start_kernel(**kwargs)
        self.kc = self.km.client()
        self.kc.start_channels()
        self.kc.wait_for_ready(timeout=self.startup_timeout)
        self.starts += 1

    def kill(self) -> None:
        """Kill the kernel process (no-op if there is none)."""
        if self.kc is not None:
            try:
                self.kc.stop_channels()
            except Exception:  # noqa: BLE001 - tearing down a dead kernel
                pass
        if self.km is not None:
            try:
                self.km.shutdown_kernel(now=True)
            except Exception:  # noqa: BLE001
                try:
                    self.km.kill_kernel()
                except Exception:  # noqa: BLE001
                    pass
        self.km = self.kc = None

    def restart(self) -> None:
        self.kill()
        self.start()

    def __enter__(self) -> "KernelSession":
        self.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.kill()

    @property
    def alive(self) -> bool:
        return self.km is not None and self.km.is_alive()

    # -- running code ------------------------------------------------------------------------
    def run(self, code: str, timeout: float, mimes: tuple[str, ...] = ()) -> RunResult:
        """Execute ``code``; kill the kernel if it is not idle again within ``timeout`` s.

        Args:
            code: Python (IPython) source.
            timeout: s, hard limit for the whole execution.
            mimes: MIME types of ``display_data`` to collect (``RunResult.displays``).
        """
        t0 = time.monotonic()
        if not self.alive:
            return RunResult("died", 0.0)
        deadline = t0 + max(float(timeout), 0.0)
        msg_id = self.kc.execute(code, store_history=True, allow_stdin=False, stop_on_error=False)
        out: list[str] = []
        kept = 0
        res = RunResult("ok", 0.0)
        idle = replied = False
        while not (idle and replied):
            now = time.monotonic()
            if now >= deadline:
                self.kill()
                res.status = "timeout"
                break
            wait = min(POLL_SLICE, deadline - now)
            got_any = False
            try:
                msg = self.kc.get_iopub_msg(timeout=wait)
                got_any = True
            except Empty:
                msg = None
            except Exception:  # noqa: BLE001 - a kernel whose json or session was patched
                msg, got_any = None, True
            if not isinstance(msg, dict) or not isinstance(msg.get("content"), dict) \
                    or not isinstance(msg.get("parent_header"), dict):
                msg = None
            if msg is not None and msg["parent_header"].get("msg_id") == msg_id:
                kind, content = msg.get("msg_type"), msg["content"]
                if kind == "stream" and kept < KEEP_CHARS:
                    text = content.get("text", "")[: KEEP_CHARS - kept]
                    out.append(text)
                    kept += len(text)
                elif kind in ("display_data", "update_display_data", "execute_result"):
                    data = content.get("data", {})
                    for mime in mimes:
                        if mime in data:
                            res.displays.append({"mime": mime, "data": data[mime],
                                                 "metadata": content.get("metadata", {})})
                elif kind == "error":
                    res.status = "error"
                    res.error = (str(content.get("ename", "")), str(content.get("evalue", "")))
                elif kind == "status" and content.get("execution_state") == "idle":
                    idle = True
            if not replied:
                try:
                    reply = self.kc.get_shell_msg(timeout=0 if got_any else 0.01)
                    if reply.get("parent_header", {}).get("msg_id") == msg_id:
                        replied = True
                        if reply["content"].get("status") == "error" and res.error is None:
                            res.status = "error"
                            c = reply["content"]
                            res.error = (str(c.get("ename", "")), str(c.get("evalue", "")))
                except Empty:
                    pass
                except Exception:  # noqa: BLE001 - an unreadable reply: wait for a good one
                    pass
            if not got_any and not self.km.is_alive():
                self.kill()
                res.status = "died"
                break
        res.elapsed = time.monotonic() - t0
        res.stdout = "".join(out)
        return res


__all__ = ["KEEP_CHARS", "KernelSession", "RunResult"]
