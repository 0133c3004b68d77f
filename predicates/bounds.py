"""Every floating-point constant the predicates rely on, derived in one place.

The derivation follows Shewchuk (1997), "Adaptive Precision Floating-Point
Arithmetic and Fast Robust Geometric Predicates": ``EPSILON`` is half a unit in
the last place of 1.0 (the largest relative rounding error of one IEEE-754
double operation under round-to-nearest) and ``SPLITTER`` is the constant that
cuts a 53-bit significand into two halves of at most 26 bits each.  The error
bounds below are the paper's, written as polynomials in ``EPSILON``; the test
suite recomputes ``EPSILON`` from scratch and checks every constant.

The A bounds guard the float filter, the B and C bounds the tail-corrected
stages, ``RESULT_ERRBOUND`` the final rounding of stage C.
"""

from __future__ import annotations


def machine_epsilon() -> tuple[float, float]:
    """Return ``(epsilon, splitter)`` measured on this machine's float type.

    ``epsilon`` is the largest power of two whose addition to 1.0 leaves 1.0
    unchanged when halved again, i.e. 2**-53 for IEEE doubles; ``splitter`` is
    ``2**ceil(p/2) + 1`` for the significand length ``p`` found on the way.
    """
    half = 0.5
    epsilon = 1.0
    splitter = 1.0
    check = 1.0
    every_other = True
    # Halve until 1 + epsilon rounds to 1; splitter doubles every other step.
    while True:
        last = check
        epsilon *= half
        if every_other:
            splitter *= 2.0
        every_other = not every_other
        check = 1.0 + epsilon
        if check == 1.0 or check == last:
            break
    return epsilon, splitter + 1.0


EPSILON, SPLITTER = machine_epsilon()
_E = EPSILON

RESULT_ERRBOUND = (3.0 + 8.0 * _E) * _E

ORIENT2D_A = (3.0 + 16.0 * _E) * _E
ORIENT2D_B = (2.0 + 12.0 * _E) * _E
ORIENT2D_C = (9.0 + 64.0 * _E) * _E * _E

# The scalar orient2d filter compares squares instead of absolute values (no
# abs() calls on the hottest path): det**2 > ORIENT2D_A_SQUARED_4 * (l**2 + r**2)
# implies |det| > sqrt(2) * ORIENT2D_A * (|l| + |r|), since (|l| + |r|)**2 <=
# 2 * (l**2 + r**2); the (1 + 8 eps) factor absorbs the four roundings of the
# test itself.  Accepting needs fl(det**2) > 0, i.e. |det| >= 2**-538, where the
# sqrt(2) - 1 slack exceeds any underflow error, so no separate guard is needed.
ORIENT2D_A_SQUARED_4 = 4.0 * ORIENT2D_A * ORIENT2D_A * (1.0 + 8.0 * _E)

# The incircle filters bound the permanent without abs(): by AM-GM,
# |bdx*cdy| + |cdx*bdy| <= (blift + clift) / 2 and likewise for the other two
# minors, so the permanent is at most alift*blift + blift*clift + clift*alift.
# The (1 + 16 eps) factor covers the roundings of the lifts and of that sum,
# which the paper's constant budgets for the permanent it computes instead.
INCIRCLE_A_LIFTS = (10.0 + 96.0 * _E) * _E * (1.0 + 16.0 * _E)

ORIENT3D_A = (7.0 + 56.0 * _E) * _E
ORIENT3D_B = (3.0 + 28.0 * _E) * _E
ORIENT3D_C = (26.0 + 288.0 * _E) * _E * _E

INCIRCLE_A = (10.0 + 96.0 * _E) * _E
INCIRCLE_B = (4.0 + 48.0 * _E) * _E
INCIRCLE_C = (44.0 + 576.0 * _E) * _E * _E

INSPHERE_A = (16.0 + 224.0 * _E) * _E
INSPHERE_B = (5.0 + 72.0 * _E) * _E
INSPHERE_C = (71.0 + 1408.0 * _E) * _E * _E

# --- Range guards -----------------------------------------------------------
# Shewchuk's analysis assumes no operation overflows or underflows.  Overflow
# anywhere in the float filter produces inf or NaN in its error bound, and every
# comparison against those is False, so the filter then defers on its own.
# Underflow is silent: a product below 2**-1022 carries an absolute error of up
# to 2**-1075 instead of a relative one.  The filters therefore add
# UNDERFLOW_GUARD times the sum of the cofactors of every product, a bound on
# the absolute error that underflow can introduce (16x the worst case, so that
# the rounding of the guard itself needs no separate argument).
UNDERFLOW_GUARD = 2.0 ** -1070

# The adaptive stages B, C and D stay exact while every intermediate value is
# either zero or between 2**-900 and 2**1000.  Every input is an integer multiple
# of u = ulp(smallest nonzero |input|) >= 2**(low - 52), every intermediate of a
# degree-d predicate is a multiple of u**d, and its magnitude is at most a small
# constant times (2**high)**d.  The table gives, per degree d, the binary
# exponents (low, high) that the nonzero |inputs| must lie in: 2**low <= |x| <
# 2**high.  Outside them, the adaptive predicates answer through gmpy2.
def _stage_range(degree: int) -> tuple[int, int]:
    low = -(900 // degree) + 52 + 8       # d * (low - 52 - 8) >= -900
    high = (1000 - 64) // degree - 4      # d * (high + 4) + 64 <= 1000
    return low, high


ORIENT2D_RANGE = _stage_range(2)
ORIENT3D_RANGE = _stage_range(3)
INCIRCLE_RANGE = _stage_range(4)
INSPHERE_RANGE = _stage_range(5)
