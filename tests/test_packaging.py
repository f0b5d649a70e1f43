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


def test_ci_runs_the_readme_test_command_on_the_locked_install():
    ci = (ROOT / ".ci" / "run").read_text()
    readme = (ROOT / "README.md").read_text()
    assert "venv" in ci
    locked = 'pip install -e ".[dev]" -c requirements/lock.txt && pytest'
    assert locked in ci and locked in readme


def test_lock_pins_every_dependency_of_the_dev_install():
    from snakelab._versions import read_lock

    pins = read_lock(ROOT / "requirements" / "lock.txt")
    lines = [ln for ln in (ROOT / "requirements" / "lock.txt").read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    assert len(pins) == len(lines), "every line of the lock is one exact pin name==version"
    project = _pyproject()["project"]
    wanted = project["dependencies"] + [d for extra in project["optional-dependencies"].values()
                                        for d in extra if not d.startswith("snakelab")]
    names = {re.sub(r"[-_.]+", "-", re.split(r"[<>=\[ ]", d)[0]).lower() for d in wanted}
    assert names <= set(pins), f"not pinned: {sorted(names - set(pins))}"
    assert "snakelab" not in pins             # the package itself is the editable install


def test_latest_check_installs_without_the_lock():
    latest = (ROOT / ".ci" / "latest").read_text()
    install = [ln for ln in latest.splitlines() if ln.startswith(".ci-latest-venv/bin/pip install")]
    assert len(install) == 1 and "--upgrade" in install[0] and " -c " not in install[0]
    assert "snakelab reproduce --quick" in latest and "pytest" in latest


def test_ci_installs_chromium_for_the_browser_test():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "apt-get install" in ci and "chromium" in ci
    assert ci.index("chromium") < ci.index('pip install -e ".[dev]" -c requirements/lock.txt')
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
def test_lock_differences_name_what_differs_from_this_install(tmp_path):
    from importlib import metadata

    from snakelab._versions import lock_differences, lock_status

    numpy = metadata.version("numpy")
    lock = tmp_path / "lock.txt"
    lock.write_text(f"# header\nNumPy=={numpy}\n")
    assert lock_differences(lock) == {} and lock_status(lock).startswith("the locked install")
    lock.write_text(f"numpy=={numpy}.post9\nno-such-dist==1.0\n")
    assert lock_differences(lock) == {"numpy": (f"{numpy}.post9", numpy),
                                      "no-such-dist": ("1.0", "not installed")}
    assert lock_status(lock).startswith("not the locked install: 2 packages differ")
    assert lock_differences(tmp_path / "missing.txt") is None
