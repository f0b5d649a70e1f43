"""Old import paths kept for one release: names that moved answer with a ``DeprecationWarning``.

A module whose public names moved sets ``__getattr__ = moved(__name__, {"Old": "new.module"})``:
``from old.module import Old`` then still works, warns at the first use, and names the new
path.
The new module is imported only when the old name is used (``importlib``), so a lower floor can
point at a higher one without depending on it.
"""

from __future__ import annotations

import importlib
import sys
import warnings
from typing import Callable


def moved(module: str, names: dict[str, str], *, since: str = "0.2.0") -> Callable[[str], object]:
    """A module ``__getattr__`` that forwards each name of ``names`` to its new module.

    Args:
        module: the old module's ``__name__`` (for the messages).
        names: old attribute name -> new module path (the attribute keeps its name there), or
            ``"new.module:NewName"`` where it was renamed.
        since: the release that moved them.
    """

    def __getattr__(name: str):
        target = names.get(name)
        if target is None:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        path, _, new_name = target.partition(":")
        new_name = new_name or name
        warnings.warn(f"{module}.{name} moved to {path}.{new_name} in snakelab {since}; "
                      f"the old path goes away in the next release", DeprecationWarning,
                      stacklevel=2)
        value = getattr(importlib.import_module(path), new_name)
        sys.modules[module].__dict__[name] = value      # warn once, not at every access
        return value

    return __getattr__
