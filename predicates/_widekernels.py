"""Exact orient2d and incircle signs for *every* finite double, compiled, scalar arguments.

``predicates._kernels``' stages are exact only inside an exponent range (products must
neither overflow nor underflow); outside it they return UNDECIDED and, until now, the
row left the compiled loops for the Python/numpy exact path.  The two functions here
close that gap inside compiled code:

    orient2d_sign_any(ax, ay, bx, by, cx, cy) -> +1 / 0 / -1
    incircle_sign_any(ax, ay, bx, by, cx, cy, dx, dy) -> +1 / 0 / -1

with ``predicates.orient2d`` / ``predicates.incircle``'s conventions (Shewchuk's:
orient2d > 0 iff a, b, c turn counterclockwise; incircle > 0 iff d lies inside the
circle through counterclockwise a, b, c).  Scalars in, an int out, no array argument
(a compiled hot loop pays dearly for one); the rare exact path allocates its own
small arrays.  Preconditions: finite arguments (the callers validated them; NaN or an
infinity gives an unspecified answer, never a hang).

Each runs, in order, until one decides:
1. the compiled stage A of ``_kernels`` in hardware doubles (valid for every finite
   input: its proof in ``bounds.py`` covers overflow and, with the guard, underflow);
2. inside their exponent range, orient2d's stages B and C / incircle's small-integer
   test and stages B-D (``_kernels``; incircle's need a workspace, allocated there);
3. the **wide filter**: Shewchuk's stage-A determinant and error bound evaluated in a
   *wide* format, a double significand ``m`` (|m| in [1/2, 1), or m = 0) and an int64
   exponent ``e`` (value m * 2**e), in which nothing overflows or underflows;
4. the **wide exact path**: expansion arithmetic (two-sum, two-product, Grow-Expansion
   with zero elimination, compression) on components of the same wide form; the sign
   is the sign of the largest component.

Why the wide filter is right (the claim: each simulated operation returns RN(exact
result) to 53 bits, i.e. relative error at most EPSILON = 2**-53 and no over/underflow,
which is the whole model Shewchuk's stage-A constants ``ORIENT2D_A``, ``INCIRCLE_A``
are derived in, so they apply verbatim):
- *Differences of input doubles* are taken in hardware: an IEEE difference is RN(exact)
  when normal and exact when subnormal (gradual underflow).  It overflows only when
  |a| + |b| >= 2**1024 (1 - 2**-54), which needs min(|a|, |b|) >= 2**970; then both
  halvings are exact and RN(a/2 - b/2) = RN(a - b) / 2, so ``(a/2 - b/2, exponent + 1)``
  is RN(a - b).  ``frexp`` (exact) makes the wide number.
- *Products*: m1 * m2 with |m1|, |m2| in [1/2, 1) lies in [1/4, 1), a normal double,
  so the hardware product is RN(exact); exponents add in int64 (inputs have |e| <=
  1075, a degree-4 formula stays within +-5000).  Doubling a product below 1/2
  renormalizes it exactly.
- *Sums* x + y, |x| >= |y| by exponent (e_x >= e_y), g = e_x - e_y: for g <= 60 the
  shifted significand m_y * 2**-g is a normal double (>= 2**-61), so the shift is exact
  and the hardware sum m_x + m_y 2**-g (magnitude below 2, a multiple of 2**-113) is
  RN(exact).  For g > 60, |y| < 2**(e_x - 60), below half an ulp of x even where x is a
  power of two and y lowers it (2**(e_x - 55)): RN(x + y) = x, which is returned.
  Zeros are returned unchanged as the other operand.
- *Comparison* |det| > bound is made on normalized wide numbers (exponent, then
  significand): exact.
The filter also picks the base point (the one the others are differenced against) as
the point of smallest magnitude, ``max(|x|, |y|)``: with mixed exponents, differencing
against the largest point cancels catastrophically (a - c ~ -c and b - c ~ -c).  The
determinant does not depend on the base (orient2d is invariant under a cyclic shift;
incircle changes sign under a swap, which is undone), so this is a choice, never a
decision.

Why the wide exact path is right: the wide format with the operations below is a binary
floating-point system with 53-bit significands, round to nearest even and unbounded
exponents, the setting of Shewchuk's (1997) theorems without their overflow/underflow
caveat.
- *Two-sum* of wide a, b (g = e_a - e_b >= 0): for g <= 60 Knuth's two-sum on m_a and
  m_b 2**-g (exact shift, all values multiples of 2**-113 below 4 in magnitude: no
  rounding error in the error term) gives x = RN(a + b) and y = a + b - x exactly; for
  g > 60, RN(a + b) = a (above), so (a, b) is the exact pair.
- *Two-product*: Dekker's product of m_a, m_b in [1/2, 1): exact error term (a multiple
  of 2**-106, nowhere near underflow).
- *Grow-Expansion* with zero elimination (Theorem 10): growing a nonoverlapping
  expansion (increasing magnitude) by one component gives a nonoverlapping expansion of
  the exact sum; every accumulator here is built only by growing, so it is one.
- *Expansion products* are sums of the two-products of every pair of components
  (exact whatever the factors' form), grown into an accumulator.
- *Compress* (Shewchuk's, with two-sum in place of fast-two-sum: the same results where
  the latter's precondition holds, which his proof shows it does) keeps accumulators
  short; it preserves the value and nonoverlap.
- The sign of a nonoverlapping expansion is the sign of its largest component, the last
  one (zero when no component is left).
The differences to the base point are exact wide two-sums of the inputs' wide forms
(``frexp`` is exact, subnormals included; -0.0 is 0).

``tests/test_widekernels.py`` checks every path against Fractions on rows over the
whole exponent range; ``tests/source_mutations/widekernels.py`` plants bugs there.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .bounds import INCIRCLE_A, INCIRCLE_RANGE, ORIENT2D_A, ORIENT2D_B, ORIENT2D_C, ORIENT2D_RANGE, RESULT_ERRBOUND
from .bounds import SPLITTER as _SPLIT
from .bounds import UNDERFLOW_GUARD, INCIRCLE_A_LIFTS, INCIRCLE_GUARD_FREE_BOUND, INCIRCLE_GUARD_FREE_LIFTS
from .bounds import ORIENT2D_A_SQUARED_4
from ._kernels import (UNDECIDED, WORKSPACE, constants, incircle_adapt, incircle_stage_a, orient2d_bc,
                       orient2d_stage_a)

__all__ = ["orient2d_sign_any", "incircle_sign_any", "orient2d_wide", "incircle_wide", "fits",
           "orient2d_wide_filter", "incircle_wide_filter",
           "orient2d_wide_exact", "incircle_wide_exact", "UNDECIDED"]

# Constants, read at compile time (predicates.jitcache drops the cached kernels when
# bounds.py or _kernels.py changes).
_IC_A_M, _IC_A_E = math.frexp(INCIRCLE_A)
_O2_LOW, _O2_HIGH = 2.0 ** ORIENT2D_RANGE[0], 2.0 ** ORIENT2D_RANGE[1]
_IC_LOW, _IC_HIGH = 2.0 ** INCIRCLE_RANGE[0], 2.0 ** INCIRCLE_RANGE[1]
_GUARD2, _GUARD1 = 2.0 * UNDERFLOW_GUARD, UNDERFLOW_GUARD
_SHIFT_LIMIT = 60          # beyond this exponent gap the smaller addend is below half an ulp
_KC = constants()          # _kernels' bounds array, for its adaptive incircle inside the range


@njit(cache=True)
def fits(v, low, high):
    """|v| in [low, high) or v = 0 (a coordinate inside a stage range of ``bounds.py``),
    without branches: the per-coordinate branches of ``_kernels``' range tests
    mispredict on mixed-exponent rows."""
    x = abs(v)
    return (x < high) & ((x >= low) | (x == 0.0))


# --------------------------------------------------------------------------- wide numbers
#
# frexp and ldexp on the bit pattern (numba calls libm's, about 6 ns each; these are
# a few integer operations): IEEE binary64 is sign, 11 exponent bits, 52 fraction bits.

_EXPONENT_BITS = np.int64(0x7FF) << np.int64(52)
_NOT_EXPONENT = ~_EXPONENT_BITS
_HALF_EXPONENT = np.int64(1022) << np.int64(52)     # the exponent field of [1/2, 1)
_TWO_54 = 2.0 ** 54


@njit(cache=True)
def _frexp(x):
    """math.frexp of a finite double (m in [1/2, 1) or 0, x = m * 2**e), exact: the
    exponent field replaced by 1022's; a subnormal is first scaled by 2**54 (exact)."""
    b = np.float64(x).view(np.int64)
    field = (b >> np.int64(52)) & np.int64(0x7FF)
    shift = np.int64(0)
    if field == 0:
        if x == 0.0:
            return 0.0, np.int64(0)
        b = np.float64(x * _TWO_54).view(np.int64)
        field = (b >> np.int64(52)) & np.int64(0x7FF)
        shift = np.int64(54)
    m = np.int64((b & _NOT_EXPONENT) | _HALF_EXPONENT).view(np.float64)
    return m, field - np.int64(1022) - shift


