"""The files snakelab ships: trained networks and reference arrays (``snakelab.data``).

In the repository this is the top-level ``data/`` folder; installed, it is the package
``snakelab.data`` inside the wheel (``pyproject.toml`` maps one onto the other, so there is one
copy). Read its files with :func:`shipped_file`, never through a path relative to the source.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["shipped_file", "shipped_files"]


def shipped_files() -> list[str]:
    """The names of the data files that ship with snakelab (``.npz``), sorted."""
    return sorted(f.name for f in resources.files(__name__).iterdir() if f.name.endswith(".npz"))


def shipped_file(name: str) -> Path:
    """The path of the shipped data file ``name`` (e.g. ``"tracking_network.npz"``).

    Raises:
        TypeError: ``name`` is not a str.
        FileNotFoundError: snakelab ships no such file (the message lists the ones it has).
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a str (a file name such as 'tracking_network.npz'), "
                        f"got {type(name).__name__}")
    f = resources.files(__name__) / name
    if not f.is_file():
        raise FileNotFoundError(f"name: snakelab ships no data file {name!r}; it has "
                                f"{shipped_files()}")
    # a package installed from a wheel or a checkout lives on the file system: a real path
    return Path(str(f))
