"""Which install made a number: the versions of Python, snakelab and the packages that move results.

Infrastructure of floor 0. :func:`versions` is what ``snakelab version`` prints and what
``snakelab reproduce`` writes into ``results.json`` and the report's header. The closed-loop
results (R10–R12) are chaotic in the last bit of a float: a new numpy, numba or pymunk can move
them, so a report names the install it was made with. :func:`lock_differences` compares this
install with the lock file ``requirements/lock.txt`` of a source checkout (the install that made
the README's numbers; ``pip install -e ".[dev]" -c requirements/lock.txt`` reproduces it).
"""

from __future__ import annotations

import platform
import re
from importlib import metadata
from pathlib import Path

__all__ = ["LOCK_FILE", "MAIN_PACKAGES", "lock_differences", "lock_status", "read_lock", "versions"]

#: The distributions whose versions a report records, in this order (NEST: ``nest-simulator``).
MAIN_PACKAGES = ("numpy", "numba", "scipy", "matplotlib", "pymunk", "mujoco", "ipywidgets",
                 "nest-simulator")

#: The lock file of a source checkout (absent in an installed wheel).
LOCK_FILE = Path(__file__).resolve().parents[1] / "requirements" / "lock.txt"

_PIN = re.compile(r"^\s*([A-Za-z0-9][A-Za-z0-9._-]*)\s*==\s*([^\s;#]+)")


def _normal(name: str) -> str:
    """A distribution name in PEP 503's normal form (``Jupyter_Core`` → ``jupyter-core``)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def versions() -> dict[str, str]:
    """The versions of snakelab, Python and :data:`MAIN_PACKAGES`.

    Returns:
        ``{"snakelab": …, "python": …, "platform": …, "numpy": …, …}``; a package that is not
        installed reads ``"not installed"``.
    """
    from snakelab import __version__

    out = {"snakelab": __version__, "python": platform.python_version(),
           "platform": f"{platform.system()} {platform.machine()}"}
    for pkg in MAIN_PACKAGES:
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def read_lock(path: str | Path = LOCK_FILE) -> dict[str, str]:
    """The pins ``name==version`` of a lock (or constraints) file, names in normal form.

    Raises:
        FileNotFoundError: no file at ``path``.
    """
    pins = {}
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        m = _PIN.match(line)
        if m:
            pins[_normal(m.group(1))] = m.group(2)
    return pins


def lock_differences(path: str | Path = LOCK_FILE) -> dict[str, tuple[str, str]] | None:
    """Where this install differs from a lock file.

    Args:
        path: the lock file (default: ``requirements/lock.txt`` of this source checkout).

    Returns:
        ``{name: (locked, installed)}`` for every pinned distribution whose installed version
        differs (``installed`` is ``"not installed"`` when it is missing): empty when this is
        the locked install; None when there is no lock file at ``path`` (an installed wheel).
    """
    path = Path(path)
    if not path.is_file():
        return None
    out = {}
    for name, locked in read_lock(path).items():
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            installed = "not installed"
        if installed != locked:
            out[name] = (locked, installed)
    return out


def lock_status(path: str | Path = LOCK_FILE, limit: int = 4) -> str:
    """One phrase: whether this is the locked install, for a report's header.

    Args:
        path: the lock file.
        limit: at most this many differing packages are named.

    Returns:
        ``"the locked install (requirements/lock.txt)"``, ``"not the locked install: 2
        packages differ from requirements/lock.txt (numpy 2.4.6, locked 2.4.5; …)"``, or
        ``"no lock file"``.
    """
    diff = lock_differences(path)
    name = f"{Path(path).parent.name}/{Path(path).name}"
    if diff is None:
        return "no lock file"
    if not diff:
        return f"the locked install ({name})"
    shown = "; ".join(f"{k} {inst}, locked {lock}" for k, (lock, inst) in list(diff.items())[:limit])
    more = f"; and {len(diff) - limit} more" if len(diff) > limit else ""
    return (f"not the locked install: {len(diff)} package{'s' if len(diff) > 1 else ''} "
            f"differ{'' if len(diff) > 1 else 's'} from {name} ({shown}{more})")
