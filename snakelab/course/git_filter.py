"""Keep outputs out of the tracked notebooks: nbstripout as a git filter.

``python -m snakelab.course git-filter`` sets the filter up in the repository's git
configuration (once per clone). From then on, git stores every ``*.ipynb`` (``.gitattributes``
names them) without outputs, execution counts or widget state, whatever the working copy
holds: a learner may run a lecture in place, and ``git status`` and ``git diff`` show only
changes to the cells' sources. The working copy itself keeps its outputs.

The filter keeps the cells' ids (``--keep-id``): the course's notebooks carry stable ids
(``n01-00``, …) that the exercise build and the grader rely on, and nbstripout would otherwise
renumber them. The tracked notebooks are exactly what this filter writes, so installing it
changes nothing in ``git status``.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

#: git configuration the filter needs, as (key, value); ``{python}`` is this interpreter.
SETTINGS = (
    ("filter.nbstripout.clean", '"{python}" -m nbstripout --keep-id'),
    ("filter.nbstripout.smudge", "cat"),
    ("filter.nbstripout.required", "true"),
    ("diff.ipynb.textconv", '"{python}" -m nbstripout --keep-id -t'),
)


def install(root: str | Path) -> list[tuple[str, str]]:
    """Write the filter's settings into the git configuration of the repository at ``root``.

    Args:
        root: a folder inside a git work tree.

    Returns:
        The (key, value) pairs written.

    Raises:
        RuntimeError: git or nbstripout is missing, or ``root`` is not in a git work tree.
    """
    if shutil.which("git") is None:
        raise RuntimeError("git-filter needs git on PATH")
    try:
        import nbstripout  # noqa: F401
    except ImportError as exc:
        raise RuntimeError("git-filter needs nbstripout (pip install -e '.[docs]')") from exc
    root = Path(root)
    inside = subprocess.run(["git", "-C", str(root), "rev-parse", "--is-inside-work-tree"],
                            capture_output=True, text=True)
    if inside.returncode != 0:
        raise RuntimeError(f"root must be inside a git work tree, got {str(root)!r}")
    written = []
    for key, value in SETTINGS:
        value = value.format(python=sys.executable)
        subprocess.run(["git", "-C", str(root), "config", "--local", key, value], check=True)
        written.append((key, value))
    return written
