"""Compiled mesh kernels of the vectorized triangulator (``vectorized.py``).

Mesh storage: triangle t owns half-edges 3t, 3t+1, 3t+2; ``F[h]`` is the origin
of half-edge h, which runs to ``F[next(h)]``; ``W[h]`` is its twin.  The mesh is
a triangulation of the sphere: besides the finite triangles (counterclockwise),
every hull edge a -> b carries a *ghost* triangle (b, a, INF) on its outer side,
INF being the symbolic vertex ``inf`` (label n, no coordinates).  So every
half-edge has a twin, a point outside the current hull lies in a ghost, and the
hull grows by the same splits and flips as the inside.

Geometric questions are asked from inside the loops, one row at a time, through
the compiled stage A of ``predicates._kernels`` (the float filter of
``IndexedPoints``, same formula, same operations, same bounds), then its adaptive
stages inside their exponent range and ``predicates._widekernels`` (exact for every
finite double: a wide-exponent filter, wide expansions) outside it, all with scalar
arguments.  So every finite row is decided in compiled code.  What remains of the
batch path: a row none of these answers (today only a zero cofactor of the
perturbation, which its precondition rules out) is looked up in the *answer table*,
exact signs that ``vectorized.py`` computed in batch (``predicates.indexed`` and
``vectorized.perturbed_incircle_signs``); a row not found there is written to the
*question buffer* and the item that needed it (a walk, a claim, an edge) waits: the
caller answers the whole buffer in one batch, stores the answers in the table and
runs the kernel again.  No kernel computes a sign any other way, so every decision
is an exact sign, and a float only chooses the order in which exact questions are
asked.

The answer table is keyed by the sorted labels (an orientation by three, with
d = -1; an InCircle by four) and stores the sign for the sorted order: both
determinants are alternating, so the sign of any order is the stored one times
the parity of the sorting permutation (the perturbed InCircle too, since the
perturbation belongs to the points, not to the argument positions).

Ghost edges (x, INF) and hull edges are decided as the symbolic perturbation
decides them, INF being the point lifted highest: the edge x - INF between
ghosts (x, INF, c) and (INF, x, d) is flipped iff orient(c, x, d) > 0 (x is a
reflex hull vertex), a finite edge with a ghost on one side never (it is a hull
edge).  An exact zero keeps the edge: collinear hull points stay hull vertices.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from predicates._kernels import (IC_HIGH, IC_LOW, O2_B, O2_C, O2_HIGH, O2_LOW, RESULT, SPLITTER, WORKSPACE,
                                 incircle_adapt, incircle_small, incircle_stage_a, orient2d_adapt, orient2d_bc,
                                 orient2d_stage_a)
from predicates._widekernels import fits as _fits
from predicates._widekernels import incircle_wide, orient2d_wide

UNKNOWN = 2           # stage A's mark for an undecided row, and "no answer stored"
LOCATED = 0           # point status: loc / onedge are valid
WALKING = 1           #               a walk is pending (new point, or paused on a question)

# Hashing in 32-bit words with an odd multiplier below 2**31, so that every product
# of a word (< 2**32) with it is below 2**63: exact in int64, compiled or not.
_MULT = np.int64(0x5BD1E995)
_LOW = np.int64(0xFFFFFFFF)


@njit(cache=True, inline="always")
def _next(h):
    return h - 2 if h % 3 == 2 else h + 1


@njit(cache=True, inline="always")
def _prev(h):
    return h + 2 if h % 3 == 0 else h - 1


@njit(cache=True, inline="always")
def _link(W, h, g):
    """Make half-edges h and g twins."""
    W[h] = g
    W[g] = h


@njit(cache=True, inline="always")
def _inf_at(F, t, inf):
    """Position (0..2) of INF in triangle t, or -1 for a finite triangle."""
    h = 3 * t
    if F[h] == inf:
        return 0
    if F[h + 1] == inf:
        return 1
    if F[h + 2] == inf:
        return 2
    return -1


# --------------------------------------------------------------------------- answers

@njit(cache=True, inline="always")
def _mix(h, x):
    """One word x (< 2**32) into the running hash h (< 2**32), murmur style."""
    x = (x * _MULT) & _LOW
    x ^= x >> 24
    x = (x * _MULT) & _LOW
    return ((h * _MULT) & _LOW) ^ x


@njit(cache=True, inline="always")
def _hash(a, b, c, d, mask):
    """Table slot of the sorted question (a, b, c, d); the final shifts spread every
    input bit over the low bits that the mask keeps."""
    h = _mix(np.int64(0x2545F491), np.int64(a))
    h = _mix(h, np.int64(b))
    h = _mix(h, np.int64(c))
    h = _mix(h, np.int64(d + 1))
    h ^= h >> 13
    h = (h * _MULT) & _LOW
    h ^= h >> 15
    return h & mask


@njit(cache=True, inline="always")
def _sorted_key(a, b, c, d):
    """(a, b, c, d) sorted ascending, and the parity (+1 / -1) of the sorting permutation;
    d = -1 (an orientation's key) stays last."""
    a = np.int64(a)
    b = np.int64(b)
    c = np.int64(c)
    d = np.int64(d)
    s = 1
    if d < 0:
        if a > b:
            a, b = b, a
            s = -s
        if b > c:
            b, c = c, b
            s = -s
        if a > b:
            a, b = b, a
            s = -s
        return a, b, c, d, s
    if a > b:
        a, b = b, a
        s = -s
    if c > d:
        c, d = d, c
        s = -s
    if a > c:
        a, c = c, a
        s = -s
    if b > d:
        b, d = d, b
        s = -s
    if b > c:
        b, c = c, b
        s = -s
    return a, b, c, d, s


@njit(cache=True)
def _lookup(keys, vals, a, b, c, d):
    """The stored sign of the question (a, b, c, d) (d = -1: orientation), or UNKNOWN."""
    x, y, z, w, s = _sorted_key(a, b, c, d)
    mask = keys.shape[0] - 1
    i = _hash(x, y, z, w, mask)
    while True:
        k = keys[i, 0]
        if k < 0:
            return UNKNOWN
        if k == x and keys[i, 1] == y and keys[i, 2] == z and keys[i, 3] == w:
            return vals[i] * s
        i = (i + 1) & mask


@njit(cache=True, inline="always")
def _store(keys, vals, a, b, c, d, sign):
    """Store the exact sign of question (a, b, c, d) (d = -1: orientation) unless it is
    there; returns 1 if it was new."""
    x, y, z, w, s = _sorted_key(a, b, c, d)
    mask = keys.shape[0] - 1
    i = _hash(x, y, z, w, mask)
    while True:
        if keys[i, 0] < 0:
            keys[i, 0] = x
            keys[i, 1] = y
            keys[i, 2] = z
            keys[i, 3] = w
            vals[i] = sign * s
            return 1
        if keys[i, 0] == x and keys[i, 1] == y and keys[i, 2] == z and keys[i, 3] == w:
            return 0
        i = (i + 1) & mask


@njit(cache=True)
def store_answers(keys, vals, rows, signs, count):
    """Store the exact signs ``signs[k]`` of questions ``rows[:, k]`` (labels; row 3 is
    -1 for an orientation) in the table (open addressing, which the caller keeps at most
    half full).  Returns the new number of entries, ``count`` plus those new."""
    for k in range(signs.size):
        count += _store(keys, vals, rows[0, k], rows[1, k], rows[2, k], rows[3, k], signs[k])
    return count


@njit(cache=True)
def rehash(keys, vals, new_keys, new_vals):
    """Move every entry of one table into a larger empty one."""
    mask = new_keys.shape[0] - 1
    for j in range(keys.shape[0]):
        if keys[j, 0] < 0:
            continue
        i = _hash(keys[j, 0], keys[j, 1], keys[j, 2], keys[j, 3], mask)
        while new_keys[i, 0] >= 0:
            i = (i + 1) & mask
        for c in range(4):
            new_keys[i, c] = keys[j, c]
        new_vals[i] = vals[j]


@njit(cache=True, inline="always")
def _ask(qrows, qn, a, b, c, d):
    """Write question (a, b, c, d) to the buffer, if it has room (else it is asked again
    on a later call)."""
    k = qn[0]
    if k < qrows.shape[1]:
        qrows[0, k] = a
        qrows[1, k] = b
        qrows[2, k] = c
        qrows[3, k] = d
        qn[0] = k + 1


@njit(cache=True, inline="always")
def _orient_row_in_range(ax, ay, bx, by, cx, cy, kc):
    low = kc[O2_LOW]
    high = kc[O2_HIGH]
    return (_fits(ax, low, high) & _fits(ay, low, high) & _fits(bx, low, high) & _fits(by, low, high)
            & _fits(cx, low, high) & _fits(cy, low, high))


@njit(cache=True, inline="always")
def _incircle_row_in_range(P, a, b, c, d, kc):
    low = kc[IC_LOW]
    high = kc[IC_HIGH]
    return (_fits(P[a, 0], low, high) & _fits(P[a, 1], low, high) & _fits(P[b, 0], low, high)
            & _fits(P[b, 1], low, high) & _fits(P[c, 0], low, high) & _fits(P[c, 1], low, high)
            & _fits(P[d, 0], low, high) & _fits(P[d, 1], low, high))


@njit(cache=True, inline="always")
def _orient(P, a, b, c, kc, keys, vals):
    """The exact orient2d sign of labels a, b, c: stage A; stages B and C inside their
    exponent range; then the wide stages of ``predicates._widekernels`` (filter and
    expansions, exact for every finite double) for stage D's rows and every row outside
    the range.  Scalar
    arguments only: a call that passes arrays to a compiled function, even one seldom
    taken, slowed the walks by a factor of three to five (the wide path allocates its
    own small arrays, on its rare exact branch).  Never UNKNOWN; ``keys`` and ``vals``
    are kept in the signature for the callers' symmetry with the InCircle rows."""
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0]
    by = P[b, 1]
    cx = P[c, 0]
    cy = P[c, 1]
    s = orient2d_stage_a(ax, ay, bx, by, cx, cy, kc[0])
    if s != UNKNOWN:
        return s
    if _orient_row_in_range(ax, ay, bx, by, cx, cy, kc):
        s = orient2d_bc(ax, ay, bx, by, cx, cy, kc[O2_LOW], kc[O2_HIGH], kc[O2_B], kc[O2_C], kc[RESULT],
                        kc[SPLITTER])
        if s != UNKNOWN:
            return s
    return orient2d_wide(ax, ay, bx, by, cx, cy)


