"""The grading engine: run a learner's function on seeded cases against the reference.

Each :class:`Exercise` names the function the learner writes in the notebook, a reference
implementation from snakelab, a generator of seeded test cases and a comparison. :func:`check`
calls the learner's function on every case

- in a separate daemon thread with a time limit (an endless loop is stopped by an
  asynchronous exception and reported as a time-out; the notebook carries on, and the
  remaining cases of that exercise are marked as not run so one loop costs one time limit),
- catching every exception (``NotImplementedError`` in every case, the untouched stub's,
  scores 0 and is reported as "not attempted"; in some cases only, a case the learner left for
  later, those cases fail and the others are graded),
- on deep copies of the inputs, so that a function that modifies its arguments cannot change
  the expected answer,

and prints one line of feedback per case: what was expected, what came back and a hint.
The expected values are computed from the reference at grading time, never stored.

Scores: every exercise is worth ``points``; a learner earns ``points · passed / cases``.
"""

from __future__ import annotations

import contextlib
import contextvars
import copy
import ctypes
import dataclasses
import math
import threading
from dataclasses import dataclass, field
from numbers import Real
from typing import Any, Callable, Mapping, NamedTuple, Sequence

import numpy as np

# -- the draw of the cases ---------------------------------------------------------------------
#: the draw the case functions read (None: the self-check's cases, printed in the notebooks)
_CASE_DRAW: contextvars.ContextVar[int | None] = contextvars.ContextVar("case_draw",
                                                                         default=None)


def case_rng(seed: int) -> np.random.Generator:
    """The generator a case function draws its cases from: ``default_rng(seed)`` for the
    self-check, ``default_rng([seed, draw])`` inside :func:`drawn_cases` (``snakelab grade``'s
    cases, which the self-check never shows)."""
    draw = _CASE_DRAW.get()
    return np.random.default_rng(seed if draw is None else [seed, draw])


@contextlib.contextmanager
def drawn_cases(draw: int | None):
    """Within it, every exercise's cases are drawn with ``draw`` (``None``: the self-check's)."""
    if draw is not None:
        draw = _check_draw(draw)
    token = _CASE_DRAW.set(draw)
    try:
        yield
    finally:
        _CASE_DRAW.reset(token)


def _check_draw(draw) -> int:
    if isinstance(draw, (bool, np.bool_)) or not isinstance(draw, (int, np.integer)) or draw < 0:
        raise ValueError(f"cases_seed must be a whole number ≥ 0 (or None for the self-check's "
                         f"cases), got {draw!r}")
    return int(draw)

#: Seconds a learner's function may take on one case, by default.
DEFAULT_TIMEOUT = 5.0


@dataclass(frozen=True)
class Case:
    """One seeded input to an exercise.

    Attributes:
        label: a short human-readable description of the input (shown in the feedback).
        args: positional arguments for the learner's and the reference function.
        kwargs: keyword arguments.
        params: the case's parameters by the name the feedback gives them (``{"A": 0.4}``),
            shown after the label, each with the unit the exercise declares for it
            (:attr:`Exercise.units`), in the unit the learner's function receives.
    """

    label: str
    args: tuple = ()
    kwargs: dict = field(default_factory=dict)
    params: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class CaseResult:
    """Outcome of one case: ``passed`` and one line of feedback."""

    label: str
    passed: bool
    message: str


