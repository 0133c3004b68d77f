"""Campaigns: generate adversarial cases, run a target, verify exactly, keep and shrink every new failure.

Case ``i`` of a campaign with seed ``K`` is fully determined by ``(K, i)``: its
family is ``families[i % len(families)]`` (the families run in rotation) and
its points come from ``numpy.random.default_rng([K, i])``.  A campaign writes

- each failure with a new signature ``(target, checks, family)`` to the corpus
  directory *before* shrinking it (``"shrunk": false``), then rewrites it
  shrunk; a campaign killed at any point loses nothing, and the next run with
  the same directory finishes shrinking what was left unshrunk;
- a state file per (target, seed) recording how many cases are done, so that
  a campaign started again with the same directory, target and seed resumes
  after the last completed case instead of repeating it.

See :func:`run_campaign` and :func:`replay`.
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import corpus as _corpus
from . import strategies as _strategies
from .shrink import ShrinkStats, shrink_points
from .targets import TARGET_ERRORS, make_runner, resolve_target, run_target

__all__ = ["Verdict", "judge", "case_points", "CampaignConfig", "CampaignResult", "run_campaign",
           "replay", "format_summary", "VERIFY_CHECKS"]

VERIFY_CHECKS = ("input", "orientation", "edges", "vertices", "coverage", "hull", "euler", "delaunay")
_CHUNK = 8  # cases per task handed to a worker process


@dataclass
class Verdict:
    """One case judged: ``checks`` are the failed verifier checks or a target error kind (empty: pass)."""

    checks: tuple[str, ...]
    triangles: np.ndarray | None
    report: dict | None
    message: str = ""

    @property
    def failed(self) -> bool:
        return bool(self.checks)


def judge(runner, points: np.ndarray) -> Verdict:
    """Run ``runner``'s target on ``points`` through the adapter and verify the output exactly."""
    import verify

    result = run_target(runner, points)
    if result.error is not None:
        return Verdict((result.error,), None, None, result.message)
    try:
        report = verify.check(points, result.triangles)
    except ValueError as exc:  # the verifier refused the triangles themselves
        return Verdict(("output",), result.triangles, None, f"verify.check refused the output: {exc}")
    return Verdict(tuple(report.failed_checks), result.triangles, report.to_dict(), result.message)


def case_points(seed: int, case: int, families, n: int) -> tuple[str, np.ndarray]:
    """The family and points of case ``case`` of a campaign with ``seed``."""
    family = families[case % len(families)]
    return family, _strategies.generate(family, np.random.default_rng([seed, case]), n=n)


@dataclass
class CampaignConfig:
    """Parameters of :func:`run_campaign` (validated by it).

    Exactly one of ``seconds`` (time spent generating cases) and ``cases``
    (number of cases) bounds the campaign.  ``shrink_seconds`` bounds the
    shrinking of each new failure.  ``timeout`` bounds one target call (child
    process targets only).  ``isolate`` forces (True) or forbids (False) the
    child process; None runs crashable targets in a child only.
    """

    target: str
    corpus: Path
    seconds: float | None = None
    cases: int | None = None
    seed: int = 0
    workers: int = 1
    families: tuple[str, ...] = _strategies.FAMILIES
    points: int = 50
    timeout: float = 10.0
    shrink_seconds: float = 10.0
    isolate: bool | None = None
    quiet: bool = False
    progress: bool | None = None   # None: a bar on stderr when it is a terminal and not quiet


@dataclass
class CampaignResult:
    """What a campaign did: per-family counts, stored reproducers, and the exit status."""

    target: str
    seed: int
    first_case: int
    cases_run: int = 0
    failures: int = 0
    seconds: float = 0.0
    table: dict = field(default_factory=dict)          # family -> {"cases": n, "failed": n, check: n}
    new_reproducers: list = field(default_factory=list)
    known_reproducers: int = 0

    @property
    def exit_status(self) -> int:
        return 1 if self.failures else 0


