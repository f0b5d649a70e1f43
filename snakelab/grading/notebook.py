"""Grade a learner's notebook from outside: the verdicts are computed in the grader's process.

:func:`grade_notebook` (behind ``snakelab grade``)

1. reads the notebook and looks at the learner's code cells for delegation (imports of
   :mod:`snakelab.grading`, the solution notebooks, functions' code objects; see
   :mod:`snakelab.grading.delegation`): such an exercise scores 0, with the reason;
2. starts a fresh ``python3`` kernel (working directory = the notebook's folder) and runs
   :data:`PRELUDE` there: ``snakelab.grading`` becomes a stand-in whose ``check`` and ``grade``
   only print that the self-check is skipped, and the plain-data codec
   (:mod:`snakelab.grading.wire`) is defined;
3. runs every code cell but the grading cell (``grade(N, globals())``), each with a hard limit;
   a cell past its limit, or one that kills the kernel (``os._exit``), is skipped: the kernel is
   killed, a new one is started and the cells before it are run again;
4. for every case of every exercise, sends only the case's inputs as JSON text, has the kernel
   call the learner's function and publish the answer as a ``display_data`` message of MIME type
   :data:`ANSWER_MIME` tagged with a random per-run token, and compares that answer with the
   reference computed here. A case past ``case_timeout`` s is stopped by killing the kernel.
   A case larger than :data:`INLINE_CASE_CHARS` travels in a file of the grader's private
   temporary folder instead of inside the code the kernel runs (removed when grading ends).

Why ``display_data`` and not a marked line on stdout: the answer then travels on its own
message, apart from whatever the learner prints (``print('.', end='')`` once hid the marked
line), it needs no parsing of text, and it holds the JSON text whole (IOPub messages are not
truncated). Anything the learner's code does in its kernel (patching numpy, json or snakelab,
replacing ``grade``) changes only the answers it sends; nothing from the kernel is unpickled or
executed here (:func:`snakelab.grading.wire.loads` builds plain data only).

Limits: every wait on the kernel counts against ``notebook_timeout`` (default 300 s); when it is
used up, or the kernel dies during an exercise, every exercise finished before keeps its
grade, the case that was running scores 0 with "time limit" / "kernel died during exercise
X.Y", and grading goes on in a new kernel while time is left.

The chapter comes from the notebook metadata ``{"snakelab": {"chapter": N}}`` or, failing that,
from the number the file name starts with (``01_serpentine_gait.ipynb`` → 1).
"""

from __future__ import annotations

import ast
import inspect
import json
import os
import re
import secrets
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

#: Kept for compatibility: the marker of the old in-kernel grading cell's output line.
MARKER = "SNAKELAB-GRADE-JSON:"
#: MIME type of the answers the kernel publishes.
ANSWER_MIME = "application/x-snakelab-answer"
#: s, default hard limit per case (an exercise with a larger ``timeout`` keeps its own).
CASE_TIMEOUT = 10.0
#: s, default hard limit for the whole notebook (cells, cases and restarts).
NOTEBOOK_TIMEOUT = 300.0
#: Characters of a case's arguments sent inside the code the kernel runs; a larger case goes
#: through a file in the grader's private folder. IPython echoes, parses and compiles the code
#: of every run: a 1.65 MB case of exercise 5.3 took 0.54 s that way and 0.05 s from a file.
INLINE_CASE_CHARS = 65_536

