"""A vectorized exact Delaunay triangulator: insertion and flipping in rounds
over whole arrays, in the manner of GPU algorithms (gDel2D, Qi, Cao and Tan
2013), with compiled loops (``_vkernels``) doing the mesh work and every
geometric decision an exact sign (the compiled stages of ``predicates._kernels``
and, outside their exponent range, ``predicates._widekernels``, inside the loops).

Points are the distinct points in lexicographic rank order (``_common``);
internally each is labelled by its position along a Hilbert curve of the ranks,
so that points near in the plane are near in memory.

1. **A triangulation of the sphere.**  The first three non-collinear points of a
   random order make a triangle; each of its edges carries a ghost triangle whose
   third vertex is the symbolic INF (no coordinates), and so does every hull edge
   from then on.  A point outside the hull lies in the ghost of a hull edge it
   sees; it is inserted like any other point, and the ghost flips that follow make
   the hull convex again (the perturbation's view of INF: the point lifted
   highest).  No bounding triangle, no coordinates made up.
2. **Batches in random order** (a biased randomized insertion order, BRIO, Amenta,
   Choi and Rote 2003): all points, hull corners among them, in batches of
   geometrically growing size, each sorted along the curve.  A batch's points walk
   from a triangle at the inserted point nearest along the curve (predecessor or
   successor); the walks run compiled, one point after the other, and stop only
   at a question stage A cannot decide and the table has no answer for.
3. **Rounds.**  Every triangle that holds located uninserted points claims one.  A
   point strictly inside splits its triangle in three; a point on an edge splits
   the two triangles of that edge in four (one of them a ghost on the hull); a
   point in a ghost splits it in three after reserving the ghosts of the hull
   edges it sees plus one on either side.  A claim that touches a triangle an
   earlier claim of the round rewrote waits for the next round, so claims outside
   the hull build disjoint fans and every round keeps a valid triangulation.
4. **Flips.**  Lawson's flips (compiled, from a stack of the edges opposite the new
   points): an edge is flipped when the symbolically perturbed InCircle says it is
   illegal (``_common.incircle_sign``; in batch ``perturbed_incircle_signs``: an
   exact zero is decided by the orient2d cofactor of the highest-ranked point),
   a ghost edge when its hull vertex is reflex.  An edge whose sign stage A leaves
   open is parked until the batch of exact answers comes back.  Each round
   therefore ends with the Delaunay triangulation of the inserted points, and the
   perturbation makes it unique, so the result equals the other methods' triangle
   for triangle.  The uninserted points of rewritten triangles walk again from
   where they were.

A row the compiled stages do not answer (since ``predicates._widekernels``, none
that is finite; the batch path is kept for a zero cofactor, which is a bug, and a
full table) leaves the compiled loops: the loops write it to a question buffer, and
the caller answers the buffer in one batch (``IndexedPoints`` and
``perturbed_incircle_signs``) and stores the answers in a table the loops read
(``_vkernels``: the answers of a row do not change, so a loop that waited simply
runs again).

Storage: triangle t has vertices ``F[3t:3t + 3]`` counterclockwise; its half-edge
``3t + i`` runs from ``F[3t + i]`` to ``F[3t + (i + 1) % 3]``, and ``W[3t + i]``
is the opposite half-edge in the neighbouring triangle (ghosts included).
"""

from __future__ import annotations

import os
import tempfile
import time
import warnings

import numba
import numpy as np

import predicates
from predicates import _kernels as _pk
from predicates._kernels import constants
from predicates.indexed import IndexedPoints

from . import _vkernels as _k
from ._common import cocircular_sign
from .incremental import hilbert_index


__all__ = ["build", "extract", "perturbed_incircle_signs"]

_IDX = np.int32         # vertex, triangle and half-edge indices (6n < 2**31)
_NEXT = np.array([1, 2, 0], dtype=_IDX)
_FIRST_BATCH = 512      # points of the first batch
_BATCH_GROWTH = 2.0      # each later batch: this many times the points inserted so far
_SCALAR_ROWS = 256       # questions answered by scalar calls, not in batch, up to this many
_QUESTIONS_MIN = 1 << 14  # rows of the question buffer (at least; n / 8 for larger inputs)
_LEX_STARTS = 0.01       # share of tied coordinates from which walks may start at lexicographic neighbours
_THREADS = min(2, os.cpu_count() or 1)   # threads that walk a large batch, a part each
_THREADED_WALKS = 1 << 16                # walking points from which they do
_walkers = None


