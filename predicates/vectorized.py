"""Exact signs of the predicates over whole numpy arrays of points.

``orient2d_signs(a, b, c)`` and friends take one array per point, shape (N, 2)
or (N, 3), row i of each forming the i-th query, and return an int8 array of
-1, 0, +1: the exact sign, in the conventions of the scalar predicates.

Stages (each vectorized; no Python loop per element):

``A``      the float filter of the scalar predicates, run over chunks of rows
           so that temporaries stay in cache and peak memory stays bounded;
``B``      (orient2d) exact products of the rounded differences, exact when
           those differences were, in float expansion arithmetic;
``exact``  the determinant of the rows the earlier stages left undecided, on
           integers: each double is ``m * 2**e`` with an integer m, every row
           is brought to its own smallest exponent; where a row's exponents
           span at most 9 bits the determinant is evaluated in int64 digit
           arithmetic (``limbs``), otherwise on Python integers held in numpy
           object arrays.  Exact for every finite double, subnormals and
           near-overflow values included.

Non-finite entries make the filter defer, and every deferred row is checked,
so a NaN or an infinity raises ``ValueError`` naming the argument and the row
without costing the fast path anything.
"""

from __future__ import annotations

import numpy as np

from ._validate import as_coordinate_array, first_nonfinite_row
from .bounds import (
    INCIRCLE_A_LIFTS, ORIENT2D_A_SQUARED_4, ORIENT2D_B, UNDERFLOW_GUARD,
    ORIENT2D_RANGE,
)
from . import exact as _exact_formulas
from .limbs import Limbs
from .adaptive import insphere_terms, orient3d_terms
from .expansion import two_diff, two_product, two_sum

__all__ = ["orient2d_signs", "incircle_signs", "orient3d_signs", "insphere_signs", "StageStats",
           "CHUNK_ROWS"]

CHUNK_ROWS = 1 << 13   # rows per filter chunk: temporaries of 64 KiB each fit in L2
EXACT_CHUNK_ROWS = 1 << 12   # rows per exact-stage chunk (measured: 1.7x faster than unchunked)


class StageStats:
    """Counts of decisions per stage, accumulated over the calls it is passed to.

    ``counts`` maps a stage name (``"A"``, ``"B"``, ``"exact"``) to the number
    of queries it decided; ``total`` is their sum.
    """

    def __init__(self):
        self.counts = {"A": 0, "B": 0, "exact": 0}

    def add(self, stage: str, n: int) -> None:
        """Record ``n`` decisions taken by ``stage``."""
        self.counts[stage] = self.counts.get(stage, 0) + int(n)

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    def __repr__(self) -> str:
        return f"StageStats({self.counts})"


def _prepare(function, names, arrays, dim):
    # no copy of the caller's arrays: the filter reads strided columns directly
    coords = [as_coordinate_array(n, x, dim, function=function, contiguous=False)
              for n, x in zip(names, arrays)]
    n = coords[0].shape[0]
    for name, arr in zip(names[1:], coords[1:]):
        if arr.shape[0] != n:
            raise ValueError(f"{function}(): argument {name} has {arr.shape[0]} rows but "
                             f"{names[0]} has {n}; every argument needs one row per query")
    return coords, n


def _check_finite(function, names, coords, rows):
    """Raise ValueError for the first non-finite entry among ``rows`` (indices)."""
    for name, arr in zip(names, coords):
        bad = first_nonfinite_row(arr[rows])
        if bad is not None:
            row = int(rows[bad])
            raise ValueError(f"{function}(): argument {name}, row {row}: {arr[row].tolist()} "
                             f"is not finite")


# --------------------------------------------------------------------------- exact stage

_DEGREE = {"orient2d": 2, "incircle": 4, "orient3d": 3, "insphere": 5}


def _drop_common_twos(d):
    """Divide each row of int64 ``d`` by the largest power of two dividing all its entries.

    The forms are homogeneous, so this keeps every sign; it makes integer and
    grid coordinates small enough for plain int64 evaluation.
    """
    nonzero = d != 0
    lowest = np.where(nonzero, d & -d, np.iinfo(np.int64).max)     # lowest set bit of each entry
    row_lowest = lowest.min(axis=1)
    power = np.where(nonzero.any(axis=1), np.log2(row_lowest.astype(np.float64)), 0).astype(np.int64)
    return d >> power[:, None]


