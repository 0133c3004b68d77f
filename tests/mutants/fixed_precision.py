"""Fixed-precision "exact" fallbacks: the determinant in 60-bit mpmath, or in numpy long double.

Both look exact on easy input and are wrong wherever the sign needs more bits
than they carry (near-degenerate input, exponent spreads); long double (64-bit
significand on x86, plain double elsewhere) also overflows and underflows.
"""

import mpmath
import numpy as np

from . import _core


def _mp(predicate, coords):
    with mpmath.workprec(60):
        det, _, _ = _core.TERMS[predicate](*[mpmath.mpf(c) for c in coords])
        return float(mpmath.sign(det))


def _long(predicate, coords):
    with np.errstate(all="ignore"):
        det, _, _ = _core.TERMS[predicate](*np.asarray(coords, dtype=np.longdouble))
    return float(det)


def orient2d(*coords):
    return _mp("orient2d", coords)


def incircle(*coords):
    return _mp("incircle", coords)


def orient3d(*coords):
    return _mp("orient3d", coords)


def insphere(*coords):
    return _mp("insphere", coords)


def orient2d_longdouble(*coords):
    return _long("orient2d", coords)


def incircle_longdouble(*coords):
    return _long("incircle", coords)


def orient3d_longdouble(*coords):
    return _long("orient3d", coords)


def insphere_longdouble(*coords):
    return _long("insphere", coords)