@dataclass(frozen=True)
class Exercise:
    """A graded exercise.

    Attributes:
        id: ``"N.k"``, chapter N, exercise k.
        title: what the learner implements or measures.
        name: the name of the learner's function in the notebook.
        reference: the reference implementation (same signature).
        cases: a callable returning the seeded list of :class:`Case`.
        compare: ``compare(got, expected) -> (ok, why)``; ``why`` explains a mismatch.
        hint: one sentence that helps when a case fails.
        points: worth of the exercise.
        timeout: seconds per case.
        explain: optional ``explain(got, expected, *args, **kwargs) -> (what, hint) | None``,
            called when an answer of the right kind compares wrong: ``what`` replaces the
            expected/got preview (e.g. the inputs at the first wrong element), ``hint`` (if
            not ``None``) the generic hint for this case (a hint for the mistake it shows);
            ``None`` keeps the usual feedback.
        units: the unit of each case parameter (:attr:`Case.params`) by name, e.g.
            ``{"A": "rad", "t": "s", "N": ""}`` ("" for a pure number); an angle in "rad" is
            also shown in degrees.
        unit: the unit of the answer (expected and got), "" for none. A wrong answer to a
            "rad" exercise that is right in degrees is shown in ° and called so.
    """

    id: str
    title: str
    name: str
    reference: Callable
    cases: Callable[[], Sequence[Case]]
    compare: Callable[[Any, Any], tuple[bool, str]]
    hint: str
    points: float = 10.0
    timeout: float = DEFAULT_TIMEOUT
    explain: Callable[..., tuple[str, str | None] | None] | None = None
    units: Mapping[str, str] = field(default_factory=dict, compare=False)
    unit: str = ""


@dataclass
class ExerciseResult:
    """Outcome of :func:`check` for one exercise."""

    id: str
    title: str
    points: float
    earned: float
    status: str                      # "passed", "partial", "failed", "not attempted", "missing"
    cases: list[CaseResult]
    hint: str = ""                   # the exercise's hint (each failed case's message ends in it)

    @property
    def n_passed(self) -> int:
        """How many of the exercise's cases passed."""
        return sum(c.passed for c in self.cases)

    def to_dict(self) -> dict:
        """The result as plain data (what ``snakelab grade --json`` prints per exercise)."""
        return {"id": self.id, "title": self.title, "points": self.points, "earned": self.earned,
                "status": self.status, "passed": self.n_passed, "cases": len(self.cases),
                "feedback": [c.message for c in self.cases if c.message], "hint": self.hint}

    def feedback_lines(self, failed_only: bool = False) -> list[str]:
        """The feedback to print: one line per case, the exercise's hint once at the end."""
        return feedback_lines([c.message for c in self.cases
                               if c.message and not (failed_only and c.passed)], self.hint)


def feedback_lines(messages: Sequence[str], hint: str) -> list[str]:
    """``messages`` without the ``" – hint: …"`` tail of the exercise's ``hint``, then
    ``"hint: …"`` once if any message had it. A case's own hint (from ``explain``) stays in its
    line when no other line has it; one that several lines share (every case of an answer
    with all signs flipped) is said once at the end too, after the exercise's."""
    sep = " – hint: "
    tails = [msg.rsplit(sep, 1)[1] if sep in msg else None for msg in messages]
    shared = {t for t in tails if t is not None and (t == hint or tails.count(t) > 1)}
    lines, moved = [], []
    for msg, t in zip(messages, tails):
        if t in shared:
            msg = msg[:-len(sep + t)]
            if t not in moved:
                moved.append(t)
        lines.append(msg)
    if hint in moved:                               # the exercise's own hint first
        moved.remove(hint)
        moved.insert(0, hint)
    return lines + [f"hint: {t}" for t in moved]


#: characters of the grade table's title column
_TITLE_WIDTH = 50


@dataclass
class GradeTable:
    """Scores of every exercise of a chapter; ``str()`` gives the printed table."""

    chapter: int
    results: list[ExerciseResult]

    @property
    def earned(self) -> float:
        """Points earned over all exercises of the chapter."""
        return float(sum(r.earned for r in self.results))

    @property
    def total(self) -> float:
        """Points available over all exercises of the chapter."""
        return float(sum(r.points for r in self.results))

    @property
    def percent(self) -> float:
        """The score in per cent (0 when there is nothing to earn)."""
        return 100.0 * self.earned / self.total if self.total else 0.0

    def to_dict(self) -> dict:
        """The table as plain data (what ``snakelab grade --json`` prints)."""
        return {"chapter": self.chapter, "earned": self.earned, "total": self.total,
                "percent": self.percent, "exercises": [r.to_dict() for r in self.results]}

    def __str__(self) -> str:
        # the title column holds the longest title of the course (48 characters; at 44, eight
        # were cut, "one R-STDP update from eligibility and rewa…"), longer ones are cut
        w = _TITLE_WIDTH
        head = f"{'exercise':9s} {'title':{w}s} {'cases':>7s} {'score':>11s}  status"
        lines = [f"Chapter {self.chapter}: grade", head, "-" * len(head)]
        for r in self.results:
            title = r.title if len(r.title) <= w else r.title[:w - 1] + "…"
            lines.append(f"{r.id:9s} {title:{w}s} {r.n_passed:3d}/{len(r.cases):<3d} "
                         f"{r.earned:5.1f}/{r.points:<5.1f}  {r.status}")
        lines.append("-" * len(head))
        lines.append(f"{'total':9s} {'':{w}s} {'':7s} {self.earned:5.1f}/{self.total:<5.1f}  "
                     f"{self.percent:.0f} %")
        return "\n".join(lines)


