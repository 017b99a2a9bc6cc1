"""``trend --report``: report.html opened in headless Chromium, one plot per mechanism, every image loaded."""

from __future__ import annotations

import pytest
from browser import CHROMIUM, render

from physics_core.tools.cli import main

from ._event import trend_event

pytest.importorskip("matplotlib")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium on this machine (apt-get install chromium)")


def test_report_renders_in_chromium_with_a_plot_per_mechanism(tmp_path, capsys):
    plan = trend_event.plan_event(8, seed=3)
    trend_event.write_event(tmp_path / "event", plan, 20.0, seed=3, formats=("daemon",))
    assert main(["trend", str(tmp_path / "event" / "daemon"), "--report", str(tmp_path / "report")]) == 0
    out = capsys.readouterr().out
    assert "report:" in out
    dom, loaded, total = render(tmp_path / "report" / "report.html", tmp_path)
    assert "What changed across 8 recordings" in dom and 'id="summary"' in dom
    mechanisms = {"Elevator", "Flywheel", "Battery", "Drivetrain"}
    pngs = sorted(p.name for p in (tmp_path / "report").glob("*.png"))
    assert pngs == sorted(f"trend_{m}.png" for m in mechanisms)
    assert total == len(pngs) and loaded == total
