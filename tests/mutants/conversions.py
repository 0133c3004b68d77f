"""Exact arithmetic on badly converted inputs, and exact values badly returned.

``*_repr15``: each double goes through ``format(x, ".15g")`` and back before an
exact determinant (the 17-digit form in ``controls`` round-trips and passes).
``*_float_result``: the exact determinant, returned as ``float(D)``: it
underflows to 0.0 (a false zero) and overflows (an exception).
``*_perturbed``: the exact sign with zeros broken towards +1, as if a symbolic
perturbation had leaked into the predicate.
"""

from fractions import Fraction

import predicates.exact

from ._core import exact_value
from .controls import digits


def _float_result(predicate, coords):
    d, s = getattr(predicates.exact, f"{predicate}_det")(*coords)
    return float(Fraction(int(d), 1 << int(s)))


def _perturbed(predicate, coords):
    return exact_value(predicate, coords) or 1.0


orient2d_repr15 = digits("orient2d", 15)
incircle_repr15 = digits("incircle", 15)
orient3d_repr15 = digits("orient3d", 15)
insphere_repr15 = digits("insphere", 15)


def orient2d_float_result(*c):
    return _float_result("orient2d", c)


def incircle_float_result(*c):
    return _float_result("incircle", c)


def orient3d_float_result(*c):
    return _float_result("orient3d", c)


def insphere_float_result(*c):
    return _float_result("insphere", c)


def orient2d_perturbed(*c):
    return _perturbed("orient2d", c)


def incircle_perturbed(*c):
    return _perturbed("incircle", c)


def orient3d_perturbed(*c):
    return _perturbed("orient3d", c)


def insphere_perturbed(*c):
    return _perturbed("insphere", c)
