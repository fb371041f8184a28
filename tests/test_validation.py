"""One validation for numeric arguments: the same words from every module that takes arrays."""

from __future__ import annotations

import numpy as np
import pytest

from vrcatch_web import calibration, control, oracle
from vrcatch_web.validation import finite_array


@pytest.mark.parametrize(
    ("value", "tail", "ndim", "message"),
    [
        (np.ones((4, 2)), (3,), None, r"x must have shape \(\.\.\., 3\), got \(4, 2\)"),
        (np.ones((2, 4, 3)), (3,), 2, r"x must have shape \(N, 3\), got \(2, 4, 3\)"),
        (np.ones((2, 4, 3)), (3,), (1, 2), r"x must have shape \(3,\) or \(N, 3\)"),
        (np.ones((3, 2)), (), 1, r"x must have shape \(N,\), got \(3, 2\)"),
        ([1.0, np.nan, 2.0], (3,), 1, "x contains NaN or inf"),
        (["a", "b", "c"], (3,), None, "x must be numeric, got list"),
    ],
)
def test_finite_array_names_the_argument_and_the_shape(value, tail, ndim, message) -> None:
    with pytest.raises(ValueError, match=message):
        finite_array(value, "x", tail, ndim=ndim)


def test_finite_array_accepts_what_it_promises() -> None:
    assert finite_array([1, 2, 3], "x", (3,), ndim=(1, 2)).dtype == float
    assert finite_array(np.zeros((5, 3)), "x", (3,), ndim=2).shape == (5, 3)


def test_modules_refuse_bad_arrays_with_the_same_words() -> None:
    with pytest.raises(ValueError, match=r"tracker_points must have shape \(N, 3\)"):
        calibration.solve_calibration(np.ones((4, 2)), np.ones((4, 3)))
    with pytest.raises(ValueError, match="robot_points contains NaN or inf"):
        calibration.solve_calibration(np.ones((4, 3)), np.full((4, 3), np.inf))
    with pytest.raises(ValueError, match=r"velocity must have shape \(3,\) or \(N, 3\)"):
        oracle.oracle_catches(np.zeros(3), np.ones((2, 2, 3)))
    with pytest.raises(ValueError, match=r"velocity must have shape \(3,\), got \(2,\)"):
        control.ThrowCommand(velocity=[1.0, 2.0])
