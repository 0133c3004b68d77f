"""Mutation testing of the gate: every mutant in tests/mutants fails it, every control passes.

For each mutant (``mutants.MUTANTS``: a realistic bug planted in an otherwise
correct predicate) ``circumspect conformance --impl`` must exit 1, with
mismatches that are real (recomputed here against the Fraction oracle of
``tests/oracles.py``), and ``fuzz-predicates`` (seed 0) must find it within
the number of cases stated for it.  The controls, built from the same parts
with nothing broken, must exit 0 and survive the same fuzzing.  The full
kill table (counts and cases to the first find) is ``scripts/kill_table.py``.
"""

from __future__ import annotations

import io
import json
import math

import pytest

import mutants
import oracles
from gate_helpers import run_cli
from fuzz import predfuzz
from fuzz.predfuzz import resolve_impl
from predicates.conformance import infer_predicates

CONTROL_FUZZ_CASES = 450     # 50 per predicate family


def sign(x) -> int:
    return (x > 0) - (x < 0)


def judged_wrong(function, predicate, coords) -> bool:
    """True when ``function`` disagrees with the independent oracle on ``coords``, fails, or returns
    a value that is not finite (the gate's contract: an answer is a finite number)."""
    try:
        value = float(function(*coords))
    except Exception:
        return True
    return not math.isfinite(value) or sign(value) != getattr(oracles, predicate)(*coords)


@pytest.mark.parametrize("spec, what, budget", mutants.MUTANTS, ids=[m[0] for m in mutants.MUTANTS])
def test_gate_fails_the_mutant_with_real_mismatches(spec, what, budget):
    status, out, err = run_cli("conformance", "--impl", spec, "--format", "json")
    assert status == 1, (spec, what, err)
    report = json.loads(out)
    assert report["mismatch_count"] > 0
    (predicate,) = infer_predicates(spec)
    function = resolve_impl(spec)
    for m in report["mismatches"][:5]:
        coords = [float.fromhex(h) for h in m["coords"]]
        assert m["expected"] == getattr(oracles, predicate)(*coords)
        assert judged_wrong(function, predicate, coords), (spec, m["call"])


@pytest.mark.parametrize("spec, what, budget", mutants.MUTANTS, ids=[m[0] for m in mutants.MUTANTS])
def test_fuzz_predicates_finds_the_mutant_within_its_stated_budget(spec, what, budget):
    (predicate,) = infer_predicates(spec)
    result = predfuzz.fuzz_predicates(spec, predicate, cases=budget, seed=0, stop_on_mismatch=True,
                                      out=io.StringIO())
    assert result.first_mismatch is not None and result.first_mismatch <= budget, (spec, what)
    assert result.cases == result.first_mismatch


def test_the_stated_budgets_and_the_mutant_list_are_sane():
    specs = [m[0] for m in mutants.MUTANTS]
    assert len(specs) == len(set(specs)) >= 40
    assert all(isinstance(b, int) and 0 < b <= 30000 for _, _, b in mutants.MUTANTS)
    # Each of the bug classes is present for each predicate it applies to.
    for module in ("noguard", "nan_trusting", "nan_trusting_vectorized", "half_bound", "float32",
                   "fixed_precision", "dropped_tail"):
        assert {infer_predicates(s)[0] for s in specs if s.split(":")[0] == f"mutants.{module}"} == \
            {"orient2d", "incircle", "orient3d", "insphere"}, module
    assert {infer_predicates(s)[0] for s in specs if "rounded_lifts" in s} == {"incircle", "insphere"}


@pytest.mark.parametrize("spec", mutants.CONTROLS)
def test_controls_pass_the_gate_and_the_fuzzer(spec):
    status, out, err = run_cli("conformance", "--impl", spec)
    assert status == 0 and "PASS" in out, (spec, err)
    (predicate,) = infer_predicates(spec)
    result = predfuzz.fuzz_predicates(spec, predicate, cases=CONTROL_FUZZ_CASES, seed=0, out=io.StringIO())
    assert result.mismatches == 0 and result.cases == CONTROL_FUZZ_CASES


def test_survivors_are_listed_with_their_evidence():
    # The mutants the net does not kill are named, never silently dropped from the table.
    listed = {m[0] for m in mutants.MUTANTS}
    for spec, what, evidence in mutants.SURVIVORS:
        assert spec not in listed and callable(resolve_impl(spec)) and "bound" in evidence
