"""The regression corpus (tests/data/fuzz): real failures found by campaigns, frozen.

For each third-party reproducer: the library still fails exactly the recorded
checks on the stored points (if a library release fixes one, this test says
so and the file should be retired).  For our own triangulators: they pass on
every one of those point sets.
"""

from __future__ import annotations

import io
from pathlib import Path

import pytest

import verify
from fuzz import campaign as C
from fuzz import corpus as K
from fuzz.space2d import PLANE
from fuzz.targets import make_runner, resolve_target

CORPUS = Path(__file__).parent / "data" / "fuzz"
ENTRIES = K.load_reproducers(CORPUS)


def test_corpus_is_present_and_covers_several_checks():
    assert len(ENTRIES) >= 10
    checks = {c for _, d in ENTRIES for c in d["checks"]}
    assert {"delaunay", "coverage", "edges", "orientation", "hull", "exception", "crash"} <= checks
    targets = {d["target"] for _, d in ENTRIES}
    assert {"scipy", "triangle", "shapely", "dylaunator"} <= targets
    assert any(d["n_points"] <= 10 for _, d in ENTRIES)


@pytest.fixture(scope="module")
def runners():
    made = {}
    yield lambda name: made.setdefault(name, make_runner(resolve_target(name), timeout=20))
    for runner in made.values():
        runner.close()


@pytest.mark.parametrize("path, data", ENTRIES, ids=[p.stem for p, _ in ENTRIES])
def test_recorded_failure_still_reproduces(path, data, runners):
    if data["target"] not in ("naive",):
        pytest.importorskip({"scipy": "scipy", "scipy-qj": "scipy", "triangle": "triangle",
                             "mpl": "matplotlib", "shapely": "shapely", "dylaunator": "dylaunator",
                             "cgal": "CGAL"}[data["target"]])
    pts = K.points_from_json(data)
    verdict = PLANE.judge(runners(data["target"]), pts)
    assert list(verdict.checks) == data["checks"], path.name
    if data["triangles"] is not None:
        # The stored triangles are what the adapter handed to the verifier, and the
        # verifier, run on them directly, names the same checks.
        assert verdict.triangles.tolist() == data["triangles"]
        assert verify.check(pts, data["triangles"]).failed_checks == data["checks"]


@pytest.mark.parametrize("target", ["dc", "compiled", "incremental", "vectorized"])
def test_our_triangulators_pass_on_every_corpus_point_set(target, runners):
    runner = runners(target)
    for path, data in ENTRIES:
        verdict = PLANE.judge(runner, K.points_from_json(data))
        assert verdict.checks == (), (path.name, verdict.checks)


def test_replay_command_on_the_corpus():
    assert C.replay(CORPUS, target="dc", out=io.StringIO()) == 0