@njit(cache=True)
def _pow2(k):
    """2.0**k for an integer -1022 <= k <= 1023, exact (the bit pattern)."""
    return np.int64(np.int64(k + 1023) << np.int64(52)).view(np.float64)


@njit(cache=True)
def _wide(x):
    """The double x as a normalized wide number (m, e): exact (frexp), 0 for +-0.0."""
    if x == 0.0:
        return 0.0, np.int64(0)
    return _frexp(x)


@njit(cache=True)
def _wdiff(a, b):
    """RN(a - b) of two finite doubles, wide (see the module docstring: the overflowing
    case is halved exactly)."""
    d = a - b
    if d == 0.0:
        return 0.0, np.int64(0)
    if abs(d) == np.inf:
        m, e = _frexp(0.5 * a - 0.5 * b)
        return m, e + 1
    return _frexp(d)


@njit(cache=True)
def _wmul(am, ae, bm, be):
    """RN(a * b), wide and normalized."""
    p = am * bm
    if p == 0.0:
        return 0.0, np.int64(0)
    e = ae + be
    if abs(p) < 0.5:
        p *= 2.0
        e -= 1
    return p, e


@njit(cache=True)
def _wadd(am, ae, bm, be):
    """RN(a + b), wide and normalized."""
    if bm == 0.0:
        return am, ae
    if am == 0.0:
        return bm, be
    if ae < be:
        am, ae, bm, be = bm, be, am, ae
    g = ae - be
    if g > _SHIFT_LIMIT:
        return am, ae
    s = am + bm * _pow2(-g)
    if s == 0.0:
        return 0.0, np.int64(0)
    m, k = _frexp(s)
    return m, ae + k


