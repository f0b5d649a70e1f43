"""Sphinx extension of the snakelab website: the generated pages and the docstring check.

Before Sphinx reads the sources (``builder-inited``) it writes, all under ``docs/`` and ignored
by git:

- ``lectures/NN_*.ipynb``: every lecture notebook of ``notebooks/`` with its outputs. They come
  from the cache the notebook tests fill (:mod:`snakelab.course.notebook_cache`); a notebook
  whose copy is missing or stale is executed here, the way the tests execute it (fast mode,
  the inline backend, the project's kernel runner), and stored for the next build. A note at
  the top of each page says how it was run.
- ``api/*.rst``: one page per subpackage of snakelab, each an ``automodule`` over the
  subpackage's ``__all__`` (and ``snakelab.config``), so the reference follows the package:
  a new subpackage gets its page, a name leaves with its ``__all__`` entry.
- ``report/``: the report of ``snakelab reproduce --quick`` with its figures. The test suite's
  quick run (``tests/test_reproduce.py``) leaves its results in the cache; the results it leaves
  out (R12, which fails today; R8 without NEST) are run here and joined to them.

It also warns, once per name, about every public name (an entry of a subpackage's ``__all__``
that is a class or a function, and the public methods and properties a public class defines)
without a docstring, so that ``sphinx-build -W`` fails on it.

Configuration (``-D name=value``): ``snakelab_site_stale=1`` shows cached notebooks and a
cached report even when the sources changed since, and runs nothing that is missing (a quick
preview while editing; the pages then say so); never in CI.
"""

from __future__ import annotations

import importlib
import inspect
import os
import pkgutil
import re
import shutil
import tempfile
from pathlib import Path

import nbformat
from sphinx.util import logging

logger = logging.getLogger(__name__)

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
NOTEBOOKS = ROOT / "notebooks"


def _write_if_changed(path: Path, text: str) -> None:
    """Write ``text`` unless the file already holds it (Sphinx then keeps its cached page)."""
    if path.is_file() and path.read_text(encoding="utf-8") == text:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")


# --- lectures ------------------------------------------------------------------------------------

def lecture_paths() -> list[Path]:
    """The lecture notebooks, in reading order (as ``tests/test_notebooks.py`` finds them)."""
    return sorted(NOTEBOOKS.glob("[0-9][0-9]*_*.ipynb"))


def execute_lecture(path: Path) -> nbformat.NotebookNode:
    """Run a lecture notebook as the notebook tests do: fresh kernel, fast mode, the inline
    backend (so ``plt.show()`` leaves a PNG), the notebook's folder as working directory."""
    from snakelab.grading.execute import notebook_client

    nb = nbformat.read(path, as_version=4)
    env = {**os.environ, "SNAKELAB_FAST": "1",
           "MPLBACKEND": "module://matplotlib_inline.backend_inline"}
    notebook_client(nb, timeout=120, cwd=path.parent).execute(env=env)
    return nb


def _note(path: Path, how: str) -> nbformat.NotebookNode:
    text = (
        ":::{note}\n"
        f"This page is the notebook `notebooks/{path.name}` run from top to bottom when the site "
        f"was built, in fast mode (`SNAKELAB_FAST=1`: short simulations, the same code); {how}. "
        "The sliders need a live kernel: copy the notebook and open it in JupyterLab to move "
        "them (see the home page).\n:::"
    )
    cell = nbformat.v4.new_markdown_cell(text)
    cell.id = "snakelab-site-note"
    return cell


def write_lectures(app) -> None:
    """Write ``docs/lectures/``: the executed notebooks and their table of contents."""
    from snakelab.course.notebook_cache import load_executed, store_executed

    stale_ok = bool(app.config.snakelab_site_stale)
    out = DOCS / "lectures"
    names = []
    for path in lecture_paths():
        nb = load_executed(path)
        how = "its outputs are those of the test run (`tests/test_notebooks.py`)"
        if nb is None and stale_ok:
            nb = load_executed(path, allow_stale=True)
            how = "PREVIEW: its outputs may be older than the code"
            if nb is None:
                nb = nbformat.read(path, as_version=4)
                how = "PREVIEW: not executed"
        if nb is None:
            logger.info(f"executing {path.name} (no current copy in the cache)")
            nb = execute_lecture(path)
            store_executed(path, nb)
            how = "it was executed for this build"
        cells = nb.cells
        at = 1 if cells and cells[0].cell_type == "markdown" and cells[0].source.lstrip().startswith("#") else 0
        for cell in cells:       # links into the repository, seen from docs/lectures/
            if cell.cell_type == "markdown":
                cell.source = cell.source.replace("](../docs/", "](../")
        nb.cells = cells[:at] + [_note(path, how)] + cells[at:]
        _write_if_changed(out / path.name, nbformat.writes(nb))
        names.append(path.stem)
    for old in out.glob("*.ipynb"):
        if old.stem not in names:
            old.unlink()
    toc = "\n".join(names)
    _write_if_changed(out / "index.md", f"""# Lectures

One page per chapter step of the course, in reading order. Each page is the lecture notebook
of `notebooks/` as it ran when this site was built, in fast mode (short simulations, the same
code as a full run), with its figures and animations.

```{{toctree}}
:maxdepth: 1

{toc}
```
""")


