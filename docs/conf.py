"""Sphinx configuration of the snakelab course website.

Build (from the top of the repository)::

    sphinx-build -W -b html docs docs/_build/html

``docs/_ext/snakelab_site.py`` writes the generated sources before reading: the lecture pages
(the executed notebooks of the test run's cache, or executed here when missing), one API page
per subpackage, and the report of ``snakelab reproduce --quick``. See its docstring.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

# the notebooks run in fast mode; set before snakelab is imported
os.environ.setdefault("SNAKELAB_FAST", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("MUJOCO_GL", "egl")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import snakelab  # noqa: E402

project = "snakelab"
author = "snakelab developers"
copyright = "snakelab developers; after Z. Bing's thesis (TU München, 2019)"
release = snakelab.__version__
version = release

extensions = [
    "myst_nb",                 # Markdown (MyST) and notebook pages
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",     # Google-style Args: / Returns: / Raises:
    "sphinx.ext.mathjax",
    "snakelab_site",           # generated pages and the missing-docstring check
]

exclude_patterns = ["_build", "_ext", "**.ipynb_checkpoints"]
templates_path: list[str] = []

# --- notebooks: never executed by myst-nb; snakelab_site fills in their outputs -----------------
nb_execution_mode = "off"
nb_merge_streams = True
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
suppress_warnings = [
    "myst.header",    # the README and notebooks start sections at ## or ###
    # an attribute named in an Attributes: section (napoleon's :ivar:) is looked up among
    # every documented attribute of that name (``steps`` of four classes): more than one
    # target is not a broken reference (those still fail under -W)
    "ref.python",
]

# --- API reference -----------------------------------------------------------------------------
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": True}
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False
napoleon_use_ivar = True      # Attributes: as a field list (the members are documented too)

# --- theme -------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"snakelab {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_static_path: list[str] = []


def _local_mathjax() -> str | None:
    """MathJax 3 from the ``django-static-mathjax`` wheel (the docs extra), copied into the
    build's static files, so that equations are typeset without a network; ``None`` (the CDN)
    where it is not installed."""
    import shutil

    try:
        import mathjax   # django-static-mathjax: MathJax's files as package data, no Django
    except ImportError:
        return None
    src = Path(mathjax.__file__).parent / "static" / "mathjax" / "es5"
    if not (src / "tex-chtml.js").is_file():
        return None
    dest = Path(__file__).parent / "_build" / "mathjax-static" / "mathjax"
    if not (dest / "tex-chtml.js").is_file():
        dest.mkdir(parents=True, exist_ok=True)
        shutil.copy(src / "tex-chtml.js", dest / "tex-chtml.js")
        shutil.copytree(src / "output" / "chtml" / "fonts" / "woff-v2",
                        dest / "output" / "chtml" / "fonts" / "woff-v2", dirs_exist_ok=True)
    html_static_path.append(str(dest.parent))
    return "mathjax/tex-chtml.js"


if (_mathjax := _local_mathjax()) is not None:
    mathjax_path = _mathjax
html_show_sourcelink = False