def _validate(config: CampaignConfig) -> CampaignConfig:
    if (config.seconds is None) == (config.cases is None):
        raise ValueError("give exactly one of seconds= or cases= (e.g. --seconds 30 or --cases 1000)")
    if config.seconds is not None and not (config.seconds > 0):
        raise ValueError(f"seconds must be > 0, got {config.seconds!r}")
    if config.cases is not None and not (isinstance(config.cases, int) and config.cases >= 1):
        raise ValueError(f"cases must be an integer >= 1, got {config.cases!r}")
    if not (isinstance(config.workers, int) and 1 <= config.workers <= 256):
        raise ValueError(f"workers must be an integer in [1, 256], got {config.workers!r}")
    if not (isinstance(config.seed, int) and config.seed >= 0):
        raise ValueError(f"seed must be an integer >= 0, got {config.seed!r}")
    if not (isinstance(config.points, int) and 3 <= config.points <= 100_000):
        raise ValueError(f"points must be an integer in [3, 100000], got {config.points!r}")
    if not config.families:
        raise ValueError("families must name at least one family")
    for family in config.families:
        if family not in _strategies.FAMILIES:
            raise ValueError(f"unknown family {family!r}; choose from: {', '.join(_strategies.FAMILIES)}")
    if not (config.timeout > 0) or not (config.shrink_seconds >= 0):
        raise ValueError("timeout must be > 0 and shrink_seconds >= 0")
    corpus = Path(config.corpus)
    if corpus.exists() and not corpus.is_dir():
        raise ValueError(f"corpus {str(corpus)!r} exists and is not a directory")
    return config


# --------------------------------------------------------------------------- worker processes

_WORKER = {}


def _worker_init(target: str, timeout: float, isolate: bool | None) -> None:
    spec = resolve_target(target)
    _WORKER["runner"] = make_runner(spec, timeout=timeout, isolate=isolate)


def _run_cases(seed: int, start: int, stop: int, families, n: int, runner=None) -> list:
    """Judge cases ``start <= i < stop``; full data only for failures."""
    runner = runner if runner is not None else _WORKER["runner"]
    out = []
    for case in range(start, stop):
        family, pts = case_points(seed, case, families, n)
        verdict = judge(runner, pts)
        if verdict.failed:
            out.append((case, family, verdict.checks, pts, verdict))
        else:
            out.append((case, family, (), None, None))
    return out


# --------------------------------------------------------------------------- the campaign

def _state_path(config: CampaignConfig) -> Path:
    name = _corpus.reproducer_path(config.corpus, ("state", config.target, str(config.seed))).stem
    return Path(config.corpus) / f"{name}{_corpus.STATE_SUFFIX}"


def _signature(data: dict) -> tuple:
    return (data["target"], tuple(data["checks"]), data["family"])


def _reproducer(config, spec, family, case, pts, verdict, *, shrunk, original=None) -> dict:
    error = verdict.message if verdict.checks and verdict.checks[0] in TARGET_ERRORS else ""
    return {
        "format": _corpus.FORMAT, "kind": "triangulation",
        "target": config.target, "checks": list(verdict.checks), "family": family,
        "seed": config.seed, "case": case, "shrunk": shrunk,
        "n_points": len(pts), "original_n_points": len(original) if original is not None else len(pts),
        "points": pts.tolist(),
        "triangles": verdict.triangles.tolist() if verdict.triangles is not None else None,
        "message": verdict.message, "report": verdict.report,
        "python": _corpus.triangulation_snippet(spec.snippet, pts, verdict.checks,
                                                promises_ccw=spec.promises_ccw, error=error),
        **({"original_points": original.tolist()} if original is not None else {}),
    }


def _shrink_and_store(config, spec, runner, path, family, case, pts, verdict) -> dict:
    wanted = set(verdict.checks)

    def still_fails(candidate):
        return set(judge(runner, candidate).checks) == wanted

    stats = ShrinkStats()
    small = shrink_points(pts, still_fails, seconds=config.shrink_seconds, stats=stats)
    final = judge(runner, small)
    if set(final.checks) != wanted:  # a flaky target (e.g. a time-out): keep the original
        small, final = pts, verdict
    data = _reproducer(config, spec, family, case, small, final, shrunk=True, original=pts)
    data["shrink"] = {"evaluations": stats.evaluations, "budget_exhausted": stats.exhausted}
    _corpus.write_json_atomic(path, data)
    return data


