"""The import graph of the package respects its floors (:mod:`snakelab._floors`).

The graph is read from the source with :mod:`ast`: every ``import snakelab…`` and
``from snakelab… import …`` anywhere in a module (top level, inside functions and classes,
under ``if TYPE_CHECKING:``), absolute and relative. An import may go down a floor or stay on
its floor; it may not go up, and one app may not import another.
"""

from __future__ import annotations

import ast
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pytest

import snakelab
from snakelab import _floors

PACKAGE_DIR = Path(snakelab.__file__).resolve().parent


@dataclass(frozen=True)
class ImportEdge:
    """One import of the package by one of its own modules."""

    file: str          # path relative to the package's parent folder
    line: int
    source: str        # importing unit
    target: str        # imported unit
    module: str        # imported module, dotted

    def where(self) -> str:
        return f"{self.file}:{self.line}"


def _top_name(parts: list[str]) -> str:
    """Top-level name under the package for a module path without the package ('__init__' = root)."""
    return parts[0] if parts else "__init__"


def _is_member(pkg_dir: Path, name: str) -> bool:
    return (pkg_dir / f"{name}.py").is_file() or (pkg_dir / name / "__init__.py").is_file()


def import_edges(pkg_dir: Path, unit_of: Callable[[str], str]) -> list[ImportEdge]:
    """Every import of the package ``pkg_dir`` (its folder) by its own modules.

    Args:
        pkg_dir: the package's folder; its name is the package's name.
        unit_of: top-level name under the package ("gait", "cli", "__init__" for the root) →
            unit name.
    """
    package = pkg_dir.name
    edges = []
    for path in sorted(pkg_dir.rglob("*.py")):
        rel = path.relative_to(pkg_dir.parent)
        if "__pycache__" in rel.parts:
            continue
        parts = list(rel.with_suffix("").parts)          # ["snakelab", "control", "x"]
        is_init = parts[-1] == "__init__"
        if is_init:
            parts = parts[:-1]
        here_pkg = parts if is_init else parts[:-1]      # the package a relative import starts in
        source = unit_of(_top_name(parts[1:]))
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names
                           if a.name == package or a.name.startswith(package + ".")]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    if node.level - 1 >= len(here_pkg):
                        raise ValueError(f"{rel}:{node.lineno}: relative import beyond the package")
                    base = here_pkg[: len(here_pkg) - (node.level - 1)]
                    mod = base + (node.module.split(".") if node.module else [])
                else:
                    mod = node.module.split(".")
                if mod[0] != package:
                    continue
                if len(mod) == 1:                       # from snakelab import gait, __version__
                    targets = [f"{package}.{a.name}" if _is_member(pkg_dir, a.name) else package
                               for a in node.names]
                else:
                    targets = [".".join(mod)]
            for t in targets:
                edges.append(ImportEdge(str(rel), node.lineno, source,
                                        unit_of(_top_name(t.split(".")[1:])), t))
    return edges


def floor_violations(edges: list[ImportEdge], floors: dict[str, int],
                     apps: frozenset[str]) -> list[str]:
    """One message per import that goes up a floor, sideways between two units of one floor
    (the apps included; floor 0's infrastructure excepted) or names an unknown unit."""
    out = []
    for e in edges:
        if e.source == e.target:
            continue
        fs, ft = floors.get(e.source), floors.get(e.target)
        if fs is None or ft is None:
            unknown = e.source if fs is None else e.target
            out.append(f"{e.where()}: {e.source} imports {e.target} ({e.module}): "
                       f"unit {unknown!r} has no floor")
        elif ft > fs:
            out.append(f"{e.where()}: {e.source} (floor {fs}) imports {e.target} (floor {ft}, "
                       f"{e.module}): upward")
        elif e.source in apps and e.target in apps:
            out.append(f"{e.where()}: {e.source} imports {e.target} ({e.module}): "
                       f"sideways between apps")
        elif ft == fs and fs > 0:
            out.append(f"{e.where()}: {e.source} imports {e.target} ({e.module}): "
                       f"sideways on floor {fs}")
    return out


def package_units(pkg_dir: Path, unit_of: Callable[[str], str]) -> set[str]:
    """Units present in ``pkg_dir``: its top-level modules and subpackages, and the root."""
    units = {unit_of("__init__")}
    for entry in pkg_dir.iterdir():
        if entry.name.startswith((".", "__pycache__")):
            continue
        if entry.is_file() and entry.suffix == ".py":
            units.add(unit_of(entry.stem))
        elif entry.is_dir() and any(entry.rglob("*.py")):
            units.add(unit_of(entry.name))
    return units


# --------------------------------------------------------------------------------------------
# the package itself
# --------------------------------------------------------------------------------------------
def test_every_unit_of_the_package_has_a_floor():
    missing = sorted(package_units(PACKAGE_DIR, _floors.unit_of) - set(_floors.FLOORS))
    assert not missing, (f"units without a floor in snakelab/_floors.py: {missing}; "
                         f"give each one a floor there")