# --- API reference -------------------------------------------------------------------------------

def subpackages() -> list[str]:
    """The public subpackages of snakelab (``snakelab.gait``, …), in alphabetical order."""
    import snakelab

    return [f"snakelab.{m.name}" for m in pkgutil.iter_modules(snakelab.__path__)
            if m.ispkg and not m.name.startswith("_")]


def write_api(app) -> None:
    """Write ``docs/api/``: one page per subpackage (its ``__all__``) and an index."""
    out = DOCS / "api"
    names = subpackages() + ["snakelab.config"]
    for name in names:
        module = importlib.import_module(name)
        summary = (inspect.getdoc(module) or "").strip().splitlines()
        title = f"``{name}``"
        body = f"""{title}
{'=' * len(title)}

.. automodule:: {name}
   :members:
   :imported-members:
   :show-inheritance:
"""
        if not summary:
            logger.warning(f"{name} has no module docstring")
        _write_if_changed(out / f"{name}.rst", body)
    for old in out.glob("*.rst"):
        if old.stem not in names:
            old.unlink()
    toc = "\n".join(names)
    _write_if_changed(out / "index.md", f"""# API reference

The public names of every subpackage of `snakelab` (what `from snakelab.X import *` gives),
from their docstrings. The floors of the package (which subpackage may import which) are in
`snakelab/_floors.py`; the units and signs in [the conventions](../conventions.md).

```{{toctree}}
:maxdepth: 1

{toc}
```
""")


def _defined_here(cls, name: str) -> bool:
    return name in vars(cls)


def _missing_doc(obj) -> bool:
    doc = getattr(obj, "__doc__", None)
    if not doc or not doc.strip():
        return True
    # a dataclass without a docstring gets its signature as __doc__
    return inspect.isclass(obj) and doc.startswith(f"{obj.__name__}(")


def missing_docstrings() -> list[str]:
    """Every public name of the subpackages (and their classes' public members) without a
    docstring, as dotted names."""
    found: list[str] = []
    seen: set[int] = set()
    for name in subpackages() + ["snakelab.config"]:
        module = importlib.import_module(name)
        for attr in getattr(module, "__all__", []):
            obj = getattr(module, attr)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)) or id(obj) in seen:
                continue
            seen.add(id(obj))
            if _missing_doc(obj):
                found.append(f"{name}.{attr}")
            if not inspect.isclass(obj):
                continue
            for member, value in vars(obj).items():
                if member.startswith("_"):
                    continue
                func = value.fget if isinstance(value, property) else value
                if isinstance(func, (staticmethod, classmethod)):
                    func = func.__func__
                if not inspect.isfunction(func):
                    continue
                inherited = any(getattr(getattr(base, member, None), "__doc__", None)
                                for base in obj.__mro__[1:])
                if _missing_doc(func) and not inherited:
                    found.append(f"{name}.{attr}.{member}")
    return found




def check_docstrings(app) -> None:
    """Warn about every public name without a docstring (an error under ``-W``)."""
    for name in missing_docstrings():
        logger.warning(f"public name without a docstring: {name}")


# --- the report of `snakelab reproduce --quick` --------------------------------------------------

def _join_parts(cache: Path, stale_ok: bool) -> None:
    """Join the tests' one-result quick runs (``cache/parts/KEY``) into one report in ``cache``
    (its results.json, report.md and figures), marked current when every part is."""
    import json

    from snakelab.course.notebook_cache import mark_report_current, report_is_current
    from snakelab.reproduce import registry
    from snakelab.reproduce.runner import write_report as write_markdown

    parts = cache / "parts"
    if not parts.is_dir():
        return
    doc, current = None, True
    for folder in sorted(p for p in parts.iterdir() if (p / "results.json").is_file()):
        if not (report_is_current(folder) or stale_ok):
            continue
        current = current and report_is_current(folder)
        part = json.loads((folder / "results.json").read_text())
        doc = doc or {**part, "results": {}}
        for key, r in part["results"].items():
            doc["results"][key] = r
            if r["figure"]:
                shutil.copy(folder / r["figure"], cache / r["figure"])
    if doc is None:
        return
    doc["results"] = {k: doc["results"][k] for k in registry() if k in doc["results"]}
    write_markdown(doc, cache)
    if current:
        mark_report_current(cache)


