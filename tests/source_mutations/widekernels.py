"""Planted bugs in the wide-exponent kernels (``predicates/_widekernels.py``: the
filter's constant and alignment, the exact path's two-sum, zero elimination and sign)
and in their use by the vectorized triangulator's loops (``triangulate/_vkernels.py``)."""

from . import Mutation

_WIDE = "predicates/_widekernels.py"
_TESTS = ("tests/test_widekernels.py",)
_VK = "triangulate/_vkernels.py"
_MESH_TESTS = ("tests/test_triangulate_mixed.py",)

MUTATIONS = (
    Mutation(
        "wide-filter-constant-too-small", _WIDE,
        "if abs(det) > ORIENT2D_A * (abs(lm) + abs(rm)):",
        "if abs(det) > ORIENT2D_A / 3.0 * (abs(lm) + abs(rm)):",
        "the bound written as EPSILON times the permanent, forgetting the 3 of Shewchuk's (3 + 16 eps) eps",
        _TESTS),
    Mutation(
        "wide-incircle-filter-constant-too-small", _WIDE,
        "math.frexp(INCIRCLE_A)",
        "math.frexp(INCIRCLE_A / 10.0)",
        "incircle's bound written as EPSILON times the permanent, dropping Shewchuk's 10 "
        "(a constant 4x too small survives: the hardest rows known, the corpus' hill-climbed "
        "filter-edge rows, err by at most 0.19 of the bound)",
        _TESTS),
    Mutation(
        "wide-sum-alignment-off-by-one", _WIDE,
        "s = am + bm * _pow2(-g)",
        "s = am + bm * _pow2(1 - g)",
        "the smaller addend shifted by one binade too few (exponents of frexp's [1/2, 1) "
        "confused with [1, 2))",
        _TESTS),
    Mutation(
        "wide-two-sum-alignment-off-by-one", _WIDE,
        "b = bm * _pow2(-g)",
        "b = bm * _pow2(-g - 1)",
        "the exact path's two-sum aligns the smaller component one binade too far",
        _TESTS),
    Mutation(
        "wide-two-sum-drops-the-far-term", _WIDE,
        "        return am, ae, bm, be\n",
        "        return am, ae, 0.0, np.int64(0)\n",
        "a component far below half an ulp treated as rounding noise: RN(a + b) = a is right, "
        "but the error term is b, not 0",
        _TESTS),
    Mutation(
        "wide-zero-elimination-drops-negatives", _WIDE,
        "if hm != 0.0:",
        "if hm > 0.0:",
        "zero elimination written as a positivity test: negative components vanish",
        _TESTS),
    Mutation(
        "wide-sign-of-the-smallest-component", _WIDE,
        "return _sgn(M[n - 1])",
        "return _sgn(M[0])",
        "the expansion's sign read from its first component, the smallest, not the largest",
        _TESTS),
    Mutation(
        "wide-overflowing-difference-not-rescaled", _WIDE,
        "return m, e + 1",
        "return m, e",
        "a difference that overflows is halved but its exponent not restored",
        _TESTS),
    Mutation(
        "vkernels-wide-zero-without-perturbation", _VK,
        "                    s = incircle_wide(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1], P[d, 0], P[d, 1])\n"
        "                    if s == 0:\n"
        "                        s = _cocircular(P, rank, a, b, c, d, kc, ws)\n",
        "                    s = incircle_wide(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1], P[d, 0], P[d, 1])\n",
        "an exact zero of the out-of-range InCircle taken as 'do not flip' instead of the "
        "perturbation's cofactor: cocircular ties far from unit scale break differently from dc",
        _MESH_TESTS),
    Mutation(
        "vkernels-out-of-range-orient-left-to-the-batch", _VK,
        "            return s\n    return orient2d_wide(ax, ay, bx, by, cx, cy)\n\n\n@njit(cache=True, inline=\"always\")\n"
        "def _orient_bc",
        "            return s\n    return _lookup(keys, vals, a, b, c, -1)\n\n\n@njit(cache=True, inline=\"always\")\n"
        "def _orient_bc",
        "the walks' out-of-range orientations left to the table, as before: right answers (the "
        "answer pass decides them), but every such walk pauses and runs again",
        _MESH_TESTS),
)
