"""Benchmark: our exact triangulators against dylaunator, Triangle and scipy, in one run.

The target (issue 3): on 1e5 uniform random points the faster of
``triangulate.delaunay(method="dc")`` and ``method="incremental"`` beats
``dylaunator`` (a pure-Python port of mapbox/delaunator) measured in the same
run; Triangle (C) and ``scipy.spatial.Delaunay`` (Qhull, C) are reported for
scale.

Method: the points are drawn once; then, ``--repeat`` times, every builder
runs once in turn (interleaved, so that all see the same machine state) and
the fastest wall-clock time (``time.perf_counter``) of each is kept.  Each of
our timings is the whole public call (validation, duplicate detection, the
build, canonical output arrays).  Peak memory: each builder runs once more in a
fresh subprocess, which resets its peak resident set size (Linux ``VmHWM``,
via ``/proc/self/clear_refs``) just before the build and reads it after; the
table gives the peak minus the resident size before the build, so it covers
C allocations (Triangle, Qhull) as well as Python objects.  The
triangle sets of all builders are compared with Triangle's.

``--cuts`` adds our divide and conquer with vertical cuts only (the
alternative to alternating cuts); ``--structures`` adds a micro-benchmark of
quad-edge layouts (flat lists, ``array``, numpy arrays, an object per edge).

Run ``python benchmarks/bench_triangulate.py`` (1e5 points, 3 repeats) or
``--quick`` (2e4 points, 1 repeat); ``--strict`` exits 1 if the target is missed.

``--families`` runs the table of issue 19 instead: every point family of
``tests/triangulate_families.py`` (the same generators the tests use) at each of
``--sizes`` (default 1e5 and 1e6), the default method ("ours": ``method="auto"``,
which is ``"compiled"`` there) against Triangle, ``dc`` and scipy, the load printed
before and after.  Ours and Triangle: best of ``--repeat`` (default 2), interleaved in
this process.  dc and scipy run in a child process each (best of 2 at 1e5, one run
above; a child stopped after ``--limit`` seconds, default 120, is reported as such: dc
takes about 47 s on 1e6 points, scipy minutes on collinear hull runs and rounded
circles); dc's triangles are compared with ours, or, where dc was stopped, the
vectorized builder's (marked "(vs vec)").  Triangle is not run on near-overflow input
(it crashes or runs out of memory there).  The verdict per row: within 3x Triangle and
never slower than dc (issue 19).  Then the mixed-exponent family (``WIDE_FAMILIES``)
in a child, as a ratio to uniform at the same size (target: at most 10x), the uniform
target at the largest size (at most 1.0x Triangle, both cores), and the phases of the
worst row.  ``--uniform`` prints that uniform row alone (``--points``, ``--repeat``).

``--vectorized`` runs the table of issue 11 instead: ``method="vectorized"``
against ``dc``, scipy and Triangle on 1e4, 1e5 and 1e6 uniform points, a 1e5-point
grid and a 1e5-point rounded circle (one run each, as the issue asks; ``--repeat``
to keep the best of more), peak memory of each builder in a fresh subprocess,
whether the triangles equal dc's, the targets on 1e6 uniform points (at most 1/3
of scipy's time, at most 2.5x Triangle's), and where the vectorized build spends
its time (``vectorized.build(profile=True)``: seconds per phase and the share of
the predicates' batch functions in each).  ``--sizes`` picks the uniform sizes
(``--quick``: 1e4 and 1e5 only, 2e4-point grid and circle).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import triangulate  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))
from triangulate_families import FAMILIES, TRIANGLE_UNSAFE, family_points  # noqa: E402


# --------------------------------------------------------------------------- builders

def _ours(method):
    def build(points):
        return triangulate.delaunay(points, method=method).triangles
    return build


def _dc_vertical(points):
    from triangulate import _common, dc
    prep = _common.prepare(points, "delaunay")
    mesh, edge = dc.build(prep.xs, prep.ys, list(range(len(prep.xs))))
    ranked, _ = dc.extract(mesh, edge)
    return _common.canonical_triangles(ranked, prep.original)


def _dylaunator(points):
    from dylaunator import Delaunator
    return np.asarray(Delaunator(points.ravel().tolist()).triangles, dtype=np.int64).reshape(-1, 3)


def _triangle(points):
    import triangle
    # Triangle returns no "triangles" at all where it finds every point coincident
    # (subnormal coordinates: it works in its own arithmetic, not exactly)
    return triangle.triangulate({"vertices": points.copy()}, "").get("triangles", np.zeros((0, 3), dtype=np.int32))


def _scipy(points):
    from scipy.spatial import Delaunay
    return Delaunay(points).simplices


BUILDERS = {
    "triangulate dc": _ours("dc"),
    "triangulate incremental": _ours("incremental"),
    "triangulate vectorized": _ours("vectorized"),
    "triangulate compiled": _ours("compiled"),
    "dylaunator": _dylaunator,
    "Triangle": _triangle,
    "scipy.spatial.Delaunay": _scipy,
}
EXTRA = {"triangulate dc, vertical cuts": _dc_vertical}


def _points(n, seed, family="uniform"):
    """``n`` points of a family: uniform in the unit square, an integer grid of about
    ``n`` points, or ``n`` points rounded onto the unit circle."""
    rng = np.random.default_rng(seed)
    if family == "grid":
        side = max(2, int(round(n ** 0.5)))
        return np.stack(np.meshgrid(np.arange(side), np.arange(side)), axis=-1).reshape(-1, 2).astype(np.float64)
    if family == "circle":
        theta = rng.random(n) * 2 * np.pi
        return np.column_stack([np.cos(theta), np.sin(theta)])
    return rng.random((n, 2))


def _status_kib(field):
    """A ``VmRSS``/``VmHWM`` line of /proc/self/status in KiB, or None off Linux."""
    try:
        with open("/proc/self/status") as handle:
            for line in handle:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def _reset_peak():
    """Reset this process's peak RSS to its current RSS (Linux >= 4.0); True if it worked."""
    try:
        with open("/proc/self/clear_refs", "w") as handle:
            handle.write("5")
        return True
    except OSError:
        return False