@njit(cache=True, inline="always")
def _orient_bc(P, a, b, c, kc):
    """The exact orient2d sign of labels a, b, c from stages A, B and C (scalar calls
    only), or UNKNOWN."""
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0]
    by = P[b, 1]
    cx = P[c, 0]
    cy = P[c, 1]
    s = orient2d_stage_a(ax, ay, bx, by, cx, cy, kc[0])
    if s != UNKNOWN:
        return s
    return orient2d_bc(ax, ay, bx, by, cx, cy, kc[O2_LOW], kc[O2_HIGH], kc[O2_B], kc[O2_C], kc[RESULT], kc[SPLITTER])


@njit(cache=True, inline="always")
def _incircle_in_loop(P, rank, a, b, c, d, kc):
    """Lawson's second try at a row stage A left open, with scalar calls only (a call
    passing arrays costs its loop more than the arithmetic): exact small-integer
    differences (grids), the perturbation's cofactor on an exact zero.  UNKNOWN for
    the rows :func:`_exact_incircle` must take."""
    s = incircle_small(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1], P[d, 0], P[d, 1],
                       kc[IC_LOW], kc[IC_HIGH])
    if s != 0:
        return s
    ra = rank[a]
    rb = rank[b]
    rc = rank[c]
    rd = rank[d]
    top = max(max(ra, rb), max(rc, rd))
    if top == rd:
        return -1
    if top == ra:
        s = _orient_bc(P, b, c, d, kc)
    elif top == rb:
        s = _orient_bc(P, a, c, d, kc)
        if s != UNKNOWN:
            s = -s
    else:
        s = _orient_bc(P, a, b, d, kc)
    return UNKNOWN if s == 0 else s


