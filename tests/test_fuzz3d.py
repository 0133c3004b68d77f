"""3-D fuzzing: families, targets, campaigns, shrinking, replay, and the frozen scipy failures."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import triangulate
import verify
from fuzz import campaign3d
from fuzz.strategies3d import FAMILIES_3D, generate3d
from fuzz.targets3d import run_target3d

DATA = Path(__file__).parent / "data" / "verify3d"
FROZEN = sorted(DATA.glob("*.json"))


@pytest.mark.parametrize("family", FAMILIES_3D)
def test_families_are_seeded_finite_and_ours_passes_them(family):
    a = generate3d(family, np.random.default_rng([3, 1]), n=30)
    b = generate3d(family, np.random.default_rng([3, 1]), n=30)
    assert np.array_equal(a, b) and a.ndim == 2 and a.shape[1] == 3 and np.isfinite(a).all()
    assert len(a) >= 4
    tri = triangulate.delaunay(a)
    assert verify.check(a, tri.simplices).ok


def test_bad_family_and_target():
    with pytest.raises(ValueError, match="unknown family"):
        generate3d("lattice", np.random.default_rng(0))
    with pytest.raises(ValueError, match="n must be"):
        generate3d("uniform3d", np.random.default_rng(0), n=3)
    with pytest.raises(ValueError, match="unknown 3-D target"):
        run_target3d("tetgen3d", np.zeros((4, 3)))


def test_coplanar_refusal_is_empty_not_an_exception():
    flat = np.c_[np.random.default_rng(0).random((10, 2)), np.zeros(10)]
    res = run_target3d("scipy3d", flat)
    assert res.error is None and res.tetrahedra.shape == (0, 4)


@pytest.mark.parametrize("path", FROZEN, ids=[p.stem for p in FROZEN])
def test_frozen_scipy_failures(path):
    """Each stored scipy reproducer: its tetrahedra still fail exactly the stored checks
    (verified, not re-run: scipy versions change), it is small, and ours passes it."""
    data = json.loads(path.read_text())
    pts = np.array([[float.fromhex(v) for v in p] for p in data["points_hex"]])
    assert np.array_equal(pts, np.array(data["points"]))
    assert data["shrunk"] and len(pts) <= 12
    if data["tetrahedra"] is not None:
        r = verify.check(pts, np.array(data["tetrahedra"], dtype=np.int64).reshape(-1, 4))
        assert r.failed_checks == sorted(data["checks"])
    else:
        assert data["checks"] == ["exception"]
        from verify.check3d import affine_witness

        assert len(affine_witness(pts)) == 4   # not coplanar: the refusal was wrong
    assert verify.check(pts, triangulate.delaunay(pts).simplices).ok


def test_frozen_data_covers_several_checks():
    checks = {c for p in FROZEN for c in json.loads(p.read_text())["checks"]}
    assert {"orientation", "edges", "hull", "delaunay", "coverage", "exception"} <= checks


def test_campaigns_store_shrink_and_replay(tmp_path):
    lines = []
    status = campaign3d.run_campaign3d("ours3d", tmp_path / "ours", cases=10, out=lines.append)
    assert status == 0 and not list((tmp_path / "ours").glob("*.json"))
    status = campaign3d.run_campaign3d("scipy3d", tmp_path / "sp", cases=2,
                                       families=("int-lattice3d",), shrink_seconds=5,
                                       out=lines.append)
    assert status == 1
    files = list((tmp_path / "sp").glob("*.json"))
    assert len(files) == 1
    data = json.loads(files[0].read_text())
    assert data["kind"] == "tetrahedralization" and "orientation" in data["checks"]
    assert data["n_points"] < data["original_n_points"]
    assert "verify.check(points, tetrahedra" in data["python"]
    assert campaign3d.replay3d(tmp_path / "sp", out=lines.append) == 1
    with pytest.raises(ValueError, match="exactly one"):
        campaign3d.run_campaign3d("ours3d", tmp_path / "x", out=lines.append)


def test_shrink3d_keeps_the_property():
    pts = np.random.default_rng(0).random((40, 3))
    small = campaign3d.shrink3d(pts, lambda c: len(c) >= 5, seconds=5)
    assert len(small) == 5
