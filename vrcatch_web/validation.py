"""Validation of numeric arguments at the edge of the pure numerical modules.

One function for arrays and one for single numbers (and one for whole numbers), so that every
module refuses malformed values with the same words: the argument's name, what was expected,
what came.  They are strict about types, because their values often come from JSON files and
browser messages: text (``"0.5"``), booleans and ``null`` are refused, never converted, and
the message names the element (``weights.hidden.bias[3]``).  numpy numbers and numeric arrays
pass as Python numbers do.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["finite_array", "finite_number", "numeric_array", "whole_number"]


def finite_number(value: Any, name: str, *, minimum: float | None = None) -> float:
    """``value`` as a float: a real number (not a bool, not text), finite and, if ``minimum``
    is given, at least ``minimum``; ``ValueError`` naming ``name`` otherwise (what a JSON file
    or a client message holds, checked)."""
    if isinstance(value, bool | np.bool_) or not isinstance(
        value, int | float | np.integer | np.floating
    ):
        raise ValueError(f"{name} must be a number, got {type(value).__name__}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{name} must be >= {minimum:g}, got {value!r}")
    return float(value)


def whole_number(
    value: Any, name: str, *, minimum: int | None = None, whole_floats: bool = False
) -> int:
    """``value`` as an int: an integer (not a bool, not a float such as ``2.0`` or ``2.5``, not
    text) and, if ``minimum`` is given, at least ``minimum``; ``ValueError`` naming ``name``.
    ``whole_floats`` also takes a float with no fraction (``1000.0``: what files written
    before their counts were kept as integers hold)."""
    if whole_floats and isinstance(value, float | np.floating) and not isinstance(value, bool):
        if not (math.isfinite(value) and float(value).is_integer()):
            raise ValueError(f"{name} must be a whole number, got {_describe(value)}")
        value = int(value)
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise ValueError(f"{name} must be an integer, got {_describe(value)}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _describe(item: object) -> str:
    """What came, for a message: its type and (shortened) value."""
    text = repr(item)
    return f"{type(item).__name__} {text if len(text) <= 40 else text[:37] + '...'}"


def _first_non_number(value: object, where: str) -> tuple[str, object] | None:
    """The position (``[i][j]``) and the first element of ``value`` that is not a real number
    (text, a bool, None, an object), or None when every element is one."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "iuf":
            return None
        if value.dtype.kind != "O":  # bool, text, complex, dates: no element is a real number
            return where + "[0]" * value.ndim, value.flat[0] if value.size else value
        value = value.tolist()
    if isinstance(value, list | tuple):
        for i, item in enumerate(value):
            found = _first_non_number(item, f"{where}[{i}]")
            if found is not None:
                return found
        return None
    if isinstance(value, bool | np.bool_):
        return where, value
    if isinstance(value, int | float | np.integer | np.floating):
        return None
    if hasattr(value, "__array__") and not isinstance(value, str | bytes):
        # another array library's tensor: judged by the array it converts to
        return _first_non_number(np.asarray(value), where)
    return where, value


def numeric_array(value: object, name: str) -> np.ndarray:
    """``value`` as a float array, refusing what would only convert by accident: text, booleans,
    ``None`` or other objects anywhere in it (``ValueError`` naming ``name`` and the element's
    position) and ragged rows.  Shape and finiteness are the caller's (:func:`finite_array`)."""
    found = _first_non_number(value, "")
    if found is not None:
        where, item = found
        if where:
            raise ValueError(f"{name}{where} must be a number, got {_describe(item)}")
        raise ValueError(f"{name} must be numeric, got {_describe(item)}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:  # only numbers in it: the rows differ in length
        raise ValueError(f"{name} must be a regular array, its rows differ in length") from exc


def _shape_words(shape_tail: tuple[int, ...], ndim: tuple[int, ...] | None) -> str:
    """The accepted shapes in words: ``(..., 3)``, ``(N, 3)``, ``(3,) or (N, 3)``."""

    def one(rank: int | None) -> str:
        lead = ["..."] if rank is None else ["N", "M", "K"][: max(rank - len(shape_tail), 0)]
        dims = lead + [str(d) for d in shape_tail]
        return "(" + ", ".join(dims) + ("," if len(dims) == 1 else "") + ")"

    return " or ".join(one(rank) for rank in (ndim or (None,)))


def finite_array(
    value: object,
    name: str,
    shape_tail: tuple[int, ...] = (),
    *,
    ndim: int | tuple[int, ...] | None = None,
) -> np.ndarray:
    """``value`` as a finite float array whose trailing dimensions are ``shape_tail`` and, if
    ``ndim`` is given, whose number of dimensions is ``ndim`` (or one of them).

    Raises ``ValueError`` naming ``name`` when ``value`` is not numeric (:func:`numeric_array`:
    text, booleans and ``None`` are refused, not converted), has the wrong shape, or contains
    NaN or inf.
    """
    ranks = (ndim,) if isinstance(ndim, int) else ndim
    arr = numeric_array(value, name)
    n = len(shape_tail)
    if (
        arr.ndim < n
        or arr.shape[arr.ndim - n :] != shape_tail
        or (ranks is not None and arr.ndim not in ranks)
    ):
        raise ValueError(
            f"{name} must have shape {_shape_words(shape_tail, ranks)}, got {arr.shape}"
        )
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or inf")
    return arr
