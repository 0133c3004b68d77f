"""fuzz.predfuzz: finds the naive predicates' wrong signs, none in ours, honours conventions, stores reproducers."""

from __future__ import annotations

import io
import json
import math

import pytest

import predicates
from fuzz import predfuzz
from fuzz.campaign import replay
from fuzz.strategies import PREDICATE_ARITY


def negated_incircle(*args):
    return -predicates.incircle(*args)


def sometimes_raises(*args):
    if args[0] > 0.5:
        raise ZeroDivisionError("nope")
    return predicates.orient2d(*args)


@pytest.mark.parametrize("predicate", sorted(PREDICATE_ARITY))
def test_naive_predicates_mismatch_and_ours_do_not(predicate, tmp_path):
    naive = predfuzz.fuzz_predicates(f"predicates.naive:{predicate}", predicate, cases=600,
                                     corpus=tmp_path, out=io.StringIO())
    assert naive.mismatches > 0 and naive.exit_status == 1
    ours = predfuzz.fuzz_predicates(f"predicates:{predicate}", predicate, cases=600,
                                    out=io.StringIO())
    assert ours.mismatches == 0 and ours.exit_status == 0
    # Every stored reproducer is a genuine mismatch against the exact sign.
    files = sorted(tmp_path.glob("*.json"))
    assert files
    for path in files:
        data = json.loads(path.read_text())
        args = data["args"]
        exact = getattr(predicates.exact, predicate)(*args)
        assert exact == data["expected"]
        value = getattr(predicates.naive, predicate)(*args)
        assert math.isnan(value) or (value > 0) - (value < 0) == data["got"] != exact
        assert data["shrunk"] is True
    assert replay(tmp_path, out=io.StringIO()) == 1


def test_convention_negated():
    out = io.StringIO()
    right = predfuzz.fuzz_predicates("test_fuzz_predicates:negated_incircle", "incircle", cases=450,
                                     convention="negated", out=out)
    assert right.mismatches == 0
    wrong = predfuzz.fuzz_predicates("test_fuzz_predicates:negated_incircle", "incircle", cases=450, out=out)
    # Metamorphic: read in the wrong convention, every non-zero sign is flipped.
    assert wrong.mismatches == sum(r.get("flipped", 0) for r in wrong.table.values()) > 0


def test_classify_kinds_and_exceptions():
    exact = predicates.exact.orient2d
    assert predfuzz.classify(lambda *a: 0.0, exact, [0, 0, 1, 0, 0, 1], negated=False)[0] == "false-zero"
    assert predfuzz.classify(lambda *a: 1.0, exact, [0, 0, 1, 1, 2, 2], negated=False)[0] == "missed-zero"
    assert predfuzz.classify(lambda *a: -1.0, exact, [0, 0, 1, 0, 0, 1], negated=False)[0] == "flipped"
    assert predfuzz.classify(lambda *a: float("nan"), exact, [0, 0, 1, 0, 0, 1], negated=False)[0] == "nan"
    result = predfuzz.fuzz_predicates("test_fuzz_predicates:sometimes_raises", "orient2d", cases=400,
                                      out=io.StringIO())
    assert result.mismatches == sum(r.get("exception", 0) for r in result.table.values()) > 0


def test_bad_arguments():
    with pytest.raises(ValueError, match="module:function"):
        predfuzz.fuzz_predicates("incircle", "incircle")
    with pytest.raises(ValueError, match="unknown predicate"):
        predfuzz.fuzz_predicates("predicates:incircle", "incircle4")
    with pytest.raises(ValueError, match="convention"):
        predfuzz.fuzz_predicates("predicates:incircle", "incircle", convention="cw")
    with pytest.raises(ValueError, match="cannot import"):
        predfuzz.fuzz_predicates("predicates:nothing", "incircle")


def test_pyrobust_incircle_is_caught():
    # The peer package converts through str()/limited precision: wrong signs on near-degenerate input.
    pytest.importorskip("pyrobust_predicates")
    result = predfuzz.fuzz_predicates("pyrobust_predicates:incircle", "incircle", cases=2000,
                                      families=("near-degenerate",), out=io.StringIO())
    assert result.mismatches > 0


def test_a_short_run_rotates_over_every_family():
    # Issue 9: with blocks of 500, --cases 50 tested the first family only.
    result = predfuzz.fuzz_predicates("predicates:orient2d", "orient2d", cases=50, out=io.StringIO())
    counts = {family: row["cases"] for family, row in result.table.items()}
    assert set(counts) == set(predfuzz.PREDICATE_FAMILIES) and sum(counts.values()) == 50
    assert min(counts.values()) >= 50 // len(counts) - 1 and max(counts.values()) <= -(-50 // len(counts))


def test_first_mismatch_and_stop_on_mismatch():
    full = predfuzz.fuzz_predicates("predicates.naive:incircle", "incircle", cases=900, out=io.StringIO())
    stopped = predfuzz.fuzz_predicates("predicates.naive:incircle", "incircle", cases=900, stop_on_mismatch=True,
                                       out=io.StringIO())
    assert full.first_mismatch is not None and full.mismatches > 1
    # The same cases in the same order: the stopped run ends exactly at the first mismatch.
    assert stopped.first_mismatch == stopped.cases == full.first_mismatch and stopped.mismatches == 1
    ours = predfuzz.fuzz_predicates("predicates:incircle", "incircle", cases=90, out=io.StringIO())
    assert ours.first_mismatch is None
