"""The pure packages stay pure: nothing in ``core/``, ``models/``, ``identification/``,
``diagnostics/``, ``planning/`` or ``mismatch/`` imports NetworkTables, WPILib, an adapter or a
tool, reads a clock or touches a file. Read from the source (every import, at any depth, and
every call of ``open``), so a lazy import inside a function counts too."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "service" / "physics_core"
PURE = ("core", "models", "identification", "diagnostics", "planning", "mismatch", "trend")
#: top-level modules a pure module may not import: the robot libraries, and clocks and files
BANNED_MODULES = {"ntcore", "wpimath", "wpiutil", "wpilib", "structlog", "time", "datetime", "os",
                  "pathlib", "io", "shutil", "tempfile", "glob", "socket"}
BANNED_PACKAGES = ("physics_core.adapters", "physics_core.tools")
#: none: the mismatch report writer lives in adapters/reports/mismatch_report.py
EXEMPT: set[str] = set()


def pure_modules() -> list[Path]:
    return sorted(p for d in PURE for p in (PACKAGE / d).rglob("*.py")
                  if p.relative_to(PACKAGE).as_posix() not in EXEMPT)


def offences(path: Path) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names = [node.module or ""]
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "open":
            found.append(f"line {node.lineno}: open()")
            continue
        else:
            continue
        for name in names:
            if name.split(".")[0] in BANNED_MODULES or name.startswith(BANNED_PACKAGES):
                found.append(f"line {node.lineno}: import {name}")
    return found


@pytest.mark.parametrize("path", pure_modules(), ids=lambda p: p.relative_to(PACKAGE).as_posix())
def test_a_pure_module_imports_no_adapter_robot_library_clock_or_file(path):
    assert offences(path) == []


def test_the_check_sees_what_it_bans(tmp_path):
    """A control: a module doing each banned thing is caught."""
    bad = tmp_path / "bad.py"
    bad.write_text("import ntcore\nfrom physics_core.adapters import structs\n"
                   "def f():\n    import time\n    return open('x')\n")
    assert [o.split(": ")[1] for o in offences(bad)] == [
        "import ntcore", "import physics_core.adapters", "import time", "open()"]


IMPORT_ALL = """
import importlib, sys
for name in sys.argv[1:]:
    importlib.import_module(name)
print(",".join(sorted(m for m in sys.modules if m.split(".")[0] in ("ntcore", "wpimath", "wpiutil", "structlog")
                      or m.startswith(("physics_core.adapters", "physics_core.tools")))))
"""


def test_importing_every_pure_module_loads_no_adapter_even_through_config():
    """What they import in turn counts too (``config.py`` once reached an adapter for them)."""
    import subprocess
    import sys

    names = ["physics_core." + p.relative_to(PACKAGE).with_suffix("").as_posix().replace("/", ".")
             for p in pure_modules()]
    names = [n.removesuffix(".__init__") for n in names]
    out = subprocess.run([sys.executable, "-c", IMPORT_ALL, *names], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
