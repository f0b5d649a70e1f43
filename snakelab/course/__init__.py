"""Course maintenance: build the learners' exercise notebooks from the solution notebooks.

``solutions/NN_*.ipynb`` are the one source of every graded exercise. In their code cells the
reference answer sits between ``# BEGIN SOLUTION`` and ``# END SOLUTION`` (nbgrader's markers);
the cell names its exercise in a line ``# Exercise N.k: what to do``. The build writes
``exercises/NN_*.ipynb`` with each marked block replaced, at the block's indentation, by::

    raise NotImplementedError("Exercise N.k: what to do")

and with every output and execution count removed. The result depends only on the solution
files (cell ids are kept), so ``build --check`` can compare it with the committed
``exercises/`` and fail when they differ.

    python -m snakelab.course build [--check] [--root DIR]
    snakelab course build [--check]

``python -m snakelab.course git-filter`` sets up nbstripout as a git filter, so that outputs
never reach the tracked notebooks (:mod:`snakelab.course.git_filter`).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

BEGIN = "# BEGIN SOLUTION"
END = "# END SOLUTION"
_EXERCISE_RE = re.compile(r"^\s*#\s*Exercise\s+(\d+\.\d+)\s*:\s*(.+?)\s*$", re.MULTILINE)
#: a marker line as nbgrader writes it too: any number of ``#``, text after it allowed
_MARKER_RE = re.compile(r"^\s*#+\s*(BEGIN|END) SOLUTION\b")


class BuildError(ValueError):
    """A solution notebook is malformed (unbalanced markers, no exercise id, …)."""


def default_root() -> Path:
    """The repository root (the folder holding ``solutions/`` and ``exercises/``).

    The checkout that this snakelab is imported from (an editable install), else the current
    directory.
    """
    here = Path(__file__).resolve().parents[2]
    return here if (here / "solutions").is_dir() else Path.cwd()


def strip_solution(source: str, where: str = "cell") -> str:
    """Replace every ``# BEGIN SOLUTION … # END SOLUTION`` block of a code cell by a stub.

    Args:
        source: the cell's code.
        where: name of the cell for error messages.

    Returns:
        The student version of the code (unchanged when it holds no marker).

    Raises:
        BuildError: markers unbalanced or nested, or no ``# Exercise N.k: …`` line in a cell
            that has a marker.
    """
    if "BEGIN SOLUTION" not in source and "END SOLUTION" not in source:
        return source
    first = _EXERCISE_RE.search(source)
    if first is None:
        raise BuildError(f"{where}: a solution block needs a line '# Exercise N.k: task' in its cell")
    message = f"Exercise {first.group(1)}: {first.group(2)}"
    out: list[str] = []
    inside = False
    for line in source.split("\n"):
        marker = _MARKER_RE.match(line)
        task = _EXERCISE_RE.match(line)
        if task is not None and not inside:       # a block stubs the exercise named above it
            message = f"Exercise {task.group(1)}: {task.group(2)}"
        if marker is not None and marker.group(1) == "BEGIN":
            if inside:
                raise BuildError(f"{where}: nested '{BEGIN}'")
            inside = True
            indent = line[: len(line) - len(line.lstrip())]
            out.append(f"{indent}raise NotImplementedError({json.dumps(message, ensure_ascii=False)})")
        elif marker is not None:
            if not inside:
                raise BuildError(f"{where}: '{END}' without '{BEGIN}'")
            inside = False
        elif not inside:
            out.append(line)
    if inside:
        raise BuildError(f"{where}: '{BEGIN}' without '{END}'")
    left = [ln for ln in out if "BEGIN SOLUTION" in ln or "END SOLUTION" in ln]
    if left:                                   # a marker the build cannot read: never leak
        raise BuildError(f"{where}: a line names a solution marker but is none ({left[0].strip()!r}); "
                         f"write the markers as their own comment lines, '{BEGIN}' … '{END}'")
    return "\n".join(out)


def build_notebook(solution: dict, name: str = "notebook") -> dict:
    """Student version of one solution notebook (as nbformat JSON dicts)."""
    import copy

    nb = copy.deepcopy(solution)
    for k, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            src = cell["source"] if isinstance(cell["source"], str) else "".join(cell["source"])
            cell["source"] = strip_solution(src, where=f"{name}, cell {k}")
            cell["outputs"] = []
            cell["execution_count"] = None
    nb.setdefault("metadata", {}).setdefault("snakelab", {})["generated"] = (
        "built from solutions/ by `snakelab course build`; edit the solution notebook instead")
    return nb


def _read(path: Path) -> dict:
    import nbformat

    return json.loads(json.dumps(nbformat.read(path, as_version=4)))


def _normalise(nb: dict) -> str:
    """Canonical JSON text of a notebook (sources joined, keys sorted), for comparison."""
    import nbformat

    canonical = nbformat.from_dict(json.loads(json.dumps(nb)))
    for cell in canonical.cells:
        if isinstance(cell.get("source"), list):
            cell["source"] = "".join(cell["source"])
    return json.dumps(canonical, sort_keys=True, ensure_ascii=False)


def build(root: Path | None = None, check: bool = False, out=None) -> int:
    """Write (or with ``check`` compare) ``exercises/`` from ``solutions/``.

    Returns:
        0 on success; 1 when ``check`` finds a missing, stale or extra exercise notebook.
    """
    import nbformat

    out = sys.stdout if out is None else out
    root = Path(root) if root is not None else default_root()
    sol_dir, ex_dir = root / "solutions", root / "exercises"
    sources = sorted(sol_dir.glob("[0-9][0-9]_*.ipynb"))
    if not sources:
        print(f"no solution notebooks in {sol_dir}", file=out)
        return 1
    problems = []
    for src in sources:
        built = build_notebook(_read(src), name=src.name)
        target = ex_dir / src.name
        if check:
            if not target.exists():
                problems.append(f"{target} is missing")
            elif _normalise(_read(target)) != _normalise(built):
                problems.append(f"{target} differs from a fresh build of {src}")
        else:
            ex_dir.mkdir(parents=True, exist_ok=True)
            nbformat.write(nbformat.from_dict(built), target)
            print(f"wrote {target}", file=out)
    if check:
        names = {s.name for s in sources}
        problems += [f"{p} has no solution notebook" for p in sorted(ex_dir.glob("[0-9][0-9]_*.ipynb"))
                     if p.name not in names]
        for p in problems:
            print(p, file=out)
        if problems:
            print("run `snakelab course build` to update exercises/", file=out)
            return 1
        print(f"exercises/ is up to date ({len(sources)} notebooks)", file=out)
    return 0


def main(argv: list[str] | None = None) -> int:
    """``build [--check] [--root DIR]`` or ``git-filter [--root DIR]``; returns the exit code."""
    parser = argparse.ArgumentParser(prog="python -m snakelab.course", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    bld = sub.add_parser("build", help="write exercises/ from solutions/")
    bld.add_argument("--check", action="store_true", help="only check that exercises/ is up to date")
    bld.add_argument("--root", default=None, help="repository root (default: where snakelab lives)")
    flt = sub.add_parser("git-filter", help="strip notebook outputs on every git add "
                                            "(nbstripout as a git filter; once per clone)")
    flt.add_argument("--root", default=None, help="repository root (default: where snakelab lives)")
    args = parser.parse_args(argv)
    if args.command == "git-filter":
        from snakelab.course.git_filter import install

        try:
            for key, value in install(args.root or default_root()):
                print(f"git config {key} {value}")
        except RuntimeError as exc:
            print(f"course git-filter: {exc}", file=sys.stderr)
            return 2
        print("tracked notebooks are now stored without outputs (see .gitattributes)")
        return 0
    try:
        return build(args.root, check=args.check)
    except BuildError as exc:
        print(f"course build: {exc}", file=sys.stderr)
        return 2


__all__ = ["BEGIN", "END", "BuildError", "build", "build_notebook", "default_root", "main",
           "strip_solution"]
