"""Validation of numeric arguments at the edge of the pure numerical modules.

One function, so that every module refuses malformed arrays with the same words: the argument's
name, what was expected, what came.
"""

from __future__ import annotations

import numpy as np

__all__ = ["finite_array"]


def finite_array(value: object, name: str, shape_tail: tuple[int, ...] = ()) -> np.ndarray:
    """``value`` as a finite float array whose trailing dimensions are ``shape_tail``.

    Raises ``ValueError`` naming ``name`` when ``value`` is not numeric, has the wrong trailing
    shape, or contains NaN or inf.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {type(value).__name__}") from exc
    n = len(shape_tail)
    if arr.ndim < n or arr.shape[arr.ndim - n :] != shape_tail:
        want = "(..., " + ", ".join(map(str, shape_tail)) + ")"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or inf")
    return arr