def _child(name, n, seed, family="uniform") -> int:
    """Subprocess entry: build once, print the peak-RSS increase (KiB) as JSON.

    The peak is this process's own (``VmHWM``, reset to the current RSS just
    before the build): ``ru_maxrss`` would carry the parent's high-water mark
    across fork and exec on Linux.
    """
    points = _points(n, seed, family)
    builder = {**BUILDERS, **EXTRA}[name]
    builder(_points(100, seed))              # imports and first-call set-up before the baseline
    before = _status_kib("VmRSS")
    if before is not None and _reset_peak():
        builder(points)
        increase = _status_kib("VmHWM") - before
    else:                                    # fallback: may under-report
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        builder(points)
        increase = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    print(json.dumps({"peak_increase_kib": increase}))
    return 0


def _peak_memory_mb(name, n, seed, family="uniform"):
    cmd = [sys.executable, os.path.abspath(__file__), "--child", name, "--points", str(n), "--seed", str(seed),
           "--family", family]
    env = dict(os.environ)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
    if out.returncode != 0:
        return float("nan")
    return json.loads(out.stdout.strip().splitlines()[-1])["peak_increase_kib"] / 1024


def _startup_seconds() -> float:
    """Seconds of the first 100-point vectorized build in a fresh interpreter, after imports."""
    code = ("import time, numpy, triangulate; p = numpy.random.default_rng(0).random((100, 2)); "
            "t = time.perf_counter(); triangulate.delaunay(p, method='vectorized'); "
            "print(time.perf_counter() - t)")
    env = dict(os.environ)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False)
    return float(out.stdout.strip().splitlines()[-1]) if out.returncode == 0 else float("nan")


def _available(builders):
    usable = {}
    for name, build in builders.items():
        try:
            build(_points(10, 0))
            usable[name] = build
        except ImportError as exc:
            print(f"(skipping {name}: {exc})")
    return usable


