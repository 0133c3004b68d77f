"""Exact predicates computed with gmpy2 integers alone, returning -1, 0 or 1.

Each double is converted exactly: ``x.as_integer_ratio()`` gives ``n / 2**k``;
all coordinates of one call are brought to the common denominator ``2**K`` (an
exact shift), and the determinant is evaluated on those integers.  The
determinants are homogeneous in the coordinate differences, so the common
positive scale never changes the sign.  No rounding happens anywhere, so these
functions are exact for every finite double, including subnormals and values
near overflow.

Signatures and sign conventions are those of the adaptive predicates
(Shewchuk's; see the package docstring).  Arguments are validated the same way.
"""

from __future__ import annotations

import gmpy2

from ._validate import check_scalars

__all__ = ["orient2d", "incircle", "orient3d", "insphere",
           "orient2d_det", "incircle_det", "orient3d_det", "insphere_det", "to_fraction_pair"]

_mpz = gmpy2.mpz


def scaled_integers(values) -> tuple[list, int]:
    """Return ``(ints, K)`` with ``values[i] == ints[i] / 2**K`` exactly (gmpy2 mpz)."""
    ratios = [v.as_integer_ratio() for v in values]
    shifts = [d.bit_length() - 1 for _, d in ratios]
    top = max(shifts)
    return [_mpz(n) << (top - k) for (n, _), k in zip(ratios, shifts)], top


def _sign(x) -> int:
    return (x > 0) - (x < 0)


# The determinants in difference form: each argument is a coordinate minus the
# same coordinate of the last point.  Written for any exact number type (mpz,
# Python int, numpy object arrays of ints, expansions).

def _orient2d_d(acx, acy, bcx, bcy):
    return acx * bcy - acy * bcx


def _incircle_d(adx, ady, bdx, bdy, cdx, cdy):
    return ((adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
            + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
            + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady))


def _orient3d_d(adx, ady, adz, bdx, bdy, bdz, cdx, cdy, cdz):
    return (adx * (bdy * cdz - bdz * cdy)
            + bdx * (cdy * adz - cdz * ady)
            + cdx * (ady * bdz - adz * bdy))


def _insphere_d(aex, aey, aez, bex, bey, bez, cex, cey, cez, dex, dey, dez):
    ab = aex * bey - bex * aey
    bc = bex * cey - cex * bey
    cd = cex * dey - dex * cey
    da = dex * aey - aex * dey
    ac = aex * cey - cex * aey
    bd = bex * dey - dex * bey
    abc = aez * bc - bez * ac + cez * ab
    bcd = bez * cd - cez * bd + dez * bc
    cda = cez * da + dez * ac + aez * cd
    dab = dez * ab + aez * bd + bez * da
    alift = aex * aex + aey * aey + aez * aez
    blift = bex * bex + bey * bey + bez * bez
    clift = cex * cex + cey * cey + cez * cez
    dlift = dex * dex + dey * dey + dez * dez
    return (dlift * abc - clift * dab) + (blift * cda - alift * bcd)


DIFFERENCE_FORMS = {"orient2d": (_orient2d_d, 2), "incircle": (_incircle_d, 2),
                    "orient3d": (_orient3d_d, 3), "insphere": (_insphere_d, 3)}


def _from_points(name):
    form, dim = DIFFERENCE_FORMS[name]

    def formula(*coords):
        base = coords[-dim:]
        return form(*[c - base[i % dim] for i, c in enumerate(coords[:-dim])])
    formula.__name__ = f"_{name}"
    return formula


_orient2d = _from_points("orient2d")
_incircle = _from_points("incircle")
_orient3d = _from_points("orient3d")
_insphere = _from_points("insphere")


# Degrees of the determinants in the coordinates: the value computed on the
# scaled integers equals the true determinant times 2**(degree * K).
_DEGREE = {"orient2d": 2, "orient3d": 3, "incircle": 4, "insphere": 5}


def _exact_det(name, formula, args):
    values = check_scalars(name, args)
    ints, top = scaled_integers(values)
    return formula(*ints), _DEGREE[name] * top


def orient2d_det(*args):
    """Return ``(D, s)``: the orient2d determinant is exactly ``D / 2**s`` (mpz D)."""
    return _exact_det("orient2d", _orient2d, args)


def orient3d_det(*args):
    """Return ``(D, s)``: the orient3d determinant is exactly ``D / 2**s`` (mpz D)."""
    return _exact_det("orient3d", _orient3d, args)


def incircle_det(*args):
    """Return ``(D, s)``: the incircle determinant is exactly ``D / 2**s`` (mpz D)."""
    return _exact_det("incircle", _incircle, args)


def insphere_det(*args):
    """Return ``(D, s)``: the insphere determinant is exactly ``D / 2**s`` (mpz D)."""
    return _exact_det("insphere", _insphere, args)


def to_fraction_pair(det_and_shift) -> tuple[int, int]:
    """Turn ``(D, s)`` into a reduced ``(numerator, denominator)`` pair of Python ints."""
    d, s = det_and_shift
    q = gmpy2.mpq(d, _mpz(1) << s)
    return int(q.numerator), int(q.denominator)


def orient2d(*args) -> int:
    """Exact sign of orient2d(ax, ay, bx, by, cx, cy): +1 iff a, b, c turn counterclockwise."""
    return _sign(orient2d_det(*args)[0])


def orient3d(*args) -> int:
    """Exact sign of orient3d(a, b, c, d) (12 floats): +1 iff d lies below the plane of
    a, b, c, which appear counterclockwise seen from above."""
    return _sign(orient3d_det(*args)[0])


def incircle(*args) -> int:
    """Exact sign of incircle(a, b, c, d) (8 floats): +1 iff d lies inside the circle
    through a, b, c when those are counterclockwise."""
    return _sign(incircle_det(*args)[0])


def insphere(*args) -> int:
    """Exact sign of insphere(a, b, c, d, e) (15 floats): +1 iff e lies inside the sphere
    through a, b, c, d when orient3d(a, b, c, d) > 0."""
    return _sign(insphere_det(*args)[0])