#: Run first in the learner's kernel (``{wire}`` and ``{mime}`` filled in).
PRELUDE = """\
def _snakelab_prelude():
    import sys, types, json
    stub = types.ModuleType("snakelab.grading")
    stub.__path__ = []
    def skipped(*args, **kwargs):
        print("(self-check skipped: `snakelab grade` grades this notebook from outside)")
    stub.check = stub.grade = skipped
    sys.modules["snakelab.grading"] = stub
    import snakelab
    snakelab.grading = stub
    wire = types.ModuleType("_snakelab_wire")
    exec({wire!r}, wire.__dict__)
    user = globals()

    def publish(message, token):
        from IPython.display import publish_display_data
        try:
            text = json.dumps(message, allow_nan=True)
        except BaseException as exc:
            text = json.dumps({{"status": "error", "ename": type(exc).__name__,
                               "evalue": "the answer cannot be sent: " + str(exc)[:200]}})
        publish_display_data({{{mime!r}: text}}, metadata={{"token": token}})

    def call(name, payload, token):
        try:
            args, kwargs = wire.loads(payload)
            value = user[name](*args, **kwargs)
            message = {{"status": "ok", "value": wire.encode(value)}}
        except BaseException as exc:
            message = {{"status": "error", "ename": type(exc).__name__, "evalue": str(exc)[:300]}}
        publish(message, token)

    def call_file(name, path, token):
        # a large payload comes in a file: inside the code it costs the kernel ~0.3 s per MB
        try:
            with open(path, encoding="utf-8") as f:
                payload = f.read()
        except BaseException as exc:
            publish({{"status": "error", "ename": type(exc).__name__,
                     "evalue": "the case cannot be read: " + str(exc)[:200]}}, token)
            return
        call(name, payload, token)

    def probe(names, token):
        found = {{}}
        for name in names:
            value = user.get(name)
            found[name] = None if callable(value) else repr(value)[:60]
        publish({{"status": "ok", "value": wire.encode(found)}}, token)

    # kept in sys.modules, not only in the notebook's namespace: a student's `%reset -f`
    # clears the namespace, and the grader must still reach its two functions
    grader = types.ModuleType("_snakelab_grader")
    grader.call, grader.call_file, grader.probe = call, call_file, probe
    sys.modules["_snakelab_grader"] = grader


_snakelab_prelude()
del _snakelab_prelude
"""


class NotebookError(RuntimeError):
    """The notebook could not be read, started or graded at all."""


def notebook_chapter(nb: Any, path: Path) -> int:
    """Chapter number of a notebook: its ``snakelab.chapter`` metadata, else the number its
    grading cell passes (``grade(13, globals())``), else the file name's leading number (so a
    renamed copy of an exercise notebook still grades)."""
    meta = nb.metadata.get("snakelab", {}) if hasattr(nb, "metadata") else {}
    if isinstance(meta, dict) and isinstance(meta.get("chapter"), int):
        return meta["chapter"]
    for cell in getattr(nb, "cells", []):
        if cell.get("cell_type") == "code":
            number = _graded_chapter(cell.get("source", ""))
            if number is not None:
                return number
    m = re.match(r"(\d+)", path.name)
    if m:
        return int(m.group(1))
    raise NotebookError(f"cannot tell the chapter of {path}: no snakelab.chapter metadata, no "
                        f"grading cell (grade(N, globals())) and no leading number in the file "
                        f"name")


def _grade_calls(source: str) -> list[ast.Call]:
    """The top-level ``grade(...)`` calls of a cell's ``source`` (none if it does not parse)."""
    from snakelab.grading.delegation import _python

    try:
        tree = ast.parse(_python(source))
    except SyntaxError:
        return []
    calls = [getattr(stmt, "value", None) for stmt in tree.body]
    return [c for c in calls if _is_grade_call(c)]


def _is_grade_call(node) -> bool:
    """Whether ``node`` (a statement's value) is a call of ``grade(...)``."""
    return isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "grade"


def _graded_chapter(source: str) -> int | None:
    """N of a top-level ``grade(N, ...)`` call with a literal integer N in ``source``."""
    for call in _grade_calls(source):
        if call.args and isinstance(call.args[0], ast.Constant) \
                and type(call.args[0].value) is int:
            return call.args[0].value
    return None


def is_grading_cell(source: str) -> bool:
    """True for the cell that calls ``grade(N, globals())`` at the top level."""
    return bool(_grade_calls(source))