# -- running a learner's function safely ---------------------------------------------------
class GradingTimeout(BaseException):
    """Raised inside a learner's thread to stop it after its time limit."""


def _async_raise(thread: threading.Thread, exc_type: type[BaseException]) -> None:
    ident = thread.ident
    if ident is None:
        return
    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(ident), ctypes.py_object(exc_type))


def call_with_timeout(fn: Callable, args: tuple = (), kwargs: dict | None = None,
                      timeout: float = DEFAULT_TIMEOUT) -> tuple[str, Any]:
    """Call ``fn(*args, **kwargs)`` in a daemon thread with a time limit.

    Returns:
        ``("ok", value)``, ``("error", exception)`` or ``("timeout", None)``. A function still
        running at the limit is sent :class:`GradingTimeout` (this stops Python code; a call
        blocked inside C finishes in the background, the daemon thread never blocks exit).
    """
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = fn(*args, **(kwargs or {}))
        except GradingTimeout:
            box["timeout"] = True
        except BaseException as exc:  # noqa: BLE001 - every exception is feedback
            box["error"] = exc

    thread = threading.Thread(target=target, name="snakelab-grading", daemon=True)
    thread.start()
    thread.join(timeout)
    if thread.is_alive():
        _async_raise(thread, GradingTimeout)
        thread.join(1.0)
        return "timeout", None
    if "error" in box:
        return "error", box["error"]
    if "timeout" in box:
        return "timeout", None
    return "ok", box.get("value")


# -- comparisons ------------------------------------------------------------------------------
def num(value: float, spec: str = ".6g") -> str:
    """``value`` formatted with ``spec``, a zero never signed: −0.0, or −0.0001 with ``.2f``,
    reads ``0`` / ``0.00``, not ``-0`` / ``-0.00``."""
    text = format(float(value), spec)
    if text.startswith("-") and math.isfinite(float(value)):
        try:
            if float(text) == 0.0:
                return text[1:]
        except ValueError:        # a spec with a suffix (``%``): compare the digits alone
            if not text.strip("-+.0%eE"):
                return text[1:]
    return text


def _with_unit(text: str, unit: str) -> str:
    return f"{text}{'' if unit == '°' else ' '}{unit}" if unit else text


def fmt(value: Any, width: int = 60, unit: str = "") -> str:
    """Short one-line rendering of a value for feedback, followed by ``unit`` if it is a
    number or an array of numbers (``[0.1, 0.2, …] rad, shape (7, 5)``); no ``-0``."""
    if isinstance(value, (np.ndarray, list, tuple)) and not (_holds_text(value)
                                                            or _holds_none(value)):
        # (text or None in an array is shown as written: as floats it read 0.5 or nan)
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is not None:
            if arr.ndim == 0:
                return _with_unit(num(arr), unit)
            flat = arr.ravel()
            body = ", ".join(num(v, ".4g") for v in flat[:4]) + (", …" if flat.size > 4 else "")
            return f"[{body}]{_with_unit('', unit) + ',' if unit else ''} shape {arr.shape}"
    if isinstance(value, (float, np.floating)):
        return _with_unit(num(value), unit)
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        return _with_unit(str(int(value)), unit)
    text = repr(value)
    return text if len(text) <= width else text[: width - 1] + "…"


