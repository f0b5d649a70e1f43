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