@njit(cache=True)
def _wgreater(am, ae, bm, be):
    """a > b for nonnegative normalized wide numbers: exact."""
    if am == 0.0:
        return False
    if bm == 0.0:
        return True
    if ae != be:
        return ae > be
    return am > bm


@njit(cache=True)
def _magnitude(x, y):
    return max(abs(x), abs(y))


@njit(cache=True)
def _sgn(x):
    return 1 if x > 0.0 else (-1 if x < 0.0 else 0)


# --------------------------------------------------------------------------- wide filter

@njit(cache=True)
def orient2d_wide_filter(ax, ay, bx, by, cx, cy):
    """Shewchuk's orient2d stage A in wide arithmetic, base point the smallest of the
    three (a cyclic shift: same determinant): +1 / -1 / 0 where it proves the sign
    (0 only when a product is exactly zero and so is the other), else UNDECIDED."""
    ma = _magnitude(ax, ay)
    mb = _magnitude(bx, by)
    mc = _magnitude(cx, cy)
    if ma < mc and ma <= mb:           # (a, b, c) -> (b, c, a): a becomes the base
        ax, ay, bx, by, cx, cy = bx, by, cx, cy, ax, ay
    elif mb < mc and mb < ma:          # (a, b, c) -> (c, a, b)
        ax, ay, bx, by, cx, cy = cx, cy, ax, ay, bx, by
    x1m, x1e = _wdiff(ax, cx)
    y2m, y2e = _wdiff(by, cy)
    x2m, x2e = _wdiff(ay, cy)
    y1m, y1e = _wdiff(bx, cx)
    # The products in wide form (m in [1/4, 1): RN of the exact product, exponents apart).
    lm = x1m * y2m
    le = x1e + y2e
    rm = x2m * y1m
    re = x2e + y1e
    # The signs of the products are exact (RN keeps signs; nothing underflows here):
    # unless both have one sign, the determinant's sign is known.
    sl = _sgn(lm)
    sr = _sgn(rm)
    if sl == 0:
        return -sr
    if sr == 0 or sl != sr:
        return sl
    # Both at the larger exponent: the smaller shifted exactly (by at most 60 binades,
    # so above 2**-62), or, beyond that, below half an ulp of the larger: RN(det) is
    # the larger term and the bound (ORIENT2D_A times it) is below it: decided.
    if le >= re:
        g = le - re
        if g > _SHIFT_LIMIT:
            return sl
        rm = rm * _pow2(-g)
    else:
        g = re - le
        if g > _SHIFT_LIMIT:
            return -sr
        lm = lm * _pow2(-g)
    # Shewchuk's filter at that common scale: every operation RN, nothing underflows
    # (the terms are multiples of 2**-115 below 1, the bound above 2**-56).
    det = lm - rm
    if abs(det) > ORIENT2D_A * (abs(lm) + abs(rm)):
        return _sgn(det)
    return UNDECIDED


