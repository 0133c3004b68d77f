"""Every code block of docs/predicates.md runs as written and shows what it prints.

Doctest blocks run through doctest; each "`circumspect conformance ...` (exit N):" block
is the exact output of that command; the shell one-liner, the exec: protocol exchange,
the library and pytest-plugin examples run as written.  The few blocks that are too slow
for the suite (measured benchmark tables, the whole kill table, rewriting the corpus) or
are synopses are listed in ``NOT_RUN`` by their first line, so a new block cannot go
unchecked silently.
"""

from __future__ import annotations

import contextlib
import doctest
import io
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from gate_helpers import run_cli

DOC = Path(__file__).resolve().parent.parent / "docs" / "predicates.md"
TEXT = DOC.read_text()
BLOCK = re.compile(r"^( *)```(\w*)\n(.*?)^\1```", re.S | re.M)
BLOCKS = [(m.group(2), "\n".join(line[len(m.group(1)):] for line in m.group(3).splitlines()) + "\n", m.start())
          for m in BLOCK.finditer(TEXT)]

# First lines of the blocks the suite does not run, and why.
NOT_RUN = {
    "circumspect conformance [--impl SPEC] [--convention shewchuk|negated]": "a synopsis",
    "python scripts/make_conformance_corpus.py           # rewrite, print per-family sign counts":
        "rewrites the corpus; test_conformance regenerates a prefix of it byte for byte",
    "python scripts/kill_table.py [--budget 20000] [--markdown]": "the whole kill table takes minutes",
    "python scripts/mutation_table.py --area gate      # or --area inputs, --only NAME, --list":
        "runs the named tests once per mutation: minutes",
    "=== predicates (benchmarks/bench_predicates.py) ===": "a measured benchmark table",
    "[4] vectorized cliffs: CPU microseconds per row (time.process_time, best of 5), ratio against the same "
    "predicate's unit-scale rows (stages A/A2/B/exact)": "a measured benchmark table",
    "predicate rows                   count compiled us python us  speedup agree": "a measured benchmark table",
}


def _commanded():
    """Blocks introduced by "`circumspect conformance ...` (exit N):" or "`circumspect conformance` (exit N):"."""
    found = []
    for m in re.finditer(r"`(circumspect conformance[^`]*)` \(exit (\d)\):\n\n```\n(.*?)```", TEXT, re.S):
        found.append((m.group(1), int(m.group(2)), m.group(3), m.start(3)))
    return found


def _first_line(text):
    return text.splitlines()[0] if text.strip() else ""


def test_every_block_is_run_or_listed():
    commanded = {start for *_, start in _commanded()}
    unrun = []
    for lang, text, start in BLOCKS:
        body_start = TEXT.index(text.splitlines()[0], start)
        if body_start in commanded or ">>> " in text or lang == "python" or text.startswith(("$ ", "> ")):
            continue
        if _first_line(text) not in NOT_RUN:
            unrun.append(_first_line(text))
    assert unrun == []
    firsts = {_first_line(text) for _, text, _ in BLOCKS}
    assert set(NOT_RUN) <= firsts, set(NOT_RUN) - firsts   # no stale entry either


def test_doctest_blocks_hold():
    doctests = [text for lang, text, _ in BLOCKS if ">>> " in text]
    assert doctests
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for i, text in enumerate(doctests):
        test = doctest.DocTestParser().get_doctest(text, {}, f"docs/predicates.md block {i}", str(DOC), 0)
        out = io.StringIO()
        runner.run(test, out=out.write)
        assert runner.failures == 0, out.getvalue()


@pytest.mark.parametrize("command, status, expected", [c[:3] for c in _commanded()],
                         ids=[c[0].replace("circumspect conformance", "").strip() or "ours" for c in _commanded()])
def test_conformance_outputs_shown_are_what_the_commands_print(command, status, expected):
    if "pyrobust" in command:
        pytest.importorskip("pyrobust_predicates")
    code, out, err = run_cli(*shlex.split(command)[1:])
    assert code == status, err
    assert out == expected, "the block is stale; the command prints:\n" + out


def test_shell_one_liners_print_what_is_shown():
    shell = [text for _, text, _ in BLOCKS if text.startswith("$ ")]
    assert shell
    for text in shell:
        command, *expected = text.rstrip("\n").split("\n")
        argv = shlex.split(command[2:])
        if "pyrobust_predicates" in command:
            pytest.importorskip("pyrobust_predicates")
        assert argv[0] == "python"
        done = subprocess.run([sys.executable, *argv[1:]], capture_output=True, text=True)
        assert done.returncode == 0 and done.stdout.splitlines() == expected, done.stderr


def test_the_exec_protocol_exchange_is_what_the_server_answers():
    (text,) = [text for _, text, _ in BLOCKS if text.startswith("> ")]
    requests = [line[2:] for line in text.splitlines() if line.startswith("> ")]
    answers = [line[2:] for line in text.splitlines() if line.startswith("< ")]
    done = subprocess.run([sys.executable, "-m", "predicates.gate.serve", "predicates"], input="\n".join(requests) + "\n",
                          capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.splitlines() == answers


def test_python_examples_run_as_written(tmp_path, monkeypatch):
    examples = [text for lang, text, _ in BLOCKS if lang == "python" and ">>> " not in text]
    library = [t for t in examples if "circumspect_gate" not in t]
    assert library
    if any("pyrobust" in t for t in library):
        pytest.importorskip("pyrobust_predicates")
    monkeypatch.chdir(tmp_path)
    for text in library:
        with contextlib.redirect_stdout(io.StringIO()) as shown:
            exec(compile(text, str(DOC), "exec"), {"__name__": "__main__"})
        assert "FAIL" in shown.getvalue() or "PASS" in shown.getvalue() or not shown.getvalue()


pytest_plugins = ["pytester"]


def test_the_plugin_example_is_a_working_test(pytester):
    (text,) = [t for lang, t, _ in BLOCKS if lang == "python" and "circumspect_gate" in t]
    pytester.makepyfile(mypkg="import predicates\ndef orient2d(*coords):\n    return predicates.orient2d(*coords)\n")
    pytester.syspathinsert()
    pytester.makepyfile(test_doc=text)
    result = pytester.runpytest("-p", "no:xdist", "-p", "no:cacheprovider")
    result.assert_outcomes(passed=1)