def measure(n, repeat, seed, with_cuts=False):
    """Return (rows, facts): best seconds, peak MB and agreement per builder."""
    builders = _available({**BUILDERS, **(EXTRA if with_cuts else {})})
    points = _points(n, seed)
    best = dict.fromkeys(builders, float("inf"))
    results = {}
    for _ in range(repeat):
        for name, build in builders.items():
            start = time.perf_counter()
            tris = build(points)
            best[name] = min(best[name], time.perf_counter() - start)
            results[name] = tris
    reference = {frozenset(t) for t in np.asarray(results["Triangle"]).tolist()} if "Triangle" in results else None
    rows = []
    for name in builders:
        same = None if reference is None else {frozenset(t) for t in np.asarray(results[name]).tolist()} == reference
        rows.append({"name": name, "seconds": best[name], "triangles": len(results[name]),
                     "same": same, "peak_mb": _peak_memory_mb(name, n, seed)})
    return rows, {"points": n, "repeat": repeat, "seed": seed}


def format_table(rows, facts) -> tuple[str, bool]:
    by_name = {r["name"]: r for r in rows}
    base = by_name["dylaunator"]["seconds"] if "dylaunator" in by_name else float("nan")
    width = max(len(r["name"]) for r in rows) + 2
    lines = [(f"triangulate benchmark: {facts['points']} uniform random points in the unit square "
              f"(seed {facts['seed']}); best of {facts['repeat']} interleaved runs"),
             f"{'':<{width}}{'seconds':>9}{'x dylaunator':>14}{'peak MB':>9}{'triangles':>11}  same as Triangle",
             "-" * (width + 61)]
    for r in rows:
        same = {True: "yes", False: "NO", None: "-"}[r["same"]]
        lines.append(f"{r['name']:<{width}}{r['seconds']:>9.3f}{r['seconds'] / base:>14.2f}"
                     f"{r['peak_mb']:>9.1f}{r['triangles']:>11}  {same}")
    lines.append("-" * (width + 61))
    ours = min(by_name[k]["seconds"] for k in ("triangulate dc", "triangulate incremental"))
    met = ours < base
    lines.append(f"target: faster of dc/incremental beats dylaunator: {'met' if met else 'MISSED'} "
                 f"({ours / base:.2f}x dylaunator)")
    lines.append("peak MB: peak resident set size during the build minus the resident size before it, "
                 "in a fresh subprocess per builder (Linux VmHWM after resetting it)")
    return "\n".join(lines), met


# --------------------------------------------------------------------------- issue 11

VECTOR_PEERS = ("triangulate vectorized", "triangulate dc", "scipy.spatial.Delaunay", "Triangle")


def _profile_line(points) -> str:
    """One profiled vectorized build: seconds per phase, predicates' share in brackets."""
    from triangulate import _common, vectorized
    prep = _common.prepare(points, "delaunay")
    _, _, stats = vectorized.build(prep.ranked, profile=True)
    prof = stats.pop("profile")
    total = sum(p["seconds"] for p in prof.values())
    pred = sum(p["predicates"] for p in prof.values())
    parts = ", ".join(f"{k} {v['seconds']:.2f} ({v['predicates']:.2f})" for k, v in prof.items())
    counts = ", ".join(f"{k} {v}" for k, v in stats.items())
    return (f"  build {total:.2f} s, predicates {pred:.2f} s ({pred / total:.0%}), index arithmetic, "
            f"gathers and scatters {total - pred:.2f} s; per phase (predicates): {parts}\n  counts: {counts}")