def without_grade_calls(source: str) -> str | None:
    """``source`` without its top-level ``grade(...)`` statements (as Python: IPython magics
    become calls), or ``None`` when nothing else is left: a cell that defines an answer and
    then grades itself keeps the answer (the grader grades from outside). A grade call that
    shares a line with another statement stays (in the grading kernel ``grade`` is a stand-in
    that only prints that it was skipped)."""
    from snakelab.grading.delegation import _python

    if not _grade_calls(source):
        return source
    py = _python(source)
    body = ast.parse(py).body
    drop: set[int] = set()
    other: set[int] = set()
    for stmt in body:
        span = set(range(stmt.lineno - 1, stmt.end_lineno or stmt.lineno))
        if _is_grade_call(getattr(stmt, "value", None)):
            drop |= span
        else:
            other |= span
    if drop & other:
        return source
    if not other:
        return None
    return "".join(line for k, line in enumerate(py.splitlines(keepends=True)) if k not in drop)


class _Grader:
    """One grading run: the kernel, the time budget and the cells to replay after a kill."""

    def __init__(self, session, cells, cell_timeout: float, notebook_timeout: float,
                 case_timeout: float):
        self.session = session
        self.cells = cells                     # [(index, source)]
        self.cell_timeout = cell_timeout
        self.notebook_timeout = notebook_timeout
        self.case_timeout = case_timeout
        self.used = 0.0                        # s spent waiting on the kernel
        self.token = secrets.token_hex(16)
        self.good: list[tuple[int, str]] = []  # cells that ran to their end (replayed)
        self.cell_errors: list[str] = []
        self.fresh = False                     # the kernel must be restarted before use
        self._case_dir: str | None = None      # private folder of the large cases' files

    @property
    def left(self) -> float:
        return self.notebook_timeout - self.used

    def _run(self, code: str, limit: float, mimes: tuple[str, ...] = ()):
        res = self.session.run(code, timeout=max(min(limit, self.left), 0.0), mimes=mimes)
        self.used += res.elapsed
        return res

    def _start(self) -> None:
        from snakelab.grading import wire

        if self.session.km is not None:
            self.session.kill()
        self.session.start()
        # the grader's own set-up: not counted against the learner's time
        res = self.session.run(PRELUDE.format(wire=inspect.getsource(wire), mime=ANSWER_MIME), 60.0)
        if res.status != "ok":
            raise NotebookError(f"cannot prepare the kernel: {res.status} {res.error}")

    def _replay(self) -> bool:
        """New kernel, the good cells again; False if the time ran out."""
        self._start()
        good, self.good = self.good, []
        for index, source in good:
            if self.left <= 0:
                return False
            self._cell(index, source, replay=True)
        return self.left > 0

    def _cell(self, index: int, source: str, replay: bool = False) -> str:
        limit = min(self.cell_timeout, self.left)
        res = self._run(source, limit)
        if res.status in ("ok", "error"):
            self.good.append((index, source))
            if res.status == "error" and not replay:
                ename, evalue = res.error or ("", "")
                self.cell_errors.append(f"cell {index}: {ename}: {evalue[:120]}")
            return res.status
        if res.status == "timeout":
            if self.left <= 0:
                why = f"the notebook's time limit ({self.notebook_timeout:g} s) ran out here"
            else:
                why = f"stopped after the cell time limit of {limit:g} s; skipped"
        else:
            why = "the kernel died here (os._exit, a crash or out of memory); skipped"
        self.cell_errors.append(f"cell {index}: {why}" + (" (on a re-run)" if replay else ""))
        self.fresh = True
        return res.status

    def run_cells(self) -> None:
        self._start()
        for index, source in self.cells:
            if self.left <= 0:
                self.cell_errors.append(f"cell {index}: not run, the notebook's time limit "
                                        f"({self.notebook_timeout:g} s) ran out")
                continue
            if self.fresh:
                self.fresh = False
                if not self._replay():
                    continue
            self._cell(index, source)

    def _answer(self, res) -> tuple[str, Any]:
        from snakelab.grading import wire
        from snakelab.grading.core import RemoteError

        mine = [d for d in res.displays if d["metadata"].get("token") == self.token]
        if not mine:
            return "error", RemoteError("NoAnswer", "the kernel sent no answer")
        data = mine[-1]["data"]
        if isinstance(data, str) and len(data) > wire.MAX_CHARS:    # reported, not parsed
            return "error", RemoteError("WireError", f"the answer of {len(data):,} characters "
                                        f"is too large to grade (at most {wire.MAX_CHARS:,})")
        try:
            message = json.loads(data) if isinstance(data, str) else None
            if not isinstance(message, dict):
                raise wire.WireError("the answer is not a message")
            if message.get("status") == "ok":
                return "ok", wire.decode(message.get("value"))
            return "error", RemoteError(str(message.get("ename"))[:80],
                                        str(message.get("evalue"))[:300])
        except (ValueError, TypeError, RecursionError) as exc:
            return "error", RemoteError("WireError", f"the answer cannot be read: {exc}")

    def _ready(self) -> bool:
        if self.left <= 0:
            return False
        if self.fresh:
            self.fresh = False
            return self._replay()
        return self.left > 0

    def probe(self, names: list[str]) -> dict[str, str | None] | None:
        if not self._ready():
            return None
        res = self._run(f"__import__('sys').modules['_snakelab_grader'].probe({names!r}, "
                        f"{self.token!r})", 30.0, (ANSWER_MIME,))
        if res.status != "ok":
            self.fresh = True
            return None
        kind, value = self._answer(res)
        return value if kind == "ok" and isinstance(value, dict) else None

    def case_runner(self, ex, limit: float):
        from snakelab.grading import wire
        from snakelab.grading.core import RemoteError

        def run_case(k, case):
            if self.fresh and not self._ready():
                return "deadline", self._deadline_message(ex)
            if self.left <= 0:
                return "deadline", self._deadline_message(ex)
            payload = wire.dumps((tuple(case.args), dict(case.kwargs)))
            file = self._case_file(payload) if len(payload) > INLINE_CASE_CHARS else None
            call, arg = ("call", payload) if file is None else ("call_file", file)
            try:
                res = self._run(f"__import__('sys').modules['_snakelab_grader'].{call}("
                                f"{ex.name!r}, {arg!r}, {self.token!r})", limit, (ANSWER_MIME,))
            finally:
                if file is not None:
                    os.unlink(file)
            if res.status == "ok":
                return self._answer(res)
            self.fresh = True
            if res.status == "timeout":
                if self.left <= 0:
                    return "deadline", self._deadline_message(ex)
                return "timeout", None
            if res.status == "died":
                return "died", (f"kernel died during exercise {ex.id} (os._exit, a crash or out "
                                f"of memory?) – hint: {ex.hint}")
            return "error", RemoteError(*(res.error or ("Error", "")))

        return run_case

    def _case_file(self, payload: str) -> str:
        """A new file holding ``payload`` in the grader's private folder (made on first use,
        removed by :meth:`close`); its absolute path."""
        if self._case_dir is None:
            self._case_dir = tempfile.mkdtemp(prefix="snakelab-cases-")
        fd, path = tempfile.mkstemp(suffix=".json", dir=self._case_dir)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(payload)
        return path

    def close(self) -> None:
        """Kill the kernel and remove the cases' folder."""
        self.session.kill()
        if self._case_dir is not None:
            shutil.rmtree(self._case_dir, ignore_errors=True)
            self._case_dir = None

    def _deadline_message(self, ex) -> str:
        return (f"time limit: the notebook's {self.notebook_timeout:g} s ran out during "
                f"exercise {ex.id}")


