#!/usr/bin/env python
"""The gate's kill table: every mutant in tests/mutants against the conformance corpus and fuzz-predicates.

For each mutant (``tests/mutants/__init__.py: MUTANTS``) it reports the
conformance mismatches over the predicate's corpus cases (the gate must fail
it: exit 1) and, in a fuzz-predicates run of the budget stated for it
(seed 0), the number of cases run until the first mismatch; then the known
survivors (``SURVIVORS``, shown apart, with the evidence) and the controls,
which must pass both; these two are fuzzed for ``--budget`` cases.  A mutant
is killed when the gate fails it *and* the fuzzer finds it.  Exit 0 when
every mutant is killed and every control passes, 1 otherwise.

Usage::

    python scripts/kill_table.py [--budget 20000] [--only noguard] [--markdown]
    python scripts/kill_table.py --ladder       # the budgets to state in MUTANTS
"""

from __future__ import annotations

import argparse
import io
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT))

from fuzz.predfuzz import fuzz_predicates, resolve_impl  # noqa: E402
from predicates.conformance import check_callable, infer_predicates, load_corpus, select_cases  # noqa: E402
import mutants  # noqa: E402


def measure(spec: str, corpus, budget: int) -> dict:
    """Gate mismatches and fuzz cases to the first find for one implementation ``module:function``."""
    (predicate,) = infer_predicates(spec)
    cases = select_cases(corpus, [predicate])
    gate = check_callable(cases, resolve_impl(spec), name=spec)
    fuzz = fuzz_predicates(spec, predicate, cases=budget, seed=0, stop_on_mismatch=True, out=io.StringIO())
    return {"spec": spec, "predicate": predicate, "gate": len({m.case.id for m in gate.mismatches}),
            "total": len(cases), "first": fuzz.first_mismatch}


LADDER = (100, 200, 450, 900, 1800, 3600, 7200, 14400, 28800)


def smallest_budget(spec: str) -> int | None:
    """The first run length of LADDER whose fuzz-predicates run (seed 0) finds ``spec``: the budget to state."""
    (predicate,) = infer_predicates(spec)
    for n in LADDER:
        if fuzz_predicates(spec, predicate, cases=n, seed=0, stop_on_mismatch=True,
                           out=io.StringIO()).first_mismatch is not None:
            return n
    return None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--budget", type=int, default=20000, help="fuzz cases per mutant (default 20000)")
    parser.add_argument("--only", default="", help="only implementations whose name contains this text")
    parser.add_argument("--markdown", action="store_true", help="print a Markdown table")
    parser.add_argument("--ladder", action="store_true",
                        help="print, per mutant, the smallest run length that finds it (the budget to state)")
    args = parser.parse_args(argv)
    if args.ladder:
        for spec, _, stated in mutants.MUTANTS:
            if args.only in spec:
                print(f"{spec:<46} stated {stated}  smallest {smallest_budget(spec)}")
        return 0
    corpus = load_corpus()
    rows, ok = [], True
    start = time.monotonic()
    for spec, what, stated in mutants.MUTANTS:
        if args.only not in spec:
            continue
        # The fuzz run is the stated one: `stated` cases, seed 0 (the families rotate in blocks
        # of stated / 10, so a longer run would visit the cases in another order).
        r = measure(spec, corpus, stated or args.budget)
        killed = r["gate"] > 0 and r["first"] is not None
        ok &= killed
        rows.append((spec, what, r, stated, "killed" if killed else "SURVIVED"))
    for spec, what, evidence in mutants.SURVIVORS:   # listed, not counted: the net's known limits
        if args.only not in spec:
            continue
        r = measure(spec, corpus, args.budget)
        rows.append((spec, f"{what} ({evidence})", r, None,
                     "killed" if r["gate"] and r["first"] else "survives (known)"))
    for spec in mutants.CONTROLS:
        if args.only not in spec:
            continue
        r = measure(spec, corpus, args.budget)
        passed = r["gate"] == 0 and r["first"] is None
        ok &= passed
        rows.append((spec, "control (correct)", r, None, "passes" if passed else "FAILED"))
    head = ("implementation", "bug", "gate mismatches", "fuzz: first find / run", "verdict")
    table = [(spec, what, f"{r['gate']}/{r['total']}", f"{r['first'] or 'none'} / {stated or args.budget}",
              verdict) for spec, what, r, stated, verdict in rows]
    if args.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for row in table:
            print("| " + " | ".join(row) + " |")
    else:
        widths = [max(len(x[i]) for x in table + [head]) for i in range(len(head))]
        for row in [head] + table:
            print("  ".join(v.ljust(w) for v, w in zip(row, widths)).rstrip())
    mutant_rows = [r for r in rows if r[1] != "control (correct)" and r[4] != "survives (known)"]
    killed = sum(1 for r in mutant_rows if r[4] == "killed")
    known = sum(1 for r in rows if r[4] == "survives (known)")
    print(f"\n{killed}/{len(mutant_rows)} mutants killed ({known} known survivors listed apart); "
          f"{sum(1 for r in rows if r[4] == 'passes')}/{len(mutants.CONTROLS)} controls pass; "
          f"{time.monotonic() - start:.0f} s")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