def vectorized_table(sizes, side, repeat, seed) -> tuple[str, bool]:
    """The issue-11 table: seconds, peak MB and agreement with dc per case and builder."""
    builders = _available({name: BUILDERS[name] for name in VECTOR_PEERS})
    cases = [("uniform", n) for n in sizes] + [("grid", side), ("circle", side)]
    lines = [f"vectorized triangulator benchmark (seed {seed}); best of {repeat} interleaved run(s) per case",
             f"{'case':<18}{'builder':<26}{'seconds':>9}{'x vectorized':>14}{'peak MB':>9}{'triangles':>11}"
             f"  same as dc", "-" * 98]
    profiles = []
    met = True
    verdicts = []
    skipped = []
    for build in builders.values():          # imports and first-call set-up, for every builder
        build(_points(100, seed))
    for family, n in cases:
        points = _points(n, seed, family)
        case_builders = dict(builders)
        if family == "circle" and case_builders.pop("scipy.spatial.Delaunay", None):
            # measured: Qhull takes over 100 s on 2e4 rounded-circle points
            skipped.append("scipy skipped on the rounded circle (Qhull took 104 s on 2e4 such points)")
        best = dict.fromkeys(case_builders, float("inf"))
        results = {}
        for _ in range(repeat):
            for name, build in case_builders.items():
                start = time.perf_counter()
                results[name] = build(points)
                best[name] = min(best[name], time.perf_counter() - start)
        ref = results.get("triangulate dc")
        ref_set = None if ref is None else {frozenset(t) for t in np.asarray(ref).tolist()}
        label = f"{family} {len(points)}"
        for name in case_builders:
            same = "-" if ref_set is None else \
                ("yes" if {frozenset(t) for t in np.asarray(results[name]).tolist()} == ref_set else "NO")
            peak = _peak_memory_mb(name, n, seed, family)
            lines.append(f"{label:<18}{name:<26}{best[name]:>9.3f}"
                         f"{best[name] / best['triangulate vectorized']:>14.2f}{peak:>9.1f}"
                         f"{len(results[name]):>11}  {same}")
            label = ""
        vec = best["triangulate vectorized"]
        if "triangulate dc" in best:
            verdicts.append(f"{family} {len(points)}: vectorized {'faster' if vec < best['triangulate dc'] else 'SLOWER'}"
                            f" than dc ({vec / best['triangulate dc']:.2f}x)")
        if family == "uniform" and n == max(sizes):
            for peer, limit, text in (("scipy.spatial.Delaunay", 1 / 3, "at most 1/3 of scipy's time"),
                                      ("Triangle", 2.5, "at most 2.5x Triangle's time")):
                if peer in best:
                    ok = vec <= limit * best[peer]
                    met &= ok
                    verdicts.append(f"target on {n} uniform points, {text}: {'met' if ok else 'MISSED'} "
                                    f"({vec / best[peer]:.2f}x {peer})")
        profiles.append(f"{family} {len(points)}:\n" + _profile_line(points))
    lines.append("-" * 98)
    lines += verdicts + skipped
    lines.append("peak MB: peak resident set size during the build minus the resident size before it, "
                 "in a fresh subprocess per builder (Linux VmHWM after resetting it)")
    lines.append(f"one-time start-up of the compiled kernels (numba, cache warm) in a fresh process: "
                 f"{_startup_seconds():.2f} s; excluded above, as every builder's first call is")
    lines.append("where the vectorized build spends its time (a separate profiled run per case; seconds):")
    lines += profiles
    return "\n".join(lines), met


def _family_points(family, n, seed):
    """The adversarial families of the growth table (about n points each)."""
    rng = np.random.default_rng(seed)
    if family == "ulp-cluster":
        return 1.0 + rng.integers(-64, 65, size=(n, 2)) * 2.0 ** -52
    if family == "hull-runs":
        k = n // 5
        side = np.arange(k, dtype=np.float64)
        border = np.concatenate([np.column_stack([side, 0 * side]), np.column_stack([0 * side + k, side]),
                                 np.column_stack([side + 1, 0 * side + k]), np.column_stack([0 * side, side + 1])])
        return np.concatenate([border, 0.5 + rng.random((n - 4 * k, 2)) * (k - 1)])
    if family == "huge":
        return (rng.random((n, 2)) - 0.5) * 2.0 ** 1021
    if family == "subnormal":
        return rng.integers(0, 2 ** 20, size=(n, 2)) * 5e-324
    if family == "rotated-grid":
        g = _points(n, seed, "grid") - 0.5 * round(n ** 0.5)
        return np.column_stack([0.6 * g[:, 0] - 0.8 * g[:, 1], 0.8 * g[:, 0] + 0.6 * g[:, 1]])
    return _points(n, seed, family)


GROWTH_FAMILIES = ("uniform", "grid", "rotated-grid", "circle", "ulp-cluster", "hull-runs", "huge", "subnormal")