def _exact_signs(name, block):
    """Exact signs of predicate ``name`` on the rows of ``block`` (M, k * dim) float64,
    the last ``dim`` columns being the point the others are differenced against.

    Every double is ``m * 2**e`` with an integer ``m`` of at most 53 bits.  Each
    row is scaled to its own smallest exponent, which makes every coordinate an
    integer.  Where a row's exponents span at most 9 bits those integers stay
    below 2**62 and the differences are taken in int64; the row's common power
    of two is divided out; rows whose differences are then small (integer
    grids, say) are evaluated in plain int64, the others in base-2**24 digit
    arithmetic (``limbs``).  Rows with wider exponent spans take the
    differences and the determinant on Python integers in object arrays.
    """
    if block.shape[0] > EXACT_CHUNK_ROWS:
        # in chunks, so that the digit arrays of every intermediate stay in cache
        return np.concatenate([_exact_signs(name, block[start:start + EXACT_CHUNK_ROWS])
                               for start in range(0, block.shape[0], EXACT_CHUNK_ROWS)])
    if block.shape[0] == 0:
        return np.zeros(0, dtype=np.int8)
    form, dim = _exact_formulas.DIFFERENCE_FORMS[name]
    mantissa, exponent = np.frexp(block)
    ints = (mantissa * 9007199254740992.0).astype(np.int64)          # exact: |m| < 1, 53 bits
    exponent = exponent.astype(np.int64)
    nonzero = ints != 0
    big = np.iinfo(np.int64).max
    row_min = np.where(nonzero, exponent, big).min(axis=1)
    row_max = np.where(nonzero, exponent, -big).max(axis=1)
    shift = np.where(nonzero, exponent - np.where(row_min == big, 0, row_min)[:, None], 0)
    narrow = (row_max - row_min) <= 9            # includes all-zero rows (max < min)
    out = np.empty(block.shape[0], dtype=np.int8)
    repeats = (block.shape[1] - dim) // dim
    if narrow.any():
        # int64 differences (|d| < 2**63), with the row's common power of two divided out
        scaled = np.left_shift(ints[narrow], shift[narrow])
        d = scaled[:, :-dim] - np.tile(scaled[:, -dim:], (1, repeats))
        d = _drop_common_twos(d)
        signs = np.empty(d.shape[0], dtype=np.int8)
        # Rows whose differences are small enough evaluate in plain int64: every
        # intermediate of a degree-g form in b-bit numbers stays below 2**(g*(b+1)+3).
        bits = np.frexp(np.abs(d).max(axis=1).astype(np.float64))[1]
        small = _DEGREE[name] * (bits + 1) + 3 <= 62
        if small.any():
            det = form(*[col for col in d[small].T])
            signs[small] = np.sign(det).astype(np.int8)
        rest = ~small
        if rest.any():
            columns = [Limbs.from_int64(col, max(1, int(np.abs(col).max()).bit_length()))
                       for col in d[rest].T]
            signs[rest] = form(*columns).sign()
        out[narrow] = signs
    wide = ~narrow
    if wide.any():
        scaled = np.left_shift(ints[wide].astype(object), shift[wide])
        d = scaled[:, :-dim] - np.tile(scaled[:, -dim:], (1, repeats))
        det = np.asarray(form(*[d[:, j] for j in range(d.shape[1])]), dtype=object)
        out[wide] = (det > 0).astype(np.int8) - (det < 0).astype(np.int8)
    return out


# --------------------------------------------------------------------------- orient2d

def _orient2d_filter(a, b, c, out):
    """Run the float filter over all rows; return the indices it left undecided."""
    n = a.shape[0]
    undecided = []
    size = min(CHUNK_ROWS, max(n, 1))
    acx = np.empty(size)
    bcx = np.empty(size)
    acy = np.empty(size)
    bcy = np.empty(size)
    with np.errstate(all="ignore"):
        for start in range(0, n, CHUNK_ROWS):
            stop = min(start + CHUNK_ROWS, n)
            m = stop - start
            x1, y1, x2, y2 = acx[:m], bcx[:m], acy[:m], bcy[:m]
            cx = c[start:stop, 0]
            cy = c[start:stop, 1]
            np.subtract(a[start:stop, 0], cx, out=x1)
            np.subtract(b[start:stop, 1], cy, out=y2)      # bcy
            np.subtract(a[start:stop, 1], cy, out=x2)      # acy
            np.subtract(b[start:stop, 0], cx, out=y1)      # bcx
            np.multiply(x1, y2, out=x1)                    # detleft
            np.multiply(x2, y1, out=x2)                    # detright
            np.subtract(x1, x2, out=y2)                    # det
            np.sign(y2, out=y1)
            out[start:stop] = y1
            # stage A on squares, as in the scalar orient2d (bounds.ORIENT2D_A_SQUARED_4)
            np.multiply(x1, x1, out=x1)
            np.multiply(x2, x2, out=x2)
            np.add(x1, x2, out=x1)
            np.multiply(x1, ORIENT2D_A_SQUARED_4, out=x1)
            np.multiply(y2, y2, out=y2)
            # NaN and inf (invalid or overflowing input) compare False: undecided, validated later
            undecided_mask = ~np.greater(y2, x1, out=np.empty(m, dtype=bool))
            if undecided_mask.any():
                undecided.append(np.flatnonzero(undecided_mask) + start)
    return np.concatenate(undecided) if undecided else np.zeros(0, dtype=np.int64)