@njit(cache=True)
def incircle_wide_filter(ax, ay, bx, by, cx, cy, dx, dy):
    """Shewchuk's incircle stage A (his permanent of the 2x2 products, ``INCIRCLE_A``)
    in wide arithmetic, base point the smallest of the four (swapped into d, the sign
    flipped back): +1 / -1 where it proves the sign, else UNDECIDED."""
    ma = _magnitude(ax, ay)
    mb = _magnitude(bx, by)
    mc = _magnitude(cx, cy)
    md = _magnitude(dx, dy)
    flip = 1
    if ma < md and ma <= mb and ma <= mc:
        ax, ay, dx, dy = dx, dy, ax, ay
        flip = -1
    elif mb < md and mb < ma and mb <= mc:
        bx, by, dx, dy = dx, dy, bx, by
        flip = -1
    elif mc < md and mc < ma and mc < mb:
        cx, cy, dx, dy = dx, dy, cx, cy
        flip = -1
    adxm, adxe = _wdiff(ax, dx)
    adym, adye = _wdiff(ay, dy)
    bdxm, bdxe = _wdiff(bx, dx)
    bdym, bdye = _wdiff(by, dy)
    cdxm, cdxe = _wdiff(cx, dx)
    cdym, cdye = _wdiff(cy, dy)
    # 2x2 products
    p1m, p1e = _wmul(bdxm, bdxe, cdym, cdye)      # bdx*cdy
    q1m, q1e = _wmul(cdxm, cdxe, bdym, bdye)      # cdx*bdy
    p2m, p2e = _wmul(cdxm, cdxe, adym, adye)      # cdx*ady
    q2m, q2e = _wmul(adxm, adxe, cdym, cdye)      # adx*cdy
    p3m, p3e = _wmul(adxm, adxe, bdym, bdye)      # adx*bdy
    q3m, q3e = _wmul(bdxm, bdxe, adym, adye)      # bdx*ady
    # lifts
    um, ue = _wmul(adxm, adxe, adxm, adxe)
    vm, ve = _wmul(adym, adye, adym, adye)
    alm, ale = _wadd(um, ue, vm, ve)
    um, ue = _wmul(bdxm, bdxe, bdxm, bdxe)
    vm, ve = _wmul(bdym, bdye, bdym, bdye)
    blm, ble = _wadd(um, ue, vm, ve)
    um, ue = _wmul(cdxm, cdxe, cdxm, cdxe)
    vm, ve = _wmul(cdym, cdye, cdym, cdye)
    clm, cle = _wadd(um, ue, vm, ve)
    # det = alift*(p1 - q1) + blift*(p2 - q2) + clift*(p3 - q3), left to right
    um, ue = _wadd(p1m, p1e, -q1m, q1e)
    t1m, t1e = _wmul(alm, ale, um, ue)
    um, ue = _wadd(p2m, p2e, -q2m, q2e)
    t2m, t2e = _wmul(blm, ble, um, ue)
    um, ue = _wadd(p3m, p3e, -q3m, q3e)
    t3m, t3e = _wmul(clm, cle, um, ue)
    detm, dete = _wadd(t1m, t1e, t2m, t2e)
    detm, dete = _wadd(detm, dete, t3m, t3e)
    # permanent = (|p1| + |q1|)*alift + (|p2| + |q2|)*blift + (|p3| + |q3|)*clift
    um, ue = _wadd(abs(p1m), p1e, abs(q1m), q1e)
    t1m, t1e = _wmul(alm, ale, um, ue)
    um, ue = _wadd(abs(p2m), p2e, abs(q2m), q2e)
    t2m, t2e = _wmul(blm, ble, um, ue)
    um, ue = _wadd(abs(p3m), p3e, abs(q3m), q3e)
    t3m, t3e = _wmul(clm, cle, um, ue)
    pm, pe = _wadd(t1m, t1e, t2m, t2e)
    pm, pe = _wadd(pm, pe, t3m, t3e)
    bm, be = _wmul(_IC_A_M, np.int64(_IC_A_E), pm, pe)
    if _wgreater(abs(detm), dete, bm, be):
        return flip * _sgn(detm)
    return UNDECIDED