def growth_table(sizes, seed) -> str:
    """Batches, rounds, flips per point and flip passes of the vectorized build per
    family and size (counts only: how the parallel schedule grows)."""
    from triangulate import _common, vectorized
    lines = ["vectorized build: how rounds and flips grow (counts, not times)",
             f"{'family':<14}{'points':>9}{'distinct':>10}{'batches':>9}{'rounds':>8}{'flip passes':>13}"
             f"{'flips/point':>13}", "-" * 76]
    for family in GROWTH_FAMILIES:
        for n in sizes:
            prep = _common.prepare(_family_points(family, n, seed), "delaunay")
            if _common.all_collinear(prep.ranked[:, 0], prep.ranked[:, 1]):
                continue
            ranked = prep.ranked
            _, _, st = vectorized.build(ranked)
            lines.append(f"{family:<14}{n:>9}{len(ranked):>10}{st['batches']:>9}{st['rounds']:>8}"
                         f"{st['flip_passes']:>13}{st['flips'] / len(ranked):>13.2f}")
    return "\n".join(lines)


# --------------------------------------------------------------------------- issue 19

def _timed_child(builder, family, n, seed, repeat, limit, out_path):
    """Best seconds of ``repeat`` runs of ``builder`` (a method of ``triangulate.delaunay``,
    or "scipy") on a family in a child process, stopped after ``limit`` seconds:
    (seconds or None, why).  Our triangles are saved to ``out_path``."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    code = (f"import sys, time, numpy as np\n"
            f"sys.path[:0] = {[root, os.path.join(root, 'tests')]!r}\n"
            f"from triangulate_families import family_points\n"
            f"P = family_points({family!r}, {n}, {seed})\n"
            f"import triangulate\n"
            f"from scipy.spatial import Delaunay\n"
            f"ours = {builder!r} != 'scipy'\n"
            f"if ours: triangulate.delaunay(P[:50], method={builder!r})\n"
            f"best = float('inf')\n"
            f"for _ in range({repeat}):\n"
            f"    t = time.perf_counter()\n"
            f"    r = triangulate.delaunay(P, method={builder!r}).triangles if ours else Delaunay(P).simplices\n"
            f"    best = min(best, time.perf_counter() - t)\n"
            f"    print(best, flush=True)\n"
            f"if ours: np.save({out_path!r}, r)\n")
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=limit)
    except subprocess.TimeoutExpired as exc:
        done = (exc.stdout or b"").decode().split() if isinstance(exc.stdout, bytes) else (exc.stdout or "").split()
        return (float(done[-1]), "1 run, then stopped") if done else (None, f"stopped after {limit:.0f} s")
    if out.returncode != 0:
        return None, f"failed ({out.stderr.strip().splitlines()[-1][:60] if out.stderr.strip() else out.returncode})"
    return float(out.stdout.split()[-1]), ""


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def families_table(sizes, repeat, seed, limit) -> tuple[str, bool]:
    """The issue-19 table: every family and size, the default method ("ours") against
    Triangle, dc and scipy, then the mixed-exponent family against uniform and the
    uniform target on both cores; returns (text, every row within target)."""
    import tempfile
    from triangulate_families import WIDE_FAMILIES
    default = triangulate.delaunay(np.random.default_rng(0).random((50_000, 2))).method   # kernels loaded
    lines = [f"issue 19: every point family, the default method (ours: {default!r} at these sizes) against "
             f"Triangle, dc and scipy (seed {seed}; ours and Triangle best of {repeat}, interleaved in this "
             f"process; dc and scipy in a child each, best of {repeat} at 1e5 and of 1 above, stopped after "
             f"{limit:.0f} s)",
             f"load before: {_load()}",
             f"{'family':<22}{'points':>9}{'ours':>9}{'Triangle':>10}{'x Tri':>7}{'dc':>9}{'x dc':>7}"
             f"{'scipy':>9}  {'same as dc':<16}verdict", "-" * 112]
    worst = None
    met = True
    notes = set()
    uniform = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            for family in FAMILIES:
                points = family_points(family, n, seed)
                vec = tri = float("inf")
                for _ in range(repeat):
                    start = time.perf_counter()
                    ours = triangulate.delaunay(points)
                    vec = min(vec, time.perf_counter() - start)
                    if family not in TRIANGLE_UNSAFE:
                        start = time.perf_counter()
                        _triangle(points)
                        tri = min(tri, time.perf_counter() - start)
                if family == "uniform":
                    uniform[n] = (vec, tri)
                child_repeat = repeat if n <= 100_000 else 1
                out_path = os.path.join(tmp, "dc.npy")
                if os.path.exists(out_path):
                    os.remove(out_path)
                dc, dc_note = _timed_child("dc", family, n, seed, child_repeat, limit, out_path)
                sp, sp_note = _timed_child("scipy", family, n, seed, child_repeat, limit, out_path + ".unused")
                same = "-"
                if os.path.exists(out_path):
                    same = "yes" if np.array_equal(np.load(out_path), ours.triangles) else "NO"
                elif ours.method != "vectorized":
                    other = triangulate.delaunay(points, method="vectorized")
                    same = ("yes" if np.array_equal(other.triangles, ours.triangles) else "NO") + " (vs vec)"
                ratio = vec / tri if family not in TRIANGLE_UNSAFE else float("nan")
                ok_tri = family in TRIANGLE_UNSAFE or ratio <= 3.0
                ok_dc = dc is None or vec <= dc
                verdict = "met" if (ok_tri and ok_dc and not same.startswith("NO")) else "MISSED"
                met &= verdict == "met"
                tri_text = f"{tri:>10.3f}" if family not in TRIANGLE_UNSAFE else f"{'(crash)':>10}"
                ratio_text = f"{ratio:>7.2f}" if family not in TRIANGLE_UNSAFE else f"{'-':>7}"
                dc_text = f"{dc:>9.2f}" if dc is not None else f"{'>' + str(int(limit)):>9}"
                sp_text = f"{sp:>9.2f}" if sp is not None else f"{'>' + str(int(limit)):>9}"
                for note in (dc_note and f"dc: {dc_note}", sp_note and f"scipy: {sp_note}"):
                    if note:
                        notes.add(f"{family} {n}: {note}")
                lines.append(f"{family:<22}{len(points):>9}{vec:>9.3f}{tri_text}{ratio_text}{dc_text}"
                             f"{(vec / dc if dc else float('nan')):>7.2f}{sp_text}  {same:<16}{verdict}")
                if family not in TRIANGLE_UNSAFE and (worst is None or ratio > worst[0]):
                    worst = (ratio, family, n, points)
                print(lines[-1], flush=True)
        lines.append("-" * 112)
        for family in WIDE_FAMILIES:
            for n in sizes:
                wide, note = _timed_child(default, family, n, seed, 1, limit, os.path.join(tmp, "wide.npy"))
                base = uniform.get(n, (float("nan"),))[0]
                text = (f"{wide:.2f} s, {wide / base:.1f}x uniform ({base:.3f} s)" if wide is not None
                        else f">{limit:.0f} s ({note})")
                ok = wide is not None and wide <= 10 * base
                lines.append(f"{family} {n} (ours, a child process, 1 run): {text}; target at most 10x uniform: "
                             f"{'met' if ok else 'MISSED'}")
                print(lines[-1], flush=True)
    if uniform:
        n = max(uniform)
        vec, tri = uniform[n]
        ok = vec <= tri
        met &= ok
        lines.append(f"uniform {n} on both cores, at most 1.0x Triangle: {'met' if ok else 'MISSED'} "
                     f"({vec:.3f} s vs {tri:.3f} s, {vec / tri:.2f}x)")
    lines.append(f"load after: {_load()}")
    lines += sorted(notes)
    lines.append("Triangle is not run on 'huge' (coordinates near 1.7e308: it segfaults or runs out of memory)")
    lines.append("same as dc: dc's triangles equal ours; '(vs vec)': dc was stopped, compared with vectorized")
    if worst is not None:
        lines.append(f"profile of the worst row ({worst[1]} {worst[2]}, {worst[0]:.2f}x Triangle):")
        lines.append(_phase_line(worst[3]))
    return "\n".join(lines), met


def _phase_line(points) -> str:
    """Seconds of each phase of one default build of ``points``: prepare, the compiled
    build (quarter-turn ranks, kernel, extraction), canonical output."""
    from triangulate import _common, dckernel
    start = time.perf_counter()
    prep = _common.prepare(points, "delaunay")
    t_prep = time.perf_counter() - start
    start = time.perf_counter()
    dckernel.quarter_turn_ranks(prep.ranked)
    t_keys = time.perf_counter() - start
    start = time.perf_counter()
    ranked, _ = dckernel.build(prep.ranked)
    t_build = time.perf_counter() - start
    start = time.perf_counter()
    _common.canonical_triangles(ranked, prep.original)
    t_out = time.perf_counter() - start
    return (f"  prepare {t_prep:.3f} s, compiled build {t_build:.3f} s (of which quarter-turn ranks "
            f"{t_keys:.3f} s), canonical triangles {t_out:.3f} s")


def uniform_table(n, repeat, seed) -> str:
    """The default method against Triangle on ``n`` uniform points, best of ``repeat``
    interleaved runs, with the load: issue 19's target of at most 1.0x on both cores."""
    points = _points(n, seed)
    triangulate.delaunay(points[:50_000])
    ours = tri = float("inf")
    before = _load()
    for _ in range(repeat):
        start = time.perf_counter()
        method = triangulate.delaunay(points).method
        ours = min(ours, time.perf_counter() - start)
        start = time.perf_counter()
        _triangle(points)
        tri = min(tri, time.perf_counter() - start)
    verdict = "met" if ours <= tri else "MISSED"
    return (f"uniform {n} (seed {seed}), best of {repeat} interleaved; load before {before}, after {_load()}\n"
            f"ours ({method}) {ours:.3f} s, Triangle {tri:.3f} s: {ours / tri:.2f}x; "
            f"target at most 1.0x: {verdict}\n{_phase_line(points)}")