@njit(cache=True)
def _exact_orient(P, a, b, c, kc, ws):
    """The exact orient2d sign of labels a, b, c from the compiled stages: stage A, the
    adaptive stages inside their range, ``orient2d_wide`` (any finite double) outside."""
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0]
    by = P[b, 1]
    cx = P[c, 0]
    cy = P[c, 1]
    s = orient2d_stage_a(ax, ay, bx, by, cx, cy, kc[0])
    if s != UNKNOWN:
        return s
    s = orient2d_adapt(ax, ay, bx, by, cx, cy, kc, ws)
    if s != UNKNOWN:
        return s
    return orient2d_wide(ax, ay, bx, by, cx, cy)


@njit(cache=True)
def _cocircular(P, rank, a, b, c, d, kc, ws):
    """The perturbed InCircle sign of labels a, b, c, d whose exact InCircle is zero
    (``_common.cocircular_sign``): the sign of the lift cofactor of the point of highest
    lexicographic rank (``rank[label]``), -orient(a, b, c) = -1 when it is d,
    orient(b, c, d) when a, -orient(a, c, d) when b, orient(a, b, d) when c, each
    exact for every finite double (:func:`_exact_orient`).  UNKNOWN only when that
    orientation is zero, which the precondition ((a, b, c) counterclockwise, distinct
    points) rules out: the batch path then raises."""
    ra = rank[a]
    rb = rank[b]
    rc = rank[c]
    rd = rank[d]
    top = max(max(ra, rb), max(rc, rd))
    if top == rd:
        return -1
    if top == ra:
        s = _exact_orient(P, b, c, d, kc, ws)
    elif top == rb:
        s = _exact_orient(P, a, c, d, kc, ws)
        if s != UNKNOWN:
            s = -s
    else:
        s = _exact_orient(P, a, b, d, kc, ws)
    return UNKNOWN if s == 0 else s


@njit(cache=True)
def _exact_incircle(P, rank, a, b, c, d, kc, ws):
    """The perturbed InCircle sign of labels a, b, c, d from the compiled stages: stage A,
    the adaptive stages inside their range, ``incircle_wide`` (any finite double)
    outside; an exact zero goes to the perturbation's cofactor (:func:`_cocircular`)."""
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0]
    by = P[b, 1]
    cx = P[c, 0]
    cy = P[c, 1]
    dx = P[d, 0]
    dy = P[d, 1]
    s = incircle_stage_a(ax, ay, bx, by, cx, cy, dx, dy, kc[1], kc[2], kc[3], kc[4], kc[5])
    if s != UNKNOWN:
        return s
    s = incircle_adapt(ax, ay, bx, by, cx, cy, dx, dy, kc, ws)
    if s == UNKNOWN:
        s = incircle_wide(ax, ay, bx, by, cx, cy, dx, dy)
    if s == 0:
        s = _cocircular(P, rank, a, b, c, d, kc, ws)
    return s


@njit(cache=True)
def answer(P, rank, qrows, qn, kc, keys, vals, count, ws):
    """Answer the buffered questions in compiled code (every finite row: the adaptive
    stages inside their range, ``predicates._widekernels`` outside): store the answers
    in the table (``count[0]`` entries, never past half its size) and keep the others
    (a full table, a zero cofactor), compacted, in the buffer for the caller's batch
    path.  Returns how many were stored (also added to ``count[1]``, and the calls to
    ``count[2]``).  ``ws``: a ``predicates._kernels.workspace()``."""
    room = keys.shape[0] // 2
    kept = 0
    stored = 0
    for k in range(qn[0]):
        a = qrows[0, k]
        b = qrows[1, k]
        c = qrows[2, k]
        d = qrows[3, k]
        s = UNKNOWN
        if count[0] < room:
            s = _exact_orient(P, a, b, c, kc, ws) if d < 0 else _exact_incircle(P, rank, a, b, c, d, kc, ws)
        if s == UNKNOWN:
            qrows[0, kept] = a
            qrows[1, kept] = b
            qrows[2, kept] = c
            qrows[3, kept] = d
            kept += 1
        else:
            count[0] += _store(keys, vals, a, b, c, d, s)
            stored += 1
    qn[0] = kept
    count[1] += stored
    count[2] += 1
    return stored


