"""fuzz.campaign and the CLI: smoke campaigns (naive must fail, ours must not), corpus, resume, replay, exits."""

from __future__ import annotations

import dataclasses
import io
import json

import numpy as np
import pytest

import circumspect_cli
import fuzz.campaign as C
import fuzz.shrink
from fuzz import corpus as K
from fuzz.space2d import PLANE
from fuzz.targets import make_runner, resolve_target

SMOKE_FAMILIES = ("uniform", "near-cocircular", "near-collinear", "ulp-grid", "huge", "tiny", "duplicates")


def _quiet(**kwargs):
    kwargs.setdefault("quiet", True)
    kwargs.setdefault("progress", False)
    return C.CampaignConfig(**kwargs)


def test_smoke_naive_finds_failures_and_every_reproducer_replays(tmp_path):
    out = io.StringIO()
    result = C.run_campaign(_quiet(target="naive", corpus=tmp_path, cases=28, seed=3, points=25,
                                   families=SMOKE_FAMILIES, shrink_seconds=0.5), out=out)
    assert result.failures > 0 and result.exit_status == 1
    assert result.new_reproducers
    text = out.getvalue()
    assert "near-cocircular" in text and "total" in text
    runner = make_runner(resolve_target("naive"))
    for path in result.new_reproducers:
        data = json.loads(path.read_text())
        assert data["format"] == K.FORMAT and data["target"] == "naive" and data["shrunk"] is True
        assert data["family"] in SMOKE_FAMILIES and data["seed"] == 3
        pts = K.points_from_json(data)
        # Points round-trip exactly and the stored failure is what the verifier says now.
        assert PLANE.judge(runner, pts).checks == tuple(data["checks"])
        assert data["report"] is None or data["report"]["failed_checks"] == data["checks"]
        assert len(pts) <= data["original_n_points"]
        # The original case is reproducible from (seed, case) alone.
        family, original = C.case_points(3, data["case"], SMOKE_FAMILIES, 25)
        assert family == data["family"]
        assert original.tolist() == data["original_points"]
    # The table's counts add up.
    assert sum(row["cases"] for row in result.table.values()) == 28
    assert replay_status(tmp_path) == 1


def replay_status(directory, **kwargs):
    return C.replay(directory, out=io.StringIO(), **kwargs)


@pytest.mark.parametrize("target", ["dc", "compiled", "incremental", "vectorized"])
def test_smoke_our_triangulators_have_no_failures(target, tmp_path):
    result = C.run_campaign(_quiet(target=target, corpus=tmp_path, cases=75, seed=11, points=30),
                            out=io.StringIO())
    assert result.failures == 0 and result.exit_status == 0
    assert sum(row["cases"] for row in result.table.values()) == 75
    assert K.load_reproducers(tmp_path) == []  # only the state file
    assert replay_status(tmp_path) == 0


def test_failure_is_written_before_shrinking_and_resumed(tmp_path, monkeypatch):
    config = _quiet(target="naive", corpus=tmp_path, cases=8, seed=0, points=20,
                    families=("near-cocircular",))

    def killed(*args, **kwargs):
        raise KeyboardInterrupt  # the campaign is stopped while shrinking

    monkeypatch.setattr(fuzz.shrink, "shrink_points", killed)
    with pytest.raises(KeyboardInterrupt):
        C.run_campaign(config, out=io.StringIO())
    stored = K.load_reproducers(tmp_path)
    assert len(stored) == 1
    path, data = stored[0]
    assert data["shrunk"] is False and len(data["points"]) == 20
    assert not list(tmp_path.glob(".*.tmp"))  # no half-written temporary left behind
    monkeypatch.undo()
    # Started again: the campaign's 8 cases were recorded before the shrinking, so it is
    # complete; the unshrunk reproducer is shrunk, and --more continues, none repeated.
    result = C.run_campaign(config, out=io.StringIO())
    data = json.loads(path.read_text())
    assert data["shrunk"] is True and len(data["points"]) <= 20
    assert result.first_case == 8 and result.cases_run == 0 and result.complete
    again = C.run_campaign(dataclasses.replace(config, cases=None, more=8), out=io.StringIO())
    assert again.first_case == 8 and again.cases_run == 8
    assert again.new_reproducers == [] or all(p != path for p in again.new_reproducers)


