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
