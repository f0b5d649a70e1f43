"""Package-wide switches.

``FAST`` is true when the environment variable ``SNAKELAB_FAST`` is set to ``1`` (or ``true``/
``yes``). Notebooks and tests use it to pick small durations and sizes, never a different code
path::

    from snakelab.config import FAST
    duration = 4.0 if FAST else 40.0
"""

from __future__ import annotations

import os


def _flag(name: str) -> bool:
    return os.environ.get(name, "").strip().lower() in {"1", "true", "yes", "on"}


FAST: bool = _flag("SNAKELAB_FAST")

__all__ = ["FAST"]
