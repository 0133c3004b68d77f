"""Shared pieces of the mutant predicates: a stage-A filter with one part to break.

The float determinants and permanents are ``fuzz.stage_a``'s (generic over
Python floats, ``numpy.float32``, ``numpy.longdouble``, numpy rows and
Fractions), so one formula serves the scalar, reduced-precision and
vectorized-style mutants.  ``filtered`` is the stage-A shape every filter
mutant shares: a float determinant, a bound, and a fallback; each mutant
breaks exactly one part of it.
"""

from __future__ import annotations

import predicates.exact

from fuzz.stage_a import BOUND_A, DEGREE, DIM, TERMS, incircle_lifts  # noqa: F401  (re-exported)

# A correct underflow guard: every product below 2**-1022 carries an absolute
# error of at most 2**-1075 instead of a relative one; 2**-1060 times (1 + M)^(d-1),
# M the largest |difference|, covers every such error in a degree-d determinant.
GUARD = 2.0 ** -1060


def exact_value(predicate: str, coords) -> float:
    """The fallback every mutant shares: the exact sign (from gmpy2) as a float."""
    return float(getattr(predicates.exact, predicate)(*[float(c) for c in coords]))


def correct_bound(predicate: str, permanent, largest, factor: float = 1.0):
    """The stage-A bound with the underflow guard: what a correct filter compares |det| with."""
    guard = GUARD
    for _ in range(DEGREE[predicate] - 1):
        guard = guard * (1.0 + largest)     # a product: overflows to inf (defers) instead of raising
    return factor * BOUND_A[predicate] * permanent + guard


def filtered(predicate: str, coords, *, factor: float = 1.0, guard: bool = True, nan_safe: bool = True):
    """Stage A of ``predicate`` on ``coords`` (Python floats), falling back to the exact sign.

    With the defaults this is a correct adaptive predicate.  ``factor`` scales
    the error-bound constant, ``guard=False`` drops the underflow guard (the
    paper's filter, which assumes no underflow), ``nan_safe=False`` writes the
    test as ``not (|det| <= bound)``, which trusts a NaN bound.
    """
    det, permanent, largest = TERMS[predicate](*coords)
    bound = factor * BOUND_A[predicate] * permanent
    if guard:
        bound = correct_bound(predicate, permanent, largest, factor)
    decided = not (abs(det) <= bound) if not nan_safe else (det > bound or -det > bound)
    return det if decided else exact_value(predicate, coords)


def variant(predicate: str, **broken):
    """``predicate``'s stage-A filter with the parts named in ``broken`` changed (see :func:`filtered`)."""
    def function(*coords):
        return filtered(predicate, coords, **broken)
    function.__name__ = predicate
    function.__doc__ = f"{predicate} through stage A with {broken or 'nothing'} changed."
    return function