def differing_fields(got: Any, expected: Any, limit: int = 4) -> str | None:
    """For two dataclass instances of one type: the fields in which ``got`` differs from
    ``expected`` (``phase_offset 90 (reference 1.571)``; numbers equal to 1e-9 relative count
    as equal), ``""`` when none does; ``None`` for anything else. (Their reprs, cut to one
    line, looked the same in the feedback even where a field further on differed.)"""
    if not (dataclasses.is_dataclass(got) and not isinstance(got, type)
            and type(got) is type(expected)):
        return None
    out = []
    for f in dataclasses.fields(got):
        a, b = getattr(got, f.name), getattr(expected, f.name)
        if isinstance(a, Real) and isinstance(b, Real) and not isinstance(a, bool):
            same = math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
        else:
            try:
                same = bool(np.all(np.asarray(a) == np.asarray(b))) if (
                    isinstance(a, (np.ndarray, tuple, list))) else a == b
            except (TypeError, ValueError):
                same = a is b
        if not same:
            out.append(f"{f.name} {fmt(a, width=30)} (reference {fmt(b, width=30)})")
    more = f" and {len(out) - limit} more" if len(out) > limit else ""
    return ", ".join(out[:limit]) + more


def param(name: str, value: Any, unit: str) -> str:
    """One case parameter as the feedback shows it: ``A=0.4189 rad (24°)``, ``t=2.5 s``,
    ``N=8``; an array as :func:`fmt` shows it, with its unit."""
    if isinstance(value, (bool, np.bool_, str)):
        return f"{name}={value}"
    if isinstance(value, (int, np.integer)):
        return f"{name}={_with_unit(str(int(value)), unit)}"
    if isinstance(value, (float, np.floating)):
        text = _with_unit(num(value, ".4g"), unit)
        if unit == "rad" and math.isfinite(float(value)):
            text += f" ({num(math.degrees(value), '.3g')}°)"
        return f"{name}={text}"
    return f"{name}={fmt(value, unit=unit)}"


def describe(case: Case, units: Mapping[str, str]) -> str:
    """The case as the feedback names it: its label, then each of its parameters with the
    unit ``units`` declares for it (see :attr:`Exercise.units`)."""
    parts = [case.label] if case.label else []
    parts += [param(name, value, units.get(name, "")) for name, value in case.params.items()]
    return ", ".join(parts)


def _holds_text(value: Any) -> bool:
    """``value`` is a string or bytes, or an array or list that holds some (``"0.5"`` would
    otherwise pass as the number 0.5)."""
    if isinstance(value, (str, bytes, np.str_, np.bytes_)):
        return True
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return False
    if arr.dtype.kind in "US":
        return True
    return arr.dtype.kind == "O" and any(isinstance(v, (str, bytes)) for v in arr.flat)


def _holds_none(value: Any) -> bool:
    """``value`` is a list or array with a ``None`` in it (numpy would read it as NaN)."""
    if isinstance(value, np.ndarray) and value.dtype.kind != "O":
        return False                     # a numeric array holds no None (and is not copied)
    try:
        arr = np.asarray(value, dtype=object)
    except (TypeError, ValueError):
        return False
    return any(v is None for v in arr.flat)


def close(rtol: float = 1e-6, atol: float = 1e-9) -> Callable[[Any, Any], tuple[bool, str]]:
    """A comparison: same shape and every element within ``atol + rtol·|expected|``."""

    def compare(got: Any, expected: Any) -> tuple[bool, str]:
        # the feedback line shows the answer already ("expected …, got …"): say what is wrong
        if got is None:
            return False, "the function returned None: is its `return` missing?"
        if _holds_text(got):
            return False, "text instead of a number: return the number itself, not its string"
        if _holds_none(got):
            return False, "the answer holds None where numbers belong"
        try:
            g = np.asarray(got, dtype=float)
        except (TypeError, ValueError):
            return False, "not a number or an array of numbers"
        e = np.asarray(expected, dtype=float)
        if g.shape != e.shape:
            return False, f"shape {g.shape} instead of {e.shape}"
        if not np.all(np.isfinite(g)):
            return False, "the answer contains NaN or inf"
        if np.allclose(g, e, rtol=rtol, atol=atol):
            return True, ""
        diff = np.abs(g - e)
        def rel(d, ref):                  # the difference as a share of the expected value
            return f" ({num(100.0 * d / abs(ref), '.2g')} %)" if ref != 0 else ""

        if diff.ndim == 0:
            # the line already shows both numbers: say by how much they differ, once
            return False, f"off by {num(diff, '.3g')}{rel(diff, e)}"
        where = np.unravel_index(int(np.argmax(diff)), diff.shape)
        at = (f"{int(where[0])}" if len(where) == 1 else
              "(" + ", ".join(str(int(i)) for i in where) + ")")
        return False, (f"largest difference {num(diff[where], '.3g')}{rel(diff[where], e[where])}"
                       f" at index {at} (expected {num(e[where], '.4g')}, got "
                       f"{num(g[where], '.4g')})")

    return compare


