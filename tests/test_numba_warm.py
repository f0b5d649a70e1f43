"""tests/numba_warm.py and conftest's check of numba's on-disk cache (the test run's set-up)."""

import os

import pytest

import numba_warm
from conftest import cold_kernel_modules


def _module(root, rel, text):
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _index(src, age_s):
    cache = src.parent / "__pycache__"
    cache.mkdir(exist_ok=True)
    idx = cache / f"{src.stem}.kernel-3.py311.nbi"
    idx.write_bytes(b"")
    t = src.stat().st_mtime + age_s
    os.utime(idx, (t, t))


def test_a_module_with_kernels_is_cold_until_an_index_newer_than_its_source(tmp_path, monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.delenv("NUMBA_DISABLE_JIT", raising=False)
    kernels = _module(tmp_path, "snakelab/a.py", "from snakelab._jit import jit as _jit\n\n@_jit\ndef f(x):\n    return x\n")
    inline = _module(tmp_path, "snakelab/sub/b.py", "@_inline\ndef g(x):\n    return x\n")
    _module(tmp_path, "snakelab/c.py", "from snakelab._jit import ENGINE\n# @_jit in a comment\n")
    assert cold_kernel_modules(tmp_path) == ["snakelab/a.py", "snakelab/sub/b.py"]
    _index(kernels, +5.0)
    _index(inline, -5.0)                         # older than its source: edited since
    assert cold_kernel_modules(tmp_path) == ["snakelab/sub/b.py"]
    _index(inline, +5.0)
    assert cold_kernel_modules(tmp_path) == []
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "elsewhere"))   # cannot tell: cold
    assert cold_kernel_modules(tmp_path) == ["snakelab/a.py", "snakelab/sub/b.py"]


def test_the_checkout_has_kernels_to_warm():
    # the pattern finds snakelab's kernels (none found would switch the warm-up off unseen)
    from conftest import ROOT, _KERNEL

    found = [p for p in (ROOT / "snakelab").rglob("*.py") if _KERNEL.search(p.read_text())]
    assert len(found) >= 8


def test_warm_script_rejects_an_unknown_part(capsys):
    assert numba_warm.main(["everything"]) == 2
    assert "tracking|wall" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("part", numba_warm.PARTS)
def test_each_part_runs(part, capsys):
    assert numba_warm.main([part]) == 0
    assert capsys.readouterr().out.startswith(f"{part}: ")