# --------------------------------------------------------------------------- point location

@njit(cache=True, inline="always")
def _walk_one(F, W, P, inf, q, t, limit, kc, keys, vals, qrows, qn, out):
    """Visibility walk of point q from triangle t: cross an edge that has q strictly
    on its right (one decided by stage A first, so undecided rows are asked only
    where they matter); stop in the closed finite triangle holding q, or in the
    ghost of a hull edge that has q strictly on its right.  Writes (triangle, edge
    index of a zero orientation or -1, steps) to ``out``; returns LOCATED, WALKING
    (stopped at triangle out[0] on a question now in the buffer) or -1 (no
    termination within ``limit`` steps: a bug)."""
    steps = 0
    while True:
        steps += 1
        if steps > limit:
            out[0] = t
            return -1
        h = 3 * t
        j = _inf_at(F, t, inf)
        if j >= 0:
            # ghost (x0, x1, INF): q is in it iff strictly left of x0 -> x1
            e = h + (j + 1) % 3
            s = _orient(P, F[e], F[_next(e)], q, kc, keys, vals)
            if s == UNKNOWN:
                _ask(qrows, qn, F[e], F[_next(e)], q, -1)
                out[0] = t
                return WALKING
            if s > 0:
                out[0] = t
                out[1] = -1
                out[2] = steps
                return LOCATED
            t = W[e] // 3
            continue
        cross = -1
        zero = -1
        unknown = 0
        for k in range(3):
            s = _orient(P, F[h + k], F[h + (k + 1) % 3], q, kc, keys, vals)
            if s < 0:
                cross = k
                break
            if s == 0:
                zero = k
            elif s == UNKNOWN:
                unknown += 1
        if cross >= 0:
            g = W[h + cross]
            t = g // 3
            if _inf_at(F, t, inf) >= 0:      # crossed a hull edge: q is strictly outside it
                out[0] = t
                out[1] = -1
                out[2] = steps
                return LOCATED
            continue
        if unknown:
            for k in range(3):
                a = F[h + k]
                b = F[h + (k + 1) % 3]
                if _orient(P, a, b, q, kc, keys, vals) == UNKNOWN:
                    _ask(qrows, qn, a, b, q, -1)
            out[0] = t
            return WALKING
        out[0] = t
        out[1] = zero
        out[2] = steps
        return LOCATED


@njit(cache=True)
def _walk_some(F, W, P, inf, pts, count, loc, onedge, state, limit, kc, keys, vals, qrows, qn, out, waiting):
    """Walk pts[:count] (all WALKING); those that wait go to ``waiting``.  Returns (how
    many wait, steps), or (-1 - k, 0) if the walk of pts[k] did not terminate."""
    waits = 0
    steps = 0
    for k in range(count):
        q = pts[k]
        out[2] = 0
        r = _walk_one(F, W, P, inf, q, loc[q], limit, kc, keys, vals, qrows, qn, out)
        if r < 0:
            return -1 - k, 0
        loc[q] = out[0]
        steps += out[2]
        if r == LOCATED:
            onedge[q] = out[1]
            state[q] = LOCATED
        else:
            waiting[waits] = q
            waits += 1
    return waits, steps


@njit(cache=True, nogil=True)
def walk_part(F, W, P, inf, pts, loc, onedge, state, limit, kc, keys, vals, qrows, qn):
    """One pass of the walks of ``pts`` (all WALKING), without answering questions and
    without the GIL, so that threads can walk disjoint parts of a batch at once (the
    mesh and the table are only read; each point writes its own entries).  Returns
    (points left waiting, steps), or (-1, 0) if a walk did not terminate."""
    out = np.zeros(3, np.int64)
    waiting = np.empty(pts.size, pts.dtype)
    n, steps = _walk_some(F, W, P, inf, pts, pts.size, loc, onedge, state, limit, kc, keys, vals, qrows, qn,
                          out, waiting)
    return (-1, 0) if n < 0 else (n, steps)


@njit(cache=True)
def walk(F, W, P, rank, inf, pts, loc, onedge, state, limit, kc, keys, vals, count, qrows, qn):
    """Walk every point q of ``pts`` whose ``state[q]`` is WALKING from ``loc[q]``;
    sets ``loc``, ``onedge`` and ``state`` (LOCATED, or WALKING while a question is
    pending).  Every orientation is decided in compiled code (:func:`_orient`), so
    walks wait only for what none of the compiled stages answers (:func:`answer`
    first; the kernel returns when every walk has ended or waits for the batch path).  Returns (points still walking, total
    steps), or (-1, 0) if a walk did not terminate (a bug)."""
    todo = np.empty(pts.size, pts.dtype)
    n = 0
    for k in range(pts.size):
        if state[pts[k]] == WALKING:
            todo[n] = pts[k]
            n += 1
    waiting = np.empty(n, pts.dtype)
    out = np.zeros(3, np.int64)
    ws = np.empty(0)
    total = 0
    while n:
        n, steps = _walk_some(F, W, P, inf, todo, n, loc, onedge, state, limit, kc, keys, vals, qrows, qn,
                              out, waiting)
        if n < 0:
            return -1, 0
        total += steps
        if not n:
            break
        if ws.size == 0:
            ws = np.empty(WORKSPACE)
        if not answer(P, rank, qrows, qn, kc, keys, vals, count, ws):
            break
        todo, waiting = waiting, todo
    return n, total


