"""One validation for numeric arguments: the same words from every module that takes arrays."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vrcatch_web import calibration, control, oracle
from vrcatch_web.validation import finite_array, finite_number, whole_number


@pytest.mark.parametrize(
    ("value", "tail", "ndim", "message"),
    [
        (np.ones((4, 2)), (3,), None, r"x must have shape \(\.\.\., 3\), got \(4, 2\)"),
        (np.ones((2, 4, 3)), (3,), 2, r"x must have shape \(N, 3\), got \(2, 4, 3\)"),
        (np.ones((2, 4, 3)), (3,), (1, 2), r"x must have shape \(3,\) or \(N, 3\)"),
        (np.ones((3, 2)), (), 1, r"x must have shape \(N,\), got \(3, 2\)"),
        ([1.0, np.nan, 2.0], (3,), 1, "x contains NaN or inf"),
        (["a", "b", "c"], (3,), None, r"x\[0\] must be a number, got str 'a'"),
    ],
)
def test_finite_array_names_the_argument_and_the_shape(value, tail, ndim, message) -> None:
    with pytest.raises(ValueError, match=message):
        finite_array(value, "x", tail, ndim=ndim)


def test_finite_array_accepts_what_it_promises() -> None:
    assert finite_array([1, 2, 3], "x", (3,), ndim=(1, 2)).dtype == float
    assert finite_array(np.zeros((5, 3)), "x", (3,), ndim=2).shape == (5, 3)
    # numpy numbers, in lists or as arrays of any numeric type, are numbers
    assert finite_array([np.float32(1), np.int64(2), 3.0], "x", (3,)).tolist() == [1, 2, 3]
    assert finite_array([np.zeros(3), np.ones(3)], "x", (3,), ndim=2).shape == (2, 3)
    assert finite_array(np.arange(3, dtype=np.int8), "x", (3,)).dtype == float


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (["0.5", 0.0, 1.0], r"x\[0\] must be a number, got str '0.5'"),
        ([1.0, True, 2.0], r"x\[1\] must be a number, got bool True"),
        ([[1.0, 2.0, 3.0], [1.0, None, 3.0]], r"x\[1\]\[1\] must be a number, got NoneType"),
        (np.array([True, False, True]), r"x\[0\] must be a number, got bool"),
        ("1.5", r"x must be numeric, got str '1.5'"),
        (None, "x must be numeric, got NoneType"),
        ([[1.0, 2.0, 3.0], [1.0, 2.0]], "x must be a regular array, its rows differ in length"),
    ],
)
def test_finite_array_refuses_what_would_only_convert_by_accident(value, message) -> None:
    """Text, booleans and null (what a malformed JSON file holds) are refused, never
    converted, naming the element; ragged rows are named as such."""
    with pytest.raises(ValueError, match=message):
        finite_array(value, "x", (3,), ndim=(1, 2))


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (2.0, "n must be an integer, got float 2.0"),
        (True, "n must be an integer, got bool True"),
        ("2", "n must be an integer, got str '2'"),
        (-1, "n must be an integer >= 0, got -1"),
    ],
)
def test_whole_number_takes_integers_only(value, message) -> None:
    with pytest.raises(ValueError, match=message):
        whole_number(value, "n", minimum=0)
    assert whole_number(np.int64(3), "n", minimum=0) == 3


def test_finite_number_minimum() -> None:
    with pytest.raises(ValueError, match=r"e must be >= 0, got -3.0"):
        finite_number(-3.0, "e", minimum=0)
    assert finite_number(0, "e", minimum=0) == 0.0


def test_numpy_numbers_are_numbers_and_whole_floats_are_counts_where_asked() -> None:
    """``np.float32`` and ``np.int64`` were refused as "not a number" (the module says numpy
    numbers pass), so ``PatriotEmulator(rate=np.int64(60))`` failed."""
    assert finite_number(np.float32(0.5), "x") == 0.5 and finite_number(np.int64(60), "x") == 60
    with pytest.raises(ValueError, match="x must be a number, got bool"):
        finite_number(np.bool_(True), "x")
    assert whole_number(1000.0, "n", whole_floats=True) == 1000
    for bad in (2.5, math.inf, math.nan):
        with pytest.raises(ValueError, match="n must be a whole number"):
            whole_number(bad, "n", whole_floats=True)
    with pytest.raises(ValueError, match="n must be an integer, got bool"):
        whole_number(True, "n", whole_floats=True)


def test_modules_refuse_bad_arrays_with_the_same_words() -> None:
    with pytest.raises(ValueError, match=r"tracker_points must have shape \(N, 3\)"):
        calibration.solve_calibration(np.ones((4, 2)), np.ones((4, 3)))
    with pytest.raises(ValueError, match="robot_points contains NaN or inf"):
        calibration.solve_calibration(np.ones((4, 3)), np.full((4, 3), np.inf))
    with pytest.raises(ValueError, match=r"velocity must have shape \(3,\) or \(N, 3\)"):
        oracle.oracle_catches(np.zeros(3), np.ones((2, 2, 3)))
    with pytest.raises(ValueError, match=r"velocity must have shape \(3,\), got \(2,\)"):
        control.ThrowCommand(velocity=[1.0, 2.0])
