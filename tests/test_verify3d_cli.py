"""``circumspect verify`` on 3-D files (.node/.ele, .npy, .csv, .json) and the 3-D readers."""

from __future__ import annotations

import json

import helpers3d as h
import numpy as np
import pytest

import circumspect_cli
from predicates import pointio3d


def run(capsys, *argv):
    status = circumspect_cli.main(["verify", *map(str, argv)])
    out = capsys.readouterr()
    return status, out.out, out.err


@pytest.fixture(scope="module")
def mesh():
    P = h.random_points(9, 21)
    return P, h.brute_delaunay(P)


@pytest.mark.parametrize("ps, ts", [(".node", ".ele"), (".npy", ".npy"), (".csv", ".txt"),
                                    (".json", ".json")])
def test_round_trip_and_valid_exit_0(tmp_path, capsys, mesh, ps, ts):
    P, T = mesh
    pointio3d.write_points3(tmp_path / f"p{ps}", P)
    pointio3d.write_tetrahedra(tmp_path / f"t{ts}", T)
    assert np.array_equal(pointio3d.read_points3(tmp_path / f"p{ps}"), P)
    assert np.array_equal(pointio3d.read_tetrahedra(tmp_path / f"t{ts}"), T)
    status, out, _ = run(capsys, tmp_path / f"p{ps}", tmp_path / f"t{ts}")
    assert status == 0 and "VALID" in out and "tetrahedra" in out


def test_tetgen_one_based_numbering(tmp_path, capsys, mesh):
    P, T = mesh
    (tmp_path / "m.node").write_text(f"{len(P)} 3 0 0\n" + "".join(
        f"{i + 1} {x!r} {y!r} {z!r}\n" for i, (x, y, z) in enumerate(P.tolist())))
    pointio3d.write_tetrahedra(tmp_path / "m.ele", T, first_index=1)
    assert np.array_equal(pointio3d.read_tetrahedra(tmp_path / "m.ele"), T)
    assert run(capsys, tmp_path / "m.node", tmp_path / "m.ele")[0] == 0


def test_invalid_exit_1_json_and_orientation(tmp_path, capsys, mesh):
    P, T = mesh
    pointio3d.write_points3(tmp_path / "p.npy", P)
    pointio3d.write_tetrahedra(tmp_path / "t.npy", T[:, [1, 0, 2, 3]])
    status, out, _ = run(capsys, tmp_path / "p.npy", tmp_path / "t.npy", "--format", "json")
    data = json.loads(out)
    assert status == 1 and data["failed_checks"] == ["orientation"]
    assert run(capsys, tmp_path / "p.npy", tmp_path / "t.npy", "--orientation", "auto")[0] == 0
    assert run(capsys, tmp_path / "p.npy", tmp_path / "t.npy", "--orientation", "cw")[0] == 0


def test_unusable_input_exit_2(tmp_path, capsys, mesh):
    P, T = mesh
    pointio3d.write_points3(tmp_path / "p.npy", P)
    status, _, err = run(capsys, tmp_path / "p.npy")
    assert status == 2 and "tetrahedra" in err
    (tmp_path / "bad.ele").write_text("1 4 0\n0 1 2 x 4\n")
    status, _, err = run(capsys, tmp_path / "p.npy", tmp_path / "bad.ele")
    assert status == 2 and "bad.ele" in err and "line 2" in err
    (tmp_path / "bad.node").write_text("2 3 0 0\n0 1 2 3\n")
    with pytest.raises(ValueError, match="header announces 2 vertices, found 1"):
        pointio3d.read_points3(tmp_path / "bad.node")