def _orient2d_stage_b(a, b, c):
    """Vectorized stage B on rows already known to be finite.

    Returns ``(signs, decided)``: signs valid where ``decided`` is True.  Rows
    outside the float stages' safe range are never marked decided.
    """
    low, high = ORIENT2D_RANGE
    allc = np.concatenate([a, b, c], axis=1)
    mags = np.abs(allc)
    in_range = np.all((mags == 0) | ((mags >= 2.0 ** low) & (mags < 2.0 ** high)), axis=1)
    ax, ay, bx, by, cx, cy = (allc[:, j] for j in range(6))
    with np.errstate(all="ignore"):
        acx, acxt = two_diff(ax, cx)
        bcx, bcxt = two_diff(bx, cx)
        acy, acyt = two_diff(ay, cy)
        bcy, bcyt = two_diff(by, cy)
        l1, l0 = two_product(acx, bcy)
        r1, r0 = two_product(acy, bcx)
        # (l1 + l0) - (r1 + r0) as four nonoverlapping components, smallest first
        i, x0 = two_diff(l0, r0)
        j, mid = two_sum(l1, i)
        i, x1 = two_diff(mid, r1)
        x3, x2 = two_sum(j, i)
        det = x0 + x1 + x2 + x3
        errbound = ORIENT2D_B * (np.abs(l1) + np.abs(r1))
        confident = np.abs(det) >= errbound
        exact_diffs = (acxt == 0) & (bcxt == 0) & (acyt == 0) & (bcyt == 0)
        # With exact differences the expansion is the determinant: its sign is
        # that of its largest nonzero component.
        top = np.where(x3 != 0, x3, np.where(x2 != 0, x2, np.where(x1 != 0, x1, x0)))
    decided = in_range & (confident | exact_diffs)
    # rows outside the range may hold NaN here; they are not decided, so zero them first
    signs = np.where(decided, np.where(confident, np.sign(det), np.sign(top)), 0.0).astype(np.int8)
    return signs, decided


def orient2d_signs(a, b, c, *, stats: StageStats | None = None) -> np.ndarray:
    """Exact orient2d signs for rows of ``a``, ``b``, ``c`` (each shape (N, 2)).

    Returns int8 of shape (N,): +1 where (a[i], b[i], c[i]) turn
    counterclockwise, -1 clockwise, 0 collinear.  Raises ``ValueError`` when
    shapes disagree, data are not numeric, or an entry is NaN or infinite
    (naming the argument and row).  ``stats``, when given, accumulates how many
    rows each stage decided.
    """
    names = ("a", "b", "c")
    (a, b, c), n = _prepare("orient2d_signs", names, (a, b, c), 2)
    out = np.empty(n, dtype=np.int8)
    rows = _orient2d_filter(a, b, c, out)
    if stats is not None:
        stats.add("A", n - rows.size)
    if rows.size:
        _check_finite("orient2d_signs", names, (a, b, c), rows)
        sa, sb, sc = a[rows], b[rows], c[rows]
        signs, decided = _orient2d_stage_b(sa, sb, sc)
        out[rows[decided]] = signs[decided]
        rest = ~decided
        block = np.concatenate([sa[rest], sb[rest], sc[rest]], axis=1)
        out[rows[rest]] = _exact_signs("orient2d", block)
        if stats is not None:
            stats.add("B", int(decided.sum()))
            stats.add("exact", int(rest.sum()))
    return out


# --------------------------------------------------------------------------- incircle

def _incircle_filter(a, b, c, d, out):
    n = a.shape[0]
    undecided = []
    with np.errstate(all="ignore"):
        for start in range(0, n, CHUNK_ROWS):
            stop = min(start + CHUNK_ROWS, n)
            dx = d[start:stop, 0]
            dy = d[start:stop, 1]
            adx = a[start:stop, 0] - dx
            ady = a[start:stop, 1] - dy
            bdx = b[start:stop, 0] - dx
            bdy = b[start:stop, 1] - dy
            cdx = c[start:stop, 0] - dx
            cdy = c[start:stop, 1] - dy
            alift = adx * adx
            alift += ady * ady
            blift = bdx * bdx
            blift += bdy * bdy
            clift = cdx * cdx
            clift += cdy * cdy
            det = bdx * cdy
            det -= cdx * bdy
            det *= alift
            minor = cdx * ady
            minor -= adx * cdy
            minor *= blift
            det += minor
            np.multiply(adx, bdy, out=minor)
            minor -= bdx * ady
            minor *= clift
            det += minor
            # error bound from products of lifts (AM-GM, bounds.INCIRCLE_A_LIFTS)
            bound = alift * blift
            bound += blift * clift
            bound += clift * alift
            bound *= INCIRCLE_A_LIFTS
            guard = alift + blift
            guard += clift
            guard *= 2.0 * UNDERFLOW_GUARD
            guard += UNDERFLOW_GUARD
            bound += guard
            out[start:stop] = np.sign(det)
            np.abs(det, out=det)
            mask = det <= bound
            mask |= np.isnan(det)
            if mask.any():
                undecided.append(np.flatnonzero(mask) + start)
    return np.concatenate(undecided) if undecided else np.zeros(0, dtype=np.int64)