@njit(cache=True, inline="always")
def _closer(P, q, c, best, dist):
    """Make inserted point c q's start if it is nearer (in floats) than the one so far.
    The distance is max(|dx|, |dy|): no square to overflow or underflow, so points far
    from unit scale (mixed exponents) still compare (a squared distance was inf or 0
    for most of their pairs, and the first candidate won)."""
    dx = P[c, 0] - P[q, 0]
    dy = P[c, 1] - P[q, 1]
    d = max(abs(dx), abs(dy))
    if best[q] < 0 or d < dist[q]:
        best[q] = c
        dist[q] = d


@njit(cache=True)
def starts(P, pend, inserted, pend_by_rank, inserted_ranks, label_of_rank, rank, vtri, loc, state, dist):
    """Start each new point's walk at a triangle of a nearby inserted point: of the
    predecessor and successor among the inserted points along the curve (labels are
    curve positions; ``pend`` and ``inserted`` sorted) and in lexicographic order
    (``pend_by_rank``, ``inserted_ranks`` sorted by rank: along a line the curve can
    wander, the order of x cannot), the one nearest in floating-point distance.  Two
    merges of sorted lists, no search.  Only a choice of where a walk begins: the
    walk itself decides exactly.  ``dist``: scratch, one float per label.  Empty
    ``pend_by_rank`` and ``inserted_ranks``: the curve's neighbours only."""
    best = loc
    last = inserted.size - 1
    j = 0
    for k in range(pend.size):
        q = pend[k]
        best[q] = -1
        while j < last and inserted[j + 1] < q:
            j += 1
        _closer(P, q, inserted[j], best, dist)
        if j < last:
            _closer(P, q, inserted[j + 1], best, dist)
    j = 0
    last = inserted_ranks.size - 1
    for k in range(pend_by_rank.size):
        q = pend_by_rank[k]
        r = rank[q]
        while j < last and inserted_ranks[j + 1] < r:
            j += 1
        _closer(P, q, label_of_rank[inserted_ranks[j]], best, dist)
        if j < last:
            _closer(P, q, label_of_rank[inserted_ranks[j + 1]], best, dist)
    for k in range(pend.size):
        q = pend[k]
        loc[q] = vtri[best[q]]
        state[q] = WALKING