def test_apps_are_units_with_a_floor():
    assert _floors.APPS <= set(_floors.FLOORS)
    assert len({_floors.FLOORS[a] for a in _floors.APPS}) == 1


def test_no_import_goes_up_a_floor_or_between_apps():
    edges = import_edges(PACKAGE_DIR, _floors.unit_of)
    assert len(edges) > 50              # the reader found the package's imports
    bad = floor_violations(edges, _floors.FLOORS, _floors.APPS)
    assert not bad, "imports against the floors of snakelab/_floors.py:\n" + "\n".join(bad)


@pytest.mark.parametrize("name, unit", [("gait", "gait"), ("widgets", "widgets"),
                                        ("__init__", "snakelab"),
                                        ("snakelab.widgets.cpg", "widgets"),
                                        ("snakelab.sim2d.world", "sim2d"), ("snakelab", "snakelab")])
def test_unit_of(name, unit):
    assert _floors.unit_of(name) == unit


def test_unit_of_rejects_non_strings():
    with pytest.raises(TypeError, match="name"):
        _floors.unit_of(3)


# --------------------------------------------------------------------------------------------
# the checker, on small fake packages
# --------------------------------------------------------------------------------------------
FAKE_FLOORS = {"__init__": 0, "low": 0, "mid": 1, "side": 1, "app_a": 2, "app_b": 2, "top": 3}
FAKE_APPS = frozenset({"app_a", "app_b"})


def _fake(tmp_path: Path, files: dict[str, str]) -> Path:
    pkg = tmp_path / "fakepkg"
    for name, text in {"__init__.py": "", **files}.items():
        f = pkg / name
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(textwrap.dedent(text))
    return pkg


def _check(pkg: Path) -> list[str]:
    return floor_violations(import_edges(pkg, lambda top: top), FAKE_FLOORS, FAKE_APPS)


def test_checker_passes_a_clean_package(tmp_path):
    pkg = _fake(tmp_path, {
        "low.py": "import os\nX = 1\n",
        "mid/__init__.py": "from fakepkg import low\nfrom fakepkg.low import X\n",
        "mid/core.py": "from . import helpers\nfrom .. import low\nimport fakepkg.low as L\n",
        "mid/helpers.py": "",
        "app_a.py": "from fakepkg.mid import core\n\ndef f():\n    from .low import X\n",
        "app_b.py": "import fakepkg.mid.core\nfrom fakepkg import __doc__\n",
        "top.py": "from fakepkg import app_a, app_b\n",
    })
    assert len(import_edges(pkg, lambda top: top)) == 11
    assert _check(pkg) == []


def test_checker_catches_an_upward_import(tmp_path):
    pkg = _fake(tmp_path, {"low.py": "import os\n\n\ndef later():\n    from .mid import Y\n",
                           "mid.py": "from fakepkg.low import os\nY = 1\n",
                           "app_a.py": "", "app_b.py": "", "top.py": ""})
    bad = _check(pkg)
    assert len(bad) == 1, bad
    assert bad[0].startswith("fakepkg/low.py:5: low (floor 0) imports mid (floor 1")
    assert bad[0].endswith("upward")


def test_checker_catches_upward_relative_and_sideways_imports(tmp_path):
    pkg = _fake(tmp_path, {
        "low.py": "",
        "mid/__init__.py": "",
        "mid/deep.py": "def f():\n    from ..top import main\n",
        "app_a.py": "import fakepkg.app_b\n",
        "app_b.py": "",
        "top.py": "def main():\n    pass\n",
    })
    bad = _check(pkg)
    assert len(bad) == 2, bad
    assert any(b.startswith("fakepkg/mid/deep.py:2: mid (floor 1) imports top (floor 3")
               for b in bad)
    assert any(b.startswith("fakepkg/app_a.py:1: app_a imports app_b") and "between apps" in b
               for b in bad)


def test_checker_catches_a_sideways_import_on_a_model_floor(tmp_path):
    pkg = _fake(tmp_path, {"low.py": "", "mid.py": "from fakepkg import side\n", "side.py": "",
                           "app_a.py": "", "app_b.py": "", "top.py": ""})
    bad = _check(pkg)
    assert len(bad) == 1 and bad[0].endswith("sideways on floor 1"), bad


def test_checker_names_a_unit_without_a_floor(tmp_path):
    pkg = _fake(tmp_path, {"low.py": "", "newthing/__init__.py": "from fakepkg import low\n"})
    assert package_units(pkg, lambda top: top) - set(FAKE_FLOORS) == {"newthing"}
    bad = _check(pkg)
    assert len(bad) == 1 and "unit 'newthing' has no floor" in bad[0]
