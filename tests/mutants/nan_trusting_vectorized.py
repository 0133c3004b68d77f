"""Vectorized stage A that takes ``~(|det| <= bound)`` as decided (issue 8, bug 1), in numpy.

``*_signs(rows)`` filters a (n, nargs) float64 array the way a vectorized
predicate does, with a correct underflow guard but the NaN-unsafe test: when
one lift underflows to 0 and another overflows to inf, the incircle bound
(products of lifts, AM-GM, as in our vectorized path) is 0 * inf = NaN, the
determinant is +-inf, and the float sign is trusted.  The scalar functions
call the batch function on one row, so the gate and the fuzzer can run it.
"""

import numpy as np

from . import _core


def _columns(rows, predicate):
    return [rows[:, i] for i in range(rows.shape[1])]


def signs(predicate: str, rows: np.ndarray) -> np.ndarray:
    """int8 signs of ``predicate`` on each row of ``rows``: float filter, exact fallback."""
    rows = np.asarray(rows, dtype=np.float64)
    with np.errstate(all="ignore"):
        cols = _columns(rows, predicate)
        if predicate == "incircle":
            (adx, ady, bdx, bdy, cdx, cdy), (alift, blift, clift) = _core.incircle_lifts(*cols)
            det = (alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy)
                   + clift * (adx * bdy - bdx * ady))
            permanent = alift * blift + blift * clift + clift * alift     # AM-GM bound of the permanent
            largest = np.max(np.abs(np.stack([adx, ady, bdx, bdy, cdx, cdy])), axis=0)
        else:
            det, permanent, _ = _core.TERMS[predicate](*cols)
            k = rows.shape[1] // _core.DIM[predicate]
            d = _core.DIM[predicate]
            base = rows[:, -d:]
            diffs = [rows[:, i] - base[:, i % d] for i in range(rows.shape[1] - d)]
            largest = np.max(np.abs(np.stack(diffs)), axis=0) if k > 1 else np.zeros(len(rows))
        bound = _core.correct_bound(predicate, permanent, largest)
        decided = ~(np.abs(det) <= bound)          # the bug: NaN compares False, so "decided"
        out = np.sign(np.nan_to_num(det, nan=0.0)).astype(np.int8)
    for i in np.flatnonzero(~decided):
        out[i] = int(_core.exact_value(predicate, rows[i].tolist()))
    return out


def orient2d(*coords):
    return float(signs("orient2d", np.array([coords]))[0])


def incircle(*coords):
    return float(signs("incircle", np.array([coords]))[0])


def orient3d(*coords):
    return float(signs("orient3d", np.array([coords]))[0])


def insphere(*coords):
    return float(signs("insphere", np.array([coords]))[0])
