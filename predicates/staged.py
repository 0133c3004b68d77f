"""Shewchuk's full adaptive pipeline for incircle, orient3d and insphere: reference stages.

The public predicates (``predicates.incircle`` etc.) go from the float filter
straight to an exact evaluation on Python integers, because in CPython that is
the faster exact path (3-6 us, against 30-300 us for float expansion stages
written in Python).  This module keeps the paper's stages as a reference,
used by the conformance gate's stage statistics and by the tests:

``A``      the float filter (shared with the public predicates);
``B``      the exact determinant of the rounded coordinate differences, as an
           expansion, estimated and checked against the B bound; exact
           outright when every difference was computed without error;
``C``      B's estimate plus the first-order terms in the differences' tails,
           checked against the C bound (incircle, orient3d; Shewchuk gives
           insphere no C stage of this form either);
``D``      the exact determinant as an expansion of the exact differences;
``exact``  gmpy2, when the inputs lie outside the range in which the float
           stages cannot overflow or underflow (``bounds.*_RANGE``).

Each function takes the predicate's coordinates and returns ``(value,
stage)``: a float with the exact sign (zero iff the determinant is zero) and
the stage that decided.  Errors as for the public predicates.
"""

from __future__ import annotations

from ._validate import check_scalars
from .adaptive import _COUNTS, _exact_stage, _in_range, _incircle_filter, _insphere_filter, _insphere_formula
from .adaptive import orient2d_stage as orient2d
from .adaptive import orient3d_terms
from .bounds import (
    INCIRCLE_B, INCIRCLE_C, INCIRCLE_RANGE, INSPHERE_B, INSPHERE_RANGE,
    ORIENT3D_B, ORIENT3D_C, ORIENT3D_RANGE, RESULT_ERRBOUND,
)
from .expansion import Expansion, two_diff

__all__ = ["orient2d", "incircle", "orient3d", "insphere"]

_STAGED_COUNTS = {name: dict(counts) for name, counts in _COUNTS.items()}


def _differences(values, dim):
    """Split every coordinate minus the last point's into ``(heads, tails)``: the rounded
    difference and its exact rounding error (two-diff), point by point."""
    base = values[-dim:]
    heads, tails = [], []
    for i, v in enumerate(values[:-dim]):
        head, tail = two_diff(v, base[i % dim])
        heads.append(head)
        tails.append(tail)
    return heads, tails


def incircle(*args):
    """Staged incircle: ``(value, stage)`` with stage in A, B, C, D, exact."""
    values = check_scalars("incircle", args)
    det, stage = _incircle_filter(values)
    if stage:
        return det, stage
    if not _in_range(values, INCIRCLE_RANGE):
        return _exact_stage("incircle", values)
    return _incircle_stages(values)


def _incircle_stages(values):
    counts = _STAGED_COUNTS["incircle"]
    (adx, ady, bdx, bdy, cdx, cdy), (adxtail, adytail, bdxtail, bdytail, cdxtail, cdytail) = \
        _differences(values, 2)

    # Stage B: exact determinant of the rounded differences.
    ex, ey = Expansion([adx]), Expansion([ady])
    fx, fy = Expansion([bdx]), Expansion([bdy])
    gx, gy = Expansion([cdx]), Expansion([cdy])
    bc = fx * gy - gx * fy
    ca = gx * ey - ex * gy
    ab = ex * fy - fx * ey
    stage_b = ((ex * ex + ey * ey) * bc + (fx * fx + fy * fy) * ca) + (gx * gx + gy * gy) * ab
    det = stage_b.estimate()
    alift = adx * adx + ady * ady
    blift = bdx * bdx + bdy * bdy
    clift = cdx * cdx + cdy * cdy
    permanent = ((abs(bdx * cdy) + abs(cdx * bdy)) * alift
                 + (abs(cdx * ady) + abs(adx * cdy)) * blift
                 + (abs(adx * bdy) + abs(bdx * ady)) * clift)
    errbound = INCIRCLE_B * permanent
    if det >= errbound or -det >= errbound:
        counts["B"] += 1
        return det, "B"
    if not (adxtail or bdxtail or cdxtail or adytail or bdytail or cdytail):
        counts["B"] += 1
        return stage_b.largest(), "B"

    # Stage C: first-order corrections in the tails.
    errbound = INCIRCLE_C * permanent + RESULT_ERRBOUND * abs(det)
    det += (((adx * adx + ady * ady) * ((bdx * cdytail + cdy * bdxtail) - (bdy * cdxtail + cdx * bdytail))
             + 2.0 * (adx * adxtail + ady * adytail) * (bdx * cdy - bdy * cdx))
            + ((bdx * bdx + bdy * bdy) * ((cdx * adytail + ady * cdxtail) - (cdy * adxtail + adx * cdytail))
               + 2.0 * (bdx * bdxtail + bdy * bdytail) * (cdx * ady - cdy * adx))
            + ((cdx * cdx + cdy * cdy) * ((adx * bdytail + bdy * adxtail) - (ady * bdxtail + bdx * adytail))
               + 2.0 * (cdx * cdxtail + cdy * cdytail) * (adx * bdy - ady * bdx)))
    if det >= errbound or -det >= errbound:
        counts["C"] += 1
        return det, "C"

    # Stage D: the exact determinant from the exact differences.
    ex, ey = Expansion([adxtail, adx]), Expansion([adytail, ady])
    fx, fy = Expansion([bdxtail, bdx]), Expansion([bdytail, bdy])
    gx, gy = Expansion([cdxtail, cdx]), Expansion([cdytail, cdy])
    bc = fx * gy - gx * fy
    ca = gx * ey - ex * gy
    ab = ex * fy - fx * ey
    total = ((ex * ex + ey * ey) * bc + (fx * fx + fy * fy) * ca) + (gx * gx + gy * gy) * ab
    counts["D"] += 1
    return total.largest(), "D"


