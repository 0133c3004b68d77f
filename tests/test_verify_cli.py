"""``circumspect verify``: file formats, exit statuses, JSON output, plots."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_verify_helpers import grid, random_delaunay

import circumspect_cli
from predicates import pointio


def run(capsys, *argv):
    status = circumspect_cli.main(["verify", *map(str, argv)])
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture(scope="module")
def mesh():
    return random_delaunay(40, seed=5)


def test_valid_csv_pair_exits_0(tmp_path, capsys, mesh):
    P, T = mesh
    pointio.write_points(tmp_path / "p.csv", P)
    pointio.write_triangles(tmp_path / "t.csv", T)
    status, out, _ = run(capsys, tmp_path / "p.csv", tmp_path / "t.csv")
    assert status == 0
    assert "VALID: every check passed" in out and f"{len(T)} triangles" in out


def test_invalid_exits_1_and_json_names_the_checks(tmp_path, capsys, mesh):
    P, T = mesh
    M = T.copy()
    M[3] = M[3, ::-1]
    pointio.write_points(tmp_path / "p.txt", P)
    pointio.write_triangles(tmp_path / "t.json", M)
    status, out, _ = run(capsys, tmp_path / "p.txt", tmp_path / "t.json", "--format", "json")
    assert status == 1
    report = json.loads(out)
    assert report["ok"] is False and report["failed_checks"] == ["edges", "orientation"]
    assert report["stats"]["files"]["triangles"].endswith("t.json")


def test_orientation_option(tmp_path, capsys, mesh):
    P, T = mesh
    np.save(tmp_path / "p.npy", P)
    np.save(tmp_path / "t.npy", T[:, ::-1])
    assert run(capsys, tmp_path / "p.npy", tmp_path / "t.npy")[0] == 1
    assert run(capsys, tmp_path / "p.npy", tmp_path / "t.npy", "--orientation", "auto")[0] == 0
    assert run(capsys, tmp_path / "p.npy", tmp_path / "t.npy", "--orientation", "cw")[0] == 0


def test_strict_rejects_grid_ties(tmp_path, capsys):
    P, T = grid(3, 3)
    np.savez(tmp_path / "g.npz", points=P, triangles=T)
    assert run(capsys, tmp_path / "g.npz")[0] == 0
    status, out, _ = run(capsys, tmp_path / "g.npz", "--strict", "--max-failures", "2")
    assert status == 1 and "2 more delaunay failures not listed" in out


def test_single_json_file_with_points_and_triangles(tmp_path, capsys, mesh):
    P, T = mesh
    (tmp_path / "both.json").write_text(json.dumps({"points": P.tolist(), "triangles": T.tolist()}))
    assert run(capsys, tmp_path / "both.json")[0] == 0


def test_triangle_node_and_ele_files(tmp_path, capsys, mesh):
    P, T = mesh
    pointio.write_points(tmp_path / "m.node", P)
    pointio.write_triangles(tmp_path / "m.ele", T)
    assert run(capsys, tmp_path / "m.node", tmp_path / "m.ele")[0] == 0


def test_missing_triangles_is_unusable_input(tmp_path, capsys, mesh):
    P, _ = mesh
    pointio.write_points(tmp_path / "p.csv", P)
    status, _, err = run(capsys, tmp_path / "p.csv")
    assert status == 2 and "never makes one" in err
    np.savez(tmp_path / "only.npz", points=P)
    status, _, err = run(capsys, tmp_path / "only.npz")
    assert status == 2 and "holds no 'triangles'" in err


@pytest.mark.parametrize("content, fragment", [
    ("0,0\n1,x\n", "line 2"),
    ("0,0,0,0\n", "line 1"),   # three columns are 3-D points (test_verify3d_cli.py)
])
def test_malformed_point_file_is_unusable_input(tmp_path, capsys, content, fragment):
    (tmp_path / "p.csv").write_text(content)
    pointio.write_triangles(tmp_path / "t.csv", np.zeros((0, 3), dtype=np.int64))
    status, _, err = run(capsys, tmp_path / "p.csv", tmp_path / "t.csv")
    assert status == 2 and fragment in err


def test_unreadable_files_are_unusable_input(tmp_path, capsys):
    status, _, err = run(capsys, tmp_path / "nope.csv", tmp_path / "nope2.csv")
    assert status == 2 and "nope.csv" in err


def test_bad_content_is_an_input_failure_not_unusable(tmp_path, capsys, mesh):
    P, T = mesh
    Q = P.copy()
    Q[2, 0] = np.nan
    pointio.write_points(tmp_path / "p.csv", Q)
    M = T.copy()
    M[0, 0] = len(P) + 5
    pointio.write_triangles(tmp_path / "t.csv", M)
    status, out, _ = run(capsys, tmp_path / "p.csv", tmp_path / "t.csv", "--format", "json")
    assert status == 1
    report = json.loads(out)
    assert report["failed_checks"] == ["input"]
    assert {tuple(f["indices"].get("points", [])) for f in report["failures"]} >= {(2,)}


def test_bad_option_values(tmp_path, capsys, mesh):
    P, T = mesh
    np.savez(tmp_path / "m.npz", points=P, triangles=T)
    assert run(capsys, tmp_path / "m.npz", "--max-failures", "0")[0] == 2
    assert run(capsys, tmp_path / "m.npz", "--orientation", "sideways")[0] == 2


def test_plot_writes_a_png(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    P = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [np.nextafter(0.0, 1.0), 1.0]])
    # point 3 is a subnormal inside the circle through 0, 1, 2: the diagonal 0-2 is not Delaunay
    np.savez(tmp_path / "m.npz", points=P, triangles=np.array([[0, 1, 2], [0, 2, 3]]))
    status, out, _ = run(capsys, tmp_path / "m.npz", "--plot", tmp_path / "m.png")
    assert status == 1 and "plot written" in out
    data = (tmp_path / "m.png").read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    status, _, _ = run(capsys, tmp_path / "m.npz", "--plot", tmp_path / "no" / "dir" / "m.png")
    assert status == 2


def test_plot_zooms_on_the_preferred_failure():
    import verify
    from verify.plot import pick_failure

    # a clockwise triangle (orientation) and nothing geometric elsewhere
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    assert pick_failure(verify.check(P, [[0, 2, 1]])).check == "orientation"
    assert pick_failure(verify.check(P, [[0, 1, 2]])) is None
    # an unused corner outside the hull gives coverage (no geometry) and hull (orient2d)
    Q = np.vstack([P, [[1.0, 1.0]]])
    assert pick_failure(verify.check(Q, [[0, 1, 2]])).check == "hull"
    G, T = grid(3, 3)
    assert pick_failure(verify.check(G, T, strict=True)).certificate["predicate"] == "incircle"


def test_plot_without_matplotlib_exits_2_and_keeps_the_verdict(tmp_path, capsys, mesh, monkeypatch):
    import sys

    P, T = mesh
    np.savez(tmp_path / "m.npz", points=P, triangles=T)
    for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)   # import matplotlib now fails, as uninstalled
    status, out, err = run(capsys, tmp_path / "m.npz", "--plot", tmp_path / "m.png")
    assert status == 2
    assert "VALID: every check passed" in out                        # the verdict is printed whole
    assert "pip install 'circumspect[plot]'" in err and "The verdict above stands: VALID" in err
    assert "Traceback" not in err and not (tmp_path / "m.png").exists()
