"""A regular install: the built wheel, in a fresh virtual environment outside the repository.

This is how a researcher puts snakelab into a project of their own (``pip install .``, not
editable): the shipped networks must come with the package (``snakelab.data``), and nothing
may read the repository's folders. The test builds the wheel, installs it with ``--no-deps``
(``pip install --no-deps``) into a new virtual environment whose dependencies come from the
running one (a path entry, so the running environment's editable snakelab is not seen), and
from a folder outside the repository loads the three shipped networks, runs ``evaluate_tracking`` and ``snakelab
reproduce --quick --only R10``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# one worker builds the wheel for the whole module: two `pip wheel` runs of the one checkout at
# once collide in its build/ folder (seen under pytest-xdist: both skipped as "no backend")
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("wheel")]


def _run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=900, **kw)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The wheel ``pip wheel .`` builds: with pip's build isolation (the backend of
    pyproject.toml fetched from the index), else with the running environment's setuptools;
    skipped, saying why, only where neither can build."""
    out = tmp_path_factory.mktemp("wheel")
    tried = []
    for extra in ([], ["--no-build-isolation"]):
        build = _run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q",
                      "-w", str(out), *extra])
        if build.returncode == 0:
            break
        tried.append(f"pip wheel {' '.join(extra)}: {build.stderr.strip()[-400:]}")
    else:
        pytest.skip("no build backend can be installed here: " + " | ".join(tried))
    wheels = list(out.glob("snakelab-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory):
    """(python of the fresh environment, a working folder outside the repository)."""
    env_dir = tmp_path_factory.mktemp("venv")
    _run([sys.executable, "-m", "venv", str(env_dir)]).check_returncode()
    python = env_dir / "bin" / "python"
    site = Path(_run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]
                     ).stdout.strip())
    # the dependencies: the running environment's site-packages as a plain path entry (its .pth
    # files, among them the editable snakelab's, are not processed from there)
    (site / "_snakelab_test_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    work = tmp_path_factory.mktemp("project")
    res = _run([str(python), "-m", "pip", "install", "--no-deps", "--no-index", str(wheel)],
               cwd=work)
    assert res.returncode == 0, res.stderr[-3000:]
    return python, work


def _env():
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    env.update(SNAKELAB_FAST="1", MPLBACKEND="Agg")
    return env


def test_the_wheel_ships_the_data_package(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    for f in ("tracking_network.npz", "avoidance_network.npz", "wall_following_network.npz",
              "__init__.py"):
        assert f"snakelab/data/{f}" in names
    assert not any(n.startswith("data/") for n in names)       # one copy, inside the package
    # nothing but the source tree's modules (a stale build/ folder of a checkout would add the
    # modules it once had: build from a clean checkout)
    source = {str(p.relative_to(ROOT)) for p in (ROOT / "snakelab").rglob("*.py")}
    source |= {"snakelab/data/" + p.name for p in (ROOT / "data").glob("*.py")}
    shipped = {n for n in names if n.endswith(".py")}
    assert shipped <= source, f"the wheel has modules the source has not: {sorted(shipped - source)}"
    # the licence travels with the package, declared as an SPDX expression
    meta = next(n for n in names if n.endswith(".dist-info/METADATA"))
    with zipfile.ZipFile(wheel) as z:
        text = z.read(meta).decode()
    assert "License-Expression: MIT" in text.splitlines()
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)


def test_an_installed_snakelab_loads_its_networks_and_tracks(installed):
    python, work = installed
    script = """
import json, snakelab, snakelab.tasks as tasks
from snakelab.tasks.tracking import evaluate_tracking
from snakelab.tasks.tracks import training_sine
nets = {name: tasks.load_shipped(name)
        for name in ("tracking", "avoidance", "wall-following", "tracking-3d")}
ev = evaluate_tracking(nets["tracking"][0], training_sine(), steps=300, seed=0)
print(json.dumps({"file": snakelab.__file__, "data": str(tasks.registry.get("tracking").shipped_path()),
                  "kinds": {k: type(v[0]).__name__ for k, v in nets.items()},
                  "finished": ev.finished, "steps": int(ev.record.steps)}))
"""
    res = _run([str(python), "-c", script], cwd=work, env=_env())
    assert res.returncode == 0, res.stderr[-3000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert str(ROOT) not in out["file"] and "site-packages" in out["file"]
    assert str(ROOT) not in out["data"] and out["data"].endswith("snakelab/data/tracking_network.npz")
    assert out["kinds"] == {"tracking": "RSTDPNetwork", "avoidance": "CowardNetwork",
                            "wall-following": "RSTDPNetwork", "tracking-3d": "RSTDPNetwork"}
    assert out["finished"] and out["steps"] == 300


def test_an_installed_snakelab_reproduces_r10(installed):
    python, work = installed
    snakelab = python.parent / "snakelab"                       # the installed command
    res = _run([str(snakelab), "reproduce", "--quick", "--only", "R10", "--out", "report",
                "--no-progress"], cwd=work, env=_env())
    assert res.returncode == 0, res.stderr[-3000:]
    doc = json.loads((work / "report" / "results.json").read_text())
    r10 = doc["results"]["R10"]
    assert r10["pass"] is True, r10["note"]
    assert r10["measured"]["evaluated_network"]["file"] == "tracking_network.npz"
