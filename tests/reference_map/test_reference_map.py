"""docs/reference-tests.md stays true: every mapped node id exists, the map covers every catalogue
entry of the reference files the issues name (with its tag), every port in tests/ported/ is mapped,
and the document is what build_doc.py renders from the map. Parses the test files with ast."""

from __future__ import annotations

import ast
import re
from functools import cache

import pytest

from .build_doc import DOC, REPO, render
from .ported_map import MAP
from shared_data import REFERENCE

CATALOGUE = REFERENCE / "spec-validation-and-tests.md"
SEEDS = "spec-core-pipeline §17"


@cache
def defined_tests(path: str) -> frozenset[str]:
    """'test_x' and 'TestClass::test_y' for every test defined at the top of a test file."""
    tree = ast.parse((REPO / path).read_text(encoding="utf-8"))
    names = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name.startswith("test"):
            names.add(node.name)
        elif isinstance(node, ast.ClassDef) and node.name.startswith("Test"):
            names.update(f"{node.name}::{f.name}" for f in node.body
                         if isinstance(f, ast.FunctionDef) and f.name.startswith("test"))
    return frozenset(names)


def missing_node_ids(mapping) -> list[str]:
    missing = []
    for ref, entries in mapping.items():
        for name, (_tag, nodes, _note) in entries.items():
            for node in nodes:
                path, _, test = node.partition("::")
                if not (REPO / path).is_file() or test not in defined_tests(path):
                    missing.append(f"{ref}.{name}: {node}")
    return missing


def test_every_mapped_node_id_exists():
    assert missing_node_ids(MAP) == []


def test_a_renamed_test_is_caught():
    """The check above is not vacuous: a node id that names no test is reported."""
    gone = {"X": {"y": ("P", ["tests/core/test_slip.py::test_that_does_not_exist"], "")}}
    assert missing_node_ids(gone) == ["X.y: tests/core/test_slip.py::test_that_does_not_exist"]


def test_every_entry_is_ported_or_says_why_not():
    for ref, entries in MAP.items():
        for name, (tag, nodes, note) in entries.items():
            assert nodes or note.startswith("not ported: "), f"{ref}.{name}: no node id and no reason"
            assert tag in {"P", "P~", "J", "seed"}, f"{ref}.{name}: unknown tag {tag!r}"


def catalogue() -> dict[str, dict[str, str]]:
    """Reference file -> test name -> tag, from section 5 of the catalogue."""
    text = CATALOGUE.read_text(encoding="utf-8").split("## 5. Test catalogue")[1].split("\n## 6.")[0]
    out: dict[str, dict[str, str]] = {}
    current = None
    for line in text.splitlines():
        if m := re.match(r"### 5\.\d+ (\w+) \((\d+)\)", line):
            current = out.setdefault(m.group(1), {})
        elif (m := re.match(r"- \[(P~?|J)\] (\w+):", line)) and current is not None:
            current[m.group(2)] = m.group(1)
    return out


@pytest.mark.skipif(not CATALOGUE.is_file(), reason=f"the reference catalogue is not at {CATALOGUE}")
def test_the_map_covers_every_entry_of_the_named_reference_files_with_its_tag():
    cat = catalogue()
    for ref, entries in MAP.items():
        if ref == SEEDS:
            assert list(entries) == [f"seed {i}" for i in range(1, 11)]
            continue
        assert ref in cat, f"{ref}: not a file of the catalogue"
        assert {n: e[0] for n, e in entries.items()} == cat[ref], f"{ref}: map and catalogue differ"


def test_every_port_in_tests_ported_is_mapped():
    mapped = {node for entries in MAP.values() for _t, nodes, _n in entries.values() for node in nodes}
    for path in sorted((REPO / "tests" / "ported").glob("test_*.py")):
        rel = path.relative_to(REPO).as_posix()
        for test in defined_tests(rel):
            assert f"{rel}::{test}" in mapped, f"{rel}::{test} ports nothing in the map"


def test_the_document_is_what_the_map_renders():
    assert DOC.read_text(encoding="utf-8") == render(), "run: python tests/reference_map/build_doc.py"


def test_every_deviation_test_named_in_the_compatibility_notes_exists():
    """docs/compatibility.md names, in brackets, the test that guards each deviation."""
    text = (REPO / "docs" / "compatibility.md").read_text(encoding="utf-8")
    named = set(re.findall(r"::(test_\w+)", text))
    assert named, "docs/compatibility.md names no test"
    defined = set()
    for path in (REPO / "tests").rglob("test_*.py"):
        defined |= defined_tests(path.relative_to(REPO).as_posix())
    assert sorted(named - defined) == []
