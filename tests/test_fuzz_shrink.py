"""fuzz.shrink: results still fail, are 1-minimal when the budget allows, and round exactly."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzz.shrink import ShrinkStats, round_to_bits, shrink_points


def _oracle_round(x: float, bits: int) -> float:
    """Round x to `bits` significant bits, ties to even, with Fractions."""
    if x == 0:
        return x
    q = Fraction(x)
    e = math.frexp(x)[1]
    scale = Fraction(2) ** (bits - e)
    scaled = q * scale
    floor = scaled.numerator // scaled.denominator
    rest = scaled - floor
    r = floor + (1 if rest > Fraction(1, 2) or (rest == Fraction(1, 2) and floor % 2) else 0)
    return float(Fraction(r) / scale)


@settings(max_examples=300, deadline=None, database=None)
@given(st.floats(allow_nan=False, allow_infinity=False, width=64).filter(lambda x: abs(x) < 1e300),
       st.integers(1, 53))
def test_round_to_bits_matches_fraction_oracle(x, bits):
    r = round_to_bits(x, bits)
    assert r == _oracle_round(x, bits)
    if r != 0:
        numerator = abs(Fraction(r).numerator)
        odd = numerator // (numerator & -numerator)
        assert odd.bit_length() <= bits


def test_deletes_down_to_a_one_minimal_set():
    rng = np.random.default_rng(0)
    pts = rng.random((60, 2))
    pts[17] = [5.0, 5.0]
    pts[41] = [-3.0, 2.5]

    def fails(p):  # "fails" while both special points are present
        rows = {tuple(r) for r in p.tolist()}
        return (5.0, 5.0) in rows and (-3.0, 2.5) in rows

    stats = ShrinkStats()
    small = shrink_points(pts, fails, stats=stats)
    assert not stats.exhausted
    assert sorted(map(tuple, small.tolist())) == [(-3.0, 2.5), (5.0, 5.0)]


def test_simplifies_coordinates_while_failure_holds():
    pts = np.array([[0.1234567, 7.654321], [3.3333333, 0.7071067811865476], [2.0, 9.1]])

    def fails(p):  # needs 3 points, and the first point's x strictly between 0.1 and 0.2
        return len(p) == 3 and 0.1 < p[0, 0] < 0.2

    small = shrink_points(pts, fails)
    assert fails(small)
    # Everything unconstrained became 0; x0 kept only the few bits it needs.
    assert small[1:].tolist() == [[0.0, 0.0], [0.0, 0.0]] and small[0, 1] == 0.0
    x = small[0, 0]
    assert 0.1 < x < 0.2 and Fraction(x).numerator.bit_length() <= 4


def test_budget_and_unfailing_input():
    calls = []

    def fails(p):
        calls.append(len(p))
        return True

    stats = ShrinkStats()
    shrink_points(np.random.default_rng(1).random((40, 2)), fails, max_evaluations=7, stats=stats)
    assert stats.exhausted and stats.evaluations == 7 == len(calls)
    original = np.array([[1.5, 2.5], [3.5, 4.5]])
    same = shrink_points(original, lambda p: p.tobytes() == original.tobytes())
    assert same.tobytes() == original.tobytes()


def test_min_points_and_bad_input():
    small = shrink_points(np.random.default_rng(2).random((10, 2)), lambda p: True, min_points=3)
    assert len(small) == 3
    with pytest.raises(ValueError, match="finite"):
        shrink_points([[0.0, np.inf]], lambda p: True)
