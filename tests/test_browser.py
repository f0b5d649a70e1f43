"""The course in a real browser: JupyterLab in headless Chromium, driven by Playwright.

What a learner does first, checked end to end: JupyterLab started at the top of the repository
(so ``exercises/`` and ``solutions/`` are reachable too), notebook 01 opened and every cell run
(``SNAKELAB_FAST=1`` in the server's environment, so in the kernel's), one slider of the
interactive demo moved with the keyboard, and then:

- every cell that calls ``plt.show()`` shows its figure;
- the demo's plot image changed (the ``<img>`` data before and after differ);
- no output area shows a traceback (no stderr text with "Traceback", no ``error`` output in any
  cell) and no widget failed to display.

The notebook is opened from the repository but never saved: the server gets its own settings
directory with autosave off, and the test checks that the file is byte for byte unchanged.

Uses the system Chromium (Debian's ``chromium`` package, ``/usr/bin/chromium``) through
``executable_path``; Playwright's own browser download is not needed. Skipped, with the reason,
when Playwright or a Chromium is missing. ``SNAKELAB_CHROMIUM`` names another Chromium binary.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from conftest import ROOT

NOTEBOOK = "notebooks/01_serpentine_gait.ipynb"

# Chromium as this machine (root, closed network, no screen) lets it run: without the
# background-networking flags it keeps trying to reach Google's hosts.
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

# JupyterLab settings for the test server: no autosave (the repository's notebook stays as
# committed), every cell in the DOM (no windowing), no news or update checks (offline).
LAB_SETTINGS = {
    "@jupyterlab/docmanager-extension/plugin.jupyterlab-settings": {"autosave": False},
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {
        "fetchNews": "false",
        "checkForUpdates": False,
    },
}

SERVER_START_S = 60.0
RUN_ALL_S = 60.0
REDRAW_S = 30.0


def find_chromium() -> str | None:
    """The Chromium binary to drive: ``$SNAKELAB_CHROMIUM``, ``/usr/bin/chromium``, or PATH."""
    named = os.environ.get("SNAKELAB_CHROMIUM")
    if named:
        return named if Path(named).is_file() else None
    if Path("/usr/bin/chromium").is_file():
        return "/usr/bin/chromium"
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@pytest.fixture
def chromium():
    pytest.importorskip("playwright", reason="Playwright for Python is not installed "
                        "(pip install -e '.[dev]')")
    path = find_chromium()
    if path is None and os.environ.get("SNAKELAB_CHROMIUM"):
        pytest.skip(f"SNAKELAB_CHROMIUM={os.environ['SNAKELAB_CHROMIUM']!r} is not a file")
    if path is None:
        pytest.skip("no Chromium found: install Debian's 'chromium' package (/usr/bin/chromium), "
                    "put chromium or chromium-browser on PATH, or set SNAKELAB_CHROMIUM")
    return path


@pytest.fixture
def lab(tmp_path):
    """A JupyterLab server at the repository top; yields (base URL, token); shut down after."""
    pytest.importorskip("jupyterlab", reason="JupyterLab is not installed")
    settings = tmp_path / "lab-settings"
    for name, values in LAB_SETTINGS.items():
        (settings / name).parent.mkdir(parents=True, exist_ok=True)
        (settings / name).write_text(json.dumps(values))
    port, token = _free_port(), secrets.token_urlsafe(16)
    env = {
        **os.environ,
        "SNAKELAB_FAST": "1",
        # the kernel draws with the inline backend (conftest's Agg would draw nothing)
        "MPLBACKEND": "module://matplotlib_inline.backend_inline",
        # the kernel imports this checkout's snakelab
        "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])),
        "JUPYTER_RUNTIME_DIR": str(tmp_path / "runtime"),
        "JUPYTER_CONFIG_DIR": str(tmp_path / "config"),
    }
    cmd = [
        sys.executable, "-m", "jupyterlab", "--no-browser",
        "--ServerApp.ip=127.0.0.1", f"--ServerApp.port={port}", "--ServerApp.port_retries=0",
        f"--IdentityProvider.token={token}",
        f"--ServerApp.root_dir={ROOT}",
        f"--LabApp.user_settings_dir={settings}",
        f"--LabApp.workspaces_dir={tmp_path / 'workspaces'}",
        "--LabApp.expose_app_in_browser=True",
        "--LabApp.news_url=",
        "--LabApp.extension_manager=readonly",  # no PyPI look-ups from the extension manager
        "--allow-root",  # CI containers run as root
    ]
    log = (tmp_path / "lab.log").open("w")
    server = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                              start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + SERVER_START_S
        while True:
            if server.poll() is not None:
                pytest.fail(f"JupyterLab exited with {server.returncode}:\n"
                            + (tmp_path / "lab.log").read_text()[-3000:])
            try:
                with urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=2):
                    break
            except OSError:
                if time.monotonic() > deadline:
                    pytest.fail("JupyterLab did not answer within "
                                f"{SERVER_START_S:.0f} s:\n"
                                + (tmp_path / "lab.log").read_text()[-3000:])
                time.sleep(0.3)
        yield base, token
    finally:
        try:  # the server shuts its kernels down
            request = urllib.request.Request(f"{base}/api/shutdown?token={token}", method="POST")
            urllib.request.urlopen(request, timeout=5).close()
            server.wait(timeout=15)
        except (OSError, subprocess.TimeoutExpired):
            pass
        if server.poll() is None:  # only the process group this fixture started
            os.killpg(server.pid, signal.SIGTERM)
            server.wait(timeout=10)
        log.close()


# --- JavaScript run in the page (JupyterLab exposes its app as window.jupyterapp) ---

JS_NOTEBOOK_READY = """() => {
  const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;
  if (!w || !w.context || !w.context.isReady || !w.sessionContext) return false;
  const k = w.sessionContext.session && w.sessionContext.session.kernel;
  return !!k && k.status === 'idle';
}"""

JS_RUN_ALL = """async () => {
  await window.jupyterapp.commands.execute('notebook:run-all-cells');
  return true;
}"""

JS_KERNEL_IDLE = """() =>
  window.jupyterapp.shell.currentWidget.sessionContext.session.kernel.status === 'idle'"""

JS_ALL_CELLS_RAN = """() => {
  const w = window.jupyterapp.shell.currentWidget;
  const k = w.sessionContext.session.kernel;
  const code = w.content.widgets.filter(c => c.model.type === 'code');
  return k.status === 'idle' && code.length > 0
    && code.every(c => c.model.executionCount !== null);
}"""

JS_ERROR_OUTPUTS = """() => {
  const w = window.jupyterapp.shell.currentWidget;
  const found = [];
  w.content.widgets.forEach((c, i) => {
    if (c.model.type !== 'code') return;
    for (const o of c.model.outputs.toJSON()) {
      if (o.output_type === 'error') found.push(`cell ${i}: ${o.ename}: ${o.evalue}`);
    }
  });
  return found;
}"""

# cells that call plt.show() (outside an interactive demo) but have no PNG in their outputs
JS_FIGURES_MISSING = """() => {
  const w = window.jupyterapp.shell.currentWidget;
  const missing = [];
  let checked = 0;
  w.content.widgets.forEach((c, i) => {
    if (c.model.type !== 'code') return;
    const src = c.model.sharedModel.getSource();
    if (!src.includes('plt.show()') || src.includes('interact(')) return;
    checked += 1;
    const outs = c.model.outputs.toJSON();
    if (!outs.some(o => o.data && o.data['image/png'])) missing.push(i);
  });
  return {checked, missing};
}"""

INTERACT = ".widget-interact"
INTERACT_IMG = ".widget-interact img"
STDERR = '.jp-RenderedText[data-mime-type="application/vnd.jupyter.stderr"]'
INTERACT_STDERR = f"{INTERACT} {STDERR}"

# the demo has drawn its plot, or shown an error in its output area
JS_DEMO_DRAWN = """([img, err]) =>
  !!document.querySelector(img) || !!document.querySelector(err)"""

# the demo's plot is another image than `old`, or the demo shows an error
JS_DEMO_REDRAWN = """([img, err, old]) => {
  const now = document.querySelector(img);
  return (!!now && now.getAttribute('src') !== old) || !!document.querySelector(err);
}"""


def _assert_no_traceback(page) -> None:
    """No output area shows a traceback, no cell has an error output, every widget displays."""
    tracebacks = [t for t in page.locator(STDERR).all_inner_texts() if "Traceback" in t]
    assert not tracebacks, "an output area shows a traceback:\n" + "\n---\n".join(tracebacks)
    errors = page.evaluate(JS_ERROR_OUTPUTS)
    assert not errors, f"error outputs: {errors}"
    body = page.locator("body").inner_text()
    assert "Error displaying widget" not in body
    assert "Traceback (most recent call last)" not in body


@pytest.mark.browser
@pytest.mark.timeout(150)
def test_notebook_01_runs_in_jupyterlab_and_a_slider_redraws_the_plot(chromium, lab, tmp_path):
    from playwright.sync_api import expect, sync_playwright

    base, token = lab
    committed = (ROOT / NOTEBOOK).read_bytes()
    started = time.monotonic()
    with sync_playwright() as p:
        # a fresh, empty profile (Playwright passes it as --user-data-dir)
        browser = p.chromium.launch_persistent_context(
            tmp_path / "chromium-profile",
            executable_path=chromium,
            args=CHROMIUM_ARGS,
            headless=True,
            viewport={"width": 1400, "height": 1000},
        )
        page = None
        try:
            page = browser.new_page()
            page.goto(f"{base}/lab/tree/{NOTEBOOK}?token={token}")
            page.wait_for_function(JS_NOTEBOOK_READY, timeout=SERVER_START_S * 1000)

            # resolves when the run has ended (JupyterLab stops at the first error)
            page.evaluate(JS_RUN_ALL)
            page.wait_for_function(JS_KERNEL_IDLE, timeout=RUN_ALL_S * 1000, polling=250)
            _assert_no_traceback(page)
            page.wait_for_function(JS_ALL_CELLS_RAN, timeout=RUN_ALL_S * 1000, polling=250)
            ran_after = time.monotonic() - started
            figures = page.evaluate(JS_FIGURES_MISSING)
            assert figures["checked"] >= 5, f"expected the notebook's figure cells, got {figures}"
            assert not figures["missing"], ("cells that call plt.show() but show no image: "
                                            f"{figures['missing']}")

            # the interactive demo: four labelled sliders and the plot they draw
            page.wait_for_function(JS_DEMO_DRAWN, arg=[INTERACT_IMG, INTERACT_STDERR],
                                   timeout=REDRAW_S * 1000, polling=250)
            # the browser's slider may echo its value back (40 -> 40.00000000000001) and the demo
            # redraws once more: take "before" only when the kernel has stayed idle for a while
            page.wait_for_function(JS_KERNEL_IDLE, timeout=REDRAW_S * 1000, polling=250)
            page.wait_for_timeout(1000)
            page.wait_for_function(JS_KERNEL_IDLE, timeout=REDRAW_S * 1000, polling=250)
            _assert_no_traceback(page)
            sliders = page.locator(f"{INTERACT} .widget-slider")
            assert sliders.count() == 4, "the demo should show the four sliders A, f, β, λ"
            before = page.locator(INTERACT_IMG).first.get_attribute("src")
            assert before and before.startswith("data:image/png;base64,")
            readout = page.locator(f"{INTERACT} .widget-readout").first
            value_before = readout.inner_text()

            handle = sliders.first.locator(".noUi-handle").first
            handle.focus()
            page.keyboard.press("ArrowRight")
            try:
                expect(readout).not_to_have_text(value_before, timeout=5000)
            except AssertionError:
                pytest.fail(f"ArrowRight on the A slider's handle left it at {value_before}")
            page.wait_for_function(JS_DEMO_REDRAWN, arg=[INTERACT_IMG, INTERACT_STDERR, before],
                                   timeout=REDRAW_S * 1000, polling=250)
            page.wait_for_function(JS_KERNEL_IDLE, timeout=REDRAW_S * 1000, polling=250)
            _assert_no_traceback(page)
            after = page.locator(INTERACT_IMG).first.get_attribute("src")
            value_after = readout.inner_text()
            print(f"\nall cells ran after {ran_after:.1f} s ({figures['checked']} figure cells "
                  f"drawn); slider A {value_before} -> "
                  f"{value_after}; plot sha256 {_sha(before)} -> {_sha(after)}")

            assert after and after.startswith("data:image/png;base64,")
            assert _sha(after) != _sha(before), "moving the slider did not redraw the plot"

        except Exception:
            if page is None:
                raise
            page.screenshot(path=tmp_path / "failure.png", full_page=True)
            print(f"\nscreenshot of the failure: {tmp_path / 'failure.png'}")
            raise
        finally:
            browser.close()
    elapsed = time.monotonic() - started
    print(f"browser part took {elapsed:.1f} s")
    assert (ROOT / NOTEBOOK).read_bytes() == committed, "the test must not save the notebook"
