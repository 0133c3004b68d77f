"""Reproducers that work for the user: every stored snippet runs as is and fails the same way, and
``replay`` reports file by file (corrupt, incomplete, foreign and unreplayable files are named with
the fix, the rest still replayed), for a directory or a single file."""

from __future__ import annotations

import faulthandler
import importlib
import io
import json
import multiprocessing
import os
import re
import shutil
import signal
import sys
from pathlib import Path

import pytest

import circumspect_cli
import fuzz.campaign as C
from fuzz import corpus as K

CORPUS = Path(__file__).parent / "data" / "fuzz"
ENTRIES = K.load_reproducers(CORPUS)
_MODULE_OF = {"scipy": "scipy.spatial", "scipy-qj": "scipy.spatial", "triangle": "triangle",
              "mpl": "matplotlib.tri", "shapely": "shapely", "dylaunator": "dylaunator",
              "cgal": "CGAL.CGAL_Triangulation_2", "naive": "fuzz.naive"}


def _run_snippet(source: str, name: str, out_path: str) -> None:
    """Child process: run ``source`` as a script; stdout to ``out_path``, an exception's line appended."""
    faulthandler.disable()   # a snippet's own crash is the expected outcome, not a test failure
    fd = os.open(out_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    os.dup2(fd, 1)
    os.dup2(os.open(os.devnull, os.O_WRONLY), 2)   # libraries' own chatter
    sys.stdout = os.fdopen(1, "w", closefd=False)
    try:
        exec(compile(source, name, "exec"), {"__name__": "__main__"})  # noqa: S102 - the snippet is the subject
    except BaseException as exc:   # noqa: BLE001 - what the user would see as the traceback's last line
        print("EXCEPTION " + json.dumps(f"{type(exc).__name__}: {exc}"))
        sys.stdout.flush()
        os._exit(1)
    sys.stdout.flush()
    os._exit(0)


def test_every_stored_snippet_runs_as_is_and_fails_the_same_way(tmp_path):
    # A fork of this process per snippet: a fresh process with the libraries already imported
    # (a crash or a hang stays in the child).
    context = multiprocessing.get_context("fork")
    import verify  # noqa: F401 - imported once here, inherited by every child
    checked = 0
    for path, data in ENTRIES:
        try:
            importlib.import_module(_MODULE_OF[data["target"]])   # here once, not in every child
        except ImportError:
            continue
        compile(data["python"], path.name, "exec")   # valid Python, whatever the message
        out = tmp_path / f"{path.stem}.out"
        child = context.Process(target=_run_snippet, args=(data["python"], path.name, str(out)))
        child.start()
        child.join(120)
        assert child.exitcode is not None, f"{path.name}: the snippet hangs"
        text = out.read_text()
        checks = data["checks"]
        if checks == ["crash"]:
            signame = re.search(r"killed by (SIG[A-Z]+)", data["message"]).group(1)
            assert child.exitcode == -signal.Signals[signame], (path.name, child.exitcode, text)
        elif checks == ["exception"]:
            assert child.exitcode == 1, (path.name, text)
            raised = json.loads(text.splitlines()[-1].removeprefix("EXCEPTION "))
            # The first line: Qhull's later lines carry a run id that changes from run to run.
            assert raised.splitlines()[0] == data["message"].splitlines()[0], path.name
        else:
            assert child.exitcode == 0, (path.name, text)
            assert text.splitlines()[0] == repr(checks), path.name
        checked += 1
    assert checked >= 10


def _copy_corpus(tmp_path, names):
    d = tmp_path / "corpus"
    d.mkdir()
    for name in names:
        shutil.copy(CORPUS / name, d / name)
    return d


def test_replay_reports_each_bad_file_names_the_fix_and_goes_on(tmp_path):
    good = "naive__coverage__tiny__4b9fd7f2.json"
    d = _copy_corpus(tmp_path, [good])
    (d / "broken.json").write_text('{"format": "circumspect-fuzz/1", "kind": ')
    (d / "incomplete.json").write_text(json.dumps({"format": K.FORMAT, "kind": "triangulation",
                                                   "target": "naive", "checks": ["coverage"]}))
    (d / "foreign.json").write_text(json.dumps({"format": "something-else/3"}))
    out = io.StringIO()
    status = C.replay(d, out=out)
    text = out.getvalue()
    assert status == 1                       # the good reproducer still fails: that wins
    assert re.search(rf"{good}\s+naive\s+coverage\s+coverage", text)
    assert "1 reproducer replayed; 1 still fails; 3 files not replayed" in text
    assert re.search(r"broken\.json: not a valid JSON file .*fix or delete the file", text)
    assert re.search(r"incomplete\.json: .*lacks the field 'points'.*delete the file", text)
    assert re.search(r"foreign\.json: not a circumspect reproducer \(format 'something-else/3'", text)
    # With only unusable files left, the status says "unusable input".
    os.remove(d / good)
    assert C.replay(d, out=io.StringIO()) == 2


def test_replay_one_file(tmp_path, capsys):
    assert circumspect_cli.main(["replay", str(CORPUS / "naive__coverage__tiny__4b9fd7f2.json")]) == 1
    assert circumspect_cli.main(["replay", str(CORPUS / "naive__coverage__tiny__4b9fd7f2.json"),
                                 "--target", "dc"]) == 0
    out = capsys.readouterr().out
    assert "1 reproducer replayed; 0 still fail" in out
    assert circumspect_cli.main(["replay", str(tmp_path / "nothing.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_replay_goes_on_when_a_target_library_is_missing(tmp_path, monkeypatch):
    d = _copy_corpus(tmp_path, ["naive__coverage__tiny__4b9fd7f2.json", "mpl__delaunay__near-cocircular__e889432e.json"])
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name.startswith("matplotlib") else real(name, *a))
    out = io.StringIO()
    assert C.replay(d, out=out) == 1
    text = out.getvalue()
    assert "1 reproducer replayed; 1 still fails; 1 file not replayed" in text
    assert "pip install 'circumspect[plot]'" in text
