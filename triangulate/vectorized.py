"""A vectorized exact Delaunay triangulator: parallel insertion and flipping in
rounds over whole numpy arrays, in the manner of GPU algorithms (gDel2D, Qi, Cao
and Tan 2013), with every geometric decision an exact sign from
``predicates.orient2d_signs`` / ``predicates.incircle_signs``.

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
   touch the same triangle are resolved by priority (the highest wins, so every
   round inserts at least one point).  Uninserted points of a split triangle move
   to the child containing them (closed triangles; two or three orientations).
4. **Flips.**  Edges whose triangles changed are tested with the symbolically
   perturbed InCircle (``_common.incircle_sign``, here in batch: an exact zero is
   decided by the orient2d cofactor of the highest-ranked point).  Illegal edges
   are flipped in conflict-free sets (an edge flips when it has the highest
   priority among the illegal edges of both its triangles) until none is left;
   the points of a flipped pair are relocated by one orientation against the new
   diagonal.  Each round therefore ends with the Delaunay triangulation of the
   inserted points, and the perturbation makes it unique, so the result equals
   the other methods' triangle for triangle.

Storage: triangle t has vertices ``V[t] = (v0, v1, v2)`` counterclockwise; its
half-edge ``3t + i`` runs from ``V[t, i]`` to ``V[t, (i + 1) % 3]``, and
``W[3t + i]`` is the opposite half-edge in the neighbouring triangle, or -1 on
the hull.  When triangles are rewritten in parallel, half-edges that survive on
a new slot are renamed through a ``move`` map, so simultaneous updates of
neighbours never read each other's half-written state.
"""

from __future__ import annotations

import time

import numpy as np

import predicates

from .incremental import hilbert_index


__all__ = ["build", "extract", "strict_hull", "perturbed_incircle_signs"]

_signs_orient = predicates.orient2d_signs
_signs_incircle = predicates.incircle_signs
_IDX = np.int32         # vertex, triangle and half-edge indices (6n < 2**31)
_NEXT = np.array([1, 2, 0], dtype=_IDX)
_FIRST_BATCH = 4096      # points of the first batch (located in the ear triangulation)
_BATCH_GROWTH = 2.0      # each later batch: this many times the points inserted so far
_PREV = np.array([2, 0, 1], dtype=_IDX)
_STEP_NEXT = np.array([1, 1, -2], dtype=_IDX)     # half-edge h -> next in its triangle: h + _STEP_NEXT[h % 3]
_STEP_PREV = np.array([2, -1, -1], dtype=_IDX)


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


def _orient(P, a, b, c):
    """Exact orient2d signs (int8) of rank triples a, b, c (int arrays)."""
    return _timed(_signs_orient, P.take(a, axis=0), P.take(b, axis=0), P.take(c, axis=0))


def perturbed_incircle_signs(P, a, b, c, d, rank=None) -> np.ndarray:
    """Signs of the symbolically perturbed InCircle of rank rows (a, b, c, d), in batch.

    The same decision as ``_common.incircle_sign`` row by row: the exact sign of
    ``predicates.incircle_signs``; on an exact zero, the sign of the lift cofactor
    of the highest-ranked point (``-orient(a, b, c)`` = -1 when it is d,
    ``orient(b, c, d)`` when a, ``-orient(a, c, d)`` when b, ``orient(a, b, d)``
    when c).  Precondition: each (a, b, c) is counterclockwise and the four ranks
    of a row are distinct.  ``rank``, when given, maps the labels a, b, c, d (rows of
    P) to their lexicographic ranks; by default the labels are the ranks.  Raises ``RuntimeError`` if a deciding cofactor is
    zero, which the precondition rules out.
    """
    s = _timed(_signs_incircle, P.take(a, axis=0), P.take(b, axis=0), P.take(c, axis=0), P.take(d, axis=0))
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


