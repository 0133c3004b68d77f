"""The peers' adapters (shapely, dylaunator, CGAL) against an independent exact triangulation, plus
the small command-line promises of issue 9: install hints naming the right extra, the vectorized
target, ``verify.check`` of a ``triangulate`` result, ``--version``, help texts, the next step."""

from __future__ import annotations

import importlib.metadata
import importlib.util
import io

import numpy as np
import pytest

import circumspect_cli
import triangulate
import verify
from fuzz import campaign as C
from fuzz.targets import call_target, resolve_target
from verify.adapters import from_cgal, from_shapely


def _faces(triangles):
    return sorted(tuple(sorted(row)) for row in np.asarray(triangles).tolist())


@pytest.fixture(scope="module")
def general_points():
    # Random doubles: in general position, so the Delaunay triangulation is unique.
    return np.random.default_rng(42).random((40, 2))


@pytest.mark.parametrize("target", ["shapely", "dylaunator", "cgal"])
def test_peer_target_matches_our_exact_triangulation_in_general_position(target, general_points):
    pytest.importorskip({"shapely": "shapely", "dylaunator": "dylaunator", "cgal": "CGAL"}[target])
    raw = call_target(target, general_points)
    expected = triangulate.delaunay(general_points).triangles
    assert _faces(raw) == _faces(expected)
    spec = resolve_target(target)
    if spec.promises_ccw:   # then the adapter's rows must really be counterclockwise
        assert verify.check(general_points, raw).ok


def test_from_shapely_maps_coordinates_back_to_indices_exactly():
    shapely = pytest.importorskip("shapely")
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0 + 2.0 ** -52]])
    geometry = shapely.delaunay_triangles(shapely.multipoints(P))
    points, triangles = from_shapely(P, geometry)
    assert points.tolist() == P.tolist()
    assert 3 not in triangles              # the duplicate maps to the first point with its coordinates
    assert _faces(triangles) == _faces(triangulate.delaunay(P).triangles)
    assert verify.check(P, geometry, orientation="auto").failed_checks == \
        verify.check(*from_shapely(P, geometry), orientation="auto").failed_checks
    with pytest.raises(ValueError, match="none of the input points"):
        from_shapely(P + 0.5, geometry)
    with pytest.raises(ValueError, match="triangle polygons"):
        from_shapely(P, shapely.delaunay_triangles(shapely.multipoints(P), only_edges=True))
    assert from_shapely(P[:2], shapely.delaunay_triangles(shapely.multipoints(P[:2])))[1].shape == (0, 3)


def test_from_cgal_with_and_without_the_input_points(general_points):
    pytest.importorskip("CGAL")
    from CGAL.CGAL_Kernel import Point_2
    from CGAL.CGAL_Triangulation_2 import Delaunay_triangulation_2

    dt = Delaunay_triangulation_2()
    for x, y in general_points.tolist():
        dt.insert(Point_2(x, y))
    points, triangles = from_cgal(dt, general_points)
    assert verify.check(points, triangles).ok
    own_points, own_triangles = from_cgal(dt)
    assert sorted(map(tuple, own_points.tolist())) == sorted(map(tuple, general_points.tolist()))
    assert verify.check(own_points, own_triangles).ok
    with pytest.raises(ValueError, match="none of the input points"):
        from_cgal(dt, general_points[:-1])


def test_verify_check_accepts_a_triangulate_result(general_points):
    tri = triangulate.delaunay(general_points)
    assert verify.check(tri).ok
    tri.triangles[[0, 1]] = tri.triangles[[0, 1], ::-1]       # two rows made clockwise
    assert "orientation" in verify.check(tri).failed_checks
    with pytest.raises(ValueError, match="already holds its triangles"):
        verify.check(tri, tri.triangles)


def test_install_hints_name_the_extra_that_installs_the_library(monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name.split(".")[0] in ("matplotlib", "scipy", "shapely")
                        else real(name, *a))
    with pytest.raises(ValueError, match=r"pip install 'circumspect\[plot\]'"):
        resolve_target("mpl")
    with pytest.raises(ValueError, match=r"pip install 'circumspect\[targets\]'"):
        resolve_target("scipy")
    with pytest.raises(ValueError, match=r"pip install 'circumspect\[targets\]'"):
        resolve_target("shapely")


def test_vectorized_target_is_refused_clearly_until_triangulate_has_it(tmp_path, capsys):
    if "vectorized" in triangulate.METHODS:
        result = C.run_campaign(C.CampaignConfig(target="vectorized", corpus=tmp_path, cases=16, points=20,
                                                 quiet=True, progress=False), out=io.StringIO())
        assert result.exit_status == 0
        return
    with pytest.raises(ValueError, match="not available yet.*--target dc"):
        resolve_target("vectorized")
    assert circumspect_cli.main(["fuzz", "--target", "vectorized", "--cases", "3", "--corpus", str(tmp_path)]) == 2
    assert "not available yet" in capsys.readouterr().err


def test_version_and_help_texts(capsys):
    assert circumspect_cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"circumspect {importlib.metadata.version('circumspect')}"
    assert circumspect_cli.main(["replay", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "DIR a corpus directory (from fuzz --corpus) or one reproducer .json file" in text
    assert "--timeout TIMEOUT seconds allowed per target call" in text
    assert circumspect_cli.main(["fuzz", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--scheduler tcp://HOST:PORT" in text and "130/143 interrupted" in text


def test_summary_says_one_reproducer_per_signature_and_the_next_step(tmp_path):
    out = io.StringIO()
    result = C.run_campaign(C.CampaignConfig(target="naive", corpus=tmp_path, cases=16, points=16, seed=2,
                                             families=("near-cocircular",), shrink_seconds=0, quiet=True,
                                             progress=False), out=out)
    text = out.getvalue()
    assert result.failures > len(result.new_reproducers) >= 1
    assert f"{result.failures} failing cases; {len(result.new_reproducers)} new reproducer" in text
    assert "one per signature (target, checks, family)" in text
    assert f"next: 'circumspect replay {tmp_path}'" in text
    assert f"exec(json.load(open('{result.new_reproducers[0]}'))['python'])" in text
