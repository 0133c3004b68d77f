"""The Voronoi diagram as the dual of the divide-and-conquer quad-edge structure.

Voronoi vertices are the circumcenters of the Delaunay triangles, computed
exactly on integers (every double is an integer times a common power of two)
and rounded once to the nearest double.  Triangles with exactly the same
circumcenter (cocircular points, where the Delaunay triangulation is not
unique) share one Voronoi vertex, so the diagram is the true one, independent
of the tie-breaking perturbation.  A cell is the ring of triangles around its
site (``onext`` order, counterclockwise).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import gcd

import numpy as np

from . import dc
from ._api import _quarter_turn_ranks
from ._common import all_collinear, prepare

__all__ = ["Voronoi", "voronoi"]


@dataclass(frozen=True)
class Voronoi:
    """A Voronoi diagram of ``points`` (n sites).

    ``vertices``: float64 (k, 2), distinct circumcenters, each the exact one
    rounded to the nearest double (+-inf where it exceeds the double range).
    ``cells``: tuple of n tuples; ``cells[i]`` lists the vertices of site i's cell
    counterclockwise (an exact duplicate site shares the cell of the site it
    was merged into).  For an unbounded cell the list runs from the end of the
    ray ``cell_rays[i, 0]`` to the start of the ray ``cell_rays[i, 1]``.
    ``ray_origins``: int64 (h,), the vertex each unbounded edge starts from.
    ``ray_directions``: float64 (h, 2), its outward direction, exact up to one
    rounding (scaled by a power of two so the larger component lies in [0.5, 1)).
    ``ray_sites``: int64 (h, 2), the sites (u, v) whose bisector the ray follows:
    u -> v is a counterclockwise hull edge and the ray points to its right.
    ``cell_rays``: int64 (n, 2), the rays bounding site i's cell (entering, then
    leaving, counterclockwise), or -1 for bounded cells.
    ``lines``: int64 (l, 2), only for collinear sites: consecutive sites along
    the line, whose whole bisector lines are the Voronoi edges (no vertices).
    """

    points: np.ndarray
    vertices: np.ndarray
    cells: tuple
    ray_origins: np.ndarray
    ray_directions: np.ndarray
    ray_sites: np.ndarray
    cell_rays: np.ndarray
    lines: np.ndarray
    duplicates: dict

    def __repr__(self) -> str:
        return (f"Voronoi(sites={len(self.points)}, vertices={len(self.vertices)}, "
                f"rays={len(self.ray_origins)})")


def _scaled_integers(values: list) -> tuple[list, int]:
    """``(ints, K)`` with ``values[i] == ints[i] / 2**K`` exactly."""
    ratios = [v.as_integer_ratio() for v in values]
    top = max(d.bit_length() - 1 for _, d in ratios)
    return [num << (top - (den.bit_length() - 1)) for num, den in ratios], top


def _to_float(num: int, den: int) -> float:
    """num / den (den > 0) rounded once to the nearest double; +-inf beyond range."""
    try:
        return num / den                 # int / int is correctly rounded in CPython
    except OverflowError:
        return float("inf") if num > 0 else float("-inf")


def voronoi(points) -> Voronoi:
    """Voronoi diagram of ``points`` (array-like (n, 2) of finite reals).

    Built as the dual of :func:`triangulate.delaunay` (method ``"dc"``); see
    :class:`Voronoi` for the fields.  Raises ``ValueError`` like ``delaunay``.
    """
    prep = prepare(points, "voronoi")
    n = len(prep.points)
    empty_rays = (np.zeros(0, dtype=np.int64), np.zeros((0, 2)), np.zeros((0, 2), dtype=np.int64))
    no_rays = np.full((n, 2), -1, dtype=np.int64)
    if all_collinear(prep.xs, prep.ys):
        lines = np.column_stack([prep.original[:-1], prep.original[1:]]) if len(prep.xs) > 1 \
            else np.zeros((0, 2), dtype=np.int64)
        return Voronoi(prep.points, np.zeros((0, 2)), tuple(() for _ in range(n)), *empty_rays,
                       no_rays, lines.astype(np.int64), prep.duplicates)

    xs, ys = prep.xs, prep.ys
    m = len(xs)
    mesh, hull_edge = dc.build(xs, ys, _quarter_turn_ranks(xs, ys))
    org, onext, oprev = mesh.org, mesh.ring_next, mesh.ring_prev
    org_a = np.asarray(org, dtype=np.int64)
    oprev_a = np.asarray(oprev, dtype=np.int64)
    edges = np.arange(len(org_a), dtype=np.int64)
    outer = []
    e = hull_edge ^ 1
    while True:
        outer.append(e)
        e = oprev[e ^ 1]
        if e == hull_edge ^ 1:
            break
    alive = org_a >= 0
    alive[outer] = False
    f = oprev_a[edges ^ 1]
    g = oprev_a[f ^ 1]
    first = np.flatnonzero(alive & (edges < f) & (edges < g))
    face = np.full(len(org_a), -1, dtype=np.int64)
    tid = np.arange(len(first), dtype=np.int64)
    face[first] = tid
    face[f[first]] = tid
    face[g[first]] = tid
    tri_a, tri_b, tri_c = org_a[first].tolist(), org_a[f[first]].tolist(), org_a[g[first]].tolist()

    # Exact circumcenters; equal ones share a vertex.
    xi, kx = _scaled_integers(xs)
    yi, ky = _scaled_integers(ys)
    shift = max(kx, ky)
    xi = [v << (shift - kx) for v in xi]
    yi = [v << (shift - ky) for v in yi]
    vertex_id = {}
    vertex_of_face = []
    coords = []
    for a, b, c in zip(tri_a, tri_b, tri_c):
        ax, ay = xi[a], yi[a]
        bx, by = xi[b] - ax, yi[b] - ay
        cx, cy = xi[c] - ax, yi[c] - ay
        det2 = 2 * (bx * cy - by * cx)              # > 0: counterclockwise
        b2 = bx * bx + by * by
        c2 = cx * cx + cy * cy
        num_x = ax * det2 + (cy * b2 - by * c2)
        num_y = ay * det2 + (bx * c2 - cx * b2)
        den = det2 << shift
        common = gcd(gcd(num_x, num_y), den)
        key = (num_x // common, num_y // common, den // common)
        vid = vertex_id.get(key)
        if vid is None:
            vid = vertex_id[key] = len(coords)
            coords.append((_to_float(key[0], key[2]), _to_float(key[1], key[2])))
        vertex_of_face.append(vid)

    # Rings around every site; hull sites start at their counterclockwise hull edge.
    start = [-1] * m
    for e in np.flatnonzero(alive).tolist():
        start[org[e]] = e
    ccw_hull = [onext[e] for e in outer]            # outer edges are clockwise hull edges
    for e in ccw_hull:
        start[org[e]] = e
    face_l = face.tolist()
    ranked_cells = []
    for v in range(m):
        e0 = e = start[v]
        seq = []
        while True:
            fc = face_l[e]
            if fc < 0:
                break
            vid = vertex_of_face[fc]
            if not seq or seq[-1] != vid:
                seq.append(vid)
            e = onext[e]
            if e == e0:
                if len(seq) > 1 and seq[0] == seq[-1]:
                    seq.pop()
                break
        ranked_cells.append(tuple(seq))

    # Rays: one per counterclockwise hull edge u -> v, from the circumcenter on its left.
    ray_of_edge_start = {}
    origins, directions, sites = [], [], []
    for e in ccw_hull:
        u, v = org[e], org[e ^ 1]
        ray_of_edge_start[u] = len(origins)
        origins.append(vertex_of_face[face_l[e]])
        dx, dy = xi[v] - xi[u], yi[v] - yi[u]
        nx, ny = dy, -dx                            # right of u -> v: outward
        scale = 1 << max(abs(nx), abs(ny)).bit_length()
        directions.append((_to_float(nx, scale), _to_float(ny, scale)))
        sites.append((u, v))
    cell_rays_ranked = np.full((m, 2), -1, dtype=np.int64)
    for r, (u, v) in enumerate(sites):
        cell_rays_ranked[v, 1] = r                  # leaves v's cell after its last vertex
        cell_rays_ranked[u, 0] = r                  # enters u's cell before its first vertex

    # Back to input indices.
    rank_of = np.full(n, -1, dtype=np.int64)
    rank_of[prep.original] = np.arange(m)
    for dropped, kept in prep.duplicates.items():
        rank_of[dropped] = rank_of[kept]
    cells = tuple(ranked_cells[r] for r in rank_of.tolist())
    original = prep.original
    return Voronoi(
        points=prep.points,
        vertices=np.asarray(coords, dtype=np.float64).reshape(-1, 2),
        cells=cells,
        ray_origins=np.asarray(origins, dtype=np.int64),
        ray_directions=np.asarray(directions, dtype=np.float64).reshape(-1, 2),
        ray_sites=original[np.asarray(sites, dtype=np.int64).reshape(-1, 2)],
        cell_rays=cell_rays_ranked[rank_of],
        lines=np.zeros((0, 2), dtype=np.int64),
        duplicates=prep.duplicates,
    )
