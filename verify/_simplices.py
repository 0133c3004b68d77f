"""Shared combinatorics of oriented simplices: their faces, sorted and matched.

An oriented k-simplex ``(v0, ..., vk)`` has the boundary
``sum_i (-1)**i (v0, ..., vi-hat, ..., vk)``; :data:`FACES` lists, for
triangles (k = 2) and tetrahedra (k = 3), each face as vertex positions in an
order that carries that induced orientation.  For a positively oriented
tetrahedron these are its faces counterclockwise seen from outside; for a
counterclockwise triangle, its sides.

:func:`match_faces` sorts all faces of all simplices by their vertex set, so
that the faces of one vertex set are adjacent, and classifies every vertex set
as used once (a boundary face), twice (an interior face; the two uses must
have opposite orientation) or more.  Everything is a numpy sort and a few
comparisons: no Python loop over simplices.  Only integers are compared here;
no coordinate is read.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FACES", "FaceMatch", "group_flags", "match_faces"]

FACES = {
    3: np.array([[1, 2], [2, 0], [0, 1]]),
    4: np.array([[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]]),
}

_PACKED_BITS = 64   # tests lower this to exercise the lexsort path


def group_flags(keys_sorted: np.ndarray) -> np.ndarray:
    """``first[i]`` is True where a run of equal keys starts in the sorted array."""
    first = np.empty(keys_sorted.shape[0], dtype=bool)
    if first.size:
        first[0] = True
        np.not_equal(keys_sorted[1:], keys_sorted[:-1], out=first[1:])
    return first


def _parity3(a, b, c):
    """Parity (0 even, 1 odd) of the permutation sorting three distinct values."""
    return ((a > b).astype(np.int8) + (a > c) + (b > c)) & 1


class FaceMatch:
    """Faces of ``(M, k+1)`` oriented simplices, grouped by vertex set.

    A face record ``r`` is face ``r // M`` (a row of :data:`FACES`) of simplex
    ``r % M``.  ``single``: records of vertex sets used once (boundary faces).
    ``pair_first``, ``pair_second``: the two records of vertex sets used twice,
    ``pair_same``: True where both uses have the same orientation (a failure).
    ``crowded``: first record of each vertex set used three or more times and
    ``crowded_sizes`` how many times.  ``n_faces``: distinct vertex sets.
    ``oriented(records)`` gives the faces as vertex rows in their induced
    orientation.
    """

    def __init__(self, S, single, pair_first, pair_second, pair_same, crowded, crowded_sizes,
                 n_faces, sorted_records):
        self.S = S
        self.m = S.shape[0]
        self.single = single
        self.pair_first = pair_first
        self.pair_second = pair_second
        self.pair_same = pair_same
        self.crowded = crowded
        self.crowded_sizes = crowded_sizes
        self.n_faces = n_faces
        self._sorted = sorted_records   # records in sorted order, to list a crowded group

    def simplex(self, records):
        """Simplex index of each record."""
        return np.asarray(records) % self.m

    def position(self, records):
        """Which face (row of FACES) of its simplex each record is."""
        return np.asarray(records) // self.m

    def opposite(self, records):
        """The vertex of the simplex not on the face, for each record."""
        r = np.asarray(records)
        return self.S[r % self.m, r // self.m]

    def oriented(self, records):
        """The faces as vertex rows in their induced orientation, shape (len, k)."""
        r = np.asarray(records)
        table = FACES[self.S.shape[1]]
        return self.S[(r % self.m)[:, None], table[r // self.m]]

    def group_of(self, first_record, size):
        """All records of the crowded group starting at ``first_record``."""
        at = int(np.flatnonzero(self._sorted == first_record)[0])
        return self._sorted[at:at + size]


def match_faces(S: np.ndarray, n: int) -> FaceMatch:
    """Sort and match the faces of the oriented simplices ``S`` ((M, 3) or (M, 4), indices < n).

    Returns a :class:`FaceMatch`.  A face's key is its sorted vertex tuple
    with the parity of its induced orientation as the last component, packed
    into one uint64 when that fits (else ``np.lexsort`` on the columns), so
    the two uses of an interior face sort next to each other, even parity
    first.
    """
    m, width = S.shape
    table = FACES[width]
    k = width - 1
    count = m * width
    cols = [S[:, j] for j in range(width)]
    vb = max(int(n - 1).bit_length(), 1)
    # Face vertex columns, face by face (record r = i * m + t).
    fv = [np.concatenate([cols[table[i][j]] for i in range(width)]) for j in range(k)]
    if k == 3:
        parity = _parity3(*fv)
        lo = np.minimum(np.minimum(fv[0], fv[1]), fv[2])
        hi = np.maximum(np.maximum(fv[0], fv[1]), fv[2])
        mid = fv[0] + fv[1] + fv[2] - lo - hi
        keys_cols = [lo, mid, hi]
    else:
        parity = (fv[0] > fv[1]).astype(np.int8)
        keys_cols = [np.minimum(fv[0], fv[1]), np.maximum(fv[0], fv[1])]
    del fv
    if k * vb + 1 <= _PACKED_BITS:
        key = np.zeros(count, dtype=np.uint64)
        for col in keys_cols:
            key <<= np.uint64(vb)
            key |= col.view(np.uint64)
        key <<= np.uint64(1)
        key |= parity.astype(np.uint64)
        del keys_cols
        order = np.argsort(key)
        key = key[order]
        par_sorted = (key & np.uint64(1)).astype(np.int8)
        key >>= np.uint64(1)
        vertex_set = key
        first = group_flags(vertex_set)
        del vertex_set
    else:
        order = np.lexsort((parity,) + tuple(reversed(keys_cols)))
        first = np.zeros(count, dtype=bool)
        if count:
            first[0] = True
            for col in keys_cols:
                c = col[order]
                first[1:] |= c[1:] != c[:-1]
        par_sorted = parity[order]
    return _classify(S, order, first, par_sorted)


def _classify(S, order, first, par_sorted):
    """Groups of equal vertex sets from the run-start flags (no per-group index arrays)."""
    count = order.shape[0]
    ext = np.append(first, [True, True])
    n_faces = int(np.count_nonzero(first))
    starts, next1, next2 = ext[:-2], ext[1:-1], ext[2:]
    single_at = np.flatnonzero(starts & next1)
    pair_at = np.flatnonzero(starts & ~next1 & next2)
    crowd_at = np.flatnonzero(starts & ~next1 & ~next2)
    sizes = np.zeros(0, dtype=np.int64)
    if crowd_at.size:
        ends = np.flatnonzero(ext[1:count + 1])
        sizes = ends[np.searchsorted(ends, crowd_at)] - crowd_at + 1
    same = par_sorted[pair_at] == par_sorted[pair_at + 1]
    return FaceMatch(S, order[single_at], order[pair_at], order[pair_at + 1], same,
                     order[crowd_at], sizes, n_faces, order)


def as_simplices(value, n: int, width: int, what: str, function: str = "verify.check"):
    """Return ``(simplices int64 (M, width), bad_index bool (M, width) or None)``.

    ``what`` names the argument in messages (``"tetrahedra"``, ``"facets"``).
    Raises ``ValueError`` for data that cannot be indices at all (wrong shape,
    non-integers, strings); integer entries out of ``range(n)`` are flagged in
    ``bad_index`` (and replaced by 0) so that an ``input`` check can report them.
    """
    import numbers

    try:
        raw = np.asarray(value)
    except Exception as exc:   # ragged nested lists and the like
        raise ValueError(f"{function}(): argument {what} is not an array of indices: {exc}") from exc
    if raw.shape in ((0,), (0, width)):
        return np.zeros((0, width), dtype=np.int64), None
    if raw.ndim != 2 or raw.shape[1] != width:
        raise ValueError(f"{function}(): argument {what} must have shape (M, {width}), "
                         f"got {raw.shape}")
    kind = raw.dtype.kind
    if kind == "O":
        flat = raw.ravel().tolist()
        if all(isinstance(x, numbers.Integral) and not isinstance(x, bool) for x in flat):
            # Python ints may exceed 64 bits: compare them before any conversion.
            bad = np.array([not 0 <= int(x) < n for x in flat], dtype=bool).reshape(raw.shape)
            arr = np.array([int(x) if 0 <= int(x) < n else 0 for x in flat],
                           dtype=np.int64).reshape(raw.shape)
            return arr, (bad if bad.any() else None)
        if not all(isinstance(x, numbers.Real) and not isinstance(x, bool) for x in flat):
            odd = next(x for x in flat if not isinstance(x, numbers.Real) or isinstance(x, bool))
            raise ValueError(f"{function}(): argument {what} must hold integer indices, "
                             f"got {type(odd).__name__} {odd!r}")
        raw = np.array([float(x) for x in flat], dtype=np.float64).reshape(raw.shape)
        kind = "f"
    if kind == "f":
        integral = np.isfinite(raw) & (raw == np.floor(raw))
        if not integral.all():
            row = int(np.argwhere(~integral)[0][0])
            raise ValueError(f"{function}(): argument {what}, row {row}: {raw[row].tolist()} "
                             f"holds a value that is not an integer index")
    elif kind not in "iu":
        raise ValueError(f"{function}(): argument {what} must hold integer indices, "
                         f"got dtype {raw.dtype}")
    bad = (raw < 0) | (raw >= n)
    if bad.any():
        return np.ascontiguousarray(np.where(bad, 0, raw), dtype=np.int64), bad
    return np.ascontiguousarray(raw, dtype=np.int64), None
