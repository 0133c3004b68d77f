"""fuzz.targets: the adapter's normalisation, refusals, and the child-process runner's crash/time-out handling."""

from __future__ import annotations

import ctypes
import time

import numpy as np
import pytest

import predicates
from fuzz import strategies as S
from fuzz import targets as T

# Misbehaving targets, imported by name in the child process (module:function).


def segfault_on_many(points):
    if len(points) > 4:
        ctypes.string_at(0)  # dereferences NULL: SIGSEGV
    return np.array([[0, 1, 2]])


def sleep_forever(points):
    time.sleep(60)


def return_garbage(points):
    return [[0, 1], [1, 2]]


def return_clockwise(points):
    return np.array([[0, 2, 1]])


def raise_error(points):
    raise RuntimeError("boom")


SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def test_make_ccw_uses_the_exact_sign():
    pts = S.generate("near-collinear", np.random.default_rng(0), n=40, off_line=0)
    rng = np.random.default_rng(1)
    tris = np.array([rng.choice(40, 3, replace=False) for _ in range(200)])
    fixed = T.make_ccw(pts, tris)
    before = predicates.orient2d_signs(pts[tris[:, 0]], pts[tris[:, 1]], pts[tris[:, 2]])
    after = predicates.orient2d_signs(pts[fixed[:, 0]], pts[fixed[:, 1]], pts[fixed[:, 2]])
    assert np.array_equal(after, np.abs(before))          # every non-degenerate row now positive
    assert np.array_equal(np.sort(fixed, axis=1), np.sort(tris, axis=1))  # same vertex sets
    for row, (a, b, c) in zip(fixed.tolist(), tris.tolist()):  # exact oracle, row by row
        assert predicates.exact.orient2d(*pts[row[0]], *pts[row[1]], *pts[row[2]]) >= 0 or \
            predicates.exact.orient2d(*pts[a], *pts[b], *pts[c]) == 0


def test_normalize_output():
    pts = SQUARE
    t, problem = T.normalize_output(pts, [[0, 2, 1]], promises_ccw=False)
    assert t.tolist() == [[0, 1, 2]] and problem == ""
    t, _ = T.normalize_output(pts, [[0, 2, 1]], promises_ccw=True)
    assert t.tolist() == [[0, 2, 1]]  # a promise is checked by the verifier, not fixed
    t, _ = T.normalize_output(pts, np.array([[0.0, 1.0, 2.0]]), promises_ccw=True)
    assert t.dtype == np.int64
    assert T.normalize_output(pts, [[0, 1]], promises_ccw=True)[0] is None
    assert "dtype" in T.normalize_output(pts, [[0.5, 1, 2]], promises_ccw=True)[1]
    t, _ = T.normalize_output(pts, [[0, 1, 9]], promises_ccw=False)  # out of range: left for the verifier
    assert t.tolist() == [[0, 1, 9]]
    assert T.normalize_output(pts, [], promises_ccw=False)[0].shape == (0, 3)


def test_degenerate_input():
    assert T.degenerate_input(np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 3.0]]))
    assert T.degenerate_input(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]))
    # One ulp off the line: not degenerate.
    assert not T.degenerate_input(np.array([[0.0, 0.0], [1.0, 1.0], [3.0, np.nextafter(3.0, 4.0)]]))


def test_resolve_target_errors():
    with pytest.raises(ValueError, match="unknown target 'qhull'"):
        T.resolve_target("qhull")
    with pytest.raises(ValueError, match="cannot import"):
        T.resolve_target("no_such_module_xyz:f")
    with pytest.raises(ValueError, match="cannot import"):
        T.resolve_target("test_fuzz_targets:no_such_function")
    spec = T.resolve_target("test_fuzz_targets:return_clockwise")
    assert spec.crashable and not spec.promises_ccw


def test_child_runner_reports_crash_and_recovers():
    spec = T.resolve_target("test_fuzz_targets:segfault_on_many")
    with T.ChildRunner(spec, timeout=20) as runner:
        crash = T.run_target(runner, S.generate("uniform", np.random.default_rng(0), n=10))
        assert crash.error == "crash" and "SIGSEGV" in crash.message
        ok = T.run_target(runner, SQUARE[:3])       # respawned, answers again
        assert ok.error is None and ok.triangles.tolist() == [[0, 1, 2]]


def test_child_runner_time_out_and_exceptions():
    spec = T.resolve_target("test_fuzz_targets:sleep_forever")
    with T.ChildRunner(spec, timeout=0.5) as runner:
        start = time.monotonic()
        result = T.run_target(runner, SQUARE)
        assert result.error == "timeout" and time.monotonic() - start < 5
    with T.make_runner(T.resolve_target("test_fuzz_targets:raise_error")) as runner:
        result = T.run_target(runner, SQUARE)
        assert result.error == "exception" and "RuntimeError: boom" in result.message
        # On exactly collinear input an exception is a legitimate refusal.
        refused = T.run_target(runner, np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]))
        assert refused.error is None and refused.triangles.shape == (0, 3) and "declined" in refused.message
    with T.make_runner(T.resolve_target("test_fuzz_targets:return_garbage")) as runner:
        assert T.run_target(runner, SQUARE).error == "output"
    with T.make_runner(T.resolve_target("test_fuzz_targets:return_clockwise")) as runner:
        assert T.run_target(runner, SQUARE).triangles.tolist() == [[0, 1, 2]]


@pytest.mark.parametrize("name", ["scipy", "scipy-qj", "triangle", "mpl", "naive"])
def test_library_targets_on_a_square(name):
    # Oracle: the unit square has two Delaunay triangulations (cocircular), each
    # two ccw triangles covering it; any target must give one of them.
    runner = T.make_runner(T.resolve_target(name))
    try:
        result = T.run_target(runner, SQUARE)
    finally:
        runner.close()
    assert result.error is None
    tris = result.triangles
    assert tris.shape == (2, 3)
    signs = predicates.orient2d_signs(SQUARE[tris[:, 0]], SQUARE[tris[:, 1]], SQUARE[tris[:, 2]])
    assert signs.tolist() == [1, 1]
    assert {frozenset(t) for t in tris.tolist()} in (
        {frozenset({0, 1, 2}), frozenset({0, 2, 3})}, {frozenset({0, 1, 3}), frozenset({1, 2, 3})})
