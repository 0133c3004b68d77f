"""The suite's own C implementation, built with the system compiler and gated through exec: and ctypes:.

Oracles: ``predicates.exact`` (gmpy2) on random wide-exponent input and the
corpus signs; for the broken variants, the expected mismatch sets are
recomputed by calling the same variant in-process through ctypes.
"""

from __future__ import annotations

import ctypes
import json
import math
import subprocess

import pytest
from hypothesis import given, settings, strategies as st

import predicates.exact
from predicates import conformance
from predicates.conformance import DIM, load_corpus, select_cases
from predicates.gate import cbuild, export

from gate_helpers import build_or_skip, is_subnormal, run_cli, write_corpus


class _Builds(dict):
    """Builds of the C implementation by name, made on first use: "exec", "shared", "<MUTANT>", "<MUTANT>.so"."""

    def __init__(self, factory):
        super().__init__()
        self.factory = factory

    def __missing__(self, name):
        base, shared = (name[:-3], True) if name.endswith(".so") else (name, False)
        if base == "shared":
            base, shared = "exec", True
        defines = [] if base == "exec" else [base]
        self[name] = build_or_skip(self.factory, shared=shared, defines=defines)
        return self[name]


@pytest.fixture(scope="module")
def builds(tmp_path_factory):
    return _Builds(tmp_path_factory)


def in_process(library):
    lib = ctypes.CDLL(str(library))

    def call(case):
        f = getattr(lib, case.predicate)
        f.restype = ctypes.c_double
        d = DIM[case.predicate]
        return f(*[(ctypes.c_double * d)(*p) for p in case.points()])
    return call


def sign(x):
    return (x > 0) - (x < 0)


def test_c_program_passes_the_whole_corpus_through_exec(builds):
    status, out, _ = run_cli("conformance", "--impl", f"exec:{builds['exec']}")
    assert status == 0 and f"PASS: all {len(load_corpus())} cases" in out


@pytest.mark.parametrize("predicate", conformance.PREDICATES)
def test_c_library_passes_the_corpus_through_ctypes(builds, predicate):
    status, out, _ = run_cli("conformance", "--impl", f"ctypes:{builds['shared']}:{predicate}")
    count = sum(1 for c in load_corpus() if c.predicate == predicate)
    assert status == 0 and f"PASS: all {count} cases" in out


_wide = st.floats(allow_nan=False, allow_infinity=False).filter(lambda x: x == 0 or abs(x) > 2.0 ** -1060)
_exponents = st.integers(-1074, 1000)
_coordinate = st.one_of(_wide, st.builds(lambda m, e: m * 2.0 ** e, st.integers(-4, 4),
                                         st.integers(-1074, 1010)))


@settings(deadline=None, max_examples=80)
@given(st.sampled_from(conformance.PREDICATES), st.data())
def test_c_library_agrees_with_gmpy2_on_random_wide_input(builds, predicate, data):
    coords = tuple(data.draw(st.lists(_coordinate, min_size=conformance.ARITY[predicate],
                                      max_size=conformance.ARITY[predicate])))
    case = conformance.Case("r", predicate, "random", coords, getattr(predicates.exact, predicate)(*coords))
    assert sign(in_process(builds["shared"])(case)) == case.expected


@pytest.mark.parametrize("mutant, path", [("FLOAT32", "exec"), ("FLOAT32", "ctypes"),
                                          ("NO_UNDERFLOW_GUARD", "exec"), ("NO_UNDERFLOW_GUARD", "ctypes")])
def test_wrong_mutants_exit_1_with_exactly_their_wrong_cases(builds, mutant, path):
    corpus = load_corpus()
    call = in_process(builds[mutant + ".so"])
    # a non-finite answer is wrong whatever its sign
    expected = {c.id for c in corpus if not math.isfinite(v := call(c)) or sign(v) != c.expected}
    assert expected, mutant
    predicates_hit = sorted({i.split("/")[0] for i in expected})
    if path == "exec":
        status, out, _ = run_cli("conformance", "--impl", f"exec:{builds[mutant]}", "--format", "json")
        found = {m["id"] for m in json.loads(out)["mismatches"]}
    else:
        found = set()
        for predicate in predicates_hit:
            status, out, _ = run_cli("conformance", "--impl", f"ctypes:{builds[mutant + '.so']}:{predicate}",
                                     "--format", "json")
            assert status == 1
            found |= {m["id"] for m in json.loads(out)["mismatches"]}
    assert status == 1 and found == expected


