"""A vectorized exact Delaunay triangulator: parallel insertion and flipping in
rounds over whole arrays, in the manner of GPU algorithms (gDel2D, Qi, Cao and
Tan 2013), with every geometric decision an exact sign from one batch of
``predicates.indexed.IndexedPoints`` questions (orient2d / incircle by index).

Points are the distinct points in lexicographic rank order (``_common``).

1. **Hull first, exactly.**  The strict convex hull (corners only) is found by
   pruning the lexicographically sorted chain in parallel: every point that does
   not make a strict left turn with its current chain neighbours is no corner and
   is dropped, until the lower and upper chains are strictly convex (Andrew's
   criterion, applied to all points of a pass at once; a sequential monotone
   chain finishes if pruning cascades).  Knowing the hull, the triangulation never
   needs a vertex outside the input: no bounding triangle, no coordinates made
   up, and hull edges are simply half-edges without a twin.  Points on a hull
   edge but not corners are inserted later by splitting that boundary edge.
2. **Start.**  The hull polygon is cut into ears, level by level (every other
   corner cut off), so the dual tree has logarithmic depth; every other point is
   located in it by a descent through that tree.
3. **Rounds.**  Every triangle that contains uninserted points picks one.  A
   point strictly inside splits its triangle in three; a point on an edge splits
   the two triangles of that edge in four (one in two on the hull).  Claims that
   touch the same triangle are resolved in point order (the first wins, so every
   round inserts at least one point).  Uninserted points of a split triangle move
   to the child containing them (closed triangles; one or three orientations).
4. **Flips.**  Edges whose triangles changed are tested with the symbolically
   perturbed InCircle (``_common.incircle_sign``, here in batch: an exact zero is
   decided by the orient2d cofactor of the highest-ranked point).  Illegal edges
   are flipped in conflict-free sets (an edge flips unless an earlier flip of the
   pass took one of its triangles, whose new edges are then tested again) until
   none is left;
   the points of a flipped pair are relocated by one orientation against the new
   diagonal.  Each round therefore ends with the Delaunay triangulation of the
   inserted points, and the perturbation makes it unique, so the result equals
   the other methods' triangle for triangle.

Storage: triangle t has vertices ``V[t] = (v0, v1, v2)`` counterclockwise; its
half-edge ``3t + i`` runs from ``V[t, i]`` to ``V[t, (i + 1) % 3]``, and
``W[3t + i]`` is the opposite half-edge in the neighbouring triangle, or -1 on
the hull.  The mesh updates between two batches of questions are compiled loops
(``_vkernels``): they apply a step's answers and write the next step's questions,
and never evaluate a predicate themselves.
"""

from __future__ import annotations

import time

import numpy as np

import predicates
from predicates.indexed import IndexedPoints

from . import _vkernels as _k
from .incremental import hilbert_index


__all__ = ["build", "extract", "strict_hull", "perturbed_incircle_signs"]

_IDX = np.int32         # vertex, triangle and half-edge indices (6n < 2**31)
_NEXT = np.array([1, 2, 0], dtype=_IDX)
_FIRST_BATCH = 4096      # points of the first batch (located in the ear triangulation)
_BATCH_GROWTH = 2.0      # each later batch: this many times the points inserted so far


class _Clock:
    """Optional profile of :func:`build`: seconds per phase, and within each phase the
    seconds spent in the predicates' batch functions (the rest is index arithmetic,
    gathers and scatters)."""

    def __init__(self):
        self.phase = "hull"
        self.mark = time.perf_counter()
        self.total = {}
        self.predicates = {}

    def enter(self, phase):
        now = time.perf_counter()
        self.total[self.phase] = self.total.get(self.phase, 0.0) + now - self.mark
        self.phase, self.mark = phase, now

    def report(self) -> dict:
        self.enter(self.phase)
        return {phase: {"seconds": sec, "predicates": self.predicates.get(phase, 0.0)}
                for phase, sec in self.total.items()}


_clock = None          # the active _Clock while build(profile=True) runs


def _timed(function, *arrays):
    if _clock is None:
        return function(*arrays)
    start = time.perf_counter()
    out = function(*arrays)
    _clock.predicates[_clock.phase] = _clock.predicates.get(_clock.phase, 0.0) + time.perf_counter() - start
    return out


def _phase(name):
    if _clock is not None:
        _clock.enter(name)


