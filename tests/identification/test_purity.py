"""Identification, diagnostics and planning are pure: no NetworkTables, no structlog, no adapter."""

from __future__ import annotations

import subprocess
import sys

PURE_MODULES = [
    "physics_core.identification.rls",
    "physics_core.identification.feedforward",
    "physics_core.identification.battery",
    "physics_core.identification.offline",
    "physics_core.identification.extension",
    "physics_core.diagnostics.residual",
    "physics_core.diagnostics.fault_isolation",
    "physics_core.diagnostics.jam",
    "physics_core.planning.power",
    "physics_core.planning.capability",
    "physics_core.planning.constraints",
    "physics_core.planning.extension",
]


def test_the_pure_packages_import_no_nt_no_logging_and_no_adapter():
    code = (
        "import sys\n"
        + "".join(f"import {m}\n" for m in PURE_MODULES)
        + "bad = sorted(m for m in sys.modules if m in ('ntcore', 'structlog') or m.startswith('physics_core.adapters') or m.startswith('physics_core.tools'))\n"
        + "print(','.join(bad))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == ""