# --------------------------------------------------------------------------- structures

def structures_table(n_ops: int) -> str:
    """Time the same quad-edge workload (make, splice via connect, delete, onext walks) on
    four layouts of the edge records."""
    import array

    def workload(make_store):
        org, onext, oprev, append = make_store()
        # A chain of edges spliced around a hub, then connect-like splices and deletions.
        start = time.perf_counter()
        for i in range(n_ops):
            e = 2 * i
            append(e)
            if i:
                x = e - 2                         # splice e after x around the hub
                xn = onext[x]
                onext[e] = xn; oprev[xn] = e
                onext[x] = e; oprev[e] = x
        total = 0
        e = 0
        for _ in range(n_ops):
            e = onext[e]
            total += org[e]
        for i in range(1, n_ops, 2):              # unlink every other edge
            e = 2 * i
            nx, pv = onext[e], oprev[e]
            onext[pv] = nx; oprev[nx] = pv
        return time.perf_counter() - start

    def lists():
        org, onext, oprev = [], [], []
        def append(e):
            org.extend((e, e + 1)); onext.extend((e, e + 1)); oprev.extend((e, e + 1))
        return org, onext, oprev, append

    def arrays():
        org, onext, oprev = array.array("q"), array.array("q"), array.array("q")
        def append(e):
            org.extend((e, e + 1)); onext.extend((e, e + 1)); oprev.extend((e, e + 1))
        return org, onext, oprev, append

    def numpy_arrays():
        size = 2 * n_ops
        org, onext, oprev = (np.zeros(size, dtype=np.int64) for _ in range(3))
        def append(e):
            org[e] = e; org[e + 1] = e + 1; onext[e] = e; onext[e + 1] = e + 1
            oprev[e] = e; oprev[e + 1] = e + 1
        return org, onext, oprev, append

    class Edge:
        __slots__ = ("org", "onext", "oprev")

    def objects():
        edges = []
        class Field:
            def __init__(self, attr):
                self.attr = attr
            def __getitem__(self, e):
                return getattr(edges[e], self.attr)
            def __setitem__(self, e, value):
                setattr(edges[e], self.attr, value)
        def append(e):
            for k in (e, e + 1):
                rec = Edge(); rec.org = k; rec.onext = k; rec.oprev = k
                edges.append(rec)
        return Field("org"), Field("onext"), Field("oprev"), append

    rows = [("flat lists (used)", workload(lists)), ("array('q')", workload(arrays)),
            ("numpy int64 arrays", workload(numpy_arrays)), ("object per edge (__slots__)", workload(objects))]
    base = rows[0][1]
    out = [f"quad-edge layouts: {n_ops} make/splice, {n_ops} onext steps, {n_ops // 2} unlinks",
           f"{'':<30}{'seconds':>9}{'x lists':>9}", "-" * 48]
    out += [f"{name:<30}{sec:>9.3f}{sec / base:>9.2f}" for name, sec in rows]
    return "\n".join(out)