def _table(P) -> IndexedPoints:
    """``P`` as a validated point table (no copy when it already is one)."""
    return P if isinstance(P, IndexedPoints) else IndexedPoints(P)


def _orient(T, a, b, c):
    """Exact orient2d signs (int8) of rows a, b, c (int arrays) of the table T."""
    return _timed(T.orient2d, a, b, c)


def perturbed_incircle_signs(P, a, b, c, d, rank=None) -> np.ndarray:
    """Signs of the symbolically perturbed InCircle of rank rows (a, b, c, d), in batch.

    The same decision as ``_common.incircle_sign`` row by row: the exact sign of
    ``predicates.incircle_signs``; on an exact zero, the sign of the lift cofactor
    of the highest-ranked point (``-orient(a, b, c)`` = -1 when it is d,
    ``orient(b, c, d)`` when a, ``-orient(a, c, d)`` when b, ``orient(a, b, d)``
    when c).  Precondition: each (a, b, c) is counterclockwise and the four ranks
    of a row are distinct.  ``rank``, when given, maps the labels a, b, c, d (rows of
    P, an (n, 2) array or a ``predicates.IndexedPoints``) to their lexicographic ranks;
    by default the labels are the ranks.  Raises ``RuntimeError`` if a deciding cofactor is
    zero, which the precondition rules out.
    """
    P = _table(P)
    s = _timed(P.incircle, a, b, c, d)
    zero = np.flatnonzero(s == 0)
    if zero.size:
        za, zb, zc, zd = a[zero], b[zero], c[zero], d[zero]
        ra, rb, rc, rd = (x if rank is None else rank.take(x) for x in (za, zb, zc, zd))
        top = np.maximum(np.maximum(ra, rb), np.maximum(rc, rd))
        out = np.full(zero.size, -1, dtype=np.int8)          # top == d
        # cofactor rows: top a -> +orient(b, c, d); b -> -orient(a, c, d); c -> +orient(a, b, d)
        on_a, on_b, on_c = top == ra, top == rb, top == rc
        rest = on_a | on_b | on_c
        if rest.any():
            first = np.where(on_a, zb, za)[rest]
            second = np.where(on_c, zb, zc)[rest]
            cof = _orient(P, first, second, zd[rest]).astype(np.int8)
            if not cof.all():
                raise RuntimeError("triangulate: perturbed incircle called on collinear ranks; "
                                   "this is a bug, please report it with the input")
            cof[on_b[rest]] *= -1
            out[rest] = cof
        s[zero] = out
    return s


# --------------------------------------------------------------------------- hull

def _chain_sequential(P, chain) -> np.ndarray:
    """Andrew's monotone chain over ``chain`` (ranks in the chain's order), strict turns."""
    orient = predicates.orient2d
    P = _table(P).points
    xs = P[chain, 0].tolist()
    ys = P[chain, 1].tolist()
    stack = []
    for r in range(len(xs)):
        while len(stack) >= 2:
            p, q = stack[-2], stack[-1]
            if orient(xs[p], ys[p], xs[q], ys[q], xs[r], ys[r]) > 0:
                break
            stack.pop()
        stack.append(r)
    return chain[np.asarray(stack, dtype=np.int64)]


def _chain(P, chain, passes: int = 24) -> np.ndarray:
    """The strictly convex chain (left turns only) from chain[0] to chain[-1]."""
    P = _table(P)
    for _ in range(passes):
        if len(chain) < 3:
            return chain
        turn = _orient(P, chain[:-2], chain[1:-1], chain[2:])
        keep = np.ones(len(chain), dtype=bool)
        keep[1:-1] = turn > 0
        if keep.all():
            return chain
        # A non-left turn at a point, with neighbours still in the set, proves it no corner.
        chain = chain[keep]
    return _chain_sequential(P, chain)


def strict_hull(P) -> np.ndarray:
    """Corners of the convex hull of distinct lexicographically sorted points P (k, 2),
    counterclockwise from rank 0, collinear boundary points excluded.  Needs points
    that are not all collinear.  ``P``: an array or a ``predicates.IndexedPoints``."""
    P = _table(P)
    n = len(P)
    # Only points strictly right of the line from rank 0 to rank n - 1 can be corners
    # of the lower chain, only points strictly left of it corners of the upper one.
    side = _orient(P, np.zeros(n, dtype=np.int64), np.full(n, n - 1, dtype=np.int64), np.arange(n))
    side[0] = side[n - 1] = 0
    ends = (np.arange(n) == 0) | (np.arange(n) == n - 1)
    lower = _chain(P, np.flatnonzero(ends | (side < 0)))
    upper = _chain(P, np.flatnonzero(ends | (side > 0))[::-1].copy())
    return np.concatenate([lower[:-1], upper[:-1]])


