"""A cache of executed notebooks, shared by the notebook tests and the course website.

The test suite executes every lecture notebook once (``tests/test_notebooks.py``); the website
(``docs/``, built by Sphinx) shows the same notebooks with their figures. So that nothing runs
twice, the tests store each executed copy here and the site build reads it back; the build
executes only the notebooks whose copy is missing or stale.

A copy is valid for one *key*: the SHA-256 of the notebook file, of every source file of the
installed snakelab (``*.py``) and of the shipped data files (``data/``), and of the fast flag
(``SNAKELAB_FAST``). A change to any of them makes every copy stale, so a page never shows
outputs of other code than the one it documents.

Copies live in ``docs/_build/notebooks/`` of the repository (``NAME.ipynb`` and
``NAME.key``), unless a folder is given. The report of ``snakelab reproduce --quick`` is cached
the same way in ``docs/_build/reproduce-quick/`` (:func:`report_cache_dir`), valid for
:func:`report_key`.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import nbformat

from snakelab import config

#: The package folder whose source files enter every key.
PACKAGE_DIR = Path(__file__).resolve().parents[1]


def default_cache_dir() -> Path:
    """``docs/_build/notebooks`` of the checkout snakelab is imported from (editable install),
    else of the current directory."""
    root = PACKAGE_DIR.parent
    if not (root / "notebooks").is_dir():
        root = Path.cwd()
    return root / "docs" / "_build" / "notebooks"


def _package_digest() -> str:
    """SHA-256 over snakelab's ``*.py`` files and the shipped data files, in a fixed order."""
    h = hashlib.sha256()
    files = sorted(PACKAGE_DIR.rglob("*.py"))
    data = PACKAGE_DIR.parent / "data"
    if data.is_dir():
        files += sorted(p for p in data.rglob("*") if p.is_file())
    for path in files:
        h.update(str(path.relative_to(PACKAGE_DIR.parent)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def cache_key(path: str | Path) -> str:
    """The key an executed copy of the notebook at ``path`` is valid for.

    Args:
        path: a notebook file.

    Returns:
        A hexadecimal SHA-256 of the notebook's bytes, snakelab's sources and data, and the
        fast flag.

    Raises:
        FileNotFoundError: when ``path`` does not exist.
    """
    path = Path(path)
    h = hashlib.sha256()
    h.update(path.read_bytes())
    h.update(_package_digest().encode())
    h.update(f"FAST={config.FAST}".encode())
    return h.hexdigest()


def store_executed(path: str | Path, nb: nbformat.NotebookNode,
                   cache_dir: str | Path | None = None) -> Path:
    """Store ``nb``, the executed notebook read from ``path``, under the current key.

    Args:
        path: the notebook file that was executed (its name names the copy).
        nb: the executed notebook, outputs included.
        cache_dir: the cache folder (default :func:`default_cache_dir`).

    Returns:
        The path of the stored copy.
    """
    import os
    import tempfile

    path = Path(path)
    if not isinstance(nb, nbformat.NotebookNode):
        raise TypeError(f"nb must be an nbformat.NotebookNode (an executed notebook), got "
                        f"{type(nb).__name__}")
    nbformat.validate(nb)
    folder = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / path.name
    key = target.with_suffix(".key")
    key.unlink(missing_ok=True)           # no key while the copy is written: a cut write is a miss
    fd, tmp = tempfile.mkstemp(suffix=".ipynb", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            nbformat.write(nb, f)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    key.write_text(cache_key(path) + "\n")
    return target


def load_executed(path: str | Path, cache_dir: str | Path | None = None,
                  allow_stale: bool = False) -> nbformat.NotebookNode | None:
    """The executed copy of the notebook at ``path``, or None when it is missing or stale.

    Args:
        path: the notebook file.
        cache_dir: the cache folder (default :func:`default_cache_dir`).
        allow_stale: return a copy whatever its key (a quick preview of the site while
            editing; never in CI).
    """
    path = Path(path)
    folder = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    copy, key = folder / path.name, (folder / path.name).with_suffix(".key")
    if not (copy.is_file() and key.is_file()):
        return None
    if not allow_stale and key.read_text().strip() != cache_key(path):
        return None
    try:
        return nbformat.read(copy, as_version=4)
    except Exception:  # noqa: BLE001 - a damaged copy is no copy: run the notebook again
        return None


def report_cache_dir() -> Path:
    """``docs/_build/reproduce-quick``: the test suite's quick run of ``snakelab reproduce``."""
    return default_cache_dir().parent / "reproduce-quick"


def report_part_dir(key: str) -> Path:
    """The folder of one result's quick run inside :func:`report_cache_dir` (``parts/KEY``):
    the tests run each result on its own and the site joins them."""
    return report_cache_dir() / "parts" / key


def report_key() -> str:
    """The key a cached quick report is valid for: snakelab's sources and data, the fast flag."""
    return hashlib.sha256(f"{_package_digest()} FAST={config.FAST} quick seed 0".encode()).hexdigest()


def mark_report_current(folder: str | Path) -> None:
    """Record that the report in ``folder`` was made by the current sources (``folder/key``)."""
    (Path(folder) / "key").write_text(report_key() + "\n")


def report_is_current(folder: str | Path) -> bool:
    """Whether ``folder`` holds a ``results.json`` made by the current sources."""
    folder = Path(folder)
    key = folder / "key"
    return ((folder / "results.json").is_file() and key.is_file()
            and key.read_text().strip() == report_key())
