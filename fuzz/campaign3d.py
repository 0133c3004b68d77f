"""3-D fuzz campaigns: generate (``strategies3d``), tetrahedralize (``targets3d``), verify
exactly, store each new failure signature (target, checks, family) atomically *before*
shrinking it, shrink, and print a family x check table; ``replay3d`` re-runs a corpus.

Reproducers are JSON files of kind ``"tetrahedralization"`` with the points (JSON
numbers round-trip doubles exactly, and ``points_hex`` repeats them in hex), the
target's tetrahedra, the failed checks and a paste-ready snippet.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from . import corpus as _corpus
from .shrink import round_to_bits
from .strategies3d import FAMILIES_3D, generate3d
from .targets3d import SNIPPETS_3D, TARGETS_3D, run_target3d

__all__ = ["has_3d_reproducers", "judge3d", "run_campaign3d", "replay3d", "shrink3d"]


def has_3d_reproducers(directory) -> bool:
    """True when ``directory`` holds 3-D (tetrahedralization) reproducers (False if unreadable)."""
    try:
        return any(d.get("kind") == "tetrahedralization"
                   for _, d in _corpus.load_reproducers(Path(directory)))
    except ValueError:
        return False


def judge3d(target: str, points: np.ndarray):
    """``(failed checks or (error,), tetrahedra or None, report dict or None, message)``."""
    import verify

    res = run_target3d(target, points)
    if res.error:
        return (res.error,), None, None, res.message
    try:
        report = verify.check(points, res.tetrahedra)
    except ValueError as exc:
        return ("output",), res.tetrahedra, None, str(exc)
    return tuple(report.failed_checks), res.tetrahedra, report.to_dict(), ""


def shrink3d(points, still_fails, *, seconds: float = 10.0) -> np.ndarray:
    """A smaller, simpler (k, 3) point set on which ``still_fails`` holds: delete chunks of
    points (halving the chunk size), then round coordinates to fewer significant bits."""
    best = np.array(points, dtype=np.float64)
    deadline = time.monotonic() + seconds

    def ok(c):
        return time.monotonic() < deadline and len(c) >= 1 and bool(still_fails(c))

    changed = True
    while changed and time.monotonic() < deadline:
        changed = False
        size = max(len(best) // 2, 1)
        while size >= 1 and time.monotonic() < deadline:
            i = 0
            while i < len(best) and time.monotonic() < deadline:
                cand = np.delete(best, np.arange(i, min(i + size, len(best))), axis=0)
                if ok(cand):
                    best, changed = cand, True
                else:
                    i += size
            size //= 2
        for bits in (1, 2, 4, 8, 16, 32):
            cand = np.vectorize(lambda x: round_to_bits(float(x), bits))(best) if best.size else best
            if not np.array_equal(cand, best) and np.isfinite(cand).all() and ok(cand):
                best, changed = cand, True
                break
    return best


def _snippet(target, points, checks):
    rows = ",\n    ".join(f"[{x!r}, {y!r}, {z!r}]" for x, y, z in points.tolist())
    return (f"import numpy as np\nimport verify\npoints = np.array([\n    {rows},\n])\n"
            f"{SNIPPETS_3D[target]}\n"
            f"report = verify.check(points, tetrahedra, orientation='auto')\n"
            f"print(report)   # failed: {', '.join(checks)}\n")


def _reproducer(target, family, seed, case, pts, checks, tets, report, message, *, shrunk,
                original=None):
    return {"format": _corpus.FORMAT, "kind": "tetrahedralization", "target": target,
            "checks": list(checks), "family": family, "seed": seed, "case": case,
            "shrunk": shrunk, "n_points": len(pts),
            "original_n_points": len(original) if original is not None else len(pts),
            "points": pts.tolist(), "points_hex": [[float(v).hex() for v in p] for p in pts],
            "tetrahedra": tets.tolist() if tets is not None else None,
            "message": message, "report": report, "python": _snippet(target, pts, checks)}


def run_campaign3d(target: str, corpus, *, seconds: float | None = None, cases: int | None = None,
                   seed: int = 0, families=FAMILIES_3D, n: int = 40, shrink_seconds: float = 10.0,
                   out=print) -> int:
    """Run a campaign; return the exit status (0 no failure, 1 failures found).

    Exactly one of ``seconds`` and ``cases`` bounds it.  Raises ``ValueError`` for an
    unknown target or family or an unusable corpus directory.
    """
    if target not in TARGETS_3D:
        raise ValueError(f"unknown 3-D target {target!r}; choose one of {', '.join(TARGETS_3D)}")
    bad = [f for f in families if f not in FAMILIES_3D]
    if bad:
        raise ValueError(f"unknown 3-D families {bad}; choose from {', '.join(FAMILIES_3D)}")
    if (seconds is None) == (cases is None):
        raise ValueError("give exactly one of seconds and cases")
    directory = _corpus.prepare_directory(corpus)
    known = {(d.get("target"), tuple(d.get("checks", ())), d.get("family"))
             for _, d in _corpus.load_reproducers(directory)}
    table = {f: {} for f in families}
    counts = {f: 0 for f in families}
    stored = []
    start = time.monotonic()
    case = 0
    while (cases is not None and case < cases) or \
            (seconds is not None and time.monotonic() - start < seconds):
        family = families[case % len(families)]
        pts = generate3d(family, np.random.default_rng([seed, case]), n=n)
        checks, tets, report, message = judge3d(target, pts)
        counts[family] += 1
        for c in checks:
            table[family][c] = table[family].get(c, 0) + 1
        sig = (target, tuple(checks), family)
        if checks and sig not in known:
            known.add(sig)
            path = _corpus.reproducer_path(directory, sig)
            _corpus.write_json_atomic(path, _reproducer(target, family, seed, case, pts, checks,
                                                        tets, report, message, shrunk=False))
            wanted = set(checks)
            small = shrink3d(pts, lambda c: set(judge3d(target, c)[0]) == wanted,
                             seconds=shrink_seconds)
            f_checks, f_tets, f_report, f_msg = judge3d(target, small)
            if set(f_checks) == wanted:
                _corpus.write_json_atomic(path, _reproducer(target, family, seed, case, small,
                                                            f_checks, f_tets, f_report, f_msg,
                                                            shrunk=True, original=pts))
            stored.append((path, len(small) if set(f_checks) == wanted else len(pts)))
        case += 1
    checks_seen = sorted({c for f in table.values() for c in f})
    out(f"target {target}, seed {seed}: {case} cases in {time.monotonic() - start:.1f} s")
    header = f"{'family':<20} {'cases':>6} " + " ".join(f"{c:>12}" for c in checks_seen)
    out(header)
    for f in families:
        out(f"{f:<20} {counts[f]:>6} " + " ".join(f"{table[f].get(c, 0):>12}" for c in checks_seen))
    for path, k in stored:
        out(f"stored {path} ({k} points)")
    return 1 if any(table[f] for f in families) else 0


def replay3d(directory, *, out=print) -> int:
    """Re-run every 3-D reproducer in ``directory``: 1 if any still fails, else 0."""
    status = 0
    for path, data in _corpus.load_reproducers(Path(directory)):
        if data.get("kind") != "tetrahedralization":
            continue
        pts = np.array([[float.fromhex(v) for v in p] for p in data["points_hex"]], dtype=np.float64)
        checks = judge3d(data["target"], pts)[0]
        state = "still fails: " + ", ".join(checks) if checks else "passes now"
        status = max(status, 1 if checks else 0)
        out(f"{path.name}: {data['target']} {state} (stored: {', '.join(data['checks'])})")
    return status
