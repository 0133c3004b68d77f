"""The Dask path of campaigns, on a LocalCluster of 2 worker processes (127.0.0.1 only): the same
table and the same reproducers as locally, a worker killed mid-campaign loses and doubles nothing,
and an unreachable scheduler is a clear usage error."""

from __future__ import annotations

import io
import json
import os
import signal
import threading
import time

import pytest

distributed = pytest.importorskip("distributed", reason="the Dask path needs circumspect[cluster]")

import fuzz.campaign as C  # noqa: E402
from fuzz import corpus as K  # noqa: E402
from fuzz.executors import ExecutorError, open_executor  # noqa: E402

FAMILIES = ("uniform", "near-cocircular", "ulp-grid", "huge")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=50) as local:
        yield local


def _campaign(corpus, **kwargs):
    config = C.CampaignConfig(target="naive", corpus=corpus, cases=64, seed=8, points=12, families=FAMILIES,
                              shrink_seconds=0, quiet=True, progress=False, **kwargs)
    out = io.StringIO()
    result = C.run_campaign(config, out=out)
    table = out.getvalue().splitlines()[1:3 + len(FAMILIES) + 1]
    # Unshrunk (shrinking is bounded by time): the stored case itself must not depend on the executor.
    stored = {p.name: (d["case"], d["points"]) for p, d in K.load_reproducers(corpus)}
    return result, table, stored


def test_same_table_and_reproducers_locally_with_workers_and_on_a_cluster(tmp_path, cluster):
    one = _campaign(tmp_path / "one")
    two = _campaign(tmp_path / "two", workers=2)
    dask = _campaign(tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert one[0].failures > 0 and one[0].exit_status == 1
    assert one[1] == two[1] == dask[1]          # the printed table, line for line
    assert one[2] == two[2] == dask[2]          # the same files holding the same first failing case
    assert "Dask cluster at" in dask[0].executor


def test_a_crash_prone_target_runs_in_its_child_process_on_the_workers(tmp_path, cluster):
    pytest.importorskip("scipy")
    # Dask workers are daemonic processes; the target's own child process must start anyway.
    kwargs = {"target": "scipy", "cases": 32, "seed": 3, "points": 12, "families": FAMILIES, "shrink_seconds": 0,
              "quiet": True, "progress": False}
    local = C.run_campaign(C.CampaignConfig(corpus=tmp_path / "local", **kwargs), out=io.StringIO())
    dask = C.run_campaign(C.CampaignConfig(corpus=tmp_path / "dask", scheduler=cluster.scheduler_address, **kwargs),
                          out=io.StringIO())
    assert dask.table == local.table
    assert sum(row.get("crash", 0) for row in local.table.values()) == 0


def test_a_worker_killed_mid_campaign_loses_no_case_and_counts_none_twice(tmp_path, cluster):
    client = distributed.Client(cluster.scheduler_address, set_as_default=False)
    try:
        pids = list(client.run(os.getpid).values())
    finally:
        client.close()
    corpus = tmp_path / "killed"

    def kill_when_started():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            state = list(corpus.glob(f"*{K.STATE_SUFFIX}"))
            try:
                if state and json.loads(state[0].read_text())["next_case"] >= 16:
                    break
            except (ValueError, KeyError):
                pass
            time.sleep(0.01)
        os.kill(pids[0], signal.SIGKILL)

    killer = threading.Thread(target=kill_when_started)
    killer.start()
    config = C.CampaignConfig(target="naive", corpus=corpus, cases=160, seed=8, points=12, families=FAMILIES,
                              shrink_seconds=0, quiet=True, progress=False, scheduler=cluster.scheduler_address)
    result = C.run_campaign(config, out=io.StringIO())
    killer.join()
    reference = C.run_campaign(C.CampaignConfig(**{**config.__dict__, "scheduler": None,
                                                   "corpus": tmp_path / "ref"}), out=io.StringIO())
    assert result.table == reference.table and result.cases_run == 160
    assert result.lost_workers >= 1 and reference.lost_workers == 0
    assert result.failures == reference.failures > 0


def test_unreachable_scheduler_is_a_usage_error(tmp_path):
    with pytest.raises(ExecutorError, match=r"tcp://127\.0\.0\.1:9 .*dask scheduler"):
        open_executor(scheduler="tcp://127.0.0.1:9", connect_timeout=0.5)
    with pytest.raises(ExecutorError, match="tcp://"):
        open_executor(scheduler="127.0.0.1:8786")


def test_fuzz_predicates_on_the_cluster_counts_what_a_local_run_counts(tmp_path, cluster):
    from fuzz.predfuzz import fuzz_predicates

    kwargs = {"cases": 1200, "seed": 4, "quiet": True, "progress": False, "out": io.StringIO()}
    local = fuzz_predicates("predicates.naive:incircle", "incircle", **kwargs)
    remote = fuzz_predicates("predicates.naive:incircle", "incircle", scheduler=cluster.scheduler_address,
                             corpus=tmp_path / "remote", **kwargs)
    assert local.mismatches > 0
    assert remote.table == local.table and remote.mismatches == local.mismatches
    assert remote.new_reproducers


def test_fuzz_predicates_corpus_that_is_a_file_is_a_usage_error(tmp_path, capsys):
    import circumspect_cli

    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert circumspect_cli.main(["fuzz-predicates", "--impl", "predicates:orient2d", "--predicate", "orient2d",
                                 "--cases", "10", "--corpus", str(blocker)]) == 2
    assert f"corpus {str(blocker)!r} exists and is not a directory" in capsys.readouterr().err
