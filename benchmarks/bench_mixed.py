"""Benchmark: mixed-exponent inputs (issue 19: "at most 10x uniform at 1e5").

[1] ``triangulate.delaunay(points, method="vectorized")`` on points whose coordinates
    are sign * [1, 2) * 2**e, e uniform in [-1074, 1000] (each coordinate its own), against
    uniform points in [0, 1)^2 and the two-lines family (y = 0, y = 1), at 1e4 and 1e5:
    best of ``--repeat`` (default 2) wall-clock runs, interleaved, in one process; the
    ratio to uniform, the build's counts (questions the compiled kernels answered, rows
    that left them for the batch path and its batches), the load average.
[2] rows per path: on the questions a Delaunay check of the result asks (orient2d of
    every triangle, incircle of every interior edge's quadrilateral) and on random rows
    of the same points, how many hardware stage A decides, how many the wide filter
    decides, how many reach the wide exact path.
[3] per-row cost of ``predicates._widekernels.orient2d_sign_any`` / ``incircle_sign_any``
    (a compiled loop calling them, so no Python call per row) against the exact scalar
    Python path (``predicates.orient2d`` / ``predicates.incircle``) on wide rows: random
    mixed-exponent rows (the wide filter decides) and exactly degenerate wide rows (the
    wide exact path), CPU microseconds per row, best of ``--repeat``.

    python benchmarks/bench_mixed.py [--quick] [--repeat K] [--strict]

``--quick``: 1e4 points only and fewer rows.  ``--strict``: exit 1 when the ratio at
the largest size exceeds 10x.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

TARGET = 10.0


def mixed_points(n, seed=0):
    """Issue 19's mixed-exponent points: sign * [1, 2) * 2**e, e uniform in [-1074, 1000]."""
    rng = np.random.default_rng(seed)
    m = rng.uniform(1.0, 2.0, (n, 2)) * rng.choice([-1.0, 1.0], (n, 2))
    return np.ldexp(m, rng.integers(-1074, 1001, (n, 2)))


