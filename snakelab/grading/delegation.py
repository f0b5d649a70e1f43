"""Find answers that delegate to the graders: a static look at the learner's cells.

``snakelab grade`` scores an exercise 0 when the learner's code reaches for what the grader
compares against instead of computing it:

- imports of :mod:`snakelab.grading` beyond the self-check pair ``check`` and ``grade``
  (``exercise``, ``CHAPTERS``, the ``chNN`` modules and their references), in any spelling:
  ``import snakelab.grading``, ``from snakelab import grading``, ``snakelab.grading.…``, or the
  name as a string (``importlib.import_module("snakelab.grading.ch01")``);
- reading the solution notebooks (a string naming a ``solutions`` folder or a solution
  notebook's file name);
- the code objects of functions (``__code__``, ``__globals__``, ``__closure__``; also as
  strings, for ``getattr``).

Not findings: a string standing alone (a docstring or a note, which nothing reads), a
notebook named in the lecture or exercise folder (``notebooks/04_cpg.ipynb``), and a
``.grading`` attribute of anything but the ``snakelab`` package (``settings.grading``); the
package's own names are followed through ``import snakelab as s`` in any cell.

Each finding names the cell, the line and why. A finding inside the function of an exercise
costs that exercise; one anywhere else (top level, a helper) costs every exercise of the
notebook. This is a static check: code assembled at run time from pieces (``exec`` of built
strings) can escape it; the grading kernel also replaces ``snakelab.grading`` by a stand-in
(:data:`snakelab.grading.notebook.PRELUDE`), so a plain import reaches nothing either way.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass

#: Names of ``snakelab.grading`` a notebook may import (for its self-check cells).
ALLOWED = frozenset({"check", "grade"})
_DUNDERS = frozenset({"__code__", "__globals__", "__closure__"})
_SOLUTIONS = re.compile(r"(^|[/\\])solutions([/\\]|$)|^solutions$|\d\d_[a-z0-9_]+\.ipynb")
#: A notebook's name in the lecture or exercise folder (``notebooks/04_cpg.ipynb``): not the
#: solutions, which a bare name could be.
_OTHER_FOLDER = re.compile(r"(^|[\s/\\'\"])(notebooks|exercises)[/\\]\d\d_[a-z0-9_]+\.ipynb")


@dataclass(frozen=True)
class Finding:
    """One delegation: where, why, and the exercise function it sits in (None: top level)."""

    cell: int
    line: int
    why: str
    function: str | None

    def __str__(self) -> str:
        return f"cell {self.cell}, line {self.line}: {self.why}"


def _python(source: str) -> str:
    """IPython source as plain Python (magics and shell escapes become calls)."""
    try:
        from IPython.core.inputtransformer2 import TransformerManager

        return TransformerManager().transform_cell(source)
    except Exception:  # noqa: BLE001 - without IPython, parse the source as it is
        return source


class _Aliases(ast.NodeVisitor):
    """The names a notebook binds to the ``snakelab`` package (``import snakelab [as s]``)."""

    def __init__(self) -> None:
        self.names: set[str] = set()

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            if alias.name == "snakelab" or (alias.asname is None and
                                            alias.name.startswith("snakelab.")):
                self.names.add(alias.asname or "snakelab")


class _Visitor(ast.NodeVisitor):
    def __init__(self, cell: int, names: frozenset[str], packages: frozenset[str]):
        self.cell, self.names, self.packages = cell, names, packages
        self.stack: list[str] = []
        self.found: list[Finding] = []

    def _add(self, node: ast.AST, why: str) -> None:
        owner = next((n for n in self.stack if n in self.names), None)
        self.found.append(Finding(self.cell, getattr(node, "lineno", 0), why, owner))

    def _function(self, node) -> None:
        self.stack.append(node.name)
        self.generic_visit(node)
        self.stack.pop()

    visit_FunctionDef = visit_AsyncFunctionDef = _function

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            if alias.name == "snakelab.grading" or alias.name.startswith("snakelab.grading."):
                self._add(node, f"imports {alias.name} (the graders and their references)")
        self.generic_visit(node)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        mod = node.module or ""
        if mod == "snakelab.grading":
            bad = [a.name for a in node.names if a.name not in ALLOWED]
            if bad:
                self._add(node, f"imports {', '.join(bad)} from snakelab.grading (the graders "
                                f"and their references; only check and grade are for notebooks)")
        elif mod.startswith("snakelab.grading."):
            self._add(node, f"imports from {mod} (the graders and their references)")
        elif mod == "snakelab" and any(a.name == "grading" for a in node.names):
            self._add(node, "imports snakelab.grading (the graders and their references)")
        self.generic_visit(node)

    def visit_Attribute(self, node: ast.Attribute) -> None:
        if node.attr in _DUNDERS:
            self._add(node, f"touches {node.attr} (the code of a function)")
        elif node.attr == "grading" and (not isinstance(node.value, ast.Name)
                                         or node.value.id in self.packages):
            # snakelab.grading (or the package reached any other way: sys.modules[...],
            # import_module(...)); an object of the student's own with a .grading is not it
            self._add(node, "uses snakelab.grading (the graders and their references)")
        self.generic_visit(node)

    def visit_Expr(self, node: ast.Expr) -> None:
        # a string standing alone (a docstring, a note) is read by nobody
        if not (isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)):
            self.generic_visit(node)

    def visit_Constant(self, node: ast.Constant) -> None:
        if isinstance(node.value, str):
            text = node.value
            if "snakelab.grading" in text or "snakelab/grading" in text:
                self._add(node, "names snakelab.grading in a string (the graders' code)")
            elif text in _DUNDERS:
                self._add(node, f"names {text} (the code of a function)")
            elif _SOLUTIONS.search(_OTHER_FOLDER.sub("", text)):
                self._add(node, f"names the solutions ({text[:60]!r})")


def find_delegation(cells: list[tuple[int, str]], names: set[str] | frozenset[str]) -> list[Finding]:
    """Delegations in ``cells`` (index, source) of a notebook.

    Args:
        cells: the learner's code cells with their indices in the notebook.
        names: the names of the exercise functions (a finding inside one is that exercise's).
    """
    trees = []
    aliases = _Aliases()
    for index, source in cells:
        try:
            tree = ast.parse(_python(source))
        except SyntaxError:
            continue          # it fails in the kernel too
        aliases.visit(tree)
        trees.append((index, tree))
    found: list[Finding] = []
    packages = frozenset(aliases.names)
    for index, tree in trees:
        v = _Visitor(index, frozenset(names), packages)
        v.visit(tree)
        found += v.found
    return found


__all__ = ["ALLOWED", "Finding", "find_delegation"]
