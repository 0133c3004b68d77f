"""The error-bound constants, recomputed here from an independently measured epsilon,
and the filters' validity checked where it is most fragile: right at the bound."""

from __future__ import annotations

import math
import sys
from fractions import Fraction

import pytest

from predicates import bounds as B


def test_epsilon_and_splitter_measured_independently():
    # half an ulp of 1.0, from the float type's own description
    eps = math.ulp(1.0) / 2
    assert eps == sys.float_info.epsilon / 2 == 2.0 ** -(sys.float_info.mant_dig)
    assert B.machine_epsilon() == (eps, 2.0 ** math.ceil(sys.float_info.mant_dig / 2) + 1.0)
    assert (B.EPSILON, B.SPLITTER) == (eps, 134217729.0)


# Shewchuk (1997), section 4 / predicates.c exactinit(): (a + b*eps) * eps**k
PAPER = {
    "RESULT_ERRBOUND": (3, 8, 1), "ORIENT2D_A": (3, 16, 1), "ORIENT2D_B": (2, 12, 1),
    "ORIENT2D_C": (9, 64, 2), "ORIENT3D_A": (7, 56, 1), "ORIENT3D_B": (3, 28, 1),
    "ORIENT3D_C": (26, 288, 2), "INCIRCLE_A": (10, 96, 1), "INCIRCLE_B": (4, 48, 1),
    "INCIRCLE_C": (44, 576, 2), "INSPHERE_A": (16, 224, 1), "INSPHERE_B": (5, 72, 1),
    "INSPHERE_C": (71, 1408, 2),
}


@pytest.mark.parametrize("name", sorted(PAPER))
def test_error_bounds_match_the_paper(name):
    a, b, k = PAPER[name]
    eps = Fraction(1, 2 ** 53)
    exact = (a + b * eps) * eps ** k
    value = getattr(B, name)
    # the float constant is the paper's expression evaluated in doubles: within one
    # rounding per operation, and never below the exact bound by more than that
    assert abs(Fraction(value) - exact) <= exact * 4 * eps
    assert value == (a + b * B.EPSILON) * B.EPSILON ** k


def test_stage_ranges_follow_from_the_degree():
    for (low, high), degree in ((B.ORIENT2D_RANGE, 2), (B.ORIENT3D_RANGE, 3),
                                (B.INCIRCLE_RANGE, 4), (B.INSPHERE_RANGE, 5)):
        # products of `degree` multiples of the smallest ulp stay normal with room
        assert degree * (low - 52) >= -900 > -1022 + 53
        # products of `degree` differences stay finite with room for the splitter
        assert degree * (high + 4) + 64 <= 1000 < 1023


def test_underflow_guard_covers_the_worst_absolute_error():
    eta = 2.0 ** -1075          # half the smallest subnormal: largest underflow rounding error
    assert B.UNDERFLOW_GUARD >= 16 * eta
    assert B.UNDERFLOW_GUARD > 0.0 and B.UNDERFLOW_GUARD * 2.0 ** 1000 < 1e-9


def test_filter_never_accepts_a_wrong_sign_near_its_bound():
    """Inputs whose float determinant sits just above the A bound: every sign the
    filter accepts must be the exact one (a too-small constant would fail here)."""
    import random
    import predicates as P
    rng = random.Random(3)
    accepted = 0
    for _ in range(4000):
        ax, ay = rng.uniform(-1, 1), rng.uniform(-1, 1)
        bx, by = rng.uniform(-1, 1), rng.uniform(-1, 1)
        t = rng.uniform(-1, 2)
        cx = ax + t * (bx - ax) + rng.choice([-1, 1]) * rng.uniform(0, 1) * 2.0 ** -rng.randint(40, 52)
        cy = ay + t * (by - ay)
        value, stage = P.orient2d_stage(ax, ay, bx, by, cx, cy)
        if stage == "A":
            accepted += 1
            assert (value > 0) - (value < 0) == P.exact.orient2d(ax, ay, bx, by, cx, cy)
    assert accepted > 100


from hypothesis import given, settings, strategies as st  # noqa: E402

from strategies_predicates import doubles_in  # noqa: E402

coords = doubles_in(-150, 150)


@settings(max_examples=400, deadline=None)
@given(st.lists(coords, min_size=6, max_size=6))
def test_orient2d_square_test_implies_the_papers_test(args):
    """det**2 > ORIENT2D_A_SQUARED_4 * (l**2 + r**2) must imply |det| > ORIENT2D_A * (|l| + |r|),
    the paper's stage-A condition, on the computed floats."""
    ax, ay, bx, by, cx, cy = args
    left = (ax - cx) * (by - cy)
    right = (ay - cy) * (bx - cx)
    det = left - right
    if det * det > B.ORIENT2D_A_SQUARED_4 * (left * left + right * right):
        assert abs(det) > B.ORIENT2D_A * (abs(left) + abs(right))


@settings(max_examples=400, deadline=None)
@given(st.lists(coords, min_size=8, max_size=8))
def test_incircle_lift_bound_is_never_below_the_papers(args):
    """INCIRCLE_A_LIFTS * (sum of lift products) >= INCIRCLE_A * permanent, on the computed floats."""
    ax, ay, bx, by, cx, cy, dx, dy = args
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    alift, blift, clift = adx * adx + ady * ady, bdx * bdx + bdy * bdy, cdx * cdx + cdy * cdy
    permanent = ((abs(bdx * cdy) + abs(cdx * bdy)) * alift + (abs(cdx * ady) + abs(adx * cdy)) * blift
                 + (abs(adx * bdy) + abs(bdx * ady)) * clift)
    lifts = alift * blift + blift * clift + clift * alift
    assert B.INCIRCLE_A_LIFTS * lifts >= B.INCIRCLE_A * permanent


def test_derived_filter_constants():
    eps = B.EPSILON
    assert B.ORIENT2D_A_SQUARED_4 == 4.0 * B.ORIENT2D_A * B.ORIENT2D_A * (1.0 + 8.0 * eps)
    assert B.INCIRCLE_A_LIFTS == B.INCIRCLE_A * (1.0 + 16.0 * eps)
