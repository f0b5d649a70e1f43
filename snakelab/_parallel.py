"""One function over many argument tuples: in this process, in worker processes, or on Dask.

Infrastructure of floor 0, shared by the apps that fan runs out (``snakelab reproduce``,
``snakelab sweep``): :func:`parallel_map` calls ``fn(*args)`` for every tuple of ``tasks``
through joblib — ``jobs=1`` in this process, ``jobs=J`` in J worker processes (``-1``: one
per core), or on a Dask cluster through joblib's ``dask`` backend (``dask=ADDRESS``, the
``cluster`` extra). The results come back in the order of ``tasks``, whatever ran where; a
function whose result depends only on its arguments (explicit seeds, no global state) gives
the same results on every backend.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

__all__ = ["check_jobs", "parallel_map"]


def check_jobs(jobs) -> int:
    """``jobs`` as a worker count: a whole number ≥ 1, or −1 for one per core.

    Raises:
        ValueError: anything else (0, below −1, a bool, a float).
    """
    if (isinstance(jobs, (bool, np.bool_)) or not isinstance(jobs, (int, np.integer))
            or not (jobs >= 1 or jobs == -1)):
        raise ValueError(f"jobs must be a whole number ≥ 1, or −1 for one per core, got {jobs!r}")
    return int(jobs)


def require_cluster_extra():
    """``distributed.Client``, or a ``ValueError`` saying how to install the ``cluster`` extra
    (checked before a progress bar is drawn, too)."""
    try:
        from distributed import Client
    except ImportError as exc:           # pragma: no cover - the 'cluster' extra
        raise ValueError("dask needs the 'cluster' extra: pip install "
                         "'snakelab[cluster]'") from exc
    return Client


def parallel_map(fn: Callable[..., Any], tasks: Sequence[tuple], *, jobs: int = 1,
                 dask: str | None = None,
                 on_result: Callable[[tuple, Any], None] | None = None) -> list:
    """``[fn(*t) for t in tasks]`` through joblib.

    Args:
        fn: a module-level function (worker processes and Dask workers import it by name).
        tasks: argument tuples, one call each.
        jobs: worker processes (joblib's ``n_jobs``; −1: one per core); 1 runs every call in
            this process, one after the other. Ignored with ``dask``.
        dask: address of a Dask scheduler (``tcp://host:8786``): run on its workers through
            joblib's ``dask`` backend (needs the ``cluster`` extra: ``distributed``).
        on_result: called in this process with (task, result) as each result arrives, in the
            order of ``tasks`` (e.g. a progress bar).

    Returns:
        The results, in the order of ``tasks``.

    Raises:
        ValueError: a bad ``jobs``, or ``dask`` without the ``cluster`` extra.
    """
    from contextlib import ExitStack

    from joblib import Parallel, delayed, parallel_config

    jobs = check_jobs(jobs)
    tasks = list(tasks)
    with ExitStack() as stack:
        if dask is not None:
            Client = require_cluster_extra()
            stack.enter_context(Client(dask))
            stack.enter_context(parallel_config(backend="dask"))
            jobs = -1
        run = Parallel(n_jobs=jobs, return_as="generator")
        out = []
        for task, item in zip(tasks, run(delayed(fn)(*t) for t in tasks)):
            out.append(item)
            if on_result is not None:
                on_result(task, item)
        return out
