"""Shewchuk's stage-A float determinants and permanents, for inputs that probe float filters.

Each ``*_terms`` function evaluates a predicate's determinant the way a
stage-A filter does (differences, products, sums, in the argument's float
type) and returns ``(det, permanent, largest)``: the float determinant, the
paper's permanent (the sum of absolute products that its error bound
``BOUND_A[predicate] * permanent`` multiplies), and the largest
``|difference|``.  The functions are generic: Python floats,
``numpy.float32`` and ``numpy.longdouble`` scalars, numpy arrays of rows,
and exact ``Fraction`` arguments all work.  Nothing here decides a sign:
``fuzz.strategies`` uses them to steer generated inputs towards the filters'
limits, the test mutants (``tests/mutants``) to build broken filters.
"""

from __future__ import annotations

from predicates.bounds import INCIRCLE_A, INSPHERE_A, ORIENT2D_A, ORIENT3D_A
from predicates.exact import DIFFERENCE_FORMS

__all__ = ["BOUND_A", "DEGREE", "DIM", "TERMS", "orient2d_terms", "incircle_terms",
           "orient3d_terms", "insphere_terms", "incircle_lifts"]

# Shewchuk's (1997) stage-A error-bound constants: derived in predicates.bounds, nowhere else.
BOUND_A = {"orient2d": ORIENT2D_A, "orient3d": ORIENT3D_A, "incircle": INCIRCLE_A, "insphere": INSPHERE_A}
DEGREE = {"orient2d": 2, "orient3d": 3, "incircle": 4, "insphere": 5}
DIM = {"orient2d": 2, "orient3d": 3, "incircle": 2, "insphere": 3}


def _largest(*values):
    if hasattr(values[0], "shape"):       # numpy rows: the element-wise maximum
        import numpy as np
        return np.max(np.abs(np.stack(values)), axis=0)
    return max(abs(v) for v in values)


def orient2d_terms(ax, ay, bx, by, cx, cy):
    """(det, permanent, largest |difference|) of orient2d in float arithmetic."""
    acx, bcx, acy, bcy = ax - cx, bx - cx, ay - cy, by - cy
    left, right = acx * bcy, acy * bcx
    return left - right, abs(left) + abs(right), _largest(acx, bcx, acy, bcy)


def orient3d_terms(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz):
    """(det, permanent, largest |difference|) of orient3d in float arithmetic."""
    adx, bdx, cdx = ax - dx, bx - dx, cx - dx
    ady, bdy, cdy = ay - dy, by - dy, cy - dy
    adz, bdz, cdz = az - dz, bz - dz, cz - dz
    bc, cb, ca, ac, ab, ba = bdx * cdy, cdx * bdy, cdx * ady, adx * cdy, adx * bdy, bdx * ady
    det = adz * (bc - cb) + bdz * (ca - ac) + cdz * (ab - ba)
    permanent = ((abs(bc) + abs(cb)) * abs(adz) + (abs(ca) + abs(ac)) * abs(bdz)
                 + (abs(ab) + abs(ba)) * abs(cdz))
    return det, permanent, _largest(adx, bdx, cdx, ady, bdy, cdy, adz, bdz, cdz)


def incircle_lifts(ax, ay, bx, by, cx, cy, dx, dy):
    """The six differences and the three lifts, rounded: the first step of incircle in float."""
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    return (adx, ady, bdx, bdy, cdx, cdy), (adx * adx + ady * ady, bdx * bdx + bdy * bdy, cdx * cdx + cdy * cdy)


def incircle_terms(*coords):
    """(det, permanent, largest |difference|) of incircle in float arithmetic (the paper's permanent)."""
    (adx, ady, bdx, bdy, cdx, cdy), (alift, blift, clift) = incircle_lifts(*coords)
    bc, cb, ca, ac, ab, ba = bdx * cdy, cdx * bdy, cdx * ady, adx * cdy, adx * bdy, bdx * ady
    det = alift * (bc - cb) + blift * (ca - ac) + clift * (ab - ba)
    permanent = (abs(bc) + abs(cb)) * alift + (abs(ca) + abs(ac)) * blift + (abs(ab) + abs(ba)) * clift
    return det, permanent, _largest(adx, ady, bdx, bdy, cdx, cdy)


def insphere_terms(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz, ex, ey, ez):
    """(det, permanent, largest |difference|) of insphere in float arithmetic (the paper's permanent)."""
    aex, bex, cex, dex = ax - ex, bx - ex, cx - ex, dx - ex
    aey, bey, cey, dey = ay - ey, by - ey, cy - ey, dy - ey
    aez, bez, cez, dez = az - ez, bz - ez, cz - ez, dz - ez
    # The determinant in Shewchuk's order of operations: the difference form
    # that predicates.exact evaluates on integers, here in float.
    form, _ = DIFFERENCE_FORMS["insphere"]
    det = form(aex, aey, aez, bex, bey, bez, cex, cey, cez, dex, dey, dez)
    alift = aex * aex + aey * aey + aez * aez
    blift = bex * bex + bey * bey + bez * bez
    clift = cex * cex + cey * cey + cez * cez
    dlift = dex * dex + dey * dey + dez * dez

    def pair(p, q, r, s):   # |p*q| + |r*s|, the permanent of a 2x2 minor
        return abs(p * q) + abs(r * s)

    permanent = ((pair(cex, dey, dex, cey) * abs(bez) + pair(dex, bey, bex, dey) * abs(cez)
                  + pair(bex, cey, cex, bey) * abs(dez)) * alift
                 + (pair(dex, aey, aex, dey) * abs(cez) + pair(aex, cey, cex, aey) * abs(dez)
                    + pair(cex, dey, dex, cey) * abs(aez)) * blift
                 + (pair(aex, bey, bex, aey) * abs(dez) + pair(bex, dey, dex, bey) * abs(aez)
                    + pair(dex, aey, aex, dey) * abs(bez)) * clift
                 + (pair(bex, cey, cex, bey) * abs(aez) + pair(cex, aey, aex, cey) * abs(bez)
                    + pair(aex, bey, bex, aey) * abs(cez)) * dlift)
    return det, permanent, _largest(aex, bex, cex, dex, aey, bey, cey, dey, aez, bez, cez, dez)


TERMS = {"orient2d": orient2d_terms, "orient3d": orient3d_terms, "incircle": incircle_terms,
         "insphere": insphere_terms}
