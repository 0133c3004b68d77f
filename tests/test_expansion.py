"""Property tests: every error-free transformation and expansion operation keeps the exact
rational value and the nonoverlapping, increasing-magnitude invariant."""

from __future__ import annotations

import math
from fractions import Fraction

from hypothesis import given, settings, strategies as st

from predicates import expansion as X
from strategies_predicates import doubles_in

# Expansion arithmetic is exact while nothing overflows or underflows: these
# exponents keep products of up to four components inside the normal range.
safe = doubles_in(-200, 200)
SETTINGS = settings(max_examples=300, deadline=None)


def value(components) -> Fraction:
    return sum((Fraction(c) for c in components), Fraction(0))


def lowest_bit(x: float) -> int:
    n, d = x.as_integer_ratio()
    n = abs(n)
    return (n & -n).bit_length() - 1 - (d.bit_length() - 1)


def highest_bit(x: float) -> int:
    return math.frexp(x)[1] - 1


def assert_nonoverlapping_increasing(components):
    nonzero = [c for c in components if c]
    for small, big in zip(nonzero, nonzero[1:]):
        assert abs(small) < abs(big), components
        assert highest_bit(small) < lowest_bit(big), components


@st.composite
def expansions(draw, max_len=6):
    """Expansions built by growing a random sum of doubles (zeros kept)."""
    e = []
    for x in draw(st.lists(safe, min_size=1, max_size=max_len)):
        e = X.grow_expansion(e, x)
    return e


def test_nonoverlap_checker_can_fail():
    # 3 = 0b11 and 1: overlapping bits, must be rejected by the checker itself
    try:
        assert_nonoverlapping_increasing([1.0, 3.0])
    except AssertionError:
        return
    raise AssertionError("checker accepted an overlapping expansion")


@SETTINGS
@given(safe, safe)
def test_two_sum_and_two_diff_are_error_free(a, b):
    x, y = X.two_sum(a, b)
    assert x == a + b and Fraction(x) + Fraction(y) == Fraction(a) + Fraction(b)
    assert_nonoverlapping_increasing([y, x])
    x, y = X.two_diff(a, b)
    assert x == a - b and Fraction(x) + Fraction(y) == Fraction(a) - Fraction(b)
    assert_nonoverlapping_increasing([y, x])


@SETTINGS
@given(safe, safe)
def test_fast_two_sum_with_its_precondition(a, b):
    if abs(a) < abs(b):
        a, b = b, a
    x, y = X.fast_two_sum(a, b)
    assert x == a + b and Fraction(x) + Fraction(y) == Fraction(a) + Fraction(b)
    assert_nonoverlapping_increasing([y, x])


@SETTINGS
@given(safe)
def test_split_halves_fit_in_26_bits(a):
    hi, lo = X.split(a)
    assert Fraction(hi) + Fraction(lo) == Fraction(a)
    for part in (hi, lo):
        if part:
            n, _ = part.as_integer_ratio()
            n = abs(n)
            assert (n // (n & -n)).bit_length() <= 26


@SETTINGS
@given(safe, safe)
def test_two_product_and_square_are_error_free(a, b):
    x, y = X.two_product(a, b)
    assert x == a * b and Fraction(x) + Fraction(y) == Fraction(a) * Fraction(b)
    assert_nonoverlapping_increasing([y, x])
    x, y = X.two_square(a)
    assert x == a * a and Fraction(x) + Fraction(y) == Fraction(a) ** 2


@SETTINGS
@given(safe, safe, safe, safe)
def test_two_two_diff(a, b, c, d):
    a1, a0 = X.two_product(a, b)
    b1, b0 = X.two_product(c, d)
    e = X.two_two_diff(a1, a0, b1, b0)
    assert value(e) == Fraction(a) * Fraction(b) - Fraction(c) * Fraction(d)
    assert_nonoverlapping_increasing(e)


@SETTINGS
@given(expansions(), safe)
def test_grow_expansion(e, b):
    assert_nonoverlapping_increasing(e)
    h = X.grow_expansion(e, b)
    assert len(h) == len(e) + 1
    assert value(h) == value(e) + Fraction(b)
    assert_nonoverlapping_increasing(h)


@SETTINGS
@given(expansions(), expansions())
def test_expansion_sum_and_diff(e, f):
    h = X.expansion_sum(e, f)
    assert value(h) == value(e) + value(f)
    assert_nonoverlapping_increasing(h)
    assert all(h) or h == [0.0]             # zeros eliminated
    g = X.expansion_diff(e, f)
    assert value(g) == value(e) - value(f)
    assert_nonoverlapping_increasing(g)


@SETTINGS
@given(expansions(max_len=4), safe)
def test_scale_expansion(e, b):
    h = X.scale_expansion(e, b)
    assert value(h) == value(e) * Fraction(b)
    assert_nonoverlapping_increasing(h)
    assert len(h) <= 2 * len(e)


@SETTINGS
@given(expansions(max_len=3), expansions(max_len=3))
def test_expansion_product(e, f):
    h = X.expansion_product(e, f)
    assert value(h) == value(e) * value(f)
    assert_nonoverlapping_increasing(h)


@SETTINGS
@given(expansions())
def test_compress_estimate_and_sign(e):
    h = X.compress(e)
    exact = value(e)
    assert value(h) == exact
    assert_nonoverlapping_increasing(h)
    assert len([c for c in h if c]) <= max(1, len([c for c in e if c]))
    # the largest component of a compressed expansion approximates the value to within one ulp
    if exact:
        assert abs(Fraction(h[-1]) - exact) <= Fraction(math.ulp(h[-1]))
    assert X.sign(e) == (exact > 0) - (exact < 0)
    assert abs(Fraction(X.estimate(e)) - exact) <= abs(exact) * Fraction(len(e), 2 ** 52) + Fraction(0)


@SETTINGS
@given(expansions(max_len=3), expansions(max_len=3), safe)
def test_expansion_number_type(e, f, b):
    E, F = X.Expansion(e), X.Expansion(f)
    assert value((E * F - F * b + (-E)).components) == value(e) * value(f) - value(f) * Fraction(b) - value(e)
    assert (E - E).sign() == 0
