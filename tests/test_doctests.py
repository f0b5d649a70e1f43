"""The examples in snakelab's docstrings run, and show what they print (doctest).

Every module of the package is searched; each module's examples run in a copy of its own globals, as ``python -m doctest`` would run
them, so an example may use the module's names and its ``np``. The API reference on the course
website shows these same examples.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import snakelab

def _modules() -> list[str]:
    names = [m.name for m in pkgutil.walk_packages(snakelab.__path__, "snakelab.")]
    return sorted(n for n in names if not n.endswith("__main__"))


def _examples() -> list[tuple[str, doctest.DocTest]]:
    found = []
    finder = doctest.DocTestFinder(exclude_empty=True)
    for name in _modules():
        module = importlib.import_module(name)
        for test in finder.find(module, name):
            if test.examples and test.name.startswith(name):
                found.append((test.name, test))
    return found


EXAMPLES = _examples()


def test_there_are_docstring_examples():
    assert len(EXAMPLES) >= 5


@pytest.mark.parametrize("test", [t for _, t in EXAMPLES], ids=[n for n, _ in EXAMPLES])
def test_docstring_example_runs(test):
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out: list[str] = []
    result = runner.run(test, out=out.append)
    assert result.failed == 0, "".join(out)
