"""The simulator, injector, validator and replay stay pure: no NetworkTables, no adapters."""

from __future__ import annotations

import subprocess
import sys


def test_simulation_modules_import_without_ntcore_or_adapters():
    code = (
        "import sys\n"
        "import physics_core.simulation.robot, physics_core.simulation.injector\n"
        "import physics_core.simulation.validator, physics_core.simulation.replay\n"
        "bad = sorted(m for m in sys.modules if m == 'ntcore' or m.startswith('physics_core.adapters')"
        " or m.startswith('physics_core.tools'))\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