def incircle_signs(a, b, c, d, *, stats: StageStats | None = None) -> np.ndarray:
    """Exact incircle signs for rows of ``a``, ``b``, ``c``, ``d`` (each (N, 2)).

    +1 where d[i] lies inside the circle through a[i], b[i], c[i] (taken
    counterclockwise), -1 outside, 0 on it.  Errors and ``stats`` as for
    :func:`orient2d_signs`.
    """
    names = ("a", "b", "c", "d")
    (a, b, c, d), n = _prepare("incircle_signs", names, (a, b, c, d), 2)
    out = np.empty(n, dtype=np.int8)
    rows = _incircle_filter(a, b, c, d, out)
    if stats is not None:
        stats.add("A", n - rows.size)
    if rows.size:
        _check_finite("incircle_signs", names, (a, b, c, d), rows)
        block = np.concatenate([a[rows], b[rows], c[rows], d[rows]], axis=1)
        out[rows] = _exact_signs("incircle", block)
        if stats is not None:
            stats.add("exact", rows.size)
    return out


# --------------------------------------------------------------------------- orient3d

def _chunked_filter(terms, arrays, out):
    """Run a generic stage-A ``terms`` function over row chunks of ``arrays``.

    Writes the float signs to ``out`` and returns the indices of the rows the
    filter could not decide (NaN and infinities included).
    """
    n = arrays[0].shape[0]
    undecided = []
    with np.errstate(all="ignore"):
        for start in range(0, n, CHUNK_ROWS):
            stop = min(start + CHUNK_ROWS, n)
            columns = [arr[start:stop, j] for arr in arrays for j in range(arr.shape[1])]
            det, errbound = terms(*columns)[:2]
            out[start:stop] = np.sign(np.nan_to_num(det))
            mask = ~(np.abs(det) > errbound)
            if mask.any():
                undecided.append(np.flatnonzero(mask) + start)
    return np.concatenate(undecided) if undecided else np.zeros(0, dtype=np.int64)


def orient3d_signs(a, b, c, d, *, stats: StageStats | None = None) -> np.ndarray:
    """Exact orient3d signs for rows of ``a``, ``b``, ``c``, ``d`` (each (N, 3)).

    +1 where d[i] lies below the plane through a[i], b[i], c[i] (which appear
    counterclockwise seen from above), -1 above, 0 coplanar.  Errors and
    ``stats`` as for :func:`orient2d_signs`.
    """
    names = ("a", "b", "c", "d")
    (a, b, c, d), n = _prepare("orient3d_signs", names, (a, b, c, d), 3)
    out = np.empty(n, dtype=np.int8)
    rows = _chunked_filter(orient3d_terms, (a, b, c, d), out)
    if stats is not None:
        stats.add("A", n - rows.size)
    if rows.size:
        _check_finite("orient3d_signs", names, (a, b, c, d), rows)
        block = np.concatenate([a[rows], b[rows], c[rows], d[rows]], axis=1)
        out[rows] = _exact_signs("orient3d", block)
        if stats is not None:
            stats.add("exact", rows.size)
    return out


# --------------------------------------------------------------------------- insphere

def insphere_signs(a, b, c, d, e, *, stats: StageStats | None = None) -> np.ndarray:
    """Exact insphere signs for rows of ``a`` .. ``e`` (each (N, 3)).

    +1 where e[i] lies inside the sphere through a[i], b[i], c[i], d[i] when
    orient3d of those is positive (outside when it is negative), 0 on it.
    Errors and ``stats`` as for :func:`orient2d_signs`.
    """
    names = ("a", "b", "c", "d", "e")
    (a, b, c, d, e), n = _prepare("insphere_signs", names, (a, b, c, d, e), 3)
    out = np.empty(n, dtype=np.int8)
    rows = _chunked_filter(insphere_terms, (a, b, c, d, e), out)
    if stats is not None:
        stats.add("A", n - rows.size)
    if rows.size:
        _check_finite("insphere_signs", names, (a, b, c, d, e), rows)
        block = np.concatenate([a[rows], b[rows], c[rows], d[rows], e[rows]], axis=1)
        out[rows] = _exact_signs("insphere", block)
        if stats is not None:
            stats.add("exact", rows.size)
    return out
