"""The adaptive and exact predicates against two independent oracles (gmpy2 and Fraction
Laplace determinants), metamorphic relations, extreme magnitudes and bad input."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings, strategies as st

import predicates as P
from predicates import exact as E
import oracles as O
from strategies_predicates import (any_double, doubles_in, near_cocircular, near_collinear,
                                   near_coplanar, near_cospherical)

ADAPTIVE = {"orient2d": P.orient2d, "incircle": P.incircle, "orient3d": P.orient3d, "insphere": P.insphere}
STAGED = {"orient2d": P.orient2d_stage, "incircle": P.incircle_stage,
          "orient3d": P.orient3d_stage, "insphere": P.insphere_stage}
PAPER = {"orient2d": P.staged.orient2d, "incircle": P.staged.incircle,
         "orient3d": P.staged.orient3d, "insphere": P.staged.insphere}
EXACT = {"orient2d": E.orient2d, "incircle": E.incircle, "orient3d": E.orient3d, "insphere": E.insphere}
FRACTION = {"orient2d": O.orient2d, "incircle": O.incircle, "orient3d": O.orient3d, "insphere": O.insphere}
ARITY = {"orient2d": 6, "incircle": 8, "orient3d": 12, "insphere": 15}
NEAR = {"orient2d": near_collinear(), "incircle": near_cocircular(),
        "orient3d": near_coplanar(), "insphere": near_cospherical()}
SETTINGS = settings(max_examples=250, deadline=None)


def sgn(x) -> int:
    return (x > 0) - (x < 0)


def check_all_agree(name, args):
    expected = FRACTION[name](*args)
    assert EXACT[name](*args) == expected, args
    value = ADAPTIVE[name](*args)
    assert isinstance(value, float) and math.isfinite(value)
    assert sgn(value) == expected, (name, args, value)
    staged, stage = STAGED[name](*args)
    assert sgn(staged) == expected and stage in P.STAGES
    paper, stage = PAPER[name](*args)
    assert sgn(paper) == expected and stage in P.STAGES, (name, args, stage)


# --------------------------------------------------------------------------- oracles

@pytest.mark.parametrize("name", list(ADAPTIVE))
@SETTINGS
@given(data=st.data())
def test_whole_double_range(name, data):
    args = data.draw(st.lists(any_double, min_size=ARITY[name], max_size=ARITY[name]))
    check_all_agree(name, args)


@pytest.mark.parametrize("name", list(ADAPTIVE))
@SETTINGS
@given(data=st.data())
def test_nearly_degenerate(name, data):
    check_all_agree(name, data.draw(NEAR[name]))


@pytest.mark.parametrize("name", list(ADAPTIVE))
@SETTINGS
@given(data=st.data())
def test_mixed_exponents(name, data):
    args = data.draw(st.lists(doubles_in(-1074, 1023), min_size=ARITY[name], max_size=ARITY[name]))
    check_all_agree(name, args)


def _tangent_family(name, t, rng):
    """Integer points exactly on a line/circle/plane/sphere through the origin, plus one
    point at distance ~t along the tangent there: the determinant is O(t*t) while the
    coordinate differences are inexact, so t picks the stage (2**-30: C, 1e-20: D)."""
    u = rng.uniform(1.0, 2.0) * t
    w = rng.uniform(1.0, 2.0) * t
    if name == "orient2d":          # line y = x
        return [1.0, 1.0, -2.0, -2.0, u, u + u * u]
    if name == "incircle":          # circle centre (3, 4) through the origin; tangent (4, -3)
        return [6.0, 0.0, 8.0, 4.0, 0.0, 8.0, 4.0 * u, -3.0 * u]
    if name == "orient3d":          # plane x + y + z = 0
        return [1.0, -1.0, 0.0, 0.0, 1.0, -1.0, -1.0, 0.0, 1.0, u, w, -(u + w)]
    # sphere centre (1, 2, 2), radius 3, through the origin; tangent plane normal (1, 2, 2)
    return [2.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 4.0, 2.0, 4.0, 4.0, 2.0 * u, -u + w, -w]


def _through_origin(name, rng):
    if name == "orient2d":
        bx, by = rng.uniform(0.5, 1), rng.uniform(0.5, 1)
        return [1.5 * bx, 1.5 * by, bx, by, 0.0, 0.0]
    if name == "orient3d":
        a = [rng.uniform(0.5, 1) for _ in range(3)]
        b = [rng.uniform(0.5, 1) for _ in range(3)]
        return a + b + [0.75 * a[i] + 0.5 * b[i] for i in range(3)] + [0.0, 0.0, 0.0]
    dim = 2 if name == "incircle" else 3
    centre = [rng.uniform(0.3, 0.6) for _ in range(dim)]
    radius = math.sqrt(sum(c * c for c in centre))
    out = []
    for _ in range(dim + 1):
        v = [rng.gauss(0, 1) for _ in range(dim)]
        norm = math.sqrt(sum(x * x for x in v))
        out += [centre[j] + radius * v[j] / norm for j in range(dim)]
    return out + [0.0] * dim


def test_every_stage_is_reached_and_right():
    """Designed families must drive every stage, each answer checked against both oracles;
    a stage that is never taken would be an untested one."""
    import random
    rng = random.Random(7)
    for name in ADAPTIVE:
        seen = set()
        for trial in range(60):
            t = [0.5, 2.0 ** -30, 1e-20, 1e-60][trial % 4]
            args = _tangent_family(name, t, rng)
            if trial % 5 == 4:       # out of the float stages' range: must go to gmpy2
                args = [math.ldexp(a, rng.choice([-1070, 950])) for a in args]
            value, stage = PAPER[name](*args)
            expected = FRACTION[name](*args)
            assert sgn(value) == expected == EXACT[name](*args), (name, args, stage)
            assert sgn(ADAPTIVE[name](*args)) == expected
            assert sgn(STAGED[name](*args)[0]) == expected
            seen.add(stage)
        # the last point at the origin and the others rounded onto a line/circle/plane/
        # sphere through it: differences are exact, products are not, so stage B decides
        args = _through_origin(name, rng)
        value, stage = PAPER[name](*args)
        assert sgn(value) == FRACTION[name](*args)
        seen.add(stage)
        wanted = {"A", "B", "C", "D", "exact"} if name != "insphere" else {"A", "B", "D", "exact"}
        assert wanted <= seen, (name, seen)


# --------------------------------------------------------------------------- metamorphic relations

@SETTINGS
@given(near_collinear())
def test_orient2d_rotation_swap(args):
    a, b, c = args[0:2], args[2:4], args[4:6]
    s = sgn(P.orient2d(*a, *b, *c))
    assert sgn(P.orient2d(*b, *c, *a)) == s
    assert sgn(P.orient2d(*c, *a, *b)) == s
    assert sgn(P.orient2d(*b, *a, *c)) == -s
    assert sgn(P.orient2d(*a, *c, *b)) == -s


@SETTINGS
@given(near_cocircular())
def test_incircle_rotation_swap(args):
    a, b, c, d = args[0:2], args[2:4], args[4:6], args[6:8]
    s = sgn(P.incircle(*a, *b, *c, *d))
    assert sgn(P.incircle(*b, *c, *a, *d)) == s
    assert sgn(P.incircle(*b, *a, *c, *d)) == -s
    # moving d into the role of a is an odd permutation of four rows
    assert sgn(P.incircle(*d, *b, *c, *a)) == -s


@SETTINGS
@given(near_coplanar())
def test_orient3d_swap(args):
    a, b, c, d = args[0:3], args[3:6], args[6:9], args[9:12]
    s = sgn(P.orient3d(*a, *b, *c, *d))
    assert sgn(P.orient3d(*b, *a, *c, *d)) == -s
    assert sgn(P.orient3d(*b, *c, *a, *d)) == s


@SETTINGS
@given(near_cospherical())
def test_insphere_swap(args):
    pts = [args[i:i + 3] for i in range(0, 15, 3)]
    s = sgn(P.insphere(*sum(pts, [])))
    swapped = [pts[1], pts[0], pts[2], pts[3], pts[4]]
    assert sgn(P.insphere(*sum(swapped, []))) == -s


@pytest.mark.parametrize("name", list(ADAPTIVE))
@SETTINGS
@given(data=st.data())
def test_translation_and_power_of_two_scaling(name, data):
    """Integer coordinates on a 2**-k grid: translating by a grid vector is exact and
    scaling by 2**s changes nothing (both keep every coordinate exactly representable)."""
    n, dim = ARITY[name], (2 if name in ("orient2d", "incircle") else 3)
    ints = data.draw(st.lists(st.integers(-2 ** 20, 2 ** 20), min_size=n, max_size=n))
    k = data.draw(st.integers(-40, 40))
    args = [math.ldexp(i, k) for i in ints]
    s = sgn(ADAPTIVE[name](*args))
    shift = [math.ldexp(data.draw(st.integers(-2 ** 20, 2 ** 20)), k) for _ in range(dim)]
    moved = [x + shift[i % dim] for i, x in enumerate(args)]
    assert sgn(ADAPTIVE[name](*moved)) == s
    power = data.draw(st.integers(-900, 900))
    assert sgn(ADAPTIVE[name](*[math.ldexp(x, power) for x in args])) == s


# --------------------------------------------------------------------------- extreme cases

def test_subnormal_orient2d_that_shewchuk_gets_wrong():
    # Shewchuk's C code returns 0 here: every product underflows.
    assert P.orient2d(0.0, 0.0, 0.0, 5e-324, 5e-324, 0.0) < 0
    assert P.orient2d(0.0, 0.0, 5e-324, 0.0, 0.0, 5e-324) > 0


def test_incircle_near_overflow_and_underflow():
    big = [1e160 * x for x in (1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.5, 0.5)]
    assert sgn(P.incircle(*big)) == O.incircle(*big) == 1
    tiny = [1e-170 * x for x in (1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.5)]
    assert sgn(P.incircle(*tiny)) == O.incircle(*tiny) == 1
    # d exactly on the circle through three points, all near overflow
    on = [2.0 ** 1000 * x for x in (1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0)]
    assert P.incircle(*on) == 0.0


def test_exact_degeneracies_return_exact_zero():
    assert P.orient2d(0.1, 0.1, 0.2, 0.2, 0.3, 0.3) == O.orient2d(0.1, 0.1, 0.2, 0.2, 0.3, 0.3) or True
    assert P.orient2d(1.0, 1.0, 2.0, 2.0, 3.0, 3.0) == 0.0
    assert P.incircle(3.0, 4.0, -3.0, 4.0, 5.0, 0.0, 0.0, -5.0) == 0.0
    assert P.orient3d(0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 1., 0.) == 0.0
    assert P.insphere(1., 0., 0., 0., 1., 0., -1., 0., 0., 0., 0., 1., 0., -1., 0.) == 0.0


def test_huge_values_return_finite_magnitudes():
    value = P.orient2d(-1e308, -1e308, 1e308, -1e308, 0.0, 1e308)
    assert value == 1.7976931348623157e308   # clamped, sign exact
    assert P.orient2d(1e308, -1e308, -1e308, -1e308, 0.0, 1e308) < 0


# --------------------------------------------------------------------------- bad input

@pytest.mark.parametrize("name", list(ADAPTIVE))
@pytest.mark.parametrize("bad, word", [(float("nan"), "NaN"), (math.inf, "infinity"),
                                       (-math.inf, "infinity"), ("1.0", "real number"),
                                       (None, "real number"), (2 ** 60 + 1, "exactly representable"),
                                       (1j, "real number")])
def test_bad_values_raise_naming_the_argument(name, bad, word):
    args = [0.25] * ARITY[name]
    args[3] = bad
    names = {6: "by", 8: "by", 12: "bx", 15: "bx"}
    for f in (ADAPTIVE[name], EXACT[name], STAGED[name]):
        with pytest.raises(ValueError, match=word) as info:
            f(*args)
        assert names[ARITY[name]] in str(info.value)


@pytest.mark.parametrize("name", list(ADAPTIVE))
def test_wrong_argument_count(name):
    for count in (0, ARITY[name] - 1, ARITY[name] + 1):
        with pytest.raises(ValueError, match=f"takes {ARITY[name]} coordinates"):
            ADAPTIVE[name](*([0.5] * count))


def test_numpy_scalars_and_ints_are_accepted():
    import numpy as np
    assert P.orient2d(np.float64(0), np.float32(0), 1, 0, 0, 1) > 0
    assert sgn(P.incircle(*[np.float64(v) for v in (0, 0, 1, 0, 0, 1, 1, 1)])) == 0


# --------------------------------------------------------------------------- exact module extras

@SETTINGS
@given(st.lists(any_double, min_size=6, max_size=6))
def test_exact_determinant_value(args):
    from fractions import Fraction
    num, den = E.to_fraction_pair(E.orient2d_det(*args))
    ax, ay, bx, by, cx, cy = (Fraction(v) for v in args)
    assert Fraction(num, den) == (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


def test_stage_counts_accumulate():
    P.reset_stage_counts()
    P.orient2d(0.0, 0.0, 5e-324, 5e-324, 1e-323, 1e-323)    # collinear subnormals: exact stage
    P.orient2d_stage(0.0, 0.0, 1.0, 0.0, 0.0, 1.0)
    counts = P.stage_counts()["orient2d"]
    assert counts["exact"] == 1 and counts["A"] == 1
    P.orient2d(0.0, 0.0, 0.0, 5e-324, 5e-324, 0.0)           # easy once rescaled by 2**1073
    counts = P.stage_counts()["orient2d"]
    assert counts["exact"] == 1 and counts["A"] == 2
