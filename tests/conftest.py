"""Shared test set-up: fast mode, a headless matplotlib and MuJoCo, set before any import.

Every notebook kernel started by the tests inherits these variables.
"""

import os

os.environ["SNAKELAB_FAST"] = "1"
os.environ["MPLBACKEND"] = "Agg"
os.environ["MUJOCO_GL"] = "egl"

from pathlib import Path  # noqa: E402

import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

# Property-based tests draw the same examples on every run (the project's rule: same seed, same
# result), so a green run stays green and a red one can be reproduced.
from hypothesis import settings  # noqa: E402

settings.register_profile("snakelab", derandomize=True)
settings.load_profile("snakelab")


@pytest.fixture(autouse=True)
def _close_figures():
    """Close every matplotlib figure a test opened."""
    yield
    import sys

    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


# -- the task registry's shared checks (tests/test_registry.py) ----------------------------------
@pytest.fixture(scope="session")
def task_train_steps():
    """Per registered task: a training budget short enough for a test (control steps)."""
    return {"tracking": 120, "avoidance": 60, "wall-following": 40, "tracking-3d": 60}


@pytest.fixture(scope="session")
def task_probe():
    """Per registered task: a short frozen evaluation, (network, seed) -> what it measured
    at every control step (a float array), for the checks that run over every task."""
    import numpy as np

    def tracking(net, seed):
        from snakelab.tasks.tracking import evaluate_tracking
        from snakelab.tasks.tracks import training_sine

        return evaluate_tracking(net, training_sine(), steps=60, seed=seed).record.metrics["distance"]

    def avoidance(net, seed):
        from snakelab.tasks.avoidance import evaluate_avoidance
        from snakelab.tasks.scenes import shortened, two_rooms

        ev = evaluate_avoidance(None, net, scene=shortened(two_rooms, 2.0), seed=seed)
        return np.asarray(ev.heading_error)

    def wall_following(net, seed):
        from snakelab.tasks.wall_following import WallFollowingParams, evaluate_wall_following

        ev = evaluate_wall_following(net, 2.0, 1, seed, params=WallFollowingParams(max_steps=60))
        return np.asarray(ev.record.sensors["distance"], dtype=float)

    def tracking_3d(net, seed):
        from snakelab.tasks.tracking3d.entry import evaluate

        return evaluate(net, steps=60, seed=seed).record.metrics["distance"]

    return {"tracking": tracking, "avoidance": avoidance, "wall-following": wall_following,
            "tracking-3d": tracking_3d}
#: Markers whose tests are slow by nature: ``pytest -m "not slow"`` leaves them out too.
SLOW_BY_NATURE = ("notebook", "browser")


def _profiled_slow() -> set[str]:
    """The node ids of ``tests/slow_profile.txt`` (tests measured at ≥ 0.3 s)."""
    path = ROOT / "tests" / "slow_profile.txt"
    if not path.is_file():
        return set()
    lines = path.read_text(encoding="utf-8").splitlines()
    return {line.strip() for line in lines if line.strip() and not line.startswith("#")}


def pytest_collection_modifyitems(config, items):
    """Mark every notebook and browser test ``slow`` as well (the developer's loop,
    ``pytest -m "not slow"``, leaves out whatever starts a kernel or a browser), and run the
    modules with slow tests first, each module's tests together and in their order: with
    pytest-xdist the workers start on the long tests and end close together."""
    for item in items:
        if any(item.get_closest_marker(name) for name in SLOW_BY_NATURE):
            item.add_marker(pytest.mark.slow)
    heavy = {item.module.__name__ for item in items
             if item.get_closest_marker("slow") and getattr(item, "module", None)}
    # the tests a profile measured at ≥ 0.3 s are slow too (the developer's loop leaves them
    # out); they do not change the order above
    profiled = _profiled_slow()
    for item in items:
        if item.nodeid in profiled:
            item.add_marker(pytest.mark.slow)
    order = {id(item): k for k, item in enumerate(items)}
    # the tests that read what site_input tests leave (the website's build) go last: under
    # pytest-xdist every other test has then been handed to a worker before them, so waiting for
    # the other worker's site inputs (site_inputs_done) cannot wait for a test queued behind
    # (pyproject's --no-loadscope-reorder keeps this order: xdist would put the bigger groups
    # first); the longest tests (marked run_first, from a --durations profile) lead
    items.sort(key=lambda it: (bool(it.get_closest_marker("reads_site_inputs")),
                               not it.get_closest_marker("run_first"),
                               getattr(getattr(it, "module", None), "__name__", "") not in heavy,
                               order[id(it)]))


# -- one quick run per result and test process ------------------------------------------------------
_QUICK: dict[str, tuple[dict, Path]] = {}


@pytest.fixture(scope="session")
def quick_run():
    """``quick_run(key)``: (results.json, folder) of ``snakelab reproduce --quick --only KEY``
    (seed 0, through the runner), run once per test process. The folder is where the course
    website reads the quick report (docs/_ext/snakelab_site.py joins these parts), so the site
    runs only what the tests left out. Tests that share a result share its xdist group
    (``quick-KEY``), so that it runs on one worker once."""
    import shutil

    from snakelab.course.notebook_cache import mark_report_current, report_part_dir
    from snakelab.reproduce.runner import run_experiments

    def get(key: str) -> tuple[dict, Path]:
        if key not in _QUICK:
            out = report_part_dir(key)
            shutil.rmtree(out, ignore_errors=True)
            doc = run_experiments(only=[key], quick=True, seed=0, progress=False, out_dir=out)
            mark_report_current(out)
            _QUICK[key] = (doc, out)
        return _QUICK[key]
    return get


# -- the website's inputs: tests that leave executed notebooks or quick results for it --------------
def _site_inputs_dir() -> Path | None:
    """Where the workers of one pytest-xdist run note the site inputs they finished (None in a
    single process, where the order alone puts them first)."""
    import tempfile

    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    return None if run is None else Path(tempfile.gettempdir()) / f"snakelab-site-inputs-{run}"


def _input_mark(nodeid: str) -> str:
    import hashlib

    return hashlib.sha1(nodeid.encode()).hexdigest()


@pytest.hookimpl(trylast=True)
def pytest_runtest_teardown(item, nextitem):
    """Note a finished ``site_input`` test (passed or failed: either way it is done)."""
    folder = _site_inputs_dir()
    if folder is not None and item.get_closest_marker("site_input"):
        folder.mkdir(parents=True, exist_ok=True)
        (folder / _input_mark(item.nodeid)).touch()


def site_inputs_done(session, timeout: float) -> list[str]:
    """Wait until every ``site_input`` test of this run has finished on whichever worker ran it
    (at most ``timeout`` seconds); the node ids still unfinished (empty when all are)."""
    import time

    folder = _site_inputs_dir()
    needed = [it.nodeid for it in session.items if it.get_closest_marker("site_input")]
    if folder is None:
        return []
    deadline = time.monotonic() + timeout
    while True:
        left = [n for n in needed if not (folder / _input_mark(n)).exists()]
        if not left or time.monotonic() > deadline:
            return left
        time.sleep(1.0)
