"""Stage A evaluated in float32 (numpy), with the double-precision bound: the filter trusts signs
that float32 rounding has already destroyed.  The fallback is exact (on the original doubles)."""

import numpy as np

from . import _core


def _run(predicate, coords):
    with np.errstate(all="ignore"):
        det, permanent, largest = _core.TERMS[predicate](*np.asarray(coords, dtype=np.float32))
        bound = _core.correct_bound(predicate, np.float64(permanent), np.float64(largest))
        if det > bound or -det > bound:
            return float(det)
    return _core.exact_value(predicate, coords)


def orient2d(*coords):
    return _run("orient2d", coords)


def incircle(*coords):
    return _run("incircle", coords)


def orient3d(*coords):
    return _run("orient3d", coords)


def insphere(*coords):
    return _run("insphere", coords)
