"""Tests of the ``circumspect triangulate`` and ``circumspect voronoi`` subcommands."""

from __future__ import annotations

import json

import numpy as np
import pytest

import circumspect_cli
import triangulate
from predicates import pointio

PTS = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0], [1.0, 1.0], [0.5, 1.5]])


@pytest.mark.parametrize("suffix", [".npy", ".npz", ".csv", ".txt", ".json", ".node"])
@pytest.mark.parametrize("out", [".npy", ".npz", ".json", ".ele"])
@pytest.mark.parametrize("method", ["dc", "incremental"])
def test_triangulate_every_format(tmp_path, capsys, suffix, out, method):
    src = tmp_path / f"in{suffix}"
    pointio.write_points(src, PTS)
    dst = tmp_path / f"out{out}"
    assert circumspect_cli.main(["triangulate", str(src), "-o", str(dst), "--method", method]) == 0
    expected = triangulate.delaunay(PTS).triangles
    assert np.array_equal(pointio.read_triangles(dst), expected)
    if out == ".json":
        doc = json.loads(dst.read_text())
        assert doc["hull"] == triangulate.delaunay(PTS).hull.tolist() and doc["method"] == method
    if out == ".ele":
        assert np.array_equal(pointio.read_points(tmp_path / "out.node"), PTS)
    assert "6 points (0 duplicates merged)" in capsys.readouterr().out


def test_ele_next_to_one_based_input_node(tmp_path):
    node = tmp_path / "mesh.node"
    node.write_text("4 2 0 1\n1 0 0 1\n2 3 0 1\n3 3 3 1\n4 0 3 1\n")
    assert circumspect_cli.main(["triangulate", str(node), "-o", str(tmp_path / "mesh.ele")]) == 0
    lines = (tmp_path / "mesh.ele").read_text().split("\n")
    assert lines[0] == "2 3 0" and lines[1].split()[0] == "1"     # numbered like the .node
    assert node.read_text().startswith("4 2 0 1")                 # the input is not overwritten
    assert pointio.read_triangles(tmp_path / "mesh.ele").tolist() == \
        triangulate.delaunay([[0, 0], [3, 0], [3, 3], [0, 3]]).triangles.tolist()


@pytest.mark.parametrize("content, message", [
    ("0 0\n1 nan\n", "line 2: coordinates [1.0, nan] are not finite"),
    ("0 0\n1\n", "line 2: expected 2 values per point, got 1"),
])
def test_unusable_input_exits_2_with_one_line(tmp_path, capsys, content, message):
    src = tmp_path / "bad.txt"
    src.write_text(content)
    assert circumspect_cli.main(["triangulate", str(src), "-o", str(tmp_path / "o.npy")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and err.startswith("circumspect triangulate: error:")
    assert not (tmp_path / "o.npy").exists()


def test_usage_errors_exit_2(tmp_path, capsys):
    src = tmp_path / "p.csv"
    pointio.write_points(src, PTS)
    assert circumspect_cli.main(["triangulate", str(src), "-o", str(tmp_path / "o.png")]) == 2
    assert circumspect_cli.main(["triangulate", str(src)]) == 2
    assert circumspect_cli.main(["triangulate", str(src), "-o", "x.npy", "--method", "nope"]) == 2
    assert circumspect_cli.main(["triangulate", str(tmp_path / "missing.csv"), "-o", "x.npy"]) == 2


def test_voronoi_command(tmp_path, capsys):
    src = tmp_path / "p.json"
    pointio.write_points(src, PTS)
    dst = tmp_path / "v.json"
    assert circumspect_cli.main(["voronoi", str(src), "-o", str(dst)]) == 0
    doc = json.loads(dst.read_text())
    vor = triangulate.voronoi(PTS)
    assert doc["vertices"] == vor.vertices.tolist()
    assert doc["cells"] == [list(c) for c in vor.cells]
    assert [r["origin"] for r in doc["rays"]] == vor.ray_origins.tolist()
    assert circumspect_cli.main(["voronoi", str(src), "-o", str(tmp_path / "v.npy")]) == 2