def write_report(app) -> None:
    """Write ``docs/report/``: the quick report, from the test run's cache plus what it left out."""
    import json

    from snakelab.course.notebook_cache import mark_report_current, report_cache_dir, report_is_current
    from snakelab.reproduce import registry, run_experiments
    from snakelab.reproduce.runner import write_report as write_markdown

    cache = report_cache_dir()
    stale_ok = bool(app.config.snakelab_site_stale)
    _join_parts(cache, stale_ok)
    doc = None
    if (cache / "results.json").is_file() and (report_is_current(cache) or stale_ok):
        doc = json.loads((cache / "results.json").read_text())
    how = ("the results come from the test run (`tests/test_reproduce.py`)"
           if doc is not None and report_is_current(cache) else "")
    results = {} if doc is None else doc["results"]
    missing = [k for k in registry() if k not in results]
    if stale_ok and missing:
        how = f"PREVIEW: {', '.join(missing)} not run"
        missing = []
        if doc is None:
            doc = {"snakelab_version": "", "quick": True, "seed": 0, "results": {}}
            write_markdown(doc, cache)
    if missing:
        logger.info(f"running snakelab reproduce --quick --only {','.join(missing)}")
        with tempfile.TemporaryDirectory() as tmp:
            extra = run_experiments(only=missing, quick=True, out_dir=tmp, seed=0, progress=False)
            cache.mkdir(parents=True, exist_ok=True)
            for r in extra["results"].values():
                if r["figure"]:
                    shutil.copy(Path(tmp) / r["figure"], cache / r["figure"])
        if doc is None:
            doc = extra
        else:
            results.update(extra["results"])
            doc["results"] = {k: results[k] for k in registry() if k in results}
        write_markdown(doc, cache)
        if how or not stale_ok:
            mark_report_current(cache)
        ran = ", ".join(missing)
        how = (f"{how}, and {ran} ran for this build" if how else
               f"{ran} ran for this build")
    elif not how:
        how = "PREVIEW: the results may be older than the code"
    out = DOCS / "report"
    out.mkdir(parents=True, exist_ok=True)
    for r in doc["results"].values():
        if r["figure"] and (not (out / r["figure"]).is_file()
                            or (out / r["figure"]).read_bytes() != (cache / r["figure"]).read_bytes()):
            shutil.copy(cache / r["figure"], out / r["figure"])
    report = (cache / "report.md").read_text(encoding="utf-8")
    # the report's anchors r1 … r12 become targets of their own (conventions.md has an r2)
    report = re.sub(r'<a id="(r\w+)"></a>', r'<a id="report-\1"></a>', report)
    report = re.sub(r"\]\(#(r\w+)\)", r"](#report-\1)", report)
    report = anchors_to_targets(report)
    lines = report.splitlines()
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    _write_if_changed(out / "index.md", "\n".join([
        "# The report of `snakelab reproduce --quick`",
        "",
        ":::{note}",
        "What `snakelab reproduce --quick` writes to `report/report.md` (seed 0, the smaller "
        f"sweeps), for the code this site documents; {how}. Each result's figure follows its "
        "verdict.",
        ":::",
        *lines, ""]))


_ANCHOR = re.compile(r'^<a id="([^"]+)"></a>[ \t]*$', re.MULTILINE)
# |x| for an absolute value, as the docstrings write it, reads as a substitution in reST
_ABS = re.compile(r"(?<![\\|`])\|(?=[^\s|])([^|\n]*?[^\s|\\])\|(?![\w|])")


def anchors_to_targets(text: str) -> str:
    """Turn the HTML anchors of a Markdown page (``<a id="units"></a>`` on a line of their own,
    which GitHub shows) into MyST targets (``(units)=``), so Sphinx resolves ``#units``."""
    return _ANCHOR.sub(lambda m: f"({m.group(1)})=", text)


def escape_abs(text: str) -> str:
    """Escape the bars of ``|x|`` (an absolute value) so that reST shows them as written."""
    return _ABS.sub(lambda m: f"\\|{m.group(1)}\\|", text)


def on_source_read(app, docname: str, source: list[str]) -> None:
    """``source-read``: the conventions page's anchors become targets."""
    if docname == "conventions":
        source[0] = anchors_to_targets(source[0])


def on_docstring(app, what, name, obj, options, lines: list[str]) -> None:
    """``autodoc-process-docstring``: keep ``|x|`` as written."""
    lines[:] = [escape_abs(line) for line in lines]


def generate(app) -> None:
    """``builder-inited``: write the generated sources, then check the docstrings."""
    write_lectures(app)
    write_api(app)
    write_report(app)
    check_docstrings(app)


def setup(app):
    """Register the configuration value and the ``builder-inited`` hook."""
    app.add_config_value("snakelab_site_stale", False, "env", types=(bool, int, str))
    app.connect("builder-inited", generate)
    app.connect("source-read", on_source_read)
    app.connect("autodoc-process-docstring", on_docstring)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
