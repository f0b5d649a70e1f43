"""The install promises: pyproject extras, environment.yml, README quick start, .ci/run."""

import re
import tomllib
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def _pyproject():
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_environment_yml_installs_the_same_package_set():
    env = yaml.safe_load((ROOT / "environment.yml").read_text())
    deps = env["dependencies"]
    assert any(str(d).startswith("python") and "3.11" in str(d) for d in deps)
    assert "pip" in deps
    pip_list = next(d["pip"] for d in deps if isinstance(d, dict) and "pip" in d)
    editable = [p for p in pip_list if p.startswith("-e")]
    assert len(editable) == 1
    extras = set(re.search(r"\[(.*)\]", editable[0]).group(1).split(","))
    assert extras == {"dev"}
    assert extras <= set(_pyproject()["project"]["optional-dependencies"])


def test_core_dependencies_have_lower_bounds():
    deps = _pyproject()["project"]["dependencies"]
    names = {re.split(r"[<>=\[ ]", d)[0].lower() for d in deps}
    assert {"numpy", "scipy", "matplotlib", "pymunk", "mujoco", "ipywidgets", "jupyter", "tqdm"} <= names
    assert all(">=" in d for d in deps)
    assert any(d.startswith("pymunk>=7") for d in deps)


def test_readme_quick_start_has_the_two_commands():
    readme = (ROOT / "README.md").read_text()
    assert 'pip install -e ".[dev]" && snakelab reproduce --quick' in readme
    assert 'pip install -e ".[dev]" && pytest' in readme


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "venv" in ci
    assert 'pip install -e ".[dev]" && pytest' in ci


def test_ci_installs_chromium_for_the_browser_test():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "apt-get install" in ci and "chromium" in ci
    assert ci.index("chromium") < ci.index('pip install -e ".[dev]" && pytest')
    dev = _pyproject()["project"]["optional-dependencies"]["dev"]
    assert any(d.startswith("playwright>=") for d in dev)
    markers = _pyproject()["tool"]["pytest"]["ini_options"]["markers"]
    assert any(m.startswith("browser:") for m in markers)


def test_the_wheel_lists_every_subpackage_and_maps_data_into_the_package():
    """pyproject.toml names the packages one by one (snakelab.data is the top-level data/
    folder, mapped into the package): a new subpackage missing from the list would be missing
    from a regular install."""
    tool = _pyproject()["tool"]["setuptools"]
    found = {".".join(p.parent.relative_to(ROOT).parts)
             for p in (ROOT / "snakelab").rglob("__init__.py")}
    assert set(tool["packages"]) == found | {"snakelab.data"}
    assert tool["package-dir"] == {"snakelab.data": "data"}
    assert (ROOT / "data" / "__init__.py").is_file()
    assert "*.npz" in _pyproject()["tool"]["setuptools"]["package-data"]["snakelab.data"]
