"""snakelab.grading.execute: the notebook runner's kernel channels poll in short slices."""

import asyncio
from queue import Empty

import pytest
import zmq
import zmq.asyncio
from jupyter_client.session import Session

from snakelab.grading.execute import (POLL_SLICE, SlicedPollChannel, SlicedPollKernelClient,
                                      SlicedPollKernelManager, notebook_client)


def test_the_manager_hands_out_sliced_channels():
    km = SlicedPollKernelManager()
    assert km.client_factory is SlicedPollKernelClient
    kc = km.client()
    for name in ("shell", "iopub", "stdin", "control"):
        assert getattr(kc, f"{name}_channel_class") is SlicedPollChannel
    import nbformat
    client = notebook_client(nbformat.v4.new_notebook(), timeout=5, cwd=".")
    assert client.kernel_manager_class is SlicedPollKernelManager


def test_sliced_get_msg_delivers_and_times_out():
    async def scenario():
        ctx = zmq.asyncio.Context()
        a, b = ctx.socket(zmq.PAIR), ctx.socket(zmq.PAIR)
        a.bind("inproc://sliced-poll-test")
        b.connect("inproc://sliced-poll-test")
        session = Session(key=b"k")
        channel = SlicedPollChannel(b, session)
        try:
            with pytest.raises(Empty):                       # nothing sent: Empty after the wait
                await channel.get_msg(timeout=2.5 * POLL_SLICE)
            with pytest.raises(Empty):
                await channel.get_msg(timeout=0)
            session.send(a, "execute_reply", {"status": "ok"})
            msg = await channel.get_msg(timeout=5.0)
            assert msg["header"]["msg_type"] == "execute_reply" and msg["content"] == {"status": "ok"}
            session.send(a, "status", {"execution_state": "idle"})
            msg = await channel.get_msg(timeout=None)        # no limit: waits until it comes
            assert msg["content"]["execution_state"] == "idle"
        finally:
            a.close(0)
            b.close(0)
            ctx.term()

    asyncio.run(scenario())


def test_grading_kernels_run_over_ipc_in_a_private_folder():
    import os

    from snakelab.grading.execute import SlicedPollKernelManager

    km = SlicedPollKernelManager(kernel_name="python3")
    if os.name == "posix":
        assert km.transport == "ipc" and os.path.isabs(km.ip)
        assert os.path.isdir(os.path.dirname(km.ip))
    else:
        assert km.transport == "tcp"
