"""Stages that drop a tail term.

``orient2d``: Shewchuk's stage C, returned without stage D: the exact products
of the rounded differences plus the first-order tail corrections, but never
the tail-times-tail term ``acxtail * bcytail - acytail * bcxtail``.
The others: the determinant evaluated exactly on the *rounded* differences,
that is, every difference's tail dropped (a "stage B" returned as final).
"""

import math
import warnings
from fractions import Fraction

from . import _core


def _split_difference(a, b):
    head = a - b
    return Fraction(head), Fraction(a) - Fraction(b) - Fraction(head)   # rounded value, exact tail


def orient2d(ax, ay, bx, by, cx, cy):
    if not all(abs(d) < 2.0 ** 1000 for d in (ax - cx, bx - cx, ay - cy, by - cy)):
        return _core.exact_value("orient2d", (ax, ay, bx, by, cx, cy))   # out of the stages' range
    acx, acxt = _split_difference(ax, cx)
    bcx, bcxt = _split_difference(bx, cx)
    acy, acyt = _split_difference(ay, cy)
    bcy, bcyt = _split_difference(by, cy)
    value = (acx * bcy - acy * bcx) + (acx * bcyt + bcy * acxt) - (acy * bcxt + bcx * acyt)
    return float((value > 0) - (value < 0))


def _rounded_difference_sign(predicate, coords):
    d = _core.DIM[predicate]
    base = coords[-d:]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        diffs = [c - base[i % d] for i, c in enumerate(coords[:-d])]      # rounded: the tails are gone
    if not all(math.isfinite(x) for x in diffs):
        return _core.exact_value(predicate, coords)                          # out of range: exact
    return _core.exact_value(predicate, diffs + [0.0] * d)                   # exact on the rounded values


def incircle(*coords):
    return _rounded_difference_sign("incircle", coords)


def orient3d(*coords):
    return _rounded_difference_sign("orient3d", coords)


def insphere(*coords):
    return _rounded_difference_sign("insphere", coords)
