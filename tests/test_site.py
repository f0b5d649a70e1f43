"""The course website: ``sphinx-build -W`` builds it, every internal link lands, and it reads in
headless Chromium.

The build runs once per session (``docs/_build/html``, the folder the README names). It reads
the executed notebooks and the quick report that the ``site_input`` tests of
``tests/test_notebooks.py`` and ``tests/test_reproduce.py`` leave in ``docs/_build/``. These tests
run first (conftest puts this module last); under pytest-xdist the build waits until the other
worker has finished its share of them too, so only what the run left out runs here. Alone, this
file executes every notebook and the quick run once first (minutes). The browser part uses the
Chromium of ``tests/test_browser.py``.
"""

from __future__ import annotations

import functools
import http.server
import subprocess
import sys
import threading
import time
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

from conftest import ROOT, site_inputs_done
from test_browser import CHROMIUM_ARGS, chromium  # noqa: F401  (chromium: a fixture)

HTML = ROOT / "docs" / "_build" / "html"
BUILD_S = 1200
#: at most this long for the other worker's notebooks and quick results (then the build runs
#: what is still missing itself)
WAIT_S = 1500

# after the tests whose outputs the build reads, and all on one worker (one build per run)
pytestmark = [pytest.mark.reads_site_inputs, pytest.mark.xdist_group("site")]


@pytest.fixture(scope="module")
def site(request):
    """Build the site with warnings as errors; the folder of the built pages."""
    pytest.importorskip("sphinx", reason="Sphinx is not installed (pip install -e '.[dev]')")
    started = time.monotonic()
    left = site_inputs_done(request.session, WAIT_S)
    print(f"\nwaited {time.monotonic() - started:.1f} s for the notebook and quick-run tests"
          + (f"; {len(left)} still running, the build runs them itself" if left else ""))
    started = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html",
                           str(ROOT / "docs"), str(HTML)],
                          capture_output=True, text=True, timeout=BUILD_S, cwd=ROOT)
    print(f"\nsphinx-build took {time.monotonic() - started:.1f} s")
    assert proc.returncode == 0, ("sphinx-build -W failed:\n" + proc.stdout[-3000:]
                                  + "\n" + proc.stderr[-6000:])
    return HTML


class _Links(HTMLParser):
    """The ``href``/``src`` of every element and every ``id`` of one page."""

    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs) -> None:
        for name, value in attrs:
            if value is None:
                continue
            if name in ("href", "src"):
                self.links.append(value)
            elif name in ("id", "name"):
                self.ids.add(value)


@functools.lru_cache(maxsize=None)
def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8", errors="replace"))
    return parser


def broken_links(root: Path) -> list[str]:
    """Every internal link of the pages under ``root`` whose file or ``#fragment`` is missing."""
    broken = []
    # _static/ holds the theme's files (one is a Jinja template named .html), not pages
    for page in sorted(p for p in root.rglob("*.html") if "_static" not in p.relative_to(root).parts):
        for link in _parse(page).links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith(("javascript:", "data:")):
                continue
            target = page if not parts.path else (page.parent / unquote(parts.path)).resolve()
            if target.is_dir():
                target = target / "index.html"
            where = f"{page.relative_to(root)}: {link}"
            if not target.is_file():
                broken.append(where + " (no such file)")
            elif parts.fragment and target.suffix == ".html" \
                    and unquote(parts.fragment) not in _parse(target).ids:
                broken.append(where + " (no such anchor)")
    return broken


def test_the_link_check_finds_a_broken_link_and_a_missing_anchor(tmp_path):
    (tmp_path / "a.html").write_text('<a href="b.html#there">b</a><a href="c.html">c</a>'
                                     '<a href="https://example.org/x">out</a><p id="here"></p>'
                                     '<a href="#here">self</a><a href="#nowhere">self</a>')
    (tmp_path / "b.html").write_text('<p id="elsewhere"></p>')
    assert broken_links(tmp_path) == ["a.html: b.html#there (no such anchor)",
                                      "a.html: c.html (no such file)",
                                      "a.html: #nowhere (no such anchor)"]


@pytest.mark.slow                     # the build reads every notebook's run and the quick run
def test_every_internal_link_of_the_site_lands(site):
    pages = [p for p in site.rglob("*.html") if "_static" not in p.relative_to(site).parts]
    assert len(pages) > 20
    bad = broken_links(site)
    assert not bad, f"{len(bad)} broken internal links:\n" + "\n".join(bad[:40])


@pytest.mark.slow
def test_every_lecture_and_subpackage_has_its_page(site):
    lectures = sorted(p.stem for p in (ROOT / "notebooks").glob("[0-9][0-9]*_*.ipynb"))
    assert lectures and all((site / "lectures" / f"{n}.html").is_file() for n in lectures)
    packages = sorted(p.parent.name for p in (ROOT / "snakelab").glob("[a-z]*/__init__.py"))
    assert all((site / "api" / f"snakelab.{n}.html").is_file() for n in packages)
    assert (site / "report" / "index.html").is_file() and (site / "conventions.html").is_file()


@pytest.fixture
def served(site):
    """The built site over HTTP on a free local port (as a browser opens it)."""
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(site))
    handler.log_message = lambda *a: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


# images in the page that the browser has decoded (width > 0), and their drawn widths
JS_IMAGES = """(sel) => Array.from(document.querySelectorAll(sel))
  .filter(i => i.complete && i.naturalWidth > 0)
  .map(i => [i.naturalWidth, Math.round(i.getBoundingClientRect().width)])"""


@pytest.mark.browser
@pytest.mark.timeout(BUILD_S + 120)
def test_the_site_reads_in_chromium(site, served, chromium, tmp_path):  # noqa: F811
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS, headless=True)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        try:
            # the home page is the README
            page.goto(f"{served}/index.html")
            assert "snakelab" in page.title()
            assert page.locator("h2", has_text="Quick start").count() == 1
            assert page.locator("a[href*='lectures/index']").count() >= 1
            page.screenshot(path=tmp_path / "home.png")

            # a lecture page: the note on how it ran, and its figures drawn
            page.goto(f"{served}/lectures/01_serpentine_gait.html")
            assert "SNAKELAB_FAST=1" in page.locator(".admonition.note").first.inner_text()
            # equations are marked up and typeset by the local MathJax (no network needed)
            assert page.locator(".math").count() >= 1
            page.wait_for_selector("mjx-container", timeout=20_000)
            assert page.locator("mjx-container").count() >= 1
            images = page.evaluate(JS_IMAGES, "div.cell_output img")
            assert len(images) >= 5, f"the lecture page shows {len(images)} figures"
            assert all(shown > 100 for _, shown in images), images
            page.screenshot(path=tmp_path / "lecture.png", full_page=True)

            # an API page: a function with its signature and its docstring
            page.goto(f"{served}/api/snakelab.gait.html")
            entry = page.locator("dl.py.function:has(dt#snakelab\\.gait\\.joint_angles)")
            assert entry.count() == 1
            assert "joint_angles" in entry.locator(":scope > dt").inner_text()
            assert len(entry.locator(":scope > dd").inner_text()) > 40
            page.screenshot(path=tmp_path / "api.png")
        finally:
            browser.close()
    # scripts that failed to load from the network (MathJax, widgets) are no page errors
    assert not errors, f"JavaScript errors: {errors}"
    print(f"\nscreenshots in {tmp_path}")
