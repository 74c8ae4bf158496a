"""Brent's bracketed root (roots.py): the steady speed's root finder."""

import math

import pytest

from crackscope.roots import bracketed_root

CASES = [  # f, bracket, root
    (lambda x: x**3 - 2 * x - 5, (2.0, 3.0), 2.0945514815423265),
    (lambda x: math.exp(x) - 10, (0.0, 5.0), math.log(10)),
    (lambda x: math.cos(x) - x, (0.0, 1.0), 0.7390851332151607),
    (lambda x: math.atan(x - 1), (-10.0, 30.0), 1.0),
    (lambda x: (x - 1e-3) ** 3, (-1.0, 1.0), 1e-3),   # a triple root: bisection's pace
]


@pytest.mark.parametrize("f, bracket, root", CASES)
def test_the_root_is_found_to_the_tolerance(f, bracket, root):
    x = bracketed_root(f, *bracket, rtol=1e-12, xtol=1e-14)
    assert abs(x - root) <= 1e-14 + 1e-12 * abs(root)


def test_a_smooth_root_takes_few_evaluations():
    calls = []
    bracketed_root(lambda x: calls.append(x) or math.exp(x) - 10, 0.0, 5.0, rtol=1e-10)
    assert len(calls) <= 12


def test_an_end_that_is_a_root_is_returned_and_no_bracket_is_refused():
    assert bracketed_root(lambda x: x - 2.0, 2.0, 3.0) == 2.0
    with pytest.raises(ValueError, match="bracket"):
        bracketed_root(lambda x: x * x + 1.0, -1.0, 1.0)