# --------------------------------------------------------------------------- wide expansions

@njit(cache=True)
def _wtwo_sum(am, ae, bm, be):
    """Wide two-sum: (x, y) with x = RN(a + b) and x + y = a + b exactly, both
    normalized (y may be 0).  Returns (xm, xe, ym, ye)."""
    if bm == 0.0:
        return am, ae, 0.0, np.int64(0)
    if am == 0.0:
        return bm, be, 0.0, np.int64(0)
    if ae < be:
        am, ae, bm, be = bm, be, am, ae
    g = ae - be
    if g > _SHIFT_LIMIT:
        return am, ae, bm, be
    b = bm * _pow2(-g)
    x = am + b
    b_virtual = x - am
    a_virtual = x - b_virtual
    y = (am - a_virtual) + (b - b_virtual)
    xm, xe = _wide(x)
    ym, ye = _wide(y)
    return xm, xe + ae, ym, ye + ae


@njit(cache=True)
def _wtwo_product(am, ae, bm, be):
    """Wide two-product (Dekker): (x, y) with x = RN(a * b), x + y = a * b exactly."""
    x = am * bm
    if x == 0.0:
        return 0.0, np.int64(0), 0.0, np.int64(0)
    c = _SPLIT * am
    ahi = c - (c - am)
    alo = am - ahi
    c = _SPLIT * bm
    bhi = c - (c - bm)
    blo = bm - bhi
    err = x - ahi * bhi
    err -= alo * bhi
    err -= ahi * blo
    y = alo * blo - err
    xm, xe = _wide(x)
    ym, ye = _wide(y)
    return xm, xe + ae + be, ym, ye + ae + be


@njit(cache=True)
def _grow(M, E, n, bm, be):
    """Grow-Expansion with zero elimination, in place: the expansion M[:n], E[:n]
    (nonoverlapping, increasing magnitude) plus the wide value b; returns the new
    length (at most n + 1; M, E need room for it)."""
    if bm == 0.0:
        return n
    qm = bm
    qe = be
    k = 0
    for i in range(n):
        qm, qe, hm, he = _wtwo_sum(qm, qe, M[i], E[i])
        if hm != 0.0:
            M[k] = hm
            E[k] = he
            k += 1
    if qm != 0.0:
        M[k] = qm
        E[k] = qe
        k += 1
    return k


@njit(cache=True)
def _add_product(M, E, n, am, ae, bm, be):
    """M[:n] + a * b (a two-product, both parts grown in); returns the new length."""
    xm, xe, ym, ye = _wtwo_product(am, ae, bm, be)
    n = _grow(M, E, n, ym, ye)
    return _grow(M, E, n, xm, xe)


@njit(cache=True)
def _compress(M, E, n):
    """Shewchuk's Compress in place (two-sum for fast-two-sum): the same value in a
    nonoverlapping expansion of at most n components, increasing magnitude."""
    if n <= 1:
        return n
    # downward pass: g[bottom..n-1]
    qm = M[n - 1]
    qe = E[n - 1]
    bottom = n - 1
    for i in range(n - 2, -1, -1):
        sm, se, tm, te = _wtwo_sum(qm, qe, M[i], E[i])
        if tm != 0.0:
            M[bottom] = sm
            E[bottom] = se
            bottom -= 1
            qm, qe = tm, te
        else:
            qm, qe = sm, se
    M[bottom] = qm
    E[bottom] = qe
    # upward pass
    top = 0
    qm = M[bottom]
    qe = E[bottom]
    for i in range(bottom + 1, n):
        sm, se, tm, te = _wtwo_sum(M[i], E[i], qm, qe)
        if tm != 0.0:
            M[top] = tm
            E[top] = te
            top += 1
        qm, qe = sm, se
    if qm != 0.0:
        M[top] = qm
        E[top] = qe
        top += 1
    return top


