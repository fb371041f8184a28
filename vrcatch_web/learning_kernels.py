"""Compiled back-propagation loops of the faithful training mode (numba).

Two kernels on the packed weights ``A = [W1 | b1]`` (hidden, in + 1) and ``B = [W2 | b2]``
(out, hidden + 1) of :class:`vrcatch_web.learning.Network`, updated in place:

* :func:`sgd_presentations`: per-pattern back-propagation, one gradient step on
  ``1/2 |s_k - y_k|^2`` per presentation, in the given order (the ``presentation`` and
  ``epoch`` NI units).  It is the compiled twin of :func:`vrcatch_web.learning._sgd_presentations`
  (the numpy reference, which the tests compare it with to 1e-12).
* :func:`batch_steps`: full-batch gradient descent on ``E = 1/2 sum_e |s_e - y_e|^2`` (the
  paper's sum over the learning set, not the mean; the ``batch`` NI unit).

Both stop early once ``E <= target`` (pass ``-inf`` for no target) and return how much they did.
The signatures are explicit, so the kernels are compiled (or loaded from numba's on-disk cache)
once, when this module is first imported; :mod:`vrcatch_web.learning` imports it lazily, in
faithful training only, so commands that never train do not load numba.  The 3-8-3 and 6-8-3
networks and the studies' wide 3-32-3 (``learners.WIDE_HIDDEN``) get loops specialised to their
sizes (constant trip counts, about 20 % faster, the same bits), and their full-batch loop holds
the input weights transposed so that it vectorises over the hidden units (the same bits again);
other sizes run the same code with run-time sizes.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["batch_steps", "sgd_presentations"]

_SGD_SIGNATURE = (
    "int64(float64[:, ::1], float64[:, ::1], float64[:, ::1], float64[:, ::1], int64[::1], "
    "float64, int64, float64)"
)
_BATCH_SIGNATURE = (
    "int64(float64[:, ::1], float64[:, ::1], float64[:, ::1], float64[:, ::1], int64, float64, "
    "float64)"
)


@njit(inline="always")
def _forward(a, b, xb, p, hb, y, n_in1, n_h, n_out):  # type: ignore[no-untyped-def]
    """Hidden activations into ``hb[:n_h]`` (``hb[n_h]`` stays 1) and outputs into ``y``."""
    for j in range(n_h):
        z = 0.0
        for i in range(n_in1):
            z += a[j, i] * xb[p, i]
        hb[j] = 1.0 / (1.0 + math.exp(-z))
    for o in range(n_out):
        z = 0.0
        for j in range(n_h + 1):
            z += b[o, j] * hb[j]
        y[o] = 1.0 / (1.0 + math.exp(-z))


@njit(inline="always")
def _deltas(b, s, p, hb, y, d1, d2, n_h, n_out):  # type: ignore[no-untyped-def]
    """Back-propagated errors of pattern ``p``; returns its ``1/2 |s_p - y_p|^2``."""
    half_sq = 0.0
    for o in range(n_out):
        r = y[o] - s[p, o]
        half_sq += 0.5 * r * r
        d2[o] = r * y[o] * (1.0 - y[o])
    for j in range(n_h):
        acc = 0.0
        for o in range(n_out):
            acc += d2[o] * b[o, j]
        d1[j] = acc * hb[j] * (1.0 - hb[j])
    return half_sq


@njit(inline="always")
def _error(a, b, xb, s, hb, y, n_in1, n_h, n_out):  # type: ignore[no-untyped-def]
    """E = 1/2 sum over all rows of |s - y|^2."""
    e = 0.0
    for p in range(xb.shape[0]):
        _forward(a, b, xb, p, hb, y, n_in1, n_h, n_out)
        for o in range(n_out):
            r = y[o] - s[p, o]
            e += 0.5 * r * r
    return e


@njit(inline="always")
def _sgd(a, b, xb, s, order, lr, epoch_len, target, n_in1, n_h, n_out):  # type: ignore[no-untyped-def]
    hb = np.ones(n_h + 1)
    y = np.empty(n_out)
    d1 = np.empty(n_h)
    d2 = np.empty(n_out)
    check = target > -np.inf and epoch_len > 0
    for k in range(order.shape[0]):
        p = order[k]
        _forward(a, b, xb, p, hb, y, n_in1, n_h, n_out)
        _deltas(b, s, p, hb, y, d1, d2, n_h, n_out)
        for o in range(n_out):
            g = lr * d2[o]
            for j in range(n_h + 1):
                b[o, j] -= g * hb[j]
        for j in range(n_h):
            g = lr * d1[j]
            for i in range(n_in1):
                a[j, i] -= g * xb[p, i]
        end_of_epoch = check and (k + 1) % epoch_len == 0
        if end_of_epoch and _error(a, b, xb, s, hb, y, n_in1, n_h, n_out) <= target:
            return k + 1
    return order.shape[0]


@njit(_SGD_SIGNATURE, cache=True)
def sgd_presentations(a, b, xb, s, order, lr, epoch_len, target):  # type: ignore[no-untyped-def]
    """Per-pattern updates for the rows ``order`` of ``xb`` (n, in + 1; a trailing column of
    ones) and ``s`` (n, out), in that order, at learning rate ``lr``.

    With a finite ``target``, E over all of ``xb`` is computed after every ``epoch_len``
    presentations and the loop stops once ``E <= target``.  Returns the presentations made.
    """
    n_h, n_in1 = a.shape
    n_out = b.shape[0]
    if n_h == 8 and n_out == 3 and n_in1 == 4:
        return _sgd(a, b, xb, s, order, lr, epoch_len, target, 4, 8, 3)
    if n_h == 8 and n_out == 3 and n_in1 == 7:
        return _sgd(a, b, xb, s, order, lr, epoch_len, target, 7, 8, 3)
    if n_h == 32 and n_out == 3 and n_in1 == 4:
        return _sgd(a, b, xb, s, order, lr, epoch_len, target, 4, 32, 3)
    return _sgd(a, b, xb, s, order, lr, epoch_len, target, n_in1, n_h, n_out)


@njit(inline="always")
def _batch(a, b, xb, s, steps, lr, target, n_in1, n_h, n_out):  # type: ignore[no-untyped-def]
    hb = np.ones(n_h + 1)
    y = np.empty(n_out)
    d1 = np.empty(n_h)
    d2 = np.empty(n_out)
    ga = np.empty((n_h, n_in1))
    gb = np.empty((n_out, n_h + 1))
    for step in range(steps):
        ga[:] = 0.0
        gb[:] = 0.0
        e = 0.0
        for p in range(xb.shape[0]):
            _forward(a, b, xb, p, hb, y, n_in1, n_h, n_out)
            e += _deltas(b, s, p, hb, y, d1, d2, n_h, n_out)
            for o in range(n_out):
                for j in range(n_h + 1):
                    gb[o, j] += d2[o] * hb[j]
            for j in range(n_h):
                for i in range(n_in1):
                    ga[j, i] += d1[j] * xb[p, i]
        if e <= target:
            return step
        for o in range(n_out):
            for j in range(n_h + 1):
                b[o, j] -= lr * gb[o, j]
        for j in range(n_h):
            for i in range(n_in1):
                a[j, i] -= lr * ga[j, i]
    return steps


@njit(inline="always")
def _batch_by_hidden(a, b, xb, s, steps, lr, target, n_in1, n_h, n_out):  # type: ignore[no-untyped-def]
    """:func:`_batch` with the input weights and their gradient held transposed, (in + 1,
    hidden), so the loops over the hidden units run over contiguous memory and the compiler
    vectorises them.  Every element gets the same operations in the same order as in
    :func:`_batch` (the same bits: ``tests/test_learning.py``); only the layout differs."""
    at = np.empty((n_in1, n_h))
    for j in range(n_h):
        for i in range(n_in1):
            at[i, j] = a[j, i]
    hb = np.ones(n_h + 1)
    z = np.empty(n_h)
    y = np.empty(n_out)
    d1 = np.empty(n_h)
    d2 = np.empty(n_out)
    gat = np.empty((n_in1, n_h))
    gb = np.empty((n_out, n_h + 1))
    done = steps
    for step in range(steps):
        gat[:] = 0.0
        gb[:] = 0.0
        e = 0.0
        for p in range(xb.shape[0]):
            z[:] = 0.0
            for i in range(n_in1):
                x = xb[p, i]
                for j in range(n_h):
                    z[j] += at[i, j] * x
            for j in range(n_h):
                hb[j] = 1.0 / (1.0 + math.exp(-z[j]))
            for o in range(n_out):
                zo = 0.0
                for j in range(n_h + 1):
                    zo += b[o, j] * hb[j]
                y[o] = 1.0 / (1.0 + math.exp(-zo))
            e += _deltas(b, s, p, hb, y, d1, d2, n_h, n_out)
            for o in range(n_out):
                g = d2[o]
                for j in range(n_h + 1):
                    gb[o, j] += g * hb[j]
            for i in range(n_in1):
                x = xb[p, i]
                for j in range(n_h):
                    gat[i, j] += d1[j] * x
        if e <= target:
            done = step
            break
        for o in range(n_out):
            for j in range(n_h + 1):
                b[o, j] -= lr * gb[o, j]
        for i in range(n_in1):
            for j in range(n_h):
                at[i, j] -= lr * gat[i, j]
    for j in range(n_h):
        for i in range(n_in1):
            a[j, i] = at[i, j]
    return done


# error_model "numpy": no zero-division check in the sigmoids' 1 / (1 + exp(-z)), whose
# denominator is at least 1 (a check that keeps the loops from being vectorised; no result
# changes)
@njit(_BATCH_SIGNATURE, cache=True, error_model="numpy")
def batch_steps(a, b, xb, s, steps, lr, target):  # type: ignore[no-untyped-def]
    """``steps`` full-batch gradient-descent steps on ``E = 1/2 sum |s - y|^2`` over all rows
    of ``xb`` (n, in + 1; a trailing column of ones) and ``s`` (n, out), at learning rate
    ``lr``.  E is evaluated before each step (it comes with the gradient): once
    ``E <= target`` the loop stops without stepping.  Returns the steps made."""
    n_h, n_in1 = a.shape
    n_out = b.shape[0]
    if n_h == 8 and n_out == 3 and n_in1 == 4:
        return _batch_by_hidden(a, b, xb, s, steps, lr, target, 4, 8, 3)
    if n_h == 8 and n_out == 3 and n_in1 == 7:
        return _batch_by_hidden(a, b, xb, s, steps, lr, target, 7, 8, 3)
    if n_h == 32 and n_out == 3 and n_in1 == 4:
        return _batch_by_hidden(a, b, xb, s, steps, lr, target, 4, 32, 3)
    return _batch(a, b, xb, s, steps, lr, target, n_in1, n_h, n_out)
