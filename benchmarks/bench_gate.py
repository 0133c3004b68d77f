#!/usr/bin/env python
"""Benchmark the conformance gate: wall time for the whole corpus, per implementation kind, in one run.

Rows (each the best of ``--repeat`` runs of ``check_implementation`` over the
full corpus, every predicate, answers judged):

- in-process: our scalar predicates (``predicates.orient2d`` ...) through the
  ``module:function`` adapter - the reference of the ratios;
- exec: the suite's C program (``predicates/data/c``), one stream for all cases;
- ctypes: the suite's C library, one child process per predicate;
- exec (Python): our predicates served by ``python -m predicates.gate.serve``,
  which isolates the protocol's cost from the implementation's;
- the full ``circumspect conformance`` check of ours (scalar, staged and
  vectorized paths), for scale.

Target (issue 12): exec: and ctypes: within 3x of in-process per case.  Exit
status 0, or 1 with ``--strict`` when the target is missed; 0 with a note
when there is no C compiler.  Run through the driver:
``python benchmarks/run.py gate --quick``.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _ROOT not in sys.path:  # a fresh clone without an install still finds the packages
    sys.path.insert(0, _ROOT)

import predicates
from predicates import conformance
from predicates.gate import adapters, cbuild

TARGET_RATIO = 3.0


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="bench_gate", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="one repeat (the corpus stays whole: a part of it would mostly time process starts)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement; the best counts (default 3)")
    parser.add_argument("--strict", action="store_true", help="exit 1 when the 3x target is missed")
    return parser.parse_args(argv)


def _best(function, repeat):
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return min(times), result


def _gate(cases, adapter_of):
    """Run every predicate's cases through its adapter; return the merged mismatch count."""
    bad = 0
    for predicate in conformance.PREDICATES:
        chosen = [c for c in cases if c.predicate == predicate]
        if chosen:
            bad += len(conformance.check_implementation(chosen, adapter_of(predicate)).mismatches)
    return bad


def main(argv=None) -> int:
    args = parse_args(argv)
    repeat = 1 if args.quick else max(1, args.repeat)
    cases = conformance.load_corpus()
    n = len(cases)
    ours = adapters.CallableAdapter({p: getattr(predicates, p) for p in conformance.PREDICATES},
                                    "predicates", "predicates", None)
    rows = []
    seconds, bad = _best(lambda: len(conformance.check_implementation(cases, ours).mismatches), repeat)
    rows.append(("in-process: predicates.<name>", seconds, bad))
    compiler = cbuild.find_compiler()
    with tempfile.TemporaryDirectory() as tmp:
        if compiler is not None:
            program = cbuild.build(tmp)
            library = cbuild.build(tmp, shared=True)
            exec_c = adapters.open_implementation(f"exec:{program}")
            seconds, bad = _best(lambda: len(conformance.check_implementation(cases, exec_c).mismatches), repeat)
            rows.append(("exec: the suite's C program", seconds, bad))
            seconds, bad = _best(lambda: _gate(cases, lambda p: adapters.open_implementation(
                f"ctypes:{library}:{p}")), repeat)
            rows.append(("ctypes: the suite's C library", seconds, bad))
        served = adapters.open_implementation(f"exec:{sys.executable} -m predicates.gate.serve predicates")
        seconds, bad = _best(lambda: len(conformance.check_implementation(cases, served).mismatches), repeat)
        rows.append(("exec: predicates served in Python", seconds, bad))
        seconds, bad = _best(lambda: len(conformance.check_ours(cases).mismatches), repeat)
        rows.append(("check_ours: scalar+staged+vectorized", seconds, bad))

    reference = rows[0][1]
    print(f"conformance gate wall time, {n} corpus cases, best of {repeat} "
          f"(Python {platform.python_version()}, {platform.machine()}, C compiler: {compiler or 'none'})")
    print(f"{'implementation':<38} {'seconds':>8} {'us/case':>8} {'vs in-process':>13} {'mismatches':>10}")
    for name, seconds, bad in rows:
        print(f"{name:<38} {seconds:>8.3f} {1e6 * seconds / n:>8.1f} {seconds / reference:>12.2f}x {bad:>10}")
    status = 0
    if compiler is None:
        print("no C compiler: the exec:/ctypes: rows of the C implementation were skipped")
        return 0
    worst = max(seconds / reference for name, seconds, _ in rows if name.startswith(("exec: the", "ctypes:")))
    verdict = "met" if worst <= TARGET_RATIO else "MISSED"
    print(f"target: exec:/ctypes: within {TARGET_RATIO:g}x of in-process per case: {verdict} (worst {worst:.2f}x)")
    if any(bad for _, _, bad in rows):
        print("unexpected mismatches: the measured implementations must all pass")
        status = 1
    if args.strict and worst > TARGET_RATIO:
        status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())
