# SPDX-License-Identifier: MIT
"""Argument checks shared by the Python classes: every array a user passes is turned
into a C-contiguous float64 (or float32) NumPy array of the expected shape here, and
anything else raises TypeError (not an array of real numbers) or ValueError (wrong shape,
non-finite values) naming the argument. The C++ core checks sizes again."""

from __future__ import annotations

import operator

import numpy as np


def real_array(value, name: str, dtype=np.float64) -> np.ndarray:
    """`value` as a C-contiguous array of `dtype`; TypeError unless it holds real numbers."""
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be an array of real numbers, got {type(value).__name__}")
    try:
        array = np.asarray(value)
    except Exception as error:  # ragged lists and the like
        raise ValueError(f"{name} could not be read as an array: {error}") from None
    if array.dtype.kind not in "fiub":
        raise TypeError(f"{name} must hold real numbers, got dtype {array.dtype}")
    return np.ascontiguousarray(array, dtype=dtype)


def vector(value, name: str, size: int, dtype=np.float64, finite: bool = True) -> np.ndarray:
    """A 1-D array of `size` entries (a (1, size) array is flattened)."""
    array = real_array(value, name, dtype)
    if array.ndim == 0 and size == 1:
        array = array.reshape(1)
    if array.ndim == 2 and array.shape[0] == 1:
        array = array.reshape(-1)
    if array.ndim != 1 or array.shape[0] != size:
        raise ValueError(f"{name} must have shape ({size},), got {array.shape}")
    if finite and not np.isfinite(array).all():
        raise ValueError(f"{name} holds a non-finite value: {array}")
    return array


def batch(value, name: str, width: int, dtype=np.float64, finite: bool = True) -> np.ndarray:
    """A 2-D (n, width) array; a 1-D array of `width` entries is one row."""
    array = real_array(value, name, dtype)
    if array.ndim == 1 and array.shape[0] == width:
        array = array.reshape(1, width)
    if array.ndim != 2 or array.shape[1] != width:
        raise ValueError(f"{name} must have shape (n, {width}), got {array.shape}")
    if finite and not np.isfinite(array).all():
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ValueError(f"{name} holds a non-finite value at row {bad[0]}, column {bad[1]}")
    return array


def seed(value, name: str = "seed"):
    """None, or an integer in [0, 2**64)."""
    if value is None:
        return None
    if isinstance(value, bool):
        raise TypeError(f"{name} must be an integer or None, got bool")
    try:
        integer = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an integer or None, got {type(value).__name__}") from None
    if not 0 <= integer < 2**64:
        raise ValueError(f"{name} must be in [0, 2**64), got {integer}")
    return integer


def positive_int(value, name: str, low: int = 1, high: int = 2**31 - 1) -> int:
    if isinstance(value, bool):
        raise TypeError(f"{name} must be an integer, got bool")
    try:
        integer = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}") from None
    if not low <= integer <= high:
        raise ValueError(f"{name} must be in [{low}, {high}], got {integer}")
    return integer


def finite_float(value, name: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}") from None
    if not np.isfinite(number):
        raise ValueError(f"{name} must be finite, got {number}")
    return number