@njit(cache=True)
def renumber(F, W, m, n):
    """Reorder triangles 0..m-1 by their smallest vertex label (a curve position; ghosts
    by their smaller finite one), a counting sort on labels 0..n-1, so that triangles
    near in the plane are near in memory; twins follow.  Only while no point is
    pending (their ``loc`` would go stale)."""
    count = np.zeros(n + 2, dtype=np.int64)
    key = np.empty(m, dtype=np.int64)
    for t in range(m):
        k = min(F[3 * t], min(F[3 * t + 1], F[3 * t + 2]))
        key[t] = k
        count[k + 1] += 1
    for v in range(n + 1):
        count[v + 1] += count[v]
    inv = np.empty(m, dtype=np.int64)
    for t in range(m):
        inv[t] = count[key[t]]
        count[key[t]] += 1
    Fn = np.empty(3 * m, dtype=F.dtype)
    Wn = np.empty(3 * m, dtype=W.dtype)
    for t in range(m):
        i = inv[t]
        for j in range(3):
            Fn[3 * i + j] = F[3 * t + j]
            tw = W[3 * t + j]
            Wn[3 * i + j] = 3 * inv[tw // 3] + tw % 3
    F[:3 * m] = Fn
    W[:3 * m] = Wn


# --------------------------------------------------------------------------- insertion

@njit(cache=True, inline="always")
def _claim_key(q):
    """A pseudo-random priority of label q (distinct labels, distinct keys: an odd
    multiplier is a bijection modulo 2**32; exact in int64 for q < 2**31)."""
    return (np.int64(q) * _MULT) & _LOW


@njit(cache=True)
def _reach(F, P, inf, t, q):
    """How far beyond its hull edge point q lies in ghost t, in floats (twice the area of
    the triangle on the edge): only a choice of which point claims, never a decision."""
    j = _inf_at(F, t, inf)
    e = 3 * t + (j + 1) % 3
    x0 = F[e]
    x1 = F[_next(e)]
    ex = P[x1, 0] - P[x0, 0]
    ey = P[x1, 1] - P[x0, 1]
    r = ex * (P[q, 1] - P[x0, 1]) - ey * (P[q, 0] - P[x0, 0])
    if r != r:
        return np.inf                      # NaN (overflow): as far as can be
    return max(r, -np.finfo(np.float64).max)   # never -inf, the mark of "no claim"


@njit(cache=True)
def claims(F, P, inf, pend, loc, state, best, reach, out_t, out_p, anchor):
    """Every triangle holding located uninserted points claims one.  In a finite
    triangle, the point of largest label hash (a pseudo-random pick); in a ghost, the
    point farthest beyond its hull edge (``_reach``; like Quickhull, it takes many of
    the ghost's other points inside with it, so the hull grows in few rounds).  The
    result does not depend on the pick.  Claims come in the order of ``pend``.  Returns
    their number; ``best`` is left all -1 and ``reach`` all -inf.  ``anchor[q]``: a
    finite vertex of q's triangle (where q walks from if the round rewrites the
    triangle but inserts no point into it)."""
    for k in range(pend.size):
        q = pend[k]
        if state[q] != LOCATED:
            continue
        t = loc[q]
        v = F[3 * t]
        anchor[q] = v if v != inf else F[3 * t + 1]
        if _inf_at(F, t, inf) >= 0:
            r = _reach(F, P, inf, t, q)
            if r > reach[t]:
                reach[t] = r
        else:
            key = _claim_key(q)
            if key > best[t]:
                best[t] = key
    c = 0
    for k in range(pend.size):
        q = pend[k]
        if state[q] != LOCATED:
            continue
        t = loc[q]
        if _inf_at(F, t, inf) >= 0:
            if reach[t] == -np.inf or _reach(F, P, inf, t, q) != reach[t]:
                continue
            reach[t] = -np.inf      # one claim per triangle
        else:
            if best[t] != _claim_key(q):
                continue
            best[t] = -1
        out_t[c] = t
        out_p[c] = q
        c += 1
    return c


@njit(cache=True)
def still_pending(pend, state):
    """Drop the inserted points (state -1) from ``pend`` in place; returns how many remain."""
    kept = 0
    for k in range(pend.size):
        q = pend[k]
        if state[q] >= 0:
            pend[kept] = q
            kept += 1
    return kept


@njit(cache=True)
def moved(pend, loc, state, stamp, round_id, split_by, split_round_id, anchor, vtri):
    """Every pending point whose triangle this round rewrote walks again, from a
    triangle at the point inserted into that triangle (``split_by``, written this
    round, ``split_round_id``), else at a vertex the triangle had (``anchor``): both are near it, which
    a slot moved along by a cascade of flips need not be."""
    for k in range(pend.size):
        q = pend[k]
        t = loc[q]
        if stamp[t] == round_id:
            state[q] = WALKING
            loc[q] = vtri[split_by[t] if split_round_id[t] == round_id else anchor[q]]


@njit(cache=True)
def vertex_triangles(F, m, inf, vtri):
    """``vtri[v]``: a triangle with vertex v, for every vertex of triangles 0..m-1."""
    for h in range(3 * m):
        vtri[F[h]] = h // 3


@njit(cache=True, inline="always")
def _ghost_sides(F, W, t, inf):
    """For ghost t (x0, x1, INF): its finite half-edge x0 -> x1 (the reverse of hull edge
    x1 -> x0), the ghost of the hull edge before and the one after."""
    j = _inf_at(F, t, inf)
    e = 3 * t + (j + 1) % 3
    before = W[3 * t + (j + 2) % 3] // 3
    after = W[3 * t + j] // 3
    return e, before, after


@njit(cache=True)
def _footprint(F, W, P, inf, t, p, stamp, side, round_id, kc, keys, vals, qrows, qn, limit):
    """Reserve the ghosts a point p outside the hull (in ghost t) will rewrite: the
    ghosts of the hull edges it sees (strictly right of them: a contiguous chain
    through t), and mark the ghost on either side, whose edge must stay a hull edge.
    Claims whose chains are disjoint and hold no other claim's side ghost build
    disjoint fans, and the hull stays convex at the ends of every chain (p is not
    strictly right of a side edge).  Returns False, reserving nothing, when that
    cannot be granted (a ghost of the chain is reserved, rewritten or another's side;
    a side ghost rewritten) or a question is pending (then asked)."""
    ends = np.empty(2, np.int64)
    count = 1
    for direction in range(2):
        g = t
        while True:
            if stamp[g] == round_id or side[g] == round_id:
                return False
            e, before, after = _ghost_sides(F, W, g, inf)
            n = before if direction == 0 else after
            if stamp[n] == round_id:
                return False
            count += 1
            if count > limit:
                return False
            ne, nb, na = _ghost_sides(F, W, n, inf)
            s = _orient(P, F[ne], F[_next(ne)], p, kc, keys, vals)
            if s == UNKNOWN:
                _ask(qrows, qn, F[ne], F[_next(ne)], p, -1)
                return False
            if s <= 0:
                ends[direction] = n       # n's edge is not seen: the side ghost
                break
            g = n
    g = ends[0]
    side[g] = round_id
    g = _ghost_sides(F, W, g, inf)[2]
    while g != ends[1]:
        stamp[g] = round_id
        g = _ghost_sides(F, W, g, inf)[2]
    side[ends[1]] = round_id
    return True


@njit(cache=True, inline="always")
def _push(stack, ls, onstack, h):
    """Put half-edge h on the flip stack (``ls[0]`` entries) unless it is there."""
    if onstack[h] == 0:
        onstack[h] = 1
        stack[ls[0]] = h
        ls[0] += 1


@njit(cache=True, inline="always")
def _split_side(F, W, vtri, h, p, s):
    """One side of an edge split: the triangle of half-edge h = P0->P1 (apex A), with
    p on h, becomes (P1, A, p) and the fresh slot s gets (A, P0, p); both are linked
    to their outer neighbours and to each other (the caller links the sides across
    h).  Returns A."""
    x = h // 3
    p0 = F[h]
    p1 = F[_next(h)]
    apex = F[_prev(h)]
    w_out1 = W[_next(h)]
    w_out0 = W[_prev(h)]
    F[3 * x] = p1
    F[3 * x + 1] = apex
    F[3 * x + 2] = p
    F[3 * s] = apex
    F[3 * s + 1] = p0
    F[3 * s + 2] = p
    _link(W, 3 * x, w_out1)
    _link(W, 3 * s, w_out0)
    _link(W, 3 * x + 1, 3 * s + 2)
    vtri[p1] = x
    vtri[apex] = x
    vtri[p0] = s
    vtri[p] = x
    return apex


@njit(cache=True)
def split_round(F, W, P, inf, onedge, state, stamp, side, round_id, ct, cp, m, stack, ls, onstack,
                vtri, split_by, split_round_id, kc, keys, vals, qrows, qn):
    """Insert the claimed points ``cp`` into their triangles ``ct``, one claim after the
    other, skipping a claim that touches a triangle another claim of this round
    already rewrote (``stamp``).

    A point strictly inside a finite triangle splits it in three; a point on an edge
    (``onedge``) splits the two triangles of that edge in four (one of them a ghost on
    the hull); a point in a ghost splits the ghost in three (a finite triangle on the
    hull edge and two ghosts), after reserving the ghosts of the hull edges it sees
    (:func:`_footprint`): claims outside the hull whose reservations are granted
    build disjoint fans, so the round keeps a valid triangulation, and the flips
    that follow make the hull convex again.  New
    triangles take slots from m on; the edges opposite each new point go on the flip
    stack; ``vtri`` keeps a triangle at every vertex, ``split_by`` the point inserted
    into each claimed triangle this round (``split_round_id``).  Returns (m, points
    inserted)."""
    done = 0
    limit = m + 3
    for k in range(ct.size):
        t = ct[k]
        if stamp[t] == round_id:
            continue
        p = cp[k]
        e = onedge[p]
        ghost = _inf_at(F, t, inf) >= 0
        if ghost and not _footprint(F, W, P, inf, t, p, stamp, side, round_id, kc, keys, vals, qrows, qn, limit):
            continue
        if e < 0:
            a = F[3 * t]
            b = F[3 * t + 1]
            c = F[3 * t + 2]
            w_bc = W[3 * t + 1]
            w_ca = W[3 * t + 2]
            n1 = m
            n2 = m + 1
            m += 2
            # (a, b, p) stays in t, (b, c, p) in n1, (c, a, p) in n2
            F[3 * t + 2] = p
            F[3 * n1] = b
            F[3 * n1 + 1] = c
            F[3 * n1 + 2] = p
            F[3 * n2] = c
            F[3 * n2 + 1] = a
            F[3 * n2 + 2] = p
            _link(W, 3 * t + 1, 3 * n1 + 2)
            _link(W, 3 * t + 2, 3 * n2 + 1)
            _link(W, 3 * n1 + 1, 3 * n2 + 2)
            _link(W, 3 * n1, w_bc)
            _link(W, 3 * n2, w_ca)
            stamp[t] = round_id
            stamp[n1] = round_id
            stamp[n2] = round_id
            vtri[a] = t
            vtri[b] = t
            vtri[c] = n1
            vtri[p] = t
            split_by[t] = p
            split_round_id[t] = round_id
            _push(stack, ls, onstack, 3 * t)
            _push(stack, ls, onstack, 3 * n1)
            _push(stack, ls, onstack, 3 * n2)
        else:
            h = 3 * t + e
            g = W[h]
            u = g // 3
            if stamp[u] == round_id:
                continue
            # t = (a, b, c) with p on a->b becomes (b, c, p), plus (c, a, p) in s_ca;
            # across the edge u = (b, a, d) becomes (a, d, p), plus (d, b, p) in s_db
            s_ca = m
            s_db = m + 1
            m += 2
            _split_side(F, W, vtri, h, p, s_ca)
            _split_side(F, W, vtri, g, p, s_db)
            split_by[t] = p
            split_by[u] = p
            split_round_id[t] = round_id
            split_round_id[u] = round_id
            _link(W, 3 * u + 2, 3 * s_ca + 1)      # p->a / a->p
            _link(W, 3 * s_db + 1, 3 * t + 2)      # b->p / p->b
            stamp[t] = round_id
            stamp[s_ca] = round_id
            stamp[u] = round_id
            stamp[s_db] = round_id
            _push(stack, ls, onstack, 3 * t)
            _push(stack, ls, onstack, 3 * s_ca)
            _push(stack, ls, onstack, 3 * u)
            _push(stack, ls, onstack, 3 * s_db)
        state[p] = -1
        done += 1
    return m, done


# --------------------------------------------------------------------------- flipping

@njit(cache=True)
def _lawson_pass(F, W, P, rank, inf, stack, ls, onstack, parked, pmark, stamp, round_id, vtri, kc, ws, keys,
                 vals, qrows, qn):
    """Flips from the stack until it is empty: the loop of :func:`lawson` (see there),
    parking the edges whose sign is not known yet.  Returns the number of flips."""
    call = ls[2] + 1
    ls[2] = call
    for k in range(ls[1]):
        _push(stack, ls, onstack, parked[k])
    ls[1] = 0
    flips = 0
    while ls[0] > 0:
        ls[0] -= 1
        ls[3] += 1
        h = stack[ls[0]]
        onstack[h] = 0
        g = W[h]
        a = F[h]
        b = F[_next(h)]
        c = F[_prev(h)]
        d = F[_prev(g)]
        if c == inf or d == inf:
            continue
        if a == inf:
            s = _orient(P, b, c, d, kc, keys, vals)
        elif b == inf:
            s = _orient(P, c, a, d, kc, keys, vals)
        else:
            # stage A; inside the stages' range exact small-integer differences and the
            # perturbation's cofactor (scalar calls), then stages B-D; outside it the wide
            # kernels; the table only for what none of them answers
            s = incircle_stage_a(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1], P[d, 0], P[d, 1],
                                 kc[1], kc[2], kc[3], kc[4], kc[5])
            if s == UNKNOWN:
                ls[4] += 1
                if _incircle_row_in_range(P, a, b, c, d, kc):
                    s = _incircle_in_loop(P, rank, a, b, c, d, kc)
                    if s == UNKNOWN:
                        s = _exact_incircle(P, rank, a, b, c, d, kc, ws)
                else:
                    s = incircle_wide(P[a, 0], P[a, 1], P[b, 0], P[b, 1], P[c, 0], P[c, 1], P[d, 0], P[d, 1])
                    if s == 0:
                        s = _cocircular(P, rank, a, b, c, d, kc, ws)
                if s == UNKNOWN:
                    s = _lookup(keys, vals, a, b, c, d)
        if s == UNKNOWN:
            if pmark[h] != call:
                pmark[h] = call
                parked[ls[1]] = h
                ls[1] += 1
                if a == inf:
                    _ask(qrows, qn, b, c, d, -1)
                elif b == inf:
                    _ask(qrows, qn, c, a, d, -1)
                else:
                    _ask(qrows, qn, a, b, c, d)
            continue
        if s <= 0:
            continue
        t = h // 3
        u = g // 3
        w_ca = W[_prev(h)]
        w_bc = W[_next(h)]
        w_ad = W[_next(g)]
        w_db = W[_prev(g)]
        t3 = 3 * t
        u3 = 3 * u
        F[t3] = c
        F[t3 + 1] = a
        F[t3 + 2] = d
        F[u3] = d
        F[u3 + 1] = b
        F[u3 + 2] = c
        _link(W, t3, w_ca)
        _link(W, t3 + 1, w_ad)
        _link(W, u3, w_db)
        _link(W, u3 + 1, w_bc)
        _link(W, t3 + 2, u3 + 2)
        stamp[t] = round_id
        stamp[u] = round_id
        vtri[a] = t
        vtri[c] = t
        vtri[b] = u
        vtri[d] = u
        flips += 1
        ls[5] -= 1
        if ls[5] < 0:
            return flips        # over the round's bound: a bug (see lawson)
        _push(stack, ls, onstack, t3)
        _push(stack, ls, onstack, t3 + 1)
        _push(stack, ls, onstack, u3)
        _push(stack, ls, onstack, u3 + 1)
    return flips