#: The draw of the cases ``snakelab grade`` uses by default (:func:`~snakelab.grading.core.
#: drawn_cases`): the same kinds of case as the self-check's, other numbers, so an answer that
#: memorises the self-check's expected values does not pass. A teacher passes a draw of their
#: own (``--cases-seed``) so that not even this one is known.
GRADE_CASES_SEED = 1


def grade_notebook(path: str | Path, timeout: float = 600.0, kernel_name: str = "python3", *,
                   notebook_timeout: float = NOTEBOOK_TIMEOUT,
                   case_timeout: float = CASE_TIMEOUT,
                   cases_seed: int | None = GRADE_CASES_SEED) -> dict:
    """Execute ``path`` in a fresh kernel and grade it from this process.

    Args:
        path: the notebook (.ipynb).
        timeout: s allowed per cell.
        kernel_name: Jupyter kernel to start.
        notebook_timeout: s allowed for the whole notebook (every wait on the kernel).
        case_timeout: s allowed per case (an exercise with a larger own limit keeps it).
        cases_seed: the draw of the cases (:data:`GRADE_CASES_SEED`; ``None``: the
            self-check's cases, as the notebook's ``check`` shows them).

    Returns:
        The grade as a dict (see :meth:`snakelab.grading.GradeTable.to_dict`) plus
        ``"notebook"``, ``"cell_errors"`` (one line per cell that raised, was stopped or
        killed the kernel), ``"delegation"`` (one line per finding), ``"limits"``,
        ``"elapsed"`` (s) and ``"kernel_starts"``.

    Raises:
        NotebookError: the notebook cannot be read or no kernel can be started.
    """
    import nbformat

    from snakelab.grading.core import GradeTable, score, zero
    from snakelab.grading.delegation import find_delegation
    from snakelab.grading.kernel import KernelSession
    from snakelab.grading.registry import chapter as chapter_exercises

    for name, value in (("timeout", timeout), ("notebook_timeout", notebook_timeout),
                        ("case_timeout", case_timeout)):
        if not (isinstance(value, (int, float)) and value > 0):
            raise ValueError(f"{name} must be a positive number of seconds, got {value!r}")
    from snakelab.grading.core import _check_draw, drawn_cases

    cases_seed = None if cases_seed is None else _check_draw(cases_seed)
    t_start = time.monotonic()
    nb_path = Path(path)
    try:
        nb = nbformat.read(nb_path, as_version=4)
    except Exception as exc:  # noqa: BLE001 - any reading problem means "cannot run"
        raise NotebookError(f"cannot read {nb_path}: {type(exc).__name__}: {exc}") from exc
    number = notebook_chapter(nb, nb_path)
    try:
        exercises = chapter_exercises(number)
    except ValueError as exc:
        raise NotebookError(str(exc)) from exc
    cells = [(k, src) for k, c in enumerate(nb.cells) if c.cell_type == "code"
             for src in [without_grade_calls(c.source)] if src is not None]
    findings = find_delegation(cells, {ex.name for ex in exercises})
    everywhere = [f for f in findings if f.function is None]

    session = KernelSession(nb_path.parent, kernel_name=kernel_name, env=dict(os.environ))
    grader = _Grader(session, cells, float(timeout), float(notebook_timeout), float(case_timeout))
    results = []
    try:
        try:
            grader.run_cells()
        except Exception as exc:  # noqa: BLE001 - no kernel, missing kernel spec, …
            if isinstance(exc, NotebookError):
                raise
            raise NotebookError(f"cannot run {nb_path}: {type(exc).__name__}: {exc}") from exc
        probe = None
        with drawn_cases(cases_seed):
            for ex in exercises:
                own = [f for f in findings if f.function == ex.name] + everywhere
                if own:
                    results.append(zero(ex, f"scored 0: the answer delegates to the grader – {own[0]}"
                                        f"{f' (and {len(own) - 1} more)' if len(own) > 1 else ''}"))
                    continue
                if probe is None or grader.fresh:
                    probe = grader.probe([e.name for e in exercises])
                if probe is None:
                    reason = (f"time limit: the notebook's {grader.notebook_timeout:g} s ran out "
                              f"before exercise {ex.id}" if grader.left <= 0 else
                              f"kernel died before exercise {ex.id}")
                    results.append(zero(ex, reason))
                    continue
                if probe.get(ex.name, "None") is not None:
                    results.append(score(ex, None, verbose=False, missing=probe.get(ex.name, "None")))
                    continue
                limit = max(grader.case_timeout, ex.timeout)
                results.append(score(ex, grader.case_runner(ex, limit), verbose=False,
                                     timeout=limit))
    finally:
        grader.close()
    result = GradeTable(number, results).to_dict()
    result["cases_seed"] = cases_seed
    result["notebook"] = str(nb_path)
    result["cell_errors"] = grader.cell_errors
    shadow = shadowing_snakelab(nb_path.parent)
    result["warnings"] = [] if shadow is None else [
        f"{shadow} hides the installed snakelab from the notebook's kernel (a kernel imports "
        f"from the notebook's folder first): move the notebook to another folder, or rename "
        f"that one; until then the cells that import from snakelab itself (its __version__, "
        f"say) fail"]
    result["delegation"] = [str(f) for f in findings]
    result["limits"] = {"cell": float(timeout), "case": float(case_timeout),
                        "notebook": float(notebook_timeout)}
    result["elapsed"] = round(time.monotonic() - t_start, 2)
    result["kernel_starts"] = session.starts
    return result


