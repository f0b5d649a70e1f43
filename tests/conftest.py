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
    return {"tracking": 120, "avoidance": 60, "wall-following": 40}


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

    return {"tracking": tracking, "avoidance": avoidance, "wall-following": wall_following}
#: Markers whose tests are slow by nature: ``pytest -m "not slow"`` leaves them out too.
SLOW_BY_NATURE = ("notebook", "browser")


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
    order = {id(item): k for k, item in enumerate(items)}
    items.sort(key=lambda it: (getattr(getattr(it, "module", None), "__name__", "") not in heavy,
                               order[id(it)]))
