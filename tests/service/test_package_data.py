"""pyproject.toml's package-data: each pattern names files that exist, and every file in the
package that is not Python is named, so ``pip install`` ships exactly what the package holds."""

from __future__ import annotations

import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PACKAGE = REPO / "service" / "physics_core"


def _patterns() -> list[str]:
    doc = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    return doc["tool"]["setuptools"]["package-data"]["physics_core"]


def test_every_package_data_pattern_matches_a_file():
    empty = [pattern for pattern in _patterns() if not any(PACKAGE.glob(pattern))]
    assert not empty, f"package-data patterns that match nothing under {PACKAGE}: {empty}"


def test_every_non_python_file_in_the_package_is_in_package_data():
    shipped = {path for pattern in _patterns() for path in PACKAGE.glob(pattern)}
    data = {p for p in PACKAGE.rglob("*") if p.is_file() and p.suffix not in (".py", ".pyc")}
    left_out = sorted(str(p.relative_to(PACKAGE)) for p in data - shipped)
    assert not left_out, f"files in the package that a wheel would leave out: {left_out}"
