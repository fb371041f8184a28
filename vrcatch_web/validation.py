"""Validation of numeric arguments at the edge of the pure numerical modules.

One function for arrays and one for single numbers, so that every module refuses malformed
values with the same words: the argument's name, what was expected, what came.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["finite_array", "finite_number"]


def finite_number(value: Any, name: str) -> float:
    """``value`` as a float: a real number (not a bool, not text), finite; ``ValueError``
    naming ``name`` otherwise (what a JSON file or a client message holds, checked)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{name} must be a number, got {type(value).__name__}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return float(value)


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

    Raises ``ValueError`` naming ``name`` when ``value`` is not numeric, has the wrong shape, or
    contains NaN or inf.
    """
    ranks = (ndim,) if isinstance(ndim, int) else ndim
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {type(value).__name__}") from exc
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