def orient3d(*args):
    """Staged orient3d: ``(value, stage)`` with stage in A, B, C, D, exact."""
    values = check_scalars("orient3d", args)
    det, errbound = orient3d_terms(*values)
    if det > errbound or -det > errbound:
        return det, "A"
    if not _in_range(values, ORIENT3D_RANGE):
        return _exact_stage("orient3d", values)
    return _orient3d_stages(values)


def insphere(*args):
    """Staged insphere: ``(value, stage)`` with stage in A, B, D, exact."""
    values = check_scalars("insphere", args)
    det, stage, _ = _insphere_filter(values)
    if stage:
        return det, stage
    if not _in_range(values, INSPHERE_RANGE):
        return _exact_stage("insphere", values)
    return _insphere_stages(values)


def _orient3d_stages(values):
    counts = _STAGED_COUNTS["orient3d"]
    heads, tails = _differences(values, 3)
    adx, ady, adz, bdx, bdy, bdz, cdx, cdy, cdz = heads
    adxtail, adytail, adztail, bdxtail, bdytail, bdztail, cdxtail, cdytail, cdztail = tails

    ex, ey = Expansion([adx]), Expansion([ady])
    fx, fy = Expansion([bdx]), Expansion([bdy])
    gx, gy = Expansion([cdx]), Expansion([cdy])
    stage_b = ((fx * gy - gx * fy) * adz + (gx * ey - ex * gy) * bdz) + (ex * fy - fx * ey) * cdz
    det = stage_b.estimate()
    permanent = ((abs(bdx * cdy) + abs(cdx * bdy)) * abs(adz)
                 + (abs(cdx * ady) + abs(adx * cdy)) * abs(bdz)
                 + (abs(adx * bdy) + abs(bdx * ady)) * abs(cdz))
    errbound = ORIENT3D_B * permanent
    if det >= errbound or -det >= errbound:
        counts["B"] += 1
        return det, "B"
    if not (adxtail or bdxtail or cdxtail or adytail or bdytail or cdytail
            or adztail or bdztail or cdztail):
        counts["B"] += 1
        return stage_b.largest(), "B"

    errbound = ORIENT3D_C * permanent + RESULT_ERRBOUND * abs(det)
    det += ((adz * ((bdx * cdytail + cdy * bdxtail) - (bdy * cdxtail + cdx * bdytail))
             + adztail * (bdx * cdy - bdy * cdx))
            + (bdz * ((cdx * adytail + ady * cdxtail) - (cdy * adxtail + adx * cdytail))
               + bdztail * (cdx * ady - cdy * adx))
            + (cdz * ((adx * bdytail + bdy * adxtail) - (ady * bdxtail + bdx * adytail))
               + cdztail * (adx * bdy - ady * bdx)))
    if det >= errbound or -det >= errbound:
        counts["C"] += 1
        return det, "C"

    ex, ey = Expansion([adxtail, adx]), Expansion([adytail, ady])
    fx, fy = Expansion([bdxtail, bdx]), Expansion([bdytail, bdy])
    gx, gy = Expansion([cdxtail, cdx]), Expansion([cdytail, cdy])
    ez, fz, gz = Expansion([adztail, adz]), Expansion([bdztail, bdz]), Expansion([cdztail, cdz])
    total = ((fx * gy - gx * fy) * ez + (gx * ey - ex * gy) * fz) + (ex * fy - fx * ey) * gz
    counts["D"] += 1
    return total.largest(), "D"


def _insphere_stages(values):
    counts = _STAGED_COUNTS["insphere"]
    _, _, permanent = _insphere_filter(values)
    heads, tails = _differences(values, 3)
    stage_b = _insphere_formula(*[Expansion([h]) for h in heads])
    det = stage_b.estimate()
    errbound = INSPHERE_B * permanent
    if det >= errbound or -det >= errbound:
        counts["B"] += 1
        return det, "B"
    if not any(tails):
        counts["B"] += 1
        return stage_b.largest(), "B"
    total = _insphere_formula(*[Expansion([t, h]) for h, t in zip(heads, tails)])
    counts["D"] += 1
    return total.largest(), "D"
