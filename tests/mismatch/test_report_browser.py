"""The report a student opens: ``report.html`` rendered by headless Chromium, every image loaded.

``tests/browser.py`` adds a load probe to a copy of the page and reads the count back from
Chromium's ``--dump-dom`` (shared with the trend report's test). Skipped, with the reason, only where
no Chromium is installed (``.ci/run`` installs Debian's ``chromium`` when it runs as root).
"""

from __future__ import annotations

import pytest
from browser import CHROMIUM, render

from physics_core.adapters.reports.mismatch_report import write_report
from physics_core.mismatch.analysis import analyse
from physics_core.mismatch.baseline import identify_baseline

from ._cases import cases

pytest.importorskip("matplotlib")

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium on this machine (apt-get install chromium)")


def test_report_renders_in_chromium_with_every_image_loaded(tmp_path):
    case = cases.build_cases(names=("elevator_friction_noise",))[0]
    result = analyse(case.real, identify_baseline(case.sim))
    assert result.findings, result.verdict
    files = write_report(result, tmp_path / "report")
    dom, loaded, total = render(tmp_path / "report" / "report.html", tmp_path)
    assert "Simulation versus reality" in dom and 'id="verdict"' in dom
    pngs = [name for name in files if name.endswith(".png")]
    assert total == len(pngs) >= 3  # velocity, residual and one signature per finding
    assert loaded == total