def _chain(P, chain, passes: int = 8) -> np.ndarray:
    """The strictly convex chain (left turns only) from chain[0] to chain[-1]."""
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
    that are not all collinear."""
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


def _walk(P, F, W, start, q) -> np.ndarray:
    """Triangle (closed) containing each point q, found by walking from triangle
    ``start[i]`` across any edge that has q strictly on its right.

    Terminates on the ear triangulation (its dual is a tree and each step enters the
    side of a chord that contains q) and on a (perturbed) Delaunay triangulation,
    where the "in front of" relation seen from q is acyclic (Edelsbrunner 1990).
    Every q lies in the hull, so no step leaves it.
    """
    loc = np.array(start, dtype=np.int64)
    active = np.arange(len(q))
    steps = 0
    while active.size:
        t = loc.take(active)
        p = q.take(active)
        base = 3 * t
        nxt = t.copy()
        moved = np.zeros(active.size, dtype=bool)
        left = np.arange(active.size)          # rows not yet moved: test the next edge
        for i in range(3):
            h = base.take(left) + i
            go = _orient(P, F.take(h), F.take(h - i + (i + 1) % 3), p.take(left)) < 0
            rows = left[go]
            nxt[rows] = W.take(h[go]) // 3
            moved[rows] = True
            left = left[~go]
        loc[active] = nxt
        active = active[moved]
        steps += 1
        if steps > len(W) + 8:
            raise RuntimeError("triangulate: point location did not terminate; "
                               "this is a bug, please report it with the input")
    return loc


def _curve_keys(P) -> np.ndarray:
    """Position of each point of lexicographically sorted P along a Hilbert curve of
    its (x rank, y rank) cell, about 4 cells per point: ranks, not coordinates, so
    any magnitude is fine, and only memory locality depends on it."""
    n = len(P)
    y_rank = np.empty(n, dtype=np.int64)
    y_rank[np.argsort(P[:, 1], kind="stable")] = np.arange(n)
    bits = max(1, min(16, int(np.ceil(np.log2(max(n, 2)) / 2)) + 1))
    cells = 1 << bits
    return hilbert_index((np.arange(n, dtype=np.int64) * cells) // n, (y_rank * cells) // n, bits)


# --------------------------------------------------------------------------- the mesh

class _Mesh:
    """Triangles V, twins W and the uninserted points (``pend`` ranks in ``ploc``)."""

    def __init__(self, P, n_tri_max):
        self.P = P
        self.V = np.zeros((n_tri_max, 3), dtype=_IDX)
        self.F = self.V.reshape(-1)         # flat view: vertex of half-edge h is F[h]
        self.W = np.full(3 * n_tri_max, -1, dtype=_IDX)
        self.move = np.arange(3 * n_tri_max, dtype=_IDX)
        self.best = np.full(n_tri_max, -1, dtype=_IDX)
        self.mark = np.full(n_tri_max, -1, dtype=_IDX)
        self.m = 0
        self.rounds = 0
        self.batches = 0
        self.vtri = np.zeros(len(P), dtype=np.int64)   # a triangle at each inserted vertex
        self.flips = 0
        self.flip_passes = 0

    # ---- rewriting triangles in parallel
    def rewrite(self, slots, verts, ext_old, internal):
        """Write triangles ``verts`` (s, 3) into ``slots`` (s,).

        For each new half-edge 3 * slot + i, ``ext_old[:, i]`` is the old half-edge
        it replaces (the same directed edge, its twin outside the rewritten set), or
        -1 when its twin is ``internal[:, i]`` (a new half-edge id) or, if that is
        also -1, when it lies on the hull.  Every old half-edge listed in
        ``ext_old`` must belong to a rewritten triangle.
        """
        W, move = self.W, self.move
        newh = 3 * slots[:, None] + np.arange(3)
        ext = ext_old >= 0
        old = ext_old[ext]
        nh = newh[ext]
        tw = W[old]                       # gathered before any write
        move[old] = nh
        self.F[newh.ravel()] = verts.ravel()
        W[newh[~ext]] = internal[~ext]
        has = tw >= 0
        mt = np.where(has, move[np.where(has, tw, 0)], -1)
        W[nh] = mt
        W[mt[has]] = nh[has]
        move[old] = old                   # reset the map to the identity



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
    hull_ranks = strict_hull(P)
    # Internally a point's label is its position along a space-filling curve, so that
    # nearby points, and the triangles made from them, sit nearby in memory (the
    # gathers and scatters below are memory-bound); ranks decide the perturbation.
    rank = np.argsort(_curve_keys(P), kind="stable")
    label = np.empty(n, dtype=np.int64)
    label[rank] = np.arange(n)
    P = P[rank]
    hull = label[hull_ranks]
    mesh = _Mesh(P, 2 * n)
    mesh.rank = rank
    V, W = mesh.V, mesh.W
    init = _ears(hull)
    m = len(init)
    V[:m] = init
    W[:3 * m] = _twins(init)
    mesh.m = m
    mesh.vtri[V[:m].ravel()] = np.repeat(np.arange(m), 3)
    is_corner = np.zeros(n, dtype=bool)
    is_corner[hull] = True
    rest = np.random.default_rng(seed).permutation(np.flatnonzero(~is_corner)).astype(_IDX)
    # Batches of geometrically growing size (a BRIO without the bias): each is located
    # by a walk from a triangle at the previously inserted point nearest along the
    # curve (labels are curve positions), then inserted in rounds.
    inserted = np.sort(hull)
    dirty = np.arange(3 * m, dtype=np.int64)
    mesh.m = m
    _phase("flip")
    _flip_all(mesh, dirty, rest[:0], rest[:0])
    done = 0
    first = True
    while done < rest.size:
        size = max(_FIRST_BATCH, int(_BATCH_GROWTH * (done + len(hull))))
        pend = np.sort(rest[done:done + size])
        done += pend.size
        if first:
            _phase("locate")
            ploc = _walk(P, mesh.F, W, np.full(pend.size, m - 1), pend)
            first = False
        else:
            _phase("locate")
            mesh.vtri[mesh.F[:3 * m]] = np.arange(3 * m) // 3
            near = np.searchsorted(inserted, pend).clip(0, inserted.size - 1)
            ploc = _walk(P, mesh.F, W, mesh.vtri[inserted[near]], pend)
        batch = pend
        _renumber(mesh, m)
        ploc = mesh.renumbered(ploc)
        while pend.size:
            _phase("insert")
            m, pend, ploc, dirty = _insert_round(mesh, m, pend, ploc)
            mesh.rounds += 1
            mesh.m = m
            _flip_all(mesh, dirty, pend, ploc)
        inserted = np.sort(np.concatenate([inserted, batch]))
        mesh.batches += 1
    stats = {"batches": mesh.batches, "rounds": mesh.rounds, "flips": mesh.flips,
             "flip_passes": mesh.flip_passes,
             "hull_corners": len(hull)}
    return rank[V[:m]], W[:3 * m].copy(), stats


def _renumber(mesh, m):
    """Reorder the triangles by their smallest vertex label (a curve position), so
    that triangles near in the plane are near in memory; twins, ``vtri`` follow.
    ``mesh.renumbered`` then maps old triangle ids to new ones."""
    F, W = mesh.F, mesh.W
    key = np.minimum(np.minimum(F[0:3 * m:3], F[1:3 * m:3]), F[2:3 * m:3])
    order = np.argsort(key, kind="stable")
    inv = np.empty(m, dtype=np.int64)
    inv[order] = np.arange(m)
    mesh.V[:m] = mesh.V[:m].take(order, axis=0)
    tw = W[:3 * m].reshape(m, 3).take(order, axis=0)
    has = tw >= 0
    W[:3 * m] = np.where(has, 3 * inv.take(np.where(has, tw, 0) // 3) + tw % 3, -1).ravel()
    mesh.renumbered = inv.take


def _insert_round(mesh, m, pend, ploc):
    """One round of insertions: every triangle with uninserted points claims one; claims
    that do not conflict split their triangles.  Returns the new (m, pend, ploc, dirty)."""
    P, V, W, best = mesh.P, mesh.V, mesh.W, mesh.best
    # One point per triangle: the one with the largest hash of its label (a
    # pseudo-random pick; the result does not depend on it).
    prio = pend.astype(np.uint64) * np.uint64(0x9E3779B97F4A7C15)   # Fibonacci hashing
    prio = (prio >> np.uint64(1)).astype(np.int64)
    top = np.full(m, -1, dtype=np.int64)
    np.maximum.at(top, ploc, prio)
    owner = np.full(m, -1, dtype=np.int64)
    pick = np.flatnonzero(prio == top.take(ploc))
    owner[ploc.take(pick)] = pick
    ct = np.flatnonzero(owner >= 0)
    ci = owner[ct]
    # claims in the order of their points (curve order): new triangles are laid out
    # near their neighbours in memory
    by_point = np.argsort(ci, kind="stable")
    ct, ci = ct[by_point], ci[by_point]
    cp = pend[ci]
    F = mesh.F
    a, b, c = F.take(3 * ct), F.take(3 * ct + 1), F.take(3 * ct + 2)
    s0 = _orient(P, a, b, cp)
    s1 = _orient(P, b, c, cp)
    s2 = _orient(P, c, a, cp)
    # Distinct points: at most one zero, and the point lies in the closed triangle.
    edge = np.where(s0 == 0, 0, np.where(s1 == 0, 1, np.where(s2 == 0, 2, -1)))
    on_edge = edge >= 0
    g = np.where(on_edge, W[3 * ct + np.maximum(edge, 0)], -1)
    u = np.where(g >= 0, g // 3, -1)
    # Conflicts: a claim touches its triangle and, on an interior edge, the neighbour.
    best[ct] = ci
    two = u >= 0
    np.maximum.at(best, u[two], ci[two])
    ok = best[ct] == ci
    ok[two] &= best[u[two]] == ci[two]
    best[ct] = -1
    best[u[two]] = -1

    inner = ok & ~on_edge
    side = ok & on_edge
    # ---- interior splits: t -> (a, b, p) in t, (b, c, p), (c, a, p) in two new slots
    t_in = ct[inner]
    k = t_in.size
    p_in = cp[inner]
    A, B, C = a[inner], b[inner], c[inner]
    n1 = m + 2 * np.arange(k)
    n2 = n1 + 1
    m += 2 * k
    # ---- edge splits: p on edge a->b of t (rotated), u = (b, a, d) or the hull
    t_e = ct[side]
    e_e = edge[side]
    p_e = cp[side]
    g_e = g[side]
    u_e = u[side]
    ea = F.take(3 * t_e + e_e)
    eb = F.take(3 * t_e + _NEXT[e_e])
    ec = F.take(3 * t_e + _PREV[e_e])
    has_u = u_e >= 0
    j_e = np.where(has_u, g_e % 3, 0)
    ed = np.where(has_u, F.take(3 * np.maximum(u_e, 0) + _PREV[j_e]), -1)
    ke = t_e.size
    # slots: (b, c, p) in t, (c, a, p) new; (a, d, p) in u, (d, b, p) new
    s_ca = m + np.arange(ke)
    m += ke
    nu = int(has_u.sum())
    s_ad = u_e[has_u]
    s_db = m + np.arange(nu)
    m += nu
    full_db = np.full(ke, -1, dtype=np.int64)
    full_db[has_u] = s_db
    full_ad = np.full(ke, -1, dtype=np.int64)
    full_ad[has_u] = s_ad

    slots, verts, ext, internal = [], [], [], []
    minus = np.full(k, -1, dtype=np.int64)
    # (a, b, p): a->b keeps old 3t, b->p <-> (b, c, p) p->b, p->a <-> (c, a, p) a->p
    slots += [t_in, n1, n2]
    verts += [np.column_stack([A, B, p_in]), np.column_stack([B, C, p_in]), np.column_stack([C, A, p_in])]
    ext += [np.column_stack([3 * t_in, minus, minus]),
            np.column_stack([3 * t_in + 1, minus, minus]),
            np.column_stack([3 * t_in + 2, minus, minus])]
    internal += [np.column_stack([minus, 3 * n1 + 2, 3 * n2 + 1]),
                 np.column_stack([minus, 3 * n2 + 2, 3 * t_in + 1]),
                 np.column_stack([minus, 3 * t_in + 2, 3 * n1 + 1])]
    # edge splits; old half-edges of t: b->c at 3t + next(e), c->a at 3t + prev(e)
    me = np.full(ke, -1, dtype=np.int64)
    old_bc = 3 * t_e + _NEXT[e_e]
    old_ca = 3 * t_e + _PREV[e_e]
    # (b, c, p): b->c ext, c->p <-> (c, a, p) p->c, p->b <-> (d, b, p) b->p (or hull)
    slots += [t_e, s_ca]
    verts += [np.column_stack([eb, ec, p_e]), np.column_stack([ec, ea, p_e])]
    ext += [np.column_stack([old_bc, me, me]), np.column_stack([old_ca, me, me])]
    internal += [np.column_stack([me, 3 * s_ca + 2, np.where(has_u, 3 * full_db + 1, -1)]),
                 np.column_stack([me, np.where(has_u, 3 * full_ad + 2, -1), 3 * t_e + 1])]
    if nu:
        uu = u_e[has_u]
        jj = j_e[has_u]
        aa, bb, dd, pp = ea[has_u], eb[has_u], ed[has_u], p_e[has_u]
        mu = np.full(nu, -1, dtype=np.int64)
        # (a, d, p): a->d ext, d->p <-> (d, b, p) p->d, p->a <-> (c, a, p) a->p
        # (d, b, p): d->b ext, b->p <-> (b, c, p) p->b, p->d <-> (a, d, p) d->p
        slots += [s_ad, s_db]
        verts += [np.column_stack([aa, dd, pp]), np.column_stack([dd, bb, pp])]
        ext += [np.column_stack([3 * uu + _NEXT[jj], mu, mu]), np.column_stack([3 * uu + _PREV[jj], mu, mu])]
        internal += [np.column_stack([mu, 3 * s_db + 2, 3 * s_ca[has_u] + 1]),
                     np.column_stack([mu, 3 * t_e[has_u] + 2, 3 * s_ad + 1])]
    mesh.rewrite(np.concatenate(slots), np.concatenate(verts), np.concatenate(ext),
                 np.concatenate(internal))

    # ---- relocate the uninserted points of split triangles
    _phase("relocate")
    inserted = np.zeros(pend.size, dtype=bool)
    inserted[ci[ok]] = True
    kind = np.zeros(m, dtype=np.int8)        # 1 interior split, 2 t of an edge split, 3 its u
    kind[t_in] = 1
    kind[t_e] = 2
    kind[s_ad] = 3
    # per split triangle: the new point and the vertex indices needed
    newp = np.zeros(m, dtype=np.int64)
    newp[t_in] = p_in
    newp[t_e] = p_e
    newp[s_ad] = p_e[has_u]
    keep = ~inserted
    pend = pend[keep]
    ploc = ploc[keep]
    k_of = kind[ploc]
    moving = np.flatnonzero(k_of > 0)
    if moving.size:
        q = pend[moving]
        t = ploc[moving]
        kk = k_of[moving]
        p = newp[t]
        res = t.copy()
        # interior: sectors around p bounded by rays to a (v0), b (v1), c (v2)
        i1 = np.flatnonzero(kk == 1)
        if i1.size:
            ti = t[i1]
            qi = q[i1]
            pi = p[i1]
            va = F.take(3 * ti)
            vb = F.take(3 * ti + 1)
            sa = _orient(P, pi, va, qi)
            sb = _orient(P, pi, vb, qi)
            in0 = (sa >= 0) & (sb <= 0)
            # the two children (b, c, p), (c, a, p) of ti: slot lookup through twins
            c1 = W[3 * ti + 1] // 3          # (a, b, p)'s b->p twin is in (b, c, p)
            c2 = W[3 * ti + 2] // 3          # (a, b, p)'s p->a twin is in (c, a, p)
            out = np.where(in0, ti, c2)
            rest = np.flatnonzero(~in0 & (sb >= 0))
            if rest.size:
                sc = _orient(P, pi[rest], F.take(3 * c1[rest] + 1), qi[rest])
                out[rest] = np.where(sc <= 0, c1[rest], c2[rest])
            res[i1] = out
        # edge split, t side: (b, c, p) in t, (c, a, p) beyond the segment p-c
        i2 = np.flatnonzero(kk >= 2)
        if i2.size:
            ti = t[i2]
            qi = q[i2]
            pi = p[i2]
            apex = F.take(3 * ti + 1)                 # (b, c, p) -> c ; (a, d, p) -> d
            s = _orient(P, pi, apex, qi)
            other = W[3 * ti + 1] // 3       # c->p twin in (c, a, p); d->p twin in (d, b, p)
            res[i2] = np.where(s <= 0, ti, other)
        ploc[moving] = res
    _phase("insert")
    dirty = _link_edges(t_in, n1, n2, t_e, s_ca, s_ad, s_db)
    return m, pend, ploc, dirty


def _link_edges(t_in, n1, n2, t_e, s_ca, s_ad, s_db):
    """Half-edges opposite the new points (slot 0 of every new triangle): the only edges
    whose legality a split can change (edges at the new point are legal)."""
    return 3 * np.concatenate([t_in, n1, n2, t_e, s_ca, s_ad, s_db])


def _flip_all(mesh, dirty, pend, ploc):
    """Flip illegal edges among ``dirty`` half-edges (and those flips expose) in
    conflict-free passes until every edge is locally Delaunay; relocates points."""
    P, F, W, best = mesh.P, mesh.F, mesh.W, mesh.best
    _phase("flip")
    while dirty.size:
        g = W.take(dirty)
        inner = g >= 0
        e = np.sort(np.minimum(dirty[inner], g[inner]))
        # sorted: repeated edges drop out, and the gathers below walk memory in order
        if e.size > 1:
            e = e[np.concatenate(([True], e[1:] != e[:-1]))]
        g = W.take(e)
        t = e // 3
        u = g // 3
        a = F.take(e)
        b = F.take(e + _STEP_NEXT.take(e - 3 * t))
        c = F.take(e + _STEP_PREV.take(e - 3 * t))
        d = F.take(g + _STEP_PREV.take(g - 3 * u))
        bad = np.flatnonzero(perturbed_incircle_signs(P, a, b, c, d, mesh.rank) > 0)
        if not bad.size:
            break
        mesh.flip_passes += 1
        e, t, u = e.take(bad), t.take(bad), u.take(bad)
        # Each triangle keeps one of its illegal edges; an edge flips when both of its
        # triangles kept it, so no triangle is in two flips.  Written in increasing
        # edge order, so (as numpy assigns in order) each keeps its largest and the
        # largest illegal edge always flips; should nothing flip, maximum.at decides.
        best[np.column_stack([t, u]).ravel()] = np.repeat(e, 2)
        sel = (best.take(t) == e) & (best.take(u) == e)
        if not sel.any():
            np.maximum.at(best, t, e)
            np.maximum.at(best, u, e)
            sel = (best.take(t) == e) & (best.take(u) == e)
        best[t] = -1
        best[u] = -1
        later = e[~sel]
        keep = bad[sel]
        e, t, u = e[sel], t[sel], u[sel]
        a, b, c, d, g = a.take(keep), b.take(keep), c.take(keep), d.take(keep), g.take(keep)
        i = e - 3 * t
        j = g - 3 * u
        mesh.flips += e.size
        _flip(mesh, t, u, i, j, a, b, c, d)
        if pend.size:
            _phase("relocate")
            # mark[t] = 2u (t holds (c, a, d)), mark[u] = 2t + 1; -1 elsewhere
            mark = mesh.mark
            mark[t] = 2 * u
            mark[u] = 2 * t + 1
            tag = mark.take(ploc)
            moving = np.flatnonzero(tag >= 0)
            if moving.size:
                tt = ploc[moving]
                tg = tag[moving]
                is_first = (tg & 1) == 0
                first = np.where(is_first, tt, tg >> 1)
                second = np.where(is_first, tg >> 1, tt)
                # (c, a, d) lies left of its half-edge d->c (slot 2)
                s = _orient(P, F.take(3 * first + 2), F.take(3 * first), pend[moving])
                ploc[moving] = np.where(s >= 0, first, second)
            mark[t] = -1
            mark[u] = -1
            _phase("flip")
        dirty = np.concatenate([later, 3 * t, 3 * t + 1, 3 * u, 3 * u + 1])
    return np.zeros(0, dtype=np.int64)


def _flip(mesh, t, u, i, j, a, b, c, d):
    """Flip the edges a->b of t = (a, b, c) / b->a of u = (b, a, d) (no two sharing a
    triangle): t becomes (c, a, d), u becomes (d, b, c), diagonal d->c at slot 2 of t.
    The rewrite of ``_Mesh.rewrite``, specialised: four outer edges keep their twins
    (renamed through ``move``), the two slot-2 half-edges are each other's twins."""
    F, W, move = mesh.F, mesh.W, mesh.move
    t3 = 3 * t
    u3 = 3 * u
    old = np.concatenate([t3 + _PREV.take(i), u3 + _NEXT.take(j), u3 + _PREV.take(j), t3 + _NEXT.take(i)])
    nh = np.concatenate([t3, t3 + 1, u3, u3 + 1])       # c->a, a->d, d->b, b->c
    tw = W.take(old)
    move[old] = nh
    F[t3] = c
    F[t3 + 1] = a
    F[t3 + 2] = d
    F[u3] = d
    F[u3 + 1] = b
    F[u3 + 2] = c
    W[t3 + 2] = u3 + 2
    W[u3 + 2] = t3 + 2
    has = tw >= 0
    mt = np.where(has, move.take(np.where(has, tw, 0)), -1)
    W[nh] = mt
    W[mt[has]] = nh[has]
    move[old] = old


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