def run_campaign(config: CampaignConfig, *, out=None) -> CampaignResult:
    """Run a campaign (see the module docstring); print the summary table to ``out`` (stdout).

    Raises ``ValueError`` for a bad configuration or target (a usage error).
    """
    from tqdm import tqdm

    out = out if out is not None else sys.stdout
    config = _validate(config)
    spec = resolve_target(config.target)
    corpus_dir = Path(config.corpus)
    corpus_dir.mkdir(parents=True, exist_ok=True)
    known = {}
    unshrunk = []
    for path, data in _corpus.load_reproducers(corpus_dir):
        if data.get("kind") == "triangulation":
            known[_signature(data)] = path
            if data.get("target") == config.target and not data.get("shrunk"):
                unshrunk.append((path, data))
    state_file = _state_path(config)
    first_case = 0
    if state_file.exists():
        first_case = int(_corpus.read_json(state_file).get("next_case", 0))
    result = CampaignResult(config.target, config.seed, first_case, known_reproducers=len(known))
    families = tuple(config.families)
    table = {f: {"cases": 0, "failed": 0} for f in families}
    result.table = table
    runner = make_runner(spec, timeout=config.timeout, isolate=config.isolate)
    show = config.progress if config.progress is not None else (not config.quiet and sys.stderr.isatty())
    start_time = time.monotonic()
    try:
        for path, data in unshrunk:  # left unshrunk by a campaign that was stopped
            pts = _corpus.points_from_json(data)
            verdict = judge(runner, pts)
            if set(verdict.checks) == set(data["checks"]):
                config_for = CampaignConfig(**{**config.__dict__, "seed": data.get("seed", config.seed)})
                _shrink_and_store(config_for, spec, runner, path, data["family"], data.get("case"), pts, verdict)

        deadline = start_time + config.seconds if config.seconds is not None else None
        last_case = first_case + config.cases if config.cases is not None else None
        bar = tqdm(total=config.cases, unit="case", file=sys.stderr, disable=not show,
                   desc=f"fuzz {config.target}", dynamic_ncols=True)
        done_chunks = set()
        watermark = first_case

        def record(batch):
            nonlocal watermark
            for case, family, checks, pts, verdict in batch:
                row = table[family]
                row["cases"] += 1
                result.cases_run += 1
                if not checks:
                    continue
                result.failures += 1
                row["failed"] += 1
                for check in checks:
                    row[check] = row.get(check, 0) + 1
                signature = (config.target, tuple(checks), family)
                if signature in known:
                    continue
                path = _corpus.reproducer_path(corpus_dir, signature)
                known[signature] = path
                # Stored before shrinking: a campaign killed while shrinking loses nothing.
                _corpus.write_json_atomic(path, _reproducer(config, spec, family, case, pts, verdict,
                                                            shrunk=False))
                _shrink_and_store(config, spec, runner, path, family, case, pts, verdict)
                result.new_reproducers.append(path)
            bar.update(len(batch))
            bar.set_postfix(failures=result.failures, stored=len(result.new_reproducers), refresh=False)
            done_chunks.add(batch[0][0])
            while watermark in done_chunks:
                done_chunks.discard(watermark)
                watermark += _CHUNK
            if last_case is not None:
                watermark = min(watermark, last_case)
            _corpus.write_json_atomic(state_file, {"target": config.target, "seed": config.seed,
                                                   "next_case": watermark})

        def chunks():
            case = first_case
            while True:
                if deadline is not None and time.monotonic() >= deadline:
                    return
                if last_case is not None and case >= last_case:
                    return
                stop = case + _CHUNK if last_case is None else min(case + _CHUNK, last_case)
                yield case, stop
                case = stop

        if config.workers == 1:
            for lo, hi in chunks():
                record(_run_cases(config.seed, lo, hi, families, config.points, runner))
        else:
            _run_parallel(config, families, chunks(), record)
        bar.close()
    finally:
        runner.close()
    result.seconds = time.monotonic() - start_time
    print(format_summary(result, families), file=out)
    return result


def _run_parallel(config, families, chunk_iter, record) -> None:
    import multiprocessing

    context = multiprocessing.get_context("forkserver")
    with ProcessPoolExecutor(config.workers, mp_context=context, initializer=_worker_init,
                             initargs=(config.target, config.timeout, config.isolate)) as pool:
        pending = set()
        exhausted = False
        while True:
            while not exhausted and len(pending) < 2 * config.workers:
                try:
                    lo, hi = next(chunk_iter)
                except StopIteration:
                    exhausted = True
                    break
                pending.add(pool.submit(_run_cases, config.seed, lo, hi, families, config.points))
            if not pending:
                return
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                record(future.result())


