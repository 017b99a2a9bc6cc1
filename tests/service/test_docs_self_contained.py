"""The docs a student reads point only at things in this repository: CONTRACT.md is not in it,
so a pointer to it (or to one of its sections) is a dead end."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
#: Docs that still point at CONTRACT.md, and why they are not fixed here; remove an entry once
#: its file is fixed.
PENDING = {
    "docs/configuration.md": "being rewritten by another change",
    "docs/reference-tests.md": "generated from tests/reference_map/ported_map.py",
}


def test_no_doc_points_at_contract_md():
    docs = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
    pointers = [
        f"{path.relative_to(REPO)}:{number}: {line.strip()}"
        for path in docs if str(path.relative_to(REPO)) not in PENDING
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if re.search(r"\bCONTRACT\b|\bthe contract\b", line, re.IGNORECASE)
    ]
    assert not pointers, "docs point at CONTRACT.md, which is not in the repository:\n" + "\n".join(pointers)