def _subnormal_sample(corpus, per=2):
    """A few cases with and without subnormal coordinates, from every predicate."""
    picked = []
    for predicate in conformance.PREDICATES:
        cases = select_cases(corpus, [predicate], ["subnormal", "ulp_grid"])
        picked += [c for c in cases if any(map(is_subnormal, c.coords))][:per]
        picked += [c for c in cases if not any(map(is_subnormal, c.coords))][:2]
    return picked


@pytest.mark.parametrize("mutant, kind", [("CRASH_ON_SUBNORMAL", "crash"), ("HANG_ON_SUBNORMAL", "timeout")])
def test_crashing_and_hanging_mutants_exit_3_on_exactly_the_subnormal_cases(builds, tmp_path, mutant, kind):
    sample = _subnormal_sample(load_corpus(), per=1 if kind == "timeout" else 2)
    path = write_corpus(tmp_path / "sample.json", sample)
    bad = {c.id for c in sample if any(map(is_subnormal, c.coords))}
    status, out, _ = run_cli("conformance", "--impl", f"exec:{builds[mutant]}", "--corpus", str(path),
                             "--timeout", "0.3", "--format", "json")
    report = json.loads(out)
    assert status == 3 and report["exit_status"] == 3
    assert {m["id"]: m["kind"] for m in report["mismatches"]} == dict.fromkeys(bad, kind)
    orient3d = [c.id for c in sample if c.predicate == "orient3d" and c.id in bad]
    status, out, _ = run_cli("conformance", "--impl", f"ctypes:{builds[mutant + '.so']}:orient3d",
                             "--corpus", str(path), "--timeout", "1", "--format", "json")
    report = json.loads(out)
    assert status == 3
    assert {m["id"]: m["kind"] for m in report["mismatches"]} == dict.fromkeys(orient3d, kind)


def test_ctypes_reproducer_replays_a_crash(builds, tmp_path):
    sample = [c for c in _subnormal_sample(load_corpus()) if c.predicate == "orient2d"]
    path = write_corpus(tmp_path / "sample.json", sample)
    status, out, _ = run_cli("conformance", "--impl", f"ctypes:{builds['CRASH_ON_SUBNORMAL.so']}:orient2d",
                             "--corpus", str(path), "--format", "json")
    mismatch = json.loads(out)["mismatches"][0]
    assert status == 3 and "SIGABRT" in mismatch["got"]
    replay = subprocess.run(mismatch["call"], shell=True, capture_output=True)
    assert replay.returncode != 0 and replay.stdout == b""


def test_build_refuses_unknown_switches(tmp_path):
    with pytest.raises(ValueError, match="unknown define"):
        cbuild.build(tmp_path, defines=["NO_SUCH"])


def test_export_c_reader_compiles_and_gates_the_c_implementation(builds, tmp_path):
    # The README's 20-line reader, compiled against our C implementation, reads the export.
    mutant = builds["FLOAT32.so"]          # skips without a compiler
    compiler = cbuild.find_compiler()
    files = export.write_export(load_corpus(), tmp_path / "export")
    assert len(export.C_READER.strip().splitlines()) <= 22
    (tmp_path / "reader.c").write_text(export.C_READER)
    exe = tmp_path / "reader"
    subprocess.run([compiler, "-O1", "-o", str(exe), str(tmp_path / "reader.c"), str(cbuild.SOURCE), "-lm"],
                   check=True, capture_output=True)
    done = subprocess.run([str(exe)], input=files["orient2d.jsonl"], capture_output=True)
    count = sum(1 for c in load_corpus() if c.predicate == "orient2d")
    assert done.returncode == 0 and done.stdout == f"{count} cases, 0 wrong\n".encode()
    wrong = sum(1 for c in load_corpus() if c.predicate == "orient2d"
                and sign(in_process(mutant)(c)) != c.expected)   # the reader judges by sign alone
    subprocess.run([compiler, "-O1", "-DFLOAT32", "-o", str(exe), str(tmp_path / "reader.c"), str(cbuild.SOURCE),
                    "-lm"], check=True, capture_output=True)
    done = subprocess.run([str(exe)], input=files["orient2d.jsonl"], capture_output=True)
    assert done.returncode == 1 and done.stdout == f"{count} cases, {wrong} wrong\n".encode()
