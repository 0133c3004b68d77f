"""Imports point one way: predicates <- triangulate, verify <- fuzz; verify never imports
triangulate.  Parsed from the source, so a violation anywhere in a package fails here."""

from __future__ import annotations

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
OURS = {"predicates", "triangulate", "verify", "fuzz"}
ALLOWED = {
    "predicates": set(),
    "triangulate": {"predicates"},
    "verify": {"predicates"},
    "fuzz": {"predicates", "triangulate", "verify"},
}


def imported_packages(path: pathlib.Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found & OURS


@pytest.mark.parametrize("package", sorted(OURS))
def test_import_direction(package):
    for path in sorted((ROOT / package).rglob("*.py")):
        bad = imported_packages(path) - ALLOWED[package] - {package}
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


def test_checker_detects_a_violation(tmp_path):
    bad = tmp_path / "x.py"
    bad.write_text("import os\nfrom triangulate.quadedge import x\n")
    assert imported_packages(bad) == {"triangulate"}


def test_no_tolerances_outside_predicates():
    import re
    pattern = re.compile(r"(\d\.?\d*e-\d+|np\.isclose|math\.isclose|allclose|\bEPS(ILON)?\b)")
    offenders = []
    for package in ("triangulate", "verify", "fuzz"):
        for path in (ROOT / package).rglob("*.py"):
            for lineno, line in enumerate(path.read_text().splitlines(), 1):
                code = line.split("#", 1)[0]
                if pattern.search(code):
                    offenders.append(f"{path.relative_to(ROOT)}:{lineno}: {line.strip()}")
    assert not offenders, "\n".join(offenders)