def main(argv=None) -> int:
    """Run the benchmark and print its tables; 0, 1 (``--strict`` and target missed), 2 usage."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100_000, help="number of random points")
    parser.add_argument("--repeat", type=int, default=3, help="interleaved repetitions (best kept)")
    parser.add_argument("--seed", type=int, default=20240611, help="random seed of the points")
    parser.add_argument("--quick", action="store_true", help="2e4 points, one repetition")
    parser.add_argument("--strict", action="store_true", help="exit 1 if the target is missed")
    parser.add_argument("--cuts", action="store_true", help="also time vertical-cuts divide and conquer")
    parser.add_argument("--structures", action="store_true", help="also compare quad-edge layouts")
    parser.add_argument("--vectorized", action="store_true", help="the issue-11 table for method='vectorized'")
    parser.add_argument("--sizes", default="10000,100000,1000000",
                        help="uniform sizes of --vectorized (comma-separated)")
    parser.add_argument("--families", action="store_true",
                        help="the issue-19 table: every point family at --sizes (default 1e5,1e6)")
    parser.add_argument("--limit", type=float, default=120.0,
                        help="seconds after which a dc or scipy child of --families is stopped")
    parser.add_argument("--growth", action="store_true",
                        help="rounds and flips of the vectorized build per adversarial family and --sizes")
    parser.add_argument("--uniform", action="store_true",
                        help="the default method against Triangle on --points uniform points (issue 19: <= 1.0x)")
    parser.add_argument("--family", default="uniform", help=argparse.SUPPRESS)
    parser.add_argument("--child", help=argparse.SUPPRESS)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    if args.child:
        return _child(args.child, args.points, args.seed, args.family)
    if args.families:
        given = "--sizes" in (argv if argv is not None else sys.argv[1:])
        try:
            sizes = [int(float(x)) for x in args.sizes.split(",")] if given else [100_000, 1_000_000]
        except ValueError:
            print("bench_triangulate: --sizes must be comma-separated integers", file=sys.stderr)
            return 2
        repeat = args.repeat if "--repeat" in (argv if argv is not None else sys.argv[1:]) else 2
        start = time.perf_counter()
        table, met = families_table(sizes, repeat, args.seed, args.limit)
        print(table)
        print(f"(the table took {time.perf_counter() - start:.0f} s)")
        return 1 if (args.strict and not met) else 0
    if args.uniform:
        repeat = args.repeat if "--repeat" in (argv if argv is not None else sys.argv[1:]) else 2
        print(uniform_table(args.points, repeat, args.seed))
        return 0
    if args.vectorized or args.growth:
        try:
            sizes = [int(float(x)) for x in args.sizes.split(",")]
        except ValueError:
            print("bench_triangulate: --sizes must be comma-separated integers", file=sys.stderr)
            return 2
        if args.growth:
            print(growth_table(sizes, args.seed))
            return 0
        if args.quick:
            sizes, side = [10_000, 100_000], 20_000
        else:
            side = 100_000
        # Two interleaved runs by default: on this VM the first touch of memory the guest
        # handed back costs up to ~3 ms per MB (measured: 400 MB in 1.2 s, then 0.09 s),
        # which would bill whichever builder first grows the process; the best of two
        # lets every builder run on memory already mapped.
        repeat = args.repeat if "--repeat" in (argv if argv is not None else sys.argv[1:]) else 2
        table, met = vectorized_table(sizes, side, repeat, args.seed)
        print(table)
        return 1 if (args.strict and not met) else 0
    if args.quick:
        args.points, args.repeat = 20_000, 1
    if args.points < 3 or args.repeat < 1:
        print("bench_triangulate: --points must be >= 3 and --repeat >= 1", file=sys.stderr)
        return 2
    rows, facts = measure(args.points, args.repeat, args.seed, with_cuts=args.cuts)
    table, met = format_table(rows, facts)
    print(table)
    if args.structures:
        print()
        print(structures_table(max(1000, args.points)))
    return 1 if (args.strict and not met) else 0


if __name__ == "__main__":
    sys.exit(main())