def test_dedupe_by_signature(tmp_path):
    config = _quiet(target="naive", corpus=tmp_path, cases=16, seed=1, points=20,
                    families=("near-cocircular",), shrink_seconds=0.2)
    first = C.run_campaign(config, out=io.StringIO())
    signatures = {C.signature(d) for _, d in K.load_reproducers(tmp_path)}
    assert len(signatures) == len(K.load_reproducers(tmp_path)) == len(first.new_reproducers)
    assert first.failures > len(first.new_reproducers)  # many failing cases, few signatures


def test_workers_give_the_same_counts_as_one_process(tmp_path):
    kwargs = {"target": "naive", "cases": 24, "seed": 5, "points": 20, "families": SMOKE_FAMILIES,
              "shrink_seconds": 0}
    one = C.run_campaign(_quiet(corpus=tmp_path / "one", **kwargs), out=io.StringIO())
    two = C.run_campaign(_quiet(corpus=tmp_path / "two", workers=2, **kwargs), out=io.StringIO())
    assert one.table == two.table and one.failures == two.failures > 0


def test_replay_against_another_target(tmp_path):
    C.run_campaign(_quiet(target="naive", corpus=tmp_path, cases=14, seed=2, points=20,
                          families=("near-cocircular", "ulp-grid"), shrink_seconds=0.3), out=io.StringIO())
    assert replay_status(tmp_path) == 1
    assert replay_status(tmp_path, target="dc") == 0


@pytest.mark.parametrize("argv", [
    ["fuzz", "--target", "nope", "--cases", "3", "--corpus", "{d}"],
    ["fuzz", "--target", "dc", "--cases", "3", "--seconds", "2", "--corpus", "{d}"],
    ["fuzz", "--target", "dc", "--cases", "0", "--corpus", "{d}"],
    ["fuzz", "--target", "dc", "--cases", "3", "--families", "uniform,bogus", "--corpus", "{d}"],
    ["fuzz", "--target", "dc", "--cases", "3"],
    ["replay", "{d}/missing"],
    ["fuzz-predicates", "--impl", "nomodule:f", "--predicate", "orient2d"],
    ["fuzz-predicates", "--impl", "predicates:orient2d", "--predicate", "orient5d"],
])
def test_cli_usage_errors_exit_2(argv, tmp_path, capsys):
    argv = [a.replace("{d}", str(tmp_path)) for a in argv]
    assert circumspect_cli.main(argv) == 2


def test_cli_exit_statuses(tmp_path, capsys):
    base = ["--cases", "14", "--points", "20", "--quiet", "--shrink-seconds", "0.2"]
    assert circumspect_cli.main(["fuzz", "--target", "dc", "--corpus", str(tmp_path / "dc"), *base]) == 0
    assert circumspect_cli.main(["fuzz", "--target", "naive", "--families", "near-cocircular",
                                 "--corpus", str(tmp_path / "nv"), *base]) == 1
    out = capsys.readouterr().out
    assert "family" in out and "near-cocircular" in out
    assert circumspect_cli.main(["replay", str(tmp_path / "nv")]) == 1
    assert circumspect_cli.main(["replay", str(tmp_path / "dc")]) == 0
    assert circumspect_cli.main(["fuzz-predicates", "--impl", "predicates.naive:orient2d",
                                 "--predicate", "orient2d", "--cases", "2000", "--quiet"]) == 1
    assert circumspect_cli.main(["fuzz-predicates", "--impl", "predicates:orient2d",
                                 "--predicate", "orient2d", "--cases", "2000", "--quiet"]) == 0


def test_atomic_write_and_round_trip(tmp_path):
    pts = np.array([[0.1, 5e-324], [1e308, -2.2250738585072014e-308], [1 / 3, 2 ** 0.5]])
    path = K.write_json_atomic(tmp_path / "r.json", {"format": K.FORMAT, "points": pts.tolist()})
    back = K.points_from_json(K.read_json(path))
    assert back.tobytes() == pts.tobytes()
    with pytest.raises(ValueError):
        K.write_json_atomic(tmp_path / "bad.json", {"x": float("nan")})
    assert not (tmp_path / "bad.json").exists() and not list(tmp_path.glob(".*.tmp"))