# -- checking ---------------------------------------------------------------------------------
class RemoteError(Exception):
    """An exception raised by the learner's code in its kernel, known by name and text only."""

    def __init__(self, ename: str, evalue: str):
        super().__init__(evalue)
        self.ename = ename


def _ename(exc: BaseException) -> str:
    return exc.ename if isinstance(exc, RemoteError) else type(exc).__name__


def _not_attempted(exc: BaseException) -> bool:
    return _ename(exc) == "NotImplementedError"


#: ``run_case(k, case) -> (kind, value)``: kind "ok" (value = the answer), "error" (value = the
#: exception), "timeout", or a stop of the whole run: "died" / "deadline" (value = the message).
CaseRunner = Callable[[int, Case], tuple[str, Any]]


def _explain(ex: Exercise, got: Any, expected: Any, case: Case) -> tuple[str, str | None] | None:
    """The exercise's own account of a wrong answer (``None``: none, or it failed)."""
    if ex.explain is None:
        return None
    try:
        told = ex.explain(got, expected, *copy.deepcopy(case.args), **copy.deepcopy(case.kwargs))
    except Exception:  # noqa: BLE001 - a strange answer falls back to the usual feedback
        return None
    return None if told is None else (str(told[0]), None if told[1] is None else str(told[1]))


class OtherUnit(NamedTuple):
    """A unit a wrong answer may be in (see :data:`OTHER_UNITS`): how its values are shown, its
    name in the feedback, the factor that turns it into the exercise's unit (and that factor
    as written), and the hint."""

    shown: str
    name: str
    factor: float
    factor_text: str
    hint: str


#: The units a wrong answer may be in instead of the exercise's: an answer right in one of
#: them is told so (a length in cm instead of m was told only "off by 28 (9.9e+03 %)").
OTHER_UNITS = {
    "rad": (OtherUnit("°", "degrees", math.pi / 180.0, "π/180", "return radians: np.radians(degrees)"),),
    "m": (OtherUnit("cm", "cm", 0.01, "0.01", "return m, not cm"),
          OtherUnit("mm", "mm", 0.001, "0.001", "return m, not mm")),
    "m/s": (OtherUnit("cm/s", "cm/s", 0.01, "0.01", "return m/s, not cm/s"),),
    "rad/s": (OtherUnit("°/s", "°/s", math.pi / 180.0, "π/180", "return rad/s, not °/s"),),
}


def _in_other_unit(ex: Exercise, got: Any, expected: Any) -> tuple[str, str] | None:
    """A wrong answer that is right in one of :data:`OTHER_UNITS` (degrees for rad, cm for m,
    …): the expected answer in the exercise's unit and the learner's in the other one (not
    labelled with the exercise's), with a hint to convert (``None``: not that)."""
    others = OTHER_UNITS.get(ex.unit, ())
    if not others:
        return None
    try:
        g = np.asarray(got, dtype=float)
        e = np.asarray(expected, dtype=float)
    except Exception:  # noqa: BLE001 - a strange answer falls back to the usual feedback
        return None
    if g.shape != e.shape or not np.all(np.isfinite(g)) or not np.any(e != 0.0):
        return None
    for other in others:
        try:
            ok, _ = ex.compare(g * other.factor, expected)
        except Exception:  # noqa: BLE001
            return None
        if ok:
            return (f"expected {fmt(expected, unit=ex.unit)}, got {fmt(got, unit=other.shown)}: "
                    f"the answer is in {other.name} (× {other.factor_text} it is right)", other.hint)
    return None