def two_lines(n, seed=0):
    rng = np.random.default_rng(seed)
    y = np.repeat(np.arange(2, dtype=np.float64), -(-n // 2))[:n]
    return np.column_stack([rng.random(n), y])


def _load():
    return "load average %.2f %.2f %.2f on %d logical cores" % (*os.getloadavg(), os.cpu_count() or 1)


def section_builds(sizes, repeat):
    import triangulate
    print("[1] triangulate.delaunay(method='vectorized'): mixed exponents and two lines against uniform, "
          f"best of {repeat}, wall seconds")
    print(_load())
    header = f"{'input':<16} {'n':>8} {'seconds':>8} {'vs uniform':>10} {'compiled answers':>16} " \
             f"{'batch rows':>10} {'batches':>7}"
    print(header)
    print("-" * len(header))
    worst = 0.0
    for n in sizes:
        inputs = {"uniform": np.random.default_rng(1).random((n, 2)), "two lines": two_lines(n),
                  "mixed exponents": mixed_points(n)}
        best = {k: float("inf") for k in inputs}
        for _ in range(repeat):
            for name, pts in inputs.items():
                t = time.perf_counter()
                triangulate.delaunay(pts, method="vectorized")
                best[name] = min(best[name], time.perf_counter() - t)
        for name, pts in inputs.items():
            stats = _stats(pts)
            ratio = best[name] / best["uniform"]
            if name == "mixed exponents":
                worst = ratio
            print(f"{name:<16} {n:>8,} {best[name]:>8.3f} {ratio:>9.1f}x {stats['compiled_answers']:>16,} "
                  f"{stats['exact_questions']:>10,} {stats['exact_batches']:>7,}")
    print(_load())
    verdict = "PASS" if worst <= TARGET else "MISS"
    print(f"mixed exponents at n = {sizes[-1]:,}: {worst:.1f}x uniform, target <= {TARGET:g}x: {verdict}")
    return worst


def _stats(pts):
    """The vectorized build's counts for ``pts`` (one more build, untimed)."""
    from triangulate import _common, vectorized
    return vectorized.build(_common.prepare(pts, "bench_mixed").ranked)[2]


def section_paths(n):
    import triangulate
    from predicates import _widekernels as W
    from predicates.bounds import (INCIRCLE_A_LIFTS, INCIRCLE_GUARD_FREE_BOUND, INCIRCLE_GUARD_FREE_LIFTS,
                                   ORIENT2D_A_SQUARED_4, UNDERFLOW_GUARD)
    from predicates import _kernels as K
    pts = mixed_points(n)
    tri = triangulate.delaunay(pts, method="vectorized")
    P = tri.points
    T = np.asarray(tri.triangles)
    rows = {"orient2d": [P[T[:, 0]], P[T[:, 1]], P[T[:, 2]]]}
    # every interior edge: its two triangles' apexes
    edges = {}
    quads = []
    for t, (a, b, c) in enumerate(T.tolist()):
        for u, v, w in ((a, b, c), (b, c, a), (c, a, b)):
            other = edges.pop((v, u), None)
            if other is None:
                edges[(u, v)] = w
            else:
                quads.append((u, v, w, other))
    q = np.array(quads)
    rows["incircle"] = [P[q[:, 0]], P[q[:, 1]], P[q[:, 2]], P[q[:, 3]]]
    rng = np.random.default_rng(5)
    random = {"orient2d": [P[rng.integers(0, len(P), 20000)] for _ in range(3)],
              "incircle": [P[rng.integers(0, len(P), 20000)] for _ in range(4)]}
    print(f"\n[2] rows per path on {len(P):,} mixed-exponent points: hardware stage A, wide filter, wide exact")
    header = f"{'predicate':<9} {'rows':<22} {'count':>8} {'stage A':>8} {'wide filter':>11} {'wide exact':>10}"
    print(header)
    print("-" * len(header))
    for name in ("orient2d", "incircle"):
        for label, block in ((f"Delaunay check", rows[name]), ("random", random[name])):
            flat = np.concatenate(block, axis=1).tolist()
            a = f = e = 0
            for r in flat:
                if name == "orient2d":
                    s = K.orient2d_stage_a(*r, ORIENT2D_A_SQUARED_4)
                else:
                    s = K.incircle_stage_a(*r, INCIRCLE_A_LIFTS, 2 * UNDERFLOW_GUARD, UNDERFLOW_GUARD,
                                           INCIRCLE_GUARD_FREE_BOUND, INCIRCLE_GUARD_FREE_LIFTS)
                if s != K.UNDECIDED:
                    a += 1
                    continue
                wf = (W.orient2d_wide_filter if name == "orient2d" else W.incircle_wide_filter)(*r)
                if wf != W.UNDECIDED:
                    f += 1
                else:
                    e += 1
            print(f"{name:<9} {label:<22} {len(flat):>8,} {a:>8,} {f:>11,} {e:>10,}")


def _compiled_loop():
    from numba import njit
    from predicates._widekernels import incircle_sign_any, orient2d_sign_any

    @njit(cache=True)
    def orient_all(R):
        s = 0
        for i in range(R.shape[0]):
            s += orient2d_sign_any(R[i, 0], R[i, 1], R[i, 2], R[i, 3], R[i, 4], R[i, 5])
        return s

    @njit(cache=True)
    def incircle_all(R):
        s = 0
        for i in range(R.shape[0]):
            s += incircle_sign_any(R[i, 0], R[i, 1], R[i, 2], R[i, 3], R[i, 4], R[i, 5], R[i, 6], R[i, 7])
        return s

    return orient_all, incircle_all


def _degenerate_rows(name, n, rng):
    """Exactly degenerate rows with every point at its own scale: points on a line through
    0 (orient2d), the four points (+-3, +-4)-style of a circle times 2**s (incircle)."""
    out = []
    for _ in range(n):
        if name == "orient2d":
            u, v = rng.integers(1, 2 ** 20, 2) * rng.choice([-1, 1], 2)
            ks = [float(rng.integers(1, 2 ** 30)) * 2.0 ** int(rng.integers(-1000, 900)) for _ in range(3)]
            out.append([c for k in ks for c in (k * u, k * v)])
        else:
            s = int(rng.integers(-1070, 1000))
            pts = [(3, 4), (-3, 4), (5, 0), (0, -5), (4, 3), (-4, -3)]
            idx = rng.permutation(len(pts))[:4]
            out.append([np.ldexp(float(c), s) for i in idx for c in pts[i]])
    return np.array(out)


def section_costs(rows, repeat):
    import predicates
    orient_all, incircle_all = _compiled_loop()
    rng = np.random.default_rng(9)
    print(f"\n[3] per-row cost on wide rows: compiled *_sign_any (in a compiled loop) against the exact "
          f"scalar Python predicates, CPU us per row, best of {repeat}")
    print(_load())
    header = f"{'predicate':<9} {'rows':<20} {'count':>7} {'compiled us':>11} {'python us':>9} {'speedup':>8} {'agree':>5}"
    print(header)
    print("-" * len(header))
    for name, width, loop, scalar in (("orient2d", 6, orient_all, predicates.orient2d),
                                      ("incircle", 8, incircle_all, predicates.incircle)):
        for label in ("random mixed", "degenerate wide"):
            if label == "random mixed":
                m = rng.uniform(1.0, 2.0, (rows, width)) * rng.choice([-1.0, 1.0], (rows, width))
                R = np.ldexp(m, rng.integers(-1074, 1001, (rows, width)))
            else:
                R = _degenerate_rows(name, max(rows // 10, 100), rng)
            loop(R[:2])
            best_c = best_p = float("inf")
            listed = R.tolist()
            for _ in range(repeat):
                t = time.process_time()
                loop(R)
                best_c = min(best_c, time.process_time() - t)
                t = time.process_time()
                py = [scalar(*r) for r in listed]
                best_p = min(best_p, time.process_time() - t)
            from predicates import _widekernels as W
            fn = W.orient2d_sign_any if name == "orient2d" else W.incircle_sign_any
            agree = all(fn(*r) == (v > 0) - (v < 0) for r, v in zip(listed[:2000], py[:2000]))
            k = len(R)
            print(f"{name:<9} {label:<20} {k:>7,} {1e6 * best_c / k:>11.3f} {1e6 * best_p / k:>9.3f} "
                  f"{best_p / max(best_c, 1e-12):>7.1f}x {'yes' if agree else 'NO':>5}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--strict", action="store_true")
    parser.add_argument("--sizes", type=int, nargs="*")
    args = parser.parse_args(argv)
    sizes = args.sizes or ([10_000] if args.quick else [10_000, 100_000])
    import triangulate
    triangulate.delaunay(mixed_points(5000), method="vectorized")      # compile / load the kernels
    worst = section_builds(sizes, args.repeat)
    section_paths(10_000 if args.quick else 100_000)
    section_costs(20_000 if args.quick else 100_000, args.repeat)
    return 1 if args.strict and worst > TARGET else 0


if __name__ == "__main__":
    raise SystemExit(main())
