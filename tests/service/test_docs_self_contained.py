"""The docs a student reads point only at things in this repository: CONTRACT.md is not in it,
so a pointer to it (or to one of its sections) is a dead end."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

def test_no_doc_points_at_contract_md():
    docs = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
    pointers = [
        f"{path.relative_to(REPO)}:{number}: {line.strip()}"
        for path in docs
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if re.search(r"\bCONTRACT\b|\bthe contract\b", line, re.IGNORECASE)
    ]
    assert not pointers, "docs point at CONTRACT.md, which is not in the repository:\n" + "\n".join(pointers)