def check(exercise: Exercise, student_fn: Any, *, verbose: bool = True) -> ExerciseResult:
    """Run the learner's function on every case of ``exercise`` and score it.

    Args:
        exercise: the exercise (see :mod:`snakelab.grading.registry` for them by id).
        student_fn: the learner's function (anything else is reported, not run).
        verbose: print a header and one line per case.

    Returns:
        :class:`ExerciseResult`. Never raises because of the learner's code.
    """
    ex = exercise
    if not callable(student_fn):
        return score(ex, None, verbose=verbose, missing=fmt(student_fn))

    def run_case(k: int, case: Case) -> tuple[str, Any]:
        kind, got = call_with_timeout(student_fn, copy.deepcopy(case.args),
                                      copy.deepcopy(case.kwargs), ex.timeout)
        if kind == "ok":
            # the answer as `snakelab grade` receives it from the kernel (the wire), so that
            # the self-check and the grade agree on what can be graded (an object array)
            from snakelab.grading import wire

            try:
                got = wire.loads(wire.dumps(got))
            except (wire.WireError, ValueError, TypeError, RecursionError) as exc:
                return "error", RemoteError("WireError", str(exc)[:300])
        return kind, got

    result = score(ex, run_case, verbose=verbose)
    if verbose:
        _printed[ex.id] = (student_fn, _messages(result))
    return result


#: What :func:`check` last printed for each exercise id: the learner's function and the
#: messages of its cases (see :func:`printed_by_check`).
_printed: dict[str, tuple[Any, tuple[str, ...]]] = {}


def _messages(result: ExerciseResult) -> tuple[str, ...]:
    return tuple(c.message for c in result.cases)


def printed_by_check(result: ExerciseResult, student_fn: Any) -> bool:
    """Whether the last :func:`check` that printed exercise ``result.id`` ran ``student_fn``
    itself and printed exactly ``result``'s feedback (in a notebook: the exercise's cell shows
    those lines already, so :func:`snakelab.grading.grade` need not print them again)."""
    seen = _printed.get(result.id)
    return seen is not None and seen[0] is student_fn and seen[1] == _messages(result)