@njit(cache=True)
def lawson(F, W, P, rank, inf, stack, ls, onstack, parked, pmark, stamp, round_id, vtri, kc, keys, vals, count,
           qrows, qn):
    """Lawson's flips from the stack of half-edges until every edge is locally Delaunay
    or waits for an answer.  ``ls`` = [stack size, parked count, call id]: the edges
    parked by the previous call go back on the stack first.  An edge a -> b of
    t = (a, b, c), twin in u = (b, a, d): a hull edge (c or d is INF) stays; a ghost
    edge (a or b is INF) flips iff its hull vertex is reflex; a finite one iff the
    perturbed InCircle(a, b, c, d) > 0.  An edge whose sign is not known yet is
    parked and its question asked (``ls[3]`` counts the edges tested, ``ls[4]`` the
    InCircle rows stages B-D took in the loop: calling them there does not slow it,
    unlike the walks); every finite row is answered there (stages B-D in their range,
    ``predicates._widekernels`` outside), so an edge waits only for a row none of them
    answers (:func:`answer`, then the caller's batch path).
    A flip turns t, u into (c, a, d), (d, b, c) and puts their four outer edges on
    the stack.  Returns the number of flips; ``ls[1]`` holds the edges parked for the
    next call.  ``ls[5]`` is the flips the round may still make: an edge flipped away
    never comes back (each flip lowers the lifted surface), so no correct round flips
    more often than there are edges; when it goes negative the loop stops there (the
    caller reports a bug instead of flipping forever)."""
    flips = 0
    ws = np.empty(WORKSPACE)
    while True:
        flips += _lawson_pass(F, W, P, rank, inf, stack, ls, onstack, parked, pmark, stamp, round_id, vtri, kc, ws,
                              keys, vals, qrows, qn)
        if ls[5] < 0:
            return flips
        if not ls[1]:
            return flips
        if not answer(P, rank, qrows, qn, kc, keys, vals, count, ws):
            return flips


# --------------------------------------------------------------------------- result

@njit(cache=True)
def finite_part(F, W, m, inf):
    """The finite triangles of the mesh, compacted: (V (k, 3), twins (3k,) with -1 for
    an edge whose twin is a ghost, i.e. a hull edge)."""
    new = np.full(m, -1, np.int64)
    k = 0
    for t in range(m):
        if F[3 * t] != inf and F[3 * t + 1] != inf and F[3 * t + 2] != inf:
            new[t] = k
            k += 1
    V = np.empty((k, 3), np.int64)
    Wf = np.empty(3 * k, np.int64)
    for t in range(m):
        i = new[t]
        if i < 0:
            continue
        for j in range(3):
            V[i, j] = F[3 * t + j]
            g = W[3 * t + j]
            u = new[g // 3]
            Wf[3 * i + j] = -1 if u < 0 else 3 * u + g % 3
    return V, Wf


# numba checks only this file's stamp; what the kernels took from these modules is
# compiled into them too (predicates.jitcache).
from predicates.jitcache import drop_stale_kernels  # noqa: E402

drop_stale_kernels(globals(), ("predicates._kernels", "predicates._widekernels", "predicates.bounds"))
