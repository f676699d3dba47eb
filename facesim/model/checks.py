"""Argument checks shared by the model: every bad value raises ValueError naming it."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def as_finite(name: str, value: ArrayLike) -> np.ndarray:
    """Return ``value`` as a float array, refusing NaN and ±inf."""
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {_show(value)}")
    return arr


def check_positive(name: str, value: ArrayLike) -> np.ndarray:
    """Return ``value`` as a float array, refusing values that are not finite and > 0."""
    arr = as_finite(name, value)
    if np.any(arr <= 0):
        raise ValueError(f"{name} must be > 0, got {_show(value)}")
    return arr


def check_non_negative(name: str, value: ArrayLike) -> np.ndarray:
    """Return ``value`` as a float array, refusing values that are not finite and >= 0."""
    arr = as_finite(name, value)
    if np.any(arr < 0):
        raise ValueError(f"{name} must be >= 0, got {_show(value)}")
    return arr


def check_support(support: ArrayLike) -> np.ndarray:
    """Return ``support`` as an int array of 1s and 2s."""
    arr = np.asarray(support)
    if arr.dtype.kind not in "iuf" or not np.all(np.isin(arr, (1, 2))):
        raise ValueError(f"support must be 1 or 2, got {_show(support)}")
    return arr.astype(int)


def _show(value: ArrayLike) -> str:
    arr = np.asarray(value)
    if arr.ndim == 0:
        return repr(value)
    bad = arr.ravel()[:3]
    return f"array of shape {arr.shape} (first values {bad.tolist()})"
