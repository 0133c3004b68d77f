"""Stage A written as ``not (abs(det) <= bound)``: a NaN bound counts as decided.

With the underflow guard in place; only the comparison is wrong.  When a
product overflows, the bound is inf or NaN (0 * inf) and the float value is
returned instead of deferring (a NaN determinant too, in the plain forms).
"""

from . import _core
from ._core import variant


orient2d = variant("orient2d", nan_safe=False)
incircle = variant("incircle", nan_safe=False)
orient3d = variant("orient3d", nan_safe=False)
insphere = variant("insphere", nan_safe=False)


def incircle_lifts(*coords):
    """The scalar form of issue 8's bug 1: the permanent bounded by products of lifts (as our
    adaptive incircle does), tested as ``not (|det| <= bound)``.  One lift underflowing to 0 and
    another overflowing to inf make the bound 0 * inf = NaN while det is +-inf: its sign is trusted."""
    (adx, ady, bdx, bdy, cdx, cdy), (alift, blift, clift) = _core.incircle_lifts(*coords)
    det = (alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy)
           + clift * (adx * bdy - bdx * ady))
    bound = _core.correct_bound("incircle", alift * blift + blift * clift + clift * alift,
                                max(abs(v) for v in (adx, ady, bdx, bdy, cdx, cdy)))
    if not (abs(det) <= bound) and det == det:
        return det
    return _core.exact_value("incircle", coords)
