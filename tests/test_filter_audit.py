"""Issue 8: every scalar float filter defers whenever an intermediate is inf or NaN.

The claim proven in predicates/bounds.py ("Non-finite intermediates") is checked
here on the exponent combinations that produce each case: lifts that underflow to
0 beside lifts that overflow (0 * inf), differences that overflow (inf - inf),
determinants past the double range, subnormal products.  For each case the filter's
arithmetic is replayed on numpy float64 scalars with overflow and invalid operations
trapped: if any intermediate was non-finite, the public ``*_stage`` must not report
stage ``A``.  Every sign is compared with predicates.exact (gmpy2), and a sample with
the Fraction oracle.  The public fast paths inline the filter; they must take exactly
the decisions of the ``*_terms`` functions.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import predicates
import oracles
from predicates import adaptive, exact

NAMES = ("orient2d", "incircle", "orient3d", "insphere")
ARITY = {"orient2d": 6, "incircle": 8, "orient3d": 12, "insphere": 15}
TERMS = {"orient2d": adaptive.orient2d_terms, "incircle": adaptive.incircle_terms,
         "orient3d": adaptive.orient3d_terms, "insphere": lambda *a: adaptive.insphere_terms(*a)[:2]}

# Magnitudes where the intermediates of a degree-2..5 predicate underflow or overflow.
PALETTE = [0.0, 5e-324, 2.0 ** -1060, 2.0 ** -1022, 2.0 ** -540, 2.0 ** -357, 2.0 ** -270,
           2.0 ** -216, 1.0, 2.0 ** 170, 2.0 ** 255, 2.0 ** 340, 2.0 ** 511, 2.0 ** 1000]


def palette_cases(name, rng, count):
    k = ARITY[name]
    for _ in range(count):
        # a third of the cases at one magnitude (the filter decides most), the rest mixed
        mags = rng.choice(PALETTE, size=k) if rng.random() < 2 / 3 else np.full(k, rng.choice(PALETTE))
        signs = rng.choice([-1.0, 1.0], size=k)
        jitter = 1.0 + rng.integers(0, 8, size=k) / 8.0
        args = [float(s * m * j) for s, m, j in zip(signs, mags, jitter)]
        if rng.random() < 0.5:               # near-degenerate: repeat a point up to a few ulps
            dim = 2 if name in ("orient2d", "incircle") else 3
            i, j = rng.choice(k // dim, size=2, replace=False)
            for c in range(dim):
                v = args[i * dim + c]
                args[j * dim + c] = float(np.nextafter(v, np.inf * rng.choice([-1, 1])))
        yield args


def rescaled(args):
    """The coordinates times 2**k with the largest magnitude brought to [0.5, 1) (as the
    adaptive predicates' rescaled filter does for inputs too large or too small)."""
    k = -math.frexp(max(abs(v) for v in args))[1]
    return [math.ldexp(v, k) for v in args]


def decides(name, args) -> bool:
    det, bound = TERMS[name](*args)
    return det * det > bound if name == "orient2d" else (det > bound or -det > bound)


def filter_saw_nonfinite(name, args) -> bool:
    """Replay the filter on numpy float64 scalars; True iff an intermediate overflowed or was NaN."""
    with np.errstate(over="raise", invalid="raise", under="ignore"):
        try:
            TERMS[name](*map(np.float64, args))
        except FloatingPointError:
            return True
    return False


@pytest.mark.parametrize("name", NAMES)
def test_filter_never_decides_on_a_nonfinite_intermediate(name):
    rng = np.random.default_rng(2026)
    stage_fn = getattr(predicates, f"{name}_stage")
    public = getattr(predicates, name)
    exact_fn = getattr(exact, name)
    seen_nonfinite = decided = rescued = 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")       # no RuntimeWarning may leak from a scalar predicate
        for args in palette_cases(name, rng, 1500):
            value, stage = stage_fn(*args)
            want = exact_fn(*args)
            assert (value > 0) - (value < 0) == want, (name, args)
            assert (public(*args) > 0) - (public(*args) < 0) == want
            if filter_saw_nonfinite(name, args):
                seen_nonfinite += 1
                if stage == "A":      # only the rescaled filter may decide, and on finite values
                    assert not filter_saw_nonfinite(name, rescaled(args)), args
                    assert decides(name, rescaled(args)), args
                    rescued += 1
            decided += stage == "A"
    # the palette must actually reach both regimes, or the test proves nothing
    assert seen_nonfinite > 100 and decided > 50 and rescued > 10


@pytest.mark.parametrize("name", NAMES)
def test_palette_signs_agree_with_the_fraction_oracle(name):
    rng = np.random.default_rng(7)
    f = getattr(predicates, name)
    for args in palette_cases(name, rng, 120):
        assert (f(*args) > 0) - (f(*args) < 0) == getattr(oracles, name)(*args), args


def test_issue8_mixed_scale_incircle_zero_times_inf_defers():
    # One lift underflows to 0 and another overflows to inf: the bound is 0 * inf = NaN.
    P = [(0.0, 1e-300), (1e155, 0.0), (1.0, 1e134), (0.0, 0.0)]
    for a, b, c, d in ([0, 1, 2, 3], [3, 1, 2, 0], [1, 0, 3, 2], [3, 2, 0, 1]):
        args = [*P[a], *P[b], *P[c], *P[d]]
        assert filter_saw_nonfinite("incircle", args)
        value, stage = predicates.incircle_stage(*args)
        assert stage == "exact"           # mixed scales: rescaling cannot help either
        assert (value > 0) - (value < 0) == exact.incircle(*args) == oracles.incircle(*args)


@pytest.mark.parametrize("name", NAMES)
def test_fast_path_takes_the_decisions_of_the_terms_function(name):
    rng = np.random.default_rng(11)
    public = getattr(predicates, name)
    cases = list(palette_cases(name, rng, 400)) + [rng.random(ARITY[name]).tolist() for _ in range(400)]
    for args in cases:
        det, bound = TERMS[name](*args)
        value = public(*args)
        if decides(name, args):
            assert value == det or (value != value and det != det), args
        elif predicates.__dict__[f"{name}_stage"](*args)[1] == "A":
            assert decides(name, rescaled(args)), args


def test_orient2d_square_overflow_is_the_one_decision_with_an_infinite_intermediate():
    # |det| >= 2**512 with l*l + r*r finite: det*det overflows, and the verdict is right.
    # l = 0.7 * 2**512, r = -l: l*l + r*r = 0.98 * 2**1024 is finite, det*det = 1.96 * 2**1024 is not
    args = [0.7 * 2.0 ** 256, -0.7 * 2.0 ** 256, 2.0 ** 256, 2.0 ** 256, 0.0, 0.0]
    det, bound = adaptive.orient2d_terms(*args)
    assert det * det == float("inf") and bound < float("inf")
    assert predicates.orient2d_stage(*args)[1] == "A"
    assert predicates.orient2d(*args) > 0 and oracles.orient2d(*args) == 1
