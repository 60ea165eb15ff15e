"""Argument checks shared by the package: every array that reaches the native
module is a finite float64 array of the rank and shape it expects, or the call
raises saying which argument is wrong and why: ArgumentTypeError (a TypeError)
for an argument of the wrong type, ValueError for a wrong value."""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np


class ArgumentTypeError(TypeError, ValueError):
    """An argument of the wrong type: a TypeError, as Python's habit is, and also
    a ValueError, which sfd raised for every bad argument before."""


def expect(ok: bool, name: str, what: str, x: Any) -> None:
    """ArgumentTypeError naming the argument, what it should be and what it is, unless ok."""
    if not ok:
        raise ArgumentTypeError(f"{name}: expected {what}, got {type(x).__name__}")


def _real(x: Any, name: str) -> np.ndarray:
    try:
        a = np.asarray(x)
    except Exception as e:  # ragged lists, objects numpy cannot read
        raise ArgumentTypeError(f"{name}: not an array of numbers ({e})") from None
    if a.dtype.kind not in "fiu":
        raise ArgumentTypeError(f"{name}: expected real numbers, got an array of dtype {a.dtype}")
    return a


def _finite(a: np.ndarray, name: str) -> None:
    if a.size and not np.all(np.isfinite(a)):
        where = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
        raise ValueError(f"{name}: entry {where} is {a[where]}, not a finite number")


def matrix(x: Any, name: str, shape: Optional[Tuple[Optional[int], Optional[int]]] = None) -> np.ndarray:
    """A finite float64 matrix; a scalar or 1-D input is refused, as is a
    shape other than `shape` (None: any size in that dimension)."""
    a = _real(x, name)
    if a.ndim != 2:
        raise ValueError(f"{name}: expected a 2-D array (a matrix), got {a.ndim}-D with shape {a.shape}")
    if shape is not None:
        for axis, want in enumerate(shape):
            if want is not None and a.shape[axis] != want:
                expected = "x".join("any" if s is None else str(s) for s in shape)
                raise ValueError(f"{name}: expected shape {expected}, got {a.shape[0]}x{a.shape[1]}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    _finite(a, name)
    return a


def scalar(x: Any, name: str) -> float:
    a = _real(x, name)
    if a.ndim != 0:
        raise ValueError(f"{name}: expected a number, got an array of shape {a.shape}")
    v = float(a)
    if not np.isfinite(v):
        raise ValueError(f"{name}: {v} is not a finite number")
    return v


def count(x: Any, name: str, minimum: int = 0, maximum: int = 2**31 - 1) -> int:
    """An integer in [minimum, maximum]; the default maximum is the library's int."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, np.integer)):
        raise ArgumentTypeError(f"{name}: expected an integer, got {type(x).__name__} {x!r}")
    if x < minimum:
        raise ValueError(f"{name}: must be >= {minimum}, got {x}")
    if x > maximum:
        raise ValueError(f"{name}: must be <= {maximum}, got {x}")
    return int(x)


def seed_value(x: Any, name: str) -> int:
    """A noise seed: an integer in [0, 2^64 - 1], as the command line takes."""
    return count(x, name, 0, 2**64 - 1)


def signal(x: Any, name: str, channels: Optional[int] = None) -> np.ndarray:
    """A signal as a (channels, samples) float64 array; a 1-D array is one channel. A
    table (a pandas DataFrame: rows are samples, columns channels) is turned around."""
    table = hasattr(x, "columns") and hasattr(x, "index") and np.ndim(x) == 2
    a = _real(x, name)
    if table:
        a = a.T
    if a.ndim == 1:
        a = a[np.newaxis, :]
    if a.ndim != 2:
        raise ValueError(f"{name}: expected shape (samples,) or (channels, samples), got {a.ndim}-D {a.shape}")
    if channels is not None and a.shape[0] != channels:
        raise ValueError(f"{name}: expected {channels} channel(s) (shape ({channels}, samples)), got shape {a.shape}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    _finite(a, name)
    return a


def series(x: Any, name: str, samples: Optional[int] = None) -> np.ndarray:
    a = _real(x, name)
    if a.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array (samples,), got shape {a.shape}")
    if samples is not None and a.shape[0] != samples:
        raise ValueError(f"{name}: has {a.shape[0]} samples, expected {samples}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    _finite(a, name)
    return a


def flags(x: Any, name: str, samples: int) -> np.ndarray:
    """Fault activity as a (channels, samples) bool array; (samples,) is one channel."""
    a = np.asarray(x)
    if a.dtype.kind not in "biu":
        raise ArgumentTypeError(f"{name}: expected booleans (or 0/1), got dtype {a.dtype}")
    if a.ndim == 1:
        a = a[np.newaxis, :]
    if a.ndim != 2 or a.shape[1] != samples:
        raise ValueError(f"{name}: expected shape ({samples},) or (channels, {samples}), got {np.asarray(x).shape}")
    if a.dtype.kind != "b" and not np.all((a == 0) | (a == 1)):
        raise ValueError(f"{name}: integer flags must be 0 or 1")
    return np.ascontiguousarray(a, dtype=np.bool_)


def band(x: Any, name: str) -> Tuple[float, float]:
    try:
        low, high = x
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected (low, high) in rad/s, got {x!r}") from None
    return scalar(low, f"{name}[0]"), scalar(high, f"{name}[1]")
