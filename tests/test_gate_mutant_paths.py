"""The mutation-test mutants (tests/mutants, Python) gated through the child-process paths too.

Every path must give the same verdict and the same mismatching cases as the
in-process run: ``--isolate`` (served over the exec: protocol) and an explicit
``exec:python -m predicates.gate.serve``.  The C mutants (the suite's C
implementation with a switch) go through exec: and ctypes: in test_gate_c.py.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest

from gate_helpers import run_cli

mutants = pytest.importorskip("mutants", reason="tests/mutants is not in this checkout")

HERE = Path(__file__).resolve().parent
CHOSEN = ("mutants.noguard:orient2d", "mutants.float32:incircle", "mutants.dropped_tail:orient3d")


def _mismatches(*argv):
    status, out, err = run_cli("conformance", *argv, "--format", "json")
    assert out, err
    report = json.loads(out)
    return status, {(m["id"], m["kind"]) for m in report["mismatches"]}, report


@pytest.mark.parametrize("spec", [s for s, _, _ in mutants.MUTANTS if s in CHOSEN] or
                         [s for s, _, _ in mutants.MUTANTS[:2]])
def test_python_mutant_fails_the_same_way_on_every_path(spec):
    status, in_process, report = _mismatches("--impl", spec)
    assert status == 1 and in_process
    # The child-process paths on two families: one where it fails, one more.
    failing = sorted({m["family"] for m in report["mismatches"]})[:1]
    other = [g["family"] for g in report["groups"] if g["family"] not in failing][:1]
    chosen = [x for f in failing + other for x in ("--family", f)]
    status, expected, _ = _mismatches("--impl", spec, *chosen)
    assert status == 1 and expected
    assert _mismatches("--impl", spec, "--isolate", *chosen)[:2] == (1, expected)
    path = os.pathsep.join(str(p) for p in (HERE, HERE.parent))    # where mutants and predicates live
    served = f"exec:env PYTHONPATH={path} {sys.executable} -m predicates.gate.serve {spec}"
    predicate = next(p for p in ("orient2d", "incircle", "orient3d", "insphere") if p in spec.split(":")[1])
    assert _mismatches("--impl", served, "--predicate", predicate, *chosen)[:2] == (1, expected)


def test_a_control_passes_through_exec():
    spec = mutants.CONTROLS[0]
    status, found, _ = _mismatches("--impl", spec, "--isolate", "--family", "subnormal", "--family", "ulp_grid")
    assert status == 0 and found == set()