def _pool():
    """The threads of the walks (made on first use: small inputs never start them)."""
    global _walkers
    if _walkers is None:
        from concurrent.futures import ThreadPoolExecutor
        _walkers = ThreadPoolExecutor(_THREADS, thread_name_prefix="triangulate-walk")
    return _walkers
_BOUNDS = constants()     # the compiled predicate stages' bounds (predicates.bounds)


class _Clock:
    """Optional profile of :func:`build`: seconds per phase, and within each phase the
    seconds spent in the predicates' batch functions (the rest is index arithmetic,
    gathers and scatters)."""

    def __init__(self):
        self.phase = "order"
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


def _curve_keys(P):
    """Position of each point of lexicographically sorted P along a Hilbert curve of
    its (x rank, y rank) cell, about 4 cells per point: ranks, not coordinates, so
    any magnitude is fine, and only memory locality and the walks' starts depend
    on it.  Equal y are ranked in x order (a stable sort of the x-sorted points):
    points of one horizontal line then follow it along the curve, so a point's
    neighbour on the curve is a neighbour on the line.  Also returns the share of
    points whose x or y equals their predecessor's in its order (lines, runs)."""
    n = len(P)
    by_y = np.argsort(P[:, 1])
    ys = P[by_y, 1]
    y_ties = np.count_nonzero(ys[1:] == ys[:-1])
    if y_ties:
        by_y = np.argsort(P[:, 1], kind="stable")
    y_rank = np.empty(n, dtype=np.int64)
    y_rank[by_y] = np.arange(n)
    ties = np.count_nonzero(P[1:, 0] == P[:-1, 0]) + y_ties
    bits = max(1, min(16, int(np.ceil(np.log2(max(n, 2)) / 2)) + 1))
    cells = 1 << bits
    pool = _pool() if _THREADS > 1 and n >= _THREADED_WALKS else None
    keys = hilbert_index((np.arange(n, dtype=np.int64) * cells) // n, (y_rank * cells) // n, bits, pool, _THREADS)
    return keys, ties / max(n, 1)


# --------------------------------------------------------------------------- answers

class _Answers:
    """The exact answers the kernels read (``_vkernels``' table: sorted labels ->
    sign) and the buffer of questions they leave; :meth:`resolve` answers the buffer
    in one batch."""

    def __init__(self, points: np.ndarray, rank: np.ndarray, questions: int):
        self.points = points
        self._table = None
        self.rank = rank
        self.keys = np.full((1 << 12, 4), -1, dtype=_IDX)
        self.vals = np.zeros(1 << 12, dtype=np.int8)
        self.count = np.zeros(3, dtype=np.int64)      # table entries, answers the kernels found, their calls
        self.ws = _pk.workspace()
        self.qrows = np.empty((4, questions), dtype=_IDX)
        self.qn = np.zeros(1, dtype=np.int64)
        self.answered = 0
        self.batches = 0

    @property
    def T(self) -> IndexedPoints:
        """The points as a ``predicates.IndexedPoints`` (made when the batch path first
        needs it: most builds never do)."""
        if self._table is None:
            self._table = IndexedPoints(self.points)
        return self._table

    def resolve(self) -> int:
        """Answer the buffered questions exactly, store the answers, empty the buffer;
        returns how many there were.  The compiled exact stages answer first
        (``_vkernels.answer``); the rows outside their range (and any a full table
        left) go through ``predicates`` in batch, or row by row when few."""
        self.grow(int(self.qn[0]))
        done = _k.answer(self.points, self.rank, self.qrows, self.qn, _BOUNDS, self.keys, self.vals, self.count,
                         self.ws)
        k = int(self.qn[0])
        if not k:
            return done
        rows = self.qrows[:, :k]
        signs = np.empty(k, dtype=np.int8)
        orient = rows[3] < 0
        T = self.T
        if k <= _SCALAR_ROWS:
            signs[:] = self._scalar_signs(rows)
        elif orient.all():
            signs[:] = _orient(T, rows[0], rows[1], rows[2])
        else:
            o = np.flatnonzero(orient)
            i = np.flatnonzero(~orient)
            if o.size:
                signs[o] = _orient(T, rows[0, o], rows[1, o], rows[2, o])
            signs[i] = perturbed_incircle_signs(T, rows[0, i], rows[1, i], rows[2, i], rows[3, i], self.rank)
        self.grow(k)
        self.count[0] = _k.store_answers(self.keys, self.vals, rows, signs, int(self.count[0]))
        self.qn[0] = 0
        self.answered += k
        self.batches += 1
        return done + k

    def grow(self, more: int):
        """Make room in the table for ``more`` answers (it stays at most half full), and
        for the answers the kernels store themselves."""
        need = 4 * (int(self.count[0]) + more)
        if need <= len(self.vals):
            return
        size = len(self.vals)
        while need * 2 > size:
            size *= 2
        keys = np.full((size, 4), -1, dtype=_IDX)
        vals = np.zeros(size, dtype=np.int8)
        _k.rehash(self.keys, self.vals, keys, vals)
        self.keys, self.vals = keys, vals

    def _scalar_signs(self, rows) -> list:
        """The answers of a few questions, one scalar predicate call each (cheaper than
        a batch's fixed cost): exact orient2d signs, perturbed InCircle signs."""
        P = self.points
        orient, incircle = predicates.orient2d, predicates.incircle
        rank = self.rank
        out = []
        for a, b, c, d in rows.T.tolist():
            (ax, ay), (bx, by), (cx, cy) = P[a].tolist(), P[b].tolist(), P[c].tolist()
            if d < 0:
                v = orient(ax, ay, bx, by, cx, cy)
                out.append((v > 0) - (v < 0))
                continue
            dx, dy = P[d].tolist()
            v = incircle(ax, ay, bx, by, cx, cy, dx, dy)
            if v:
                out.append(1 if v > 0 else -1)
                continue
            r = [int(rank[x]) for x in (a, b, c, d)]
            xs = dict(zip(r, (ax, bx, cx, dx)))
            ys = dict(zip(r, (ay, by, cy, dy)))
            out.append(cocircular_sign(*r, xs, ys))
        return out


# --------------------------------------------------------------------------- the mesh

class _Mesh:
    """Triangles (flat ``F``), twins ``W``, per point its triangle (``loc``), edge
    (``onedge``) and ``state``, the flip stack, and the work buffers the kernels
    write into, all allocated once for the 2n - 2 triangles of the final
    triangulation of the sphere (n points and INF)."""

    def __init__(self, points: np.ndarray, rank: np.ndarray):
        n = len(points)
        slots = 2 * n + 2
        self.n = self.inf = n
        self.P = points
        self.F = np.empty(3 * slots, dtype=_IDX)
        self.W = np.empty(3 * slots, dtype=_IDX)
        self.best = np.full(slots, -1, dtype=np.int64)
        self.reach = np.full(slots, -np.inf)
        self.side = np.zeros(slots, dtype=np.int32)          # last round a claim kept a ghost's edge
        self.stamp = np.zeros(slots, dtype=np.int32)         # last round that rewrote a triangle
        self.loc = np.zeros(n, dtype=_IDX)
        self.onedge = np.full(n, -1, dtype=np.int8)
        self.state = np.full(n, _k.WALKING, dtype=np.int8)   # -1 once inserted
        self.stack = np.empty(3 * slots, dtype=_IDX)
        self.onstack = np.zeros(3 * slots, dtype=np.int8)
        self.parked = np.empty(3 * slots, dtype=_IDX)
        self.pmark = np.zeros(3 * slots, dtype=np.int32)
        # stack size, parked, flip call id, edges tested, exact InCircles, flips the round may still make
        self.ls = np.zeros(6, dtype=np.int64)
        self.claim_t = np.empty(n, dtype=_IDX)
        self.claim_p = np.empty(n, dtype=_IDX)
        self.vtri = np.zeros(n + 1, dtype=_IDX)             # a triangle at each vertex (INF too)
        self.anchor = np.zeros(n, dtype=_IDX)
        self.dist = np.empty(n)
        self.split_by = np.zeros(slots, dtype=_IDX)
        self.split_round = np.zeros(slots, dtype=np.int32)
        self.rank = rank
        self.answers = _Answers(points, rank, max(_QUESTIONS_MIN, n // 8))
        self.m = 0
        self.rounds = 0
        self.batches = 0
        self.flips = 0
        self.flip_calls = 0
        self.walk_calls = 0
        self.steps = 0

    def start(self, p0, p1, p2):
        """The triangle (p0, p1, p2) (counterclockwise) and the ghosts of its edges."""
        inf = self.inf
        self.F[:12] = [p0, p1, p2, p1, p0, inf, p2, p1, inf, p0, p2, inf]
        self.W[:12] = [3, 6, 9, 0, 11, 7, 1, 5, 10, 2, 8, 4]
        self.m = 4
        for p in (p0, p1, p2):
            self.state[p] = -1

    def locate(self, pts):
        """Walk the WALKING points of ``pts`` until every one is located, answering the
        questions the walks leave in batches.  Many walks start in threads, a part
        each (the walk kernel runs without the GIL)."""
        a = self.answers
        limit = 3 * self.m + 8
        if _THREADS > 1 and pts.size >= _THREADED_WALKS:
            pts = self._walk_in_threads(pts, limit)
        while pts.size:
            a.grow(0)
            waiting, steps = _k.walk(self.F, self.W, self.P, self.rank, self.inf, pts, self.loc, self.onedge,
                                     self.state, limit, _BOUNDS, a.keys, a.vals, a.count, a.qrows, a.qn)
            self.walk_calls += 1
            if waiting < 0:
                raise RuntimeError("triangulate: point location did not terminate; "
                                   "this is a bug, please report it with the input")
            self.steps += steps
            if not waiting:
                return
            if not a.resolve():
                raise RuntimeError("triangulate: a walk waits for no question; this is a bug, "
                                   "please report it with the input")
            pts = pts[self.state[pts] == _k.WALKING]

    def _walk_in_threads(self, pts, limit):
        """One pass of the walks of ``pts``, split among ``_THREADS`` threads; their
        questions are gathered into the buffer.  Returns the points still walking."""
        a = self.answers
        parts = np.array_split(pts[self.state[pts] == _k.WALKING], _THREADS)
        buffers = [(np.empty((4, max(1, a.qrows.shape[1] // _THREADS)), dtype=_IDX), np.zeros(1, dtype=np.int64))
                   for _ in parts]

        def run(part, buffer):
            return _k.walk_part(self.F, self.W, self.P, self.inf, part, self.loc, self.onedge, self.state, limit,
                                _BOUNDS, a.keys, a.vals, buffer[0], buffer[1])

        results = list(_pool().map(run, parts, buffers))
        self.walk_calls += 1
        if any(r[0] < 0 for r in results):
            raise RuntimeError("triangulate: point location did not terminate; "
                               "this is a bug, please report it with the input")
        self.steps += sum(r[1] for r in results)
        for rows, count in buffers:
            k = min(int(count[0]), a.qrows.shape[1] - int(a.qn[0]))
            a.qrows[:, a.qn[0]:a.qn[0] + k] = rows[:, :k]
            a.qn[0] += k
        return pts[self.state[pts] == _k.WALKING]

    def insert_round(self, pend):
        """One round: claims, splits, flips; the pending points of rewritten triangles
        walk again.  Returns the points still pending."""
        self.rounds += 1
        rid = self.rounds
        a = self.answers
        _phase("insert")
        c = _k.claims(self.F, self.P, self.inf, pend, self.loc, self.state, self.best, self.reach,
                      self.claim_t, self.claim_p, self.anchor)
        self.m, done = _k.split_round(self.F, self.W, self.P, self.inf, self.onedge, self.state,
                                      self.stamp, self.side, rid, self.claim_t[:c], self.claim_p[:c], self.m, self.stack,
                                      self.ls, self.onstack, self.vtri, self.split_by, self.split_round, _BOUNDS, a.keys, a.vals, a.qrows, a.qn)
        _phase("flip")
        # More flips than edges on the n points and the ghost vertex: a bug (see _k.lawson).
        self.ls[5] = (self.n + 1) * (self.n + 1)
        while True:
            a.grow(0)
            self.flips += _k.lawson(self.F, self.W, self.P, self.rank, self.inf, self.stack, self.ls, self.onstack,
                                    self.parked, self.pmark, self.stamp, rid, self.vtri, _BOUNDS, a.keys, a.vals,
                                    a.count, a.qrows, a.qn)
            self.flip_calls += 1
            if self.ls[5] < 0:
                raise RuntimeError(f"triangulate: Lawson's flips in round {rid} exceeded (n + 1)**2 = "
                                   f"{(self.n + 1) ** 2}, more than there are edges; this is a bug, "
                                   f"please report it with the input")
            if not self.ls[1]:
                break
            a.resolve()
        asked = a.resolve()           # questions of claims that waited (hull edges they see)
        if not done and not asked:
            raise RuntimeError("triangulate: a round inserted nothing; this is a bug, "
                               "please report it with the input")
        _phase("locate")
        pend = pend[:_k.still_pending(pend, self.state)]
        _k.moved(pend, self.loc, self.state, self.stamp, rid, self.split_by, self.split_round, self.anchor,
                 self.vtri)
        self.locate(pend)
        return pend

    def renumber(self):
        """Triangles in curve order (between batches) and a triangle at every vertex."""
        _k.renumber(self.F, self.W, self.m, self.n)
        _k.vertex_triangles(self.F, self.m, self.inf, self.vtri)


_cache_checked = False


def _writable(path) -> bool:
    try:
        tempfile.TemporaryFile(dir=path).close()
        return True
    except OSError:
        return False


def check_cache(dispatchers=None, environ=None) -> str | None:
    """Warn when numba cannot keep the compiled kernels between processes, so that every
    process compiles them again (a minute or more; see docs/triangulate.md), or when it
    ignored ``NUMBA_CACHE_DIR``: one ``RuntimeWarning`` naming the directories and
    ``NUMBA_CACHE_DIR``.  Returns its message, or None.  ``dispatchers`` (default: a
    kernel of ``_vkernels`` and one of ``predicates._kernels``) and ``environ``
    (default ``os.environ``) are for tests."""
    environ = os.environ if environ is None else environ
    if dispatchers is None and numba.config.DISABLE_JIT:
        return None                               # nothing is compiled, nothing to keep
    wanted = environ.get("NUMBA_CACHE_DIR")
    unusable, elsewhere = [], []
    for kernel in dispatchers or (_k.lawson, _pk.incircle_adapt):
        cache = getattr(kernel, "_cache", None)
        path = getattr(cache, "_cache_path", None)
        if path is None or not getattr(cache, "_enabled", False) or not _writable(path):
            unusable.append(str(path) if path else f"(none for {kernel.__name__})")
        elif wanted and not os.path.abspath(path).startswith(os.path.abspath(wanted)):
            elsewhere.append(path)
    if unusable:
        message = (f"triangulate: numba cannot write its cache ({', '.join(unusable)}), so every process "
                   f"compiles the vectorized triangulator's kernels again; set NUMBA_CACHE_DIR to a writable "
                   f"directory" + (f" (NUMBA_CACHE_DIR={wanted!r} is not one)" if wanted else ""))
    elif elsewhere:
        message = (f"triangulate: numba cannot use NUMBA_CACHE_DIR={wanted!r} (not a writable directory) "
                   f"and caches the compiled kernels in {', '.join(elsewhere)} instead")
    else:
        return None
    warnings.warn(message, RuntimeWarning, stacklevel=3)
    return message


def build(P, *, seed: int = 0, profile: bool = False):
    """Triangulate distinct, lexicographically ranked, finite points P (n, 2) that are
    not all collinear (``_common.prepare`` makes them).  Returns ``(V, W, stats)``: triangles (m, 3) of ranks, counterclockwise,
    their twin half-edges (-1 on the hull), and a dict of counts (batches, rounds,
    flips, flip calls, walk calls and steps, exact questions and their batches, hull
    vertices); with ``profile=True`` also ``stats["profile"]``, seconds per phase
    (order, locate, insert, flip) with the predicates' share of each.  ``seed``
    changes the insertion order, never the result."""
    global _clock, _cache_checked
    if not _cache_checked:
        _cache_checked = True
        check_cache()
    if profile:
        _clock = _Clock()
    try:
        V, W, stats = _build(P, seed)
        if profile:
            stats["profile"] = _clock.report()
    finally:
        _clock = None
    return V, W, stats


def _unit_scale(P) -> np.ndarray:
    """P times the power of two 2**k that brings its largest |coordinate| into [1/2, 1),
    when P lies far from unit scale (largest |coordinate| outside [2**-100, 2**100))
    and the product is exact for every coordinate (checked: scaling back gives P
    bit for bit, so nothing overflowed or lost bits below the normal range); else P.

    The triangulation does not change: orient2d and incircle are homogeneous (of
    degree 2 and 4), so an exact scaling by 2**k > 0 keeps every sign, and the
    lexicographic order (the perturbation's ranks) is kept too.  Stage A, whose
    bounds assume that nothing over- or underflows, then decides the rows of
    subnormal or near-overflow inputs in the compiled loops instead of sending
    nearly every row to the exact stages."""
    top = float(np.abs(P).max())
    if 2.0 ** -100 <= top < 2.0 ** 100:
        return P
    k = -int(np.frexp(top)[1])
    scaled = np.ldexp(P, k)
    return scaled if np.array_equal(np.ldexp(scaled, -k), P) else P


def _first_triangle(points, order):
    """Positions in ``order`` of the first two labels and of the first label off their
    line (exact signs), counterclockwise."""
    p0, p1 = int(order[0]), int(order[1])
    start, chunk = 2, 64
    while True:
        cand = order[start:start + chunk]
        k = cand.size
        s = predicates.orient2d_signs(np.broadcast_to(points[p0], (k, 2)), np.broadcast_to(points[p1], (k, 2)),
                                      points[cand])
        hit = np.flatnonzero(s)
        if hit.size:
            k = start + int(hit[0])
            return (0, 1, k) if s[hit[0]] > 0 else (0, k, 1)
        start += chunk
        chunk *= 4
        if start >= order.size:
            raise ValueError("vectorized.build() needs points that are not all collinear")


def _build(P, seed):
    n = len(P)
    P = np.ascontiguousarray(P, dtype=np.float64)
    _phase("order")
    # Internally a point's label is its position along a space-filling curve, so that
    # nearby points, and the triangles made from them, sit nearby in memory (the
    # kernels are memory-bound); ranks decide the perturbation.
    keys, tied = _curve_keys(P)
    rank = np.argsort(keys)             # deterministic; equal keys only cost locality
    label = np.empty(n, dtype=np.int64)
    label[rank] = np.arange(n)
    points = _unit_scale(P)[rank]          # P was validated by the caller (_common.prepare)
    points.flags.writeable = False
    mesh = _Mesh(points, rank)
    order = np.random.default_rng(seed).permutation(n).astype(_IDX)
    first = _first_triangle(points, order)
    mesh.start(*(int(order[k]) for k in first))
    inserted = np.sort(order[list(first)])
    rest = np.delete(order, first)
    # Batches of geometrically growing size, each sorted along the curve: a BRIO.
    done = 0
    while done < rest.size:
        size = max(_FIRST_BATCH, int(_BATCH_GROWTH * (done + 3)))
        pend = np.sort(rest[done:done + size])
        done += pend.size
        _phase("locate")
        mesh.renumber()
        if tied > _LEX_STARTS:
            ranks = np.sort(rank.take(inserted))
            by_rank = pend[np.argsort(rank.take(pend))]
        else:
            ranks = by_rank = pend[:0]
        _k.starts(mesh.P, pend, inserted, by_rank, ranks, label, rank, mesh.vtri, mesh.loc, mesh.state, mesh.dist)
        mesh.locate(pend)
        batch = pend.copy()
        while pend.size:
            pend = mesh.insert_round(pend)
        inserted = np.sort(np.concatenate([inserted, batch]))
        mesh.batches += 1
    V, W = _k.finite_part(mesh.F, mesh.W, mesh.m, mesh.inf)
    a = mesh.answers
    stats = {"batches": mesh.batches, "rounds": mesh.rounds, "flips": mesh.flips, "flip_calls": mesh.flip_calls,
             "edges_tested": int(mesh.ls[3]), "exact_incircles_in_loop": int(mesh.ls[4]),
             "walk_calls": mesh.walk_calls, "walk_steps": mesh.steps, "compiled_answers": int(a.count[1]), "compiled_answer_calls": int(a.count[2]),
             "exact_questions": a.answered,
             "exact_batches": a.batches, "hull_vertices": int(np.count_nonzero(W < 0))}
    return rank.take(V), W, stats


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