def score(exercise: Exercise, run_case: CaseRunner | None, *, verbose: bool = True,
          missing: str = "nothing", cases: Sequence[Case] | None = None,
          timeout: float | None = None) -> ExerciseResult:
    """Score ``exercise`` with answers from ``run_case`` (see :data:`CaseRunner`).

    :func:`check` runs the learner's function in this process; ``snakelab grade`` gets the
    answers from the learner's kernel (:mod:`snakelab.grading.notebook`). Expected values are
    computed here, from the reference.

    Args:
        exercise: the exercise.
        run_case: gives the learner's answer to one case; None: the function is missing.
        verbose: print a header and one line per case.
        missing: how the missing function's value reads (feedback when ``run_case`` is None).
        cases: the cases (default ``exercise.cases()``).
        timeout: the per-case limit quoted in the feedback (default ``exercise.timeout``).
    """
    ex = exercise
    limit = ex.timeout if timeout is None else timeout
    results: list[CaseResult] = []
    status = None
    if run_case is None:
        results.append(CaseResult("-", False, f"✗ {ex.id}: `{ex.name}` is not a function "
                                  f"(got {missing}); define it in the exercise cell"))
        status = "missing"
    else:
        cases = list(ex.cases() if cases is None else cases)
        early: dict[int, tuple[str, Any]] = {}       # answers asked for before their turn
        for k, case in enumerate(cases, start=1):
            expected = ex.reference(*copy.deepcopy(case.args), **copy.deepcopy(case.kwargs))
            kind, got = early.pop(k) if k in early else run_case(k, case)
            tag = f"{ex.id} case {k} ({describe(case, ex.units)})"
            exp_text = fmt(expected, unit=ex.unit)
            if kind == "error" and k == 1 and _not_attempted(got):
                # the untouched stub raises NotImplementedError in every case; a learner's own
                # (a case left for later) in some: those are graded as errors, the rest as usual
                stub = True
                for j, c in enumerate(cases[1:], start=2):
                    early[j] = run_case(j, c)
                    if not (early[j][0] == "error" and _not_attempted(early[j][1])):
                        stub = False
                        break
            else:
                stub = False
            if stub:
                early.clear()
                results = [CaseResult(c.label, False, "") for c in cases]
                results[0] = CaseResult(case.label, False,
                                        f"· {ex.id}: not attempted yet ({_ename(got)}: "
                                        f"{got}) – 0 of {len(cases)} cases")
                status = "not attempted"
                break
            if kind in ("timeout", "died", "deadline"):
                if kind == "timeout":
                    msg = (f"✗ {tag}: expected {exp_text}, got no answer within {limit:g} s "
                           f"(endless loop?) – hint: {ex.hint}")
                    after = f"the time-out of case {k}"
                else:
                    msg = f"✗ {tag}: {got}"
                    after = "this"
                results.append(CaseResult(case.label, False, msg))
                results += [CaseResult(c.label, False, f"✗ {ex.id} case {j} "
                                       f"({describe(c, ex.units)}): not run "
                                       f"after {after}")
                            for j, c in enumerate(cases[k:], start=k + 1)]
                break
            if kind == "error":
                msg = (f"✗ {tag}: expected {exp_text}, got {_ename(got)}: "
                       f"{str(got)[:80]} – hint: {ex.hint}")
                results.append(CaseResult(case.label, False, msg))
                continue
            try:
                ok, why = ex.compare(got, expected)
            except Exception as exc:  # noqa: BLE001 - a strange return value is feedback too
                ok, why = False, f"could not compare the answer ({type(exc).__name__}: {exc})"
            told = (_in_other_unit(ex, got, expected) or _explain(ex, got, expected, case)
                    if not ok else None)
            diff = differing_fields(got, expected)
            if ok and diff is not None:
                msg = f"✓ {tag}: " + (f"passes, though it differs from the reference in {diff}"
                                      if diff else "the reference's values")
            elif ok:
                msg = f"✓ {tag}: expected {exp_text}, got {fmt(got, unit=ex.unit)}"
            elif told is not None:
                msg = f"✗ {tag}: {told[0]} – hint: {told[1] or ex.hint}"
            else:
                what = (f"expected {exp_text}, got {fmt(got, unit=ex.unit)}" if not diff else
                        f"differs from the reference in {diff}")
                msg = f"✗ {tag}: {what}{' – ' + why if why else ''} – hint: {ex.hint}"
            results.append(CaseResult(case.label, bool(ok), msg))
    return _finish(ex, results, status, verbose)


def zero(exercise: Exercise, reason: str, status: str = "failed", n_cases: int | None = None,
         verbose: bool = False) -> ExerciseResult:
    """0 points for ``exercise`` with one line of feedback (delegation, a dead kernel, …)."""
    n = len(exercise.cases()) if n_cases is None else n_cases
    results = [CaseResult("-", False, f"✗ {exercise.id}: {reason}")]
    results += [CaseResult("-", False, "") for _ in range(max(n, 1) - 1)]
    return _finish(exercise, results, status, verbose)


def _finish(ex: Exercise, results: list[CaseResult], status: str | None,
            verbose: bool) -> ExerciseResult:
    n = max(len(results), 1)
    passed = sum(r.passed for r in results)
    earned = ex.points * passed / n
    if status is None:
        status = "passed" if passed == n else ("failed" if passed == 0 else "partial")
    res = ExerciseResult(ex.id, ex.title, ex.points, float(earned), status, results, ex.hint)
    if verbose:
        print(f"Exercise {ex.id} – {ex.title}: {res.n_passed}/{len(results)} cases, "
              f"{earned:.1f}/{ex.points:g} points")
        for line in res.feedback_lines():    # the hint once, not after every failed case
            print("  " + line)
    return res