def shadowing_snakelab(folder: str | Path) -> Path | None:
    """The ``snakelab`` in ``folder`` that hides the installed package from a kernel started
    there (a kernel imports from its working directory first), or None.

    Found by a student: a notebook saved next to a clone of the repository (a folder named
    ``snakelab`` without an ``__init__.py``) imported that folder as a namespace package under an
    editable install, and ``from snakelab import __version__`` failed in the kernel.
    """
    import importlib.machinery

    import snakelab

    folder = Path(folder)
    # the kernel's import path: its folder, then this interpreter's (without our own folder)
    here = {"", os.getcwd()}
    path = [str(folder), *(p for p in sys.path if p not in here)]
    spec = importlib.machinery.PathFinder.find_spec("snakelab", path)
    if spec is None:                       # found by the editable install's finder alone
        return None
    if spec.origin is None:                # a namespace package: folders named snakelab
        here = [Path(p) for p in (spec.submodule_search_locations or [])]
        return next((p for p in here if p.parent.resolve() == folder.resolve()), None)
    origin = Path(spec.origin).resolve()
    installed = Path(snakelab.__file__).resolve()
    return None if origin == installed else (origin.parent if origin.name == "__init__.py"
                                             else origin)


def format_result(result: dict) -> str:
    """Human-readable report of :func:`grade_notebook`'s result."""
    from snakelab.grading.core import feedback_lines

    lines = [f"{result['notebook']}: chapter {result['chapter']}"]
    for ex in result["exercises"]:
        lines.append(f"  {ex['id']:5s} {ex['earned']:5.1f}/{ex['points']:<5.1f} {ex['status']:14s} "
                     f"{ex['title']}")
        failed = [m for m in ex["feedback"] if m and not m.startswith("✓")]
        for msg in feedback_lines(failed, ex.get("hint", "")):   # the hint once per exercise
            lines.append(f"        {msg}")
    lines.append(f"  total {result['earned']:.1f}/{result['total']:.1f} ({result['percent']:.0f} %)")
    for warning in result.get("warnings", []):
        lines.append(f"  warning: {warning}")
    for err in result["cell_errors"]:
        lines.append(f"  note: {err}")
    for finding in result.get("delegation", []):
        lines.append(f"  delegation: {finding}")
    return "\n".join(lines)


def grade_notebook_cli(path: str, as_json: bool = False, timeout: float = 600.0, *,
                       notebook_timeout: float = NOTEBOOK_TIMEOUT,
                       case_timeout: float = CASE_TIMEOUT,
                       cases_seed: int | None = GRADE_CASES_SEED) -> int:
    """Entry point of ``snakelab grade``: print the grade; exit code 0, or 2 if the notebook
    cannot be run at all (a low score is not an error).

    Args:
        path: the notebook.
        as_json: print JSON instead of the table.
        timeout: s per cell; notebook_timeout: s for the whole notebook; case_timeout: s per
            case; cases_seed: the draw of the cases (see :func:`grade_notebook`).
    """
    try:
        result = grade_notebook(path, timeout=timeout, notebook_timeout=notebook_timeout,
                                case_timeout=case_timeout, cases_seed=cases_seed)
    except NotebookError as exc:
        print(f"snakelab grade: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=2, ensure_ascii=False) if as_json else format_result(result))
    return 0
