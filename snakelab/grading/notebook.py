"""Grade a learner's notebook: execute it in a fresh Jupyter kernel, then grade inside it.

:func:`grade_notebook` reads the notebook, appends one cell that calls
:func:`snakelab.grading.grade` on the kernel's namespace and prints the result as JSON on a
marked line, executes everything with ``nbclient`` in a new ``python3`` kernel (working
directory = the notebook's folder; cells that raise do not stop the run; a cell that runs past
the time limit is interrupted and the run goes on) and reads the scores from that last cell's
output only. Nothing of the learner's code runs outside that kernel.

The chapter comes from the notebook metadata ``{"snakelab": {"chapter": N}}`` or, failing that,
from the number the file name starts with (``01_serpentine_gait.ipynb`` → 1).
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import Any

MARKER = "SNAKELAB-GRADE-JSON:"

_GRADE_CELL = """\
import json as _snakelab_json
from snakelab.grading import grade as _snakelab_grade
print({marker!r} + _snakelab_json.dumps(_snakelab_grade({chapter}, globals(), verbose=False).to_dict()))
"""


class NotebookError(RuntimeError):
    """The notebook could not be read, started or graded at all."""


def notebook_chapter(nb: Any, path: Path) -> int:
    """Chapter number of a notebook (metadata first, then the file name)."""
    meta = nb.metadata.get("snakelab", {}) if hasattr(nb, "metadata") else {}
    if isinstance(meta, dict) and isinstance(meta.get("chapter"), int):
        return meta["chapter"]
    m = re.match(r"(\d+)", path.name)
    if m:
        return int(m.group(1))
    raise NotebookError(f"cannot tell the chapter of {path}: no snakelab.chapter metadata and "
                        f"no leading number in the file name")


def grade_notebook(path: str | Path, timeout: float = 600.0, kernel_name: str = "python3") -> dict:
    """Execute ``path`` in a fresh kernel and grade it.

    Args:
        path: the notebook (.ipynb).
        timeout: seconds allowed per cell.
        kernel_name: Jupyter kernel to start.

    Returns:
        The grade as a dict (see :meth:`snakelab.grading.GradeTable.to_dict`) plus
        ``"notebook"`` and ``"cell_errors"`` (one line per cell that raised).

    Raises:
        NotebookError: the notebook cannot be read or run, or the grading cell gave no result.
    """
    import nbformat

    from snakelab.grading.execute import notebook_client

    nb_path = Path(path)
    try:
        nb = nbformat.read(nb_path, as_version=4)
    except Exception as exc:  # noqa: BLE001 - any reading problem means "cannot run"
        raise NotebookError(f"cannot read {nb_path}: {type(exc).__name__}: {exc}") from exc
    chapter = notebook_chapter(nb, nb_path)
    nb.cells.append(nbformat.v4.new_code_cell(_GRADE_CELL.format(marker=MARKER, chapter=chapter)))
    client = notebook_client(nb, timeout=timeout, cwd=nb_path.parent, kernel_name=kernel_name,
                             allow_errors=True, interrupt_on_timeout=True)
    try:
        client.execute()
    except Exception as exc:  # noqa: BLE001 - dead kernel, missing kernel, …
        raise NotebookError(f"cannot run {nb_path}: {type(exc).__name__}: {exc}") from exc
    errors = []
    for k, cell in enumerate(nb.cells[:-1]):
        for out in cell.get("outputs", []):
            if out.get("output_type") == "error":
                errors.append(f"cell {k}: {out.get('ename')}: {str(out.get('evalue'))[:120]}")
    result = None
    for out in nb.cells[-1].get("outputs", []):
        if out.get("output_type") == "stream":
            for line in out.get("text", "").splitlines():
                if line.startswith(MARKER):
                    result = json.loads(line[len(MARKER):])
        elif out.get("output_type") == "error":
            raise NotebookError(f"the grading cell failed: {out.get('ename')}: {out.get('evalue')}")
    if result is None:
        raise NotebookError("the grading cell printed no result")
    result["notebook"] = str(nb_path)
    result["cell_errors"] = errors
    return result


def format_result(result: dict) -> str:
    """Human-readable report of :func:`grade_notebook`'s result."""
    lines = [f"{result['notebook']}: chapter {result['chapter']}"]
    for ex in result["exercises"]:
        lines.append(f"  {ex['id']:5s} {ex['earned']:5.1f}/{ex['points']:<5.1f} {ex['status']:14s} "
                     f"{ex['title']}")
        for msg in ex["feedback"]:
            if msg and not msg.startswith("✓"):
                lines.append(f"        {msg}")
    lines.append(f"  total {result['earned']:.1f}/{result['total']:.1f} ({result['percent']:.0f} %)")
    for err in result["cell_errors"]:
        lines.append(f"  note: {err}")
    return "\n".join(lines)


def grade_notebook_cli(path: str, as_json: bool = False, timeout: float = 600.0) -> int:
    """Entry point of ``snakelab grade``: print the grade; exit code 0, or 2 if the notebook
    cannot be run at all (a low score is not an error)."""
    try:
        result = grade_notebook(path, timeout=timeout)
    except NotebookError as exc:
        print(f"snakelab grade: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=2, ensure_ascii=False) if as_json else format_result(result))
    return 0