@njit(cache=True)
def _expansion_sign(M, n):
    """The sign of a nonoverlapping expansion: that of its largest (last) component."""
    if n == 0:
        return 0
    return _sgn(M[n - 1])


@njit(cache=True)
def _exact_diff(a, b):
    """a - b exactly as two wide components (lo, hi): (lo_m, lo_e, hi_m, hi_e)."""
    am, ae = _wide(a)
    bm, be = _wide(b)
    xm, xe, ym, ye = _wtwo_sum(am, ae, -bm, be)
    return ym, ye, xm, xe


@njit(cache=True)
def _product_into(M, E, n, A, AE, an, B, BE, bn, negate):
    """M[:n] + (or -) the product of expansions A[:an] and B[:bn]; returns the length.
    M, E need room for n + 2 an bn components.  The accumulator is compressed after
    each component of A (same value, still nonoverlapping), so that the components
    grown in later meet a short expansion."""
    for i in range(an):
        am = -A[i] if negate else A[i]
        for j in range(bn):
            n = _add_product(M, E, n, am, AE[i], B[j], BE[j])
        n = _compress(M, E, n)
    return n


@njit(cache=True)
def orient2d_wide_exact(ax, ay, bx, by, cx, cy):
    """The exact orient2d sign for any finite doubles, by wide expansions:
    (a - c) x (b - c), every difference an exact two-component expansion."""
    D = np.empty(8)
    DE = np.empty(8, np.int64)
    D[0], DE[0], D[1], DE[1] = _exact_diff(ax, cx)
    D[2], DE[2], D[3], DE[3] = _exact_diff(by, cy)
    D[4], DE[4], D[5], DE[5] = _exact_diff(ay, cy)
    D[6], DE[6], D[7], DE[7] = _exact_diff(bx, cx)
    M = np.empty(17)
    E = np.empty(17, np.int64)
    n = 0
    for i in range(2):
        for j in range(2):
            n = _add_product(M, E, n, D[i], DE[i], D[2 + j], DE[2 + j])
            n = _add_product(M, E, n, -D[4 + i], DE[4 + i], D[6 + j], DE[6 + j])
    return _expansion_sign(M, n)


@njit(cache=True)
def _square_sum(X, XE, Y, YE):
    """x*x + y*y for two-component expansions x, y: a compressed expansion."""
    M = np.empty(17)
    E = np.empty(17, np.int64)
    n = _product_into(M, E, 0, X, XE, 2, X, XE, 2, False)
    n = _product_into(M, E, n, Y, YE, 2, Y, YE, 2, False)
    n = _compress(M, E, n)
    return M[:n].copy(), E[:n].copy()


@njit(cache=True)
def _minor(X, XE, Y, YE, U, UE, V, VE):
    """x*y - u*v for two-component expansions: a compressed expansion."""
    M = np.empty(17)
    E = np.empty(17, np.int64)
    n = _product_into(M, E, 0, X, XE, 2, Y, YE, 2, False)
    n = _product_into(M, E, n, U, UE, 2, V, VE, 2, True)
    n = _compress(M, E, n)
    return M[:n].copy(), E[:n].copy()


@njit(cache=True)
def _pair(a, b):
    lm, le, hm, he = _exact_diff(a, b)
    M = np.empty(2)
    E = np.empty(2, np.int64)
    M[0], E[0], M[1], E[1] = lm, le, hm, he
    return M, E


@njit(cache=True)
def incircle_wide_exact(ax, ay, bx, by, cx, cy, dx, dy):
    """The exact incircle sign for any finite doubles, by wide expansions:
    alift * (bdx cdy - cdx bdy) + blift * (cdx ady - adx cdy) + clift * (adx bdy - bdx ady)
    on the exact differences to d."""
    adx, adxe = _pair(ax, dx)
    ady, adye = _pair(ay, dy)
    bdx, bdxe = _pair(bx, dx)
    bdy, bdye = _pair(by, dy)
    cdx, cdxe = _pair(cx, dx)
    cdy, cdye = _pair(cy, dy)
    al, ale = _square_sum(adx, adxe, ady, adye)
    bl, ble = _square_sum(bdx, bdxe, bdy, bdye)
    cl, cle = _square_sum(cdx, cdxe, cdy, cdye)
    bc, bce = _minor(bdx, bdxe, cdy, cdye, cdx, cdxe, bdy, bdye)
    ca, cae = _minor(cdx, cdxe, ady, adye, adx, adxe, cdy, cdye)
    ab, abe = _minor(adx, adxe, bdy, bdye, bdx, bdxe, ady, adye)
    size = 2 * (al.size * bc.size + bl.size * ca.size + cl.size * ab.size) + 1
    M = np.empty(size)
    E = np.empty(size, np.int64)
    n = _product_into(M, E, 0, al, ale, al.size, bc, bce, bc.size, False)
    n = _product_into(M, E, n, bl, ble, bl.size, ca, cae, ca.size, False)
    n = _product_into(M, E, n, cl, cle, cl.size, ab, abe, ab.size, False)
    return _expansion_sign(M, n)