def _ears(hull: np.ndarray) -> np.ndarray:
    """Triangles (k - 2, 3) cutting the convex polygon ``hull`` into ears, level by level,
    so that the dual tree has depth O(log k)."""
    tris = []
    ring = hull
    while len(ring) >= 3:
        if len(ring) == 3:
            tris.append(ring[None, :])
            break
        k = len(ring)
        pairs = k // 2
        first = ring[0:2 * pairs:2]
        second = ring[1:2 * pairs:2]
        third = ring[(np.arange(pairs) * 2 + 2) % k]
        tris.append(np.column_stack([first, second, third]))
        ring = ring[0::2]
    return np.concatenate(tris)


def _twins(V: np.ndarray) -> np.ndarray:
    """Twin half-edges of a triangulation given by V (m, 3), -1 for boundary half-edges."""
    m = len(V)
    org = V.ravel()
    dst = V[:, _NEXT].ravel()
    width = int(V.max()) + 1
    key = org * width + dst
    rev = dst * width + org
    order = np.argsort(key, kind="stable")
    pos = np.searchsorted(key[order], rev)
    pos = np.minimum(pos, 3 * m - 1)
    found = key[order[pos]] == rev
    return np.where(found, order[pos], -1).astype(np.int64)


def _curve_keys(P) -> np.ndarray:
    """Position of each point of lexicographically sorted P along a Hilbert curve of
    its (x rank, y rank) cell, about 4 cells per point: ranks, not coordinates, so
    any magnitude is fine, and only memory locality depends on it."""
    n = len(P)
    y_rank = np.empty(n, dtype=np.int64)
    y_rank[np.argsort(P[:, 1])] = np.arange(n)
    bits = max(1, min(16, int(np.ceil(np.log2(max(n, 2)) / 2)) + 1))
    cells = 1 << bits
    return hilbert_index((np.arange(n, dtype=np.int64) * cells) // n, (y_rank * cells) // n, bits)


# --------------------------------------------------------------------------- the mesh

class _Mesh:
    """Triangles (``V``, flat ``F``), twins ``W``, the lists of uninserted points per
    triangle (``head``, ``link``, ``loc``; see ``_vkernels``) and the work buffers the
    kernels write into, all allocated once for at most ``n_tri_max`` triangles."""

    def __init__(self, P, n_tri_max):
        n = len(P)
        self.P = P
        self.V = np.zeros((n_tri_max, 3), dtype=_IDX)
        self.F = self.V.reshape(-1)         # flat view: vertex of half-edge h is F[h]
        # Slots are initialised when they come into use (the ears here, later ones by
        # _vkernels._new_slot): touching 2n triangles up front costs more than it saves.
        self.W = np.empty(3 * n_tri_max, dtype=_IDX)
        self.head = np.empty(n_tri_max, dtype=_IDX)
        self.link = np.empty(n, dtype=_IDX)
        self.loc = np.empty(n, dtype=_IDX)
        self.best = np.empty(n_tri_max, dtype=np.int64)
        self.tstamp = np.zeros(n_tri_max, dtype=np.int32)     # last round / pass that rewrote a triangle
        self.estamp = np.zeros(3 * n_tri_max, dtype=np.int32)  # last pass that asked about an edge
        self.stamp = 0
        # work buffers: claims, dirty edges, questions, relocation requests
        self.claim_t = np.empty(n, dtype=_IDX)
        self.claim_p = np.empty(n, dtype=_IDX)
        self.dirty = np.empty(4 * n + 16, dtype=_IDX)
        self.edges = np.empty(3 * n_tri_max, dtype=_IDX)
        self.qrows = np.empty((4, 3 * n_tri_max), dtype=_IDX)
        self.rq = np.empty(n, dtype=_IDX)
        self.rrow = np.empty(n, dtype=_IDX)
        self.rcand = np.empty((n, 3), dtype=_IDX)
        self.rows = np.empty((3, 3 * n), dtype=_IDX)
        self.m = 0
        self.rounds = 0
        self.batches = 0
        self.vtri = np.zeros(n, dtype=np.int64)   # a triangle at each inserted vertex
        self.flips = 0
        self.flip_passes = 0

    def next_stamp(self) -> int:
        self.stamp += 1
        return self.stamp

    def relocate(self, nq, nr):
        """Answer the ``nq`` queued relocation requests (``nr`` orient2d rows) in one batch."""
        if nq:
            rows = self.rows
            signs = _orient(self.P, rows[0, :nr], rows[1, :nr], rows[2, :nr])
            _k.relocate(self.rq[:nq], self.rrow[:nq], self.rcand[:nq], signs, self.loc, self.head, self.link)


def build(P, *, seed: int = 0, profile: bool = False):
    """Triangulate distinct, lexicographically ranked points P (n, 2) that are not all
    collinear.  Returns ``(V, W, stats)``: triangles (m, 3) of ranks, counterclockwise,
    their twin half-edges, and a dict of counts (batches, rounds, flips, flip passes,
    hull corners); with ``profile=True`` also ``stats["profile"]``, seconds per phase
    (hull, locate, insert, relocate, flip) with the predicates' share of each.
    ``seed`` changes the batches, never the result."""
    global _clock
    if profile:
        _clock = _Clock()
    try:
        V, W, stats = _build(P, seed)
        if profile:
            stats["profile"] = _clock.report()
    finally:
        _clock = None
    return V, W, stats


def _build(P, seed):
    n = len(P)
    P = np.ascontiguousarray(P, dtype=np.float64)
    _phase("hull")
    hull_ranks = strict_hull(IndexedPoints(P))
    # Internally a point's label is its position along a space-filling curve, so that
    # nearby points, and the triangles made from them, sit nearby in memory (the
    # gathers and scatters below are memory-bound); ranks decide the perturbation.
    rank = np.argsort(_curve_keys(P))   # deterministic; ties only cost locality
    label = np.empty(n, dtype=np.int64)
    label[rank] = np.arange(n)
    P = IndexedPoints(P[rank])
    hull = label[hull_ranks]
    mesh = _Mesh(P, 2 * n)
    mesh.rank = rank
    V, W = mesh.V, mesh.W
    init = _ears(hull)
    m = len(init)
    V[:m] = init
    W[:3 * m] = _twins(init)
    mesh.head[:m] = -1
    mesh.best[:m] = -1
    mesh.m = m
    is_corner = np.zeros(n, dtype=bool)
    is_corner[hull] = True
    rest = np.random.default_rng(seed).permutation(np.flatnonzero(~is_corner)).astype(_IDX)
    _flip_all(mesh, np.arange(3 * m, dtype=_IDX))
    # Batches of geometrically growing size (a BRIO without the bias): each is located
    # by a walk from a triangle at the previously inserted point nearest along the
    # curve (labels are curve positions), then inserted in rounds.
    inserted = np.sort(hull)
    done = 0
    while done < rest.size:
        size = max(_FIRST_BATCH, int(_BATCH_GROWTH * (done + len(hull))))
        pend = np.sort(rest[done:done + size])
        _phase("locate")
        if done == 0:
            start = np.full(pend.size, m - 1, dtype=np.int64)
        else:
            _k.renumber(mesh.F, mesh.W, m, n)     # no point is pending between batches
            mesh.vtri[mesh.F[:3 * m]] = np.arange(3 * m) // 3
            near = np.searchsorted(inserted, pend).clip(0, inserted.size - 1)
            start = mesh.vtri[inserted[near]]
        done += pend.size
        _k.fill_lists(pend, _walk(mesh, start, pend), mesh.loc, mesh.head, mesh.link)
        batch = pend.copy()          # the rounds compact pend in place
        while pend.size:
            _phase("insert")
            m, pend, dirty = _insert_round(mesh, m, pend)
            mesh.rounds += 1
            mesh.m = m
            _flip_all(mesh, dirty)
        inserted = np.sort(np.concatenate([inserted, batch]))
        mesh.batches += 1
    stats = {"batches": mesh.batches, "rounds": mesh.rounds, "flips": mesh.flips,
             "flip_passes": mesh.flip_passes,
             "hull_corners": len(hull)}
    return rank.take(V[:m]), W[:3 * m].copy(), stats


def _walk(mesh, start, q) -> np.ndarray:
    """Triangle (closed) containing each point q, found by walking from triangle
    ``start[i]`` across any edge that has q strictly on its right (every step one
    batch of orient2d questions, three per walking point).

    Terminates on the ear triangulation (its dual is a tree and each step enters the
    side of a chord that contains q) and on a (perturbed) Delaunay triangulation,
    where the "in front of" relation seen from q is acyclic (Edelsbrunner 1990).
    Every q lies in the hull, so no step leaves it.
    """
    where = np.array(start, dtype=np.int64)
    active = np.arange(q.size, dtype=np.int64)
    rows = np.empty((3, 3 * q.size), dtype=_IDX)
    out = np.empty(q.size, dtype=np.int64)
    steps = 0
    while active.size:
        _k.walk_rows(mesh.F, where, q, active, rows)
        k = 3 * active.size
        signs = _orient(mesh.P, rows[0, :k], rows[1, :k], rows[2, :k])
        moved = _k.walk_advance(mesh.W, where, active, signs, out)
        steps += 1
        if moved < 0 or steps > mesh.W.size + 8:
            raise RuntimeError("triangulate: point location did not terminate; "
                               "this is a bug, please report it with the input")
        active = out[:moved].copy()
    return where


def _insert_round(mesh, m, pend):
    """One round of insertions: every triangle with uninserted points claims one; claims
    that do not conflict split their triangles (``_vkernels.split_round``).  Returns
    the new (m, pend, dirty half-edges)."""
    c = _k.claims(pend, mesh.loc, mesh.best, mesh.claim_t, mesh.claim_p)
    ct, cp = mesh.claim_t[:c], mesh.claim_p[:c]
    rows = mesh.rows
    _k.claim_rows(mesh.F, ct, cp, rows)
    signs = _orient(mesh.P, rows[0, :3 * c], rows[1, :3 * c], rows[2, :3 * c]).reshape(3, c)
    m, _, nd, nq, nr = _k.split_round(mesh.F, mesh.W, mesh.head, mesh.link, mesh.loc, mesh.tstamp,
                                      mesh.next_stamp(), ct, cp, signs, m, mesh.dirty, mesh.rq,
                                      mesh.rrow, mesh.rcand, rows, mesh.best, mesh.estamp)
    _phase("relocate")
    mesh.relocate(nq, nr)
    _phase("insert")
    return m, pend[:_k.still_pending(pend, mesh.loc)], mesh.dirty[:nd]


def _flip_all(mesh, dirty):
    """Flip illegal edges among ``dirty`` half-edges (and those flips expose) in
    conflict-free passes until every edge is locally Delaunay; relocates points."""
    _phase("flip")
    while dirty.size:
        c = _k.flip_questions(mesh.F, mesh.W, dirty, mesh.estamp, mesh.next_stamp(), mesh.edges, mesh.qrows)
        q = mesh.qrows
        illegal = perturbed_incircle_signs(mesh.P, q[0, :c], q[1, :c], q[2, :c], q[3, :c], mesh.rank) > 0
        bad = mesh.edges[:c][illegal]
        if not bad.size:
            break
        mesh.flip_passes += 1
        flips, nd, nq, nr = _k.flip_pass(mesh.F, mesh.W, mesh.head, mesh.link, mesh.tstamp, mesh.next_stamp(),
                                         bad, mesh.dirty, mesh.rq, mesh.rrow, mesh.rcand, mesh.rows)
        mesh.flips += flips
        _phase("relocate")
        mesh.relocate(nq, nr)
        _phase("flip")
        dirty = mesh.dirty[:nd]


def extract(V, W):
    """Triangles (ranks) and the counterclockwise hull (ranks, from its smallest rank)
    of the mesh: the boundary half-edges (no twin) run counterclockwise around it."""
    boundary = np.flatnonzero(W < 0)
    org = V.ravel()[boundary]
    succ = np.full(int(V.max()) + 1, -1, dtype=np.int64)
    succ[org] = V[:, _NEXT].ravel()[boundary]
    hull = [int(org.min())]
    for _ in range(len(org) - 1):          # one boundary half-edge per hull vertex
        hull.append(int(succ[hull[-1]]))
    return V, hull