def format_summary(result: CampaignResult, families) -> str:
    """The family x check table of a campaign: cases, failing cases, and failing cases per check."""
    seen = {c for row in result.table.values() for c in row if c not in ("cases", "failed")}
    columns = list(VERIFY_CHECKS) + [e for e in TARGET_ERRORS if e in seen]
    head = ["family", "cases", "failed"] + columns
    rows = []
    totals = {c: 0 for c in ["cases", "failed"] + columns}
    for family in families:
        row = result.table.get(family, {})
        if not row.get("cases"):
            continue
        rows.append([family] + [str(row.get(c, 0)) for c in ["cases", "failed"] + columns])
        for c in totals:
            totals[c] += row.get(c, 0)
    rows.append(["total"] + [str(totals[c]) for c in ["cases", "failed"] + columns])
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(len(head))]
    lines = [f"campaign: target {result.target}, seed {result.seed}, cases {result.first_case}.."
             f"{result.first_case + result.cases_run - 1}, {result.seconds:.1f} s, "
             f"{result.cases_run / result.seconds if result.seconds else 0:.0f} cases/s"]

    def fmt(r):
        return "  ".join([r[0].ljust(widths[0])] + [v.rjust(w) for v, w in zip(r[1:], widths[1:])])

    lines.append(fmt(head))
    lines.append("  ".join("-" * w for w in widths))
    lines.extend(fmt(r) for r in rows)
    stored = len(result.new_reproducers)
    lines.append(f"{result.failures} failing case{'s' if result.failures != 1 else ''}; "
                 f"{stored} new reproducer{'s' if stored != 1 else ''} stored"
                 + (f" ({result.known_reproducers} already in the corpus)" if result.known_reproducers else ""))
    for path in result.new_reproducers:
        lines.append(f"  {path}")
    return "\n".join(lines)


# --------------------------------------------------------------------------- replay

def replay(directory, *, target: str | None = None, timeout: float = 10.0, out=None) -> int:
    """Re-run every stored reproducer of ``directory``; return 1 if any still fails, else 0.

    ``target`` replays triangulation reproducers against another target (e.g.
    our own triangulators on points that broke scipy).  Prints one line per
    reproducer: its file, target, recorded checks and the checks failing now.
    Raises ``ValueError`` when the directory does not exist or a target is unusable.
    """
    from .predfuzz import judge_predicate_case

    out = out if out is not None else sys.stdout
    entries = _corpus.load_reproducers(Path(directory))
    runners = {}
    still = 0
    rows = []
    try:
        for path, data in entries:
            if data.get("kind") == "predicate":
                now = judge_predicate_case(data["impl"], data["predicate"], data["args"],
                                           negated=data.get("convention") == "negated")
                label = f"{data['impl']} {data['predicate']}"
                recorded = f"exact {data['expected']}, got {data['got']}"
                current = "pass" if now is None else f"exact {now[0]}, got {now[1]}"
                failing = now is not None
            else:
                name = target or data["target"]
                if name not in runners:
                    spec = resolve_target(name)
                    runners[name] = make_runner(spec, timeout=timeout)
                verdict = judge(runners[name], _corpus.points_from_json(data))
                label = name
                recorded = "+".join(data["checks"]) + ("" if name == data["target"] else f" ({data['target']})")
                current = "+".join(verdict.checks) if verdict.failed else "pass"
                failing = verdict.failed
            still += failing
            rows.append((os.path.basename(path), label, recorded, current))
    finally:
        for runner in runners.values():
            runner.close()
    head = ("reproducer", "target", "recorded", "now")
    widths = [max([len(head[i])] + [len(r[i]) for r in rows]) for i in range(4)]
    print("  ".join(h.ljust(w) for h, w in zip(head, widths)), file=out)
    for r in rows:
        print("  ".join(v.ljust(w) for v, w in zip(r, widths)), file=out)
    print(f"{len(rows)} reproducer{'s' if len(rows) != 1 else ''} replayed; {still} still fail"
          f"{'s' if still == 1 else ''}", file=out)
    return 1 if still else 0
