"""Plain-data wire format between ``snakelab grade`` and the learner's kernel.

The grader sends a case's inputs to the kernel and reads the learner's answer back as JSON text
built from numbers, strings, booleans, ``None``, lists and objects only. Richer values are
tagged objects:

- ``{"__ndarray__": nested list, "dtype": "float64", "shape": [..]}`` for numpy arrays (NaN and
  ±inf travel as Python's JSON extensions ``NaN`` / ``Infinity``);
- ``{"__tuple__": [...]}`` for tuples, ``{"__dict__": [[key, value], ...]}`` for dicts;
- ``{"__dataclass__": "snakelab.gait.params.SlitheringParams", "fields": {...}}`` for the
  parameter dataclasses and records of snakelab (rebuilt with their constructor, so their
  validation runs; only dataclasses defined in snakelab outside ``snakelab.grading`` are
  rebuilt).

Nothing is pickled and nothing the kernel sends is executed: :func:`decode` only builds numbers,
strings, lists, arrays and the whitelisted dataclasses. This module is imported on both sides
(the kernel imports its own copy; changing it there changes only the learner's own answers).
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import math
from typing import Any

import numpy as np

#: Largest answer (characters of JSON) the grader reads; a bigger one is reported, not parsed.
MAX_CHARS = 20_000_000

_DTYPES = {"bool", "int8", "int16", "int32", "int64", "uint8", "uint16", "uint32", "uint64",
           "float16", "float32", "float64", "complex64", "complex128"}


class WireError(ValueError):
    """A value cannot be sent, or a message cannot be read as plain data."""


def encode(value: Any, _depth: int = 0) -> Any:
    """``value`` as JSON-safe plain data (see the module docstring); WireError otherwise."""
    if _depth > 50:
        raise WireError("value nested more than 50 levels deep")
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, np.integer)) and not isinstance(value, np.bool_):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.ndarray):
        if value.dtype.name not in _DTYPES:
            raise WireError(f"an array of dtype {value.dtype} cannot be graded")
        data = (np.stack([value.real, value.imag], axis=-1) if value.dtype.kind == "c" else value)
        return {"__ndarray__": data.tolist(), "dtype": value.dtype.name, "shape": list(value.shape)}
    if isinstance(value, tuple):
        return {"__tuple__": [encode(v, _depth + 1) for v in value]}
    if isinstance(value, list):
        return [encode(v, _depth + 1) for v in value]
    if isinstance(value, dict):
        return {"__dict__": [[encode(k, _depth + 1), encode(v, _depth + 1)]
                             for k, v in value.items()]}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        cls = type(value)
        return {"__dataclass__": f"{cls.__module__}.{cls.__qualname__}",
                "fields": {f.name: encode(getattr(value, f.name), _depth + 1)
                           for f in dataclasses.fields(value) if f.init}}
    raise WireError(f"a value of type {type(value).__name__} cannot be graded (return numbers, "
                    f"arrays, lists, tuples or snakelab's parameter objects)")


def _dataclass(name: Any) -> type:
    if not isinstance(name, str) or not name.startswith("snakelab.") \
            or name.startswith("snakelab.grading"):
        raise WireError(f"not a snakelab dataclass: {name!r}")
    module, _, qual = name.rpartition(".")
    try:
        cls = getattr(importlib.import_module(module), qual)
    except (ImportError, AttributeError) as exc:
        raise WireError(f"unknown class {name!r}") from exc
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        raise WireError(f"not a snakelab dataclass: {name!r}")
    return cls


def decode(obj: Any, _depth: int = 0) -> Any:
    """Inverse of :func:`encode`; WireError on anything else."""
    if _depth > 60:
        raise WireError("message nested too deep")
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    if isinstance(obj, list):
        return [decode(v, _depth + 1) for v in obj]
    if not isinstance(obj, dict):
        raise WireError(f"unexpected {type(obj).__name__} in a message")
    if "__ndarray__" in obj:
        dtype, shape = obj.get("dtype"), obj.get("shape")
        if dtype not in _DTYPES or not isinstance(shape, list):
            raise WireError(f"bad array header: dtype {dtype!r}, shape {shape!r}")
        if np.dtype(dtype).kind == "c":
            pairs = np.asarray(obj["__ndarray__"], dtype=float).reshape(*shape, 2)
            return (pairs[..., 0] + 1j * pairs[..., 1]).astype(dtype)
        arr = np.asarray(obj["__ndarray__"], dtype=dtype)
        if list(arr.shape) != shape:
            if math.prod(shape) != arr.size:
                raise WireError(f"array of {arr.size} elements does not fit shape {shape}")
            arr = arr.reshape(shape)
        return arr
    if "__tuple__" in obj:
        return tuple(decode(obj["__tuple__"], _depth + 1))
    if "__dict__" in obj:
        return {decode(k, _depth + 1): decode(v, _depth + 1) for k, v in obj["__dict__"]}
    if "__dataclass__" in obj:
        cls = _dataclass(obj["__dataclass__"])
        fields = obj.get("fields")
        if not isinstance(fields, dict):
            raise WireError("bad dataclass fields")
        return cls(**{str(k): decode(v, _depth + 1) for k, v in fields.items()})
    raise WireError("untagged object in a message")


def dumps(value: Any) -> str:
    """JSON text of :func:`encode` (``value``)."""
    return json.dumps(encode(value), allow_nan=True, separators=(",", ":"))


def loads(text: str) -> Any:
    """:func:`decode` of JSON text; WireError if it is not valid or too long."""
    if not isinstance(text, str):
        raise WireError(f"expected JSON text, got {type(text).__name__}")
    if len(text) > MAX_CHARS:
        raise WireError(f"answer of {len(text)} characters is too large to grade")
    try:
        return decode(json.loads(text))
    except (ValueError, TypeError, RecursionError) as exc:
        if isinstance(exc, WireError):
            raise
        raise WireError(f"cannot read the answer: {type(exc).__name__}: {exc}") from exc


__all__ = ["MAX_CHARS", "WireError", "decode", "dumps", "encode", "loads"]
