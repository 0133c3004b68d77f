"""Shared helpers of the tests/test_gate_*.py files: building the C implementation, small corpora."""

from __future__ import annotations

import io
import json
import sys
import textwrap
from contextlib import redirect_stderr, redirect_stdout

import pytest

from circumspect_cli import main as cli_main
from predicates.gate import cbuild


def run_cli(*argv):
    """Run ``circumspect`` in-process; return (status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        status = cli_main(list(argv))
    return status, out.getvalue(), err.getvalue()


def build_or_skip(tmp_path_factory, **options):
    """The C implementation built by the system compiler, or a skip saying why it cannot be.

    Builds go to one directory per test run, shared by the xdist workers (the
    file name carries a hash of the source and options; builds are atomic).
    """
    if cbuild.find_compiler() is None:
        pytest.skip("no C compiler (cc, gcc, clang or $CC) on this machine")
    root = tmp_path_factory.getbasetemp()
    shared = root.parent if root.name.startswith("popen-gw") else root
    return cbuild.build(shared / "circumspect-cbuild", **options)


def is_subnormal(x: float) -> bool:
    return x != 0 and abs(x) < 2.0 ** -1022


def write_corpus(path, cases):
    """Write ``cases`` (predicates.conformance.Case) as a corpus file the gate reads."""
    path.write_text(json.dumps({"cases": [
        {"id": c.id, "predicate": c.predicate, "family": c.family, "coords": [x.hex() for x in c.coords],
         "sign": c.expected} for c in cases]}))
    return path


def python_program(tmp_path, name, body):
    """An ``exec:`` spec running a small Python script (``body``) under this interpreter."""
    script = tmp_path / f"{name}.py"
    script.write_text(textwrap.dedent(body))
    return f"exec:{sys.executable} {script}"