# --------------------------------------------------------------------------- the contract

@njit(cache=True, nogil=True)
def orient2d_wide(ax, ay, bx, by, cx, cy):
    """The exact orient2d sign (+1, 0, -1) of any finite row from the wide stages alone
    (filter, then expansions): for compiled callers that already ran stage A and the
    in-range stages.  Scalars only."""
    s = orient2d_wide_filter(ax, ay, bx, by, cx, cy)
    if s != UNDECIDED:
        return s
    return orient2d_wide_exact(ax, ay, bx, by, cx, cy)


@njit(cache=True, nogil=True)
def incircle_wide(ax, ay, bx, by, cx, cy, dx, dy):
    """The exact incircle sign (+1, 0, -1) of any finite row from the wide stages alone
    (filter, then expansions), like :func:`orient2d_wide`.  Scalars only."""
    s = incircle_wide_filter(ax, ay, bx, by, cx, cy, dx, dy)
    if s != UNDECIDED:
        return s
    return incircle_wide_exact(ax, ay, bx, by, cx, cy, dx, dy)


@njit(cache=True, nogil=True)
def orient2d_sign_any(ax, ay, bx, by, cx, cy):
    """The exact sign (+1, 0, -1) of orient2d(a, b, c) for every finite double
    (positive iff a, b, c turn counterclockwise): stage A, stages B-C inside their
    range, the wide filter, the wide exact path.  Scalars only."""
    s = orient2d_stage_a(ax, ay, bx, by, cx, cy, ORIENT2D_A_SQUARED_4)
    if s != UNDECIDED:
        return s
    s = orient2d_bc(ax, ay, bx, by, cx, cy, _O2_LOW, _O2_HIGH, ORIENT2D_B, ORIENT2D_C, RESULT_ERRBOUND, _SPLIT)
    if s != UNDECIDED:
        return s
    return orient2d_wide(ax, ay, bx, by, cx, cy)


@njit(cache=True, nogil=True)
def incircle_sign_any(ax, ay, bx, by, cx, cy, dx, dy):
    """The exact sign (+1, 0, -1) of incircle(a, b, c, d) for every finite double
    (positive iff d lies inside the circle through counterclockwise a, b, c): stage A;
    inside the stages' range the small-integer test and stages B-D of ``_kernels``;
    outside it the wide filter, the wide exact path.  Scalars only."""
    s = incircle_stage_a(ax, ay, bx, by, cx, cy, dx, dy, INCIRCLE_A_LIFTS, _GUARD2, _GUARD1,
                         INCIRCLE_GUARD_FREE_BOUND, INCIRCLE_GUARD_FREE_LIFTS)
    if s != UNDECIDED:
        return s
    low = _IC_LOW
    high = _IC_HIGH
    if (fits(ax, low, high) & fits(ay, low, high) & fits(bx, low, high) & fits(by, low, high)
            & fits(cx, low, high) & fits(cy, low, high) & fits(dx, low, high) & fits(dy, low, high)):
        # inside the range the adaptive stages (small integers first) are exact, and on
        # near-cocircular rows several times faster than the wide expansions (1.6 against
        # 11 us); a workspace costs a heap allocation, untouched beyond what they use
        return incircle_adapt(ax, ay, bx, by, cx, cy, dx, dy, _KC, np.empty(WORKSPACE))
    return incircle_wide(ax, ay, bx, by, cx, cy, dx, dy)


# numba checks only this file's stamp; what the kernels took from these modules is
# compiled into them too (predicates.jitcache).
from .jitcache import drop_stale_kernels  # noqa: E402

drop_stale_kernels(globals(), ("predicates.bounds", "predicates._kernels"))
