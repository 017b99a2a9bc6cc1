"""The report a student opens: ``report.html`` rendered by headless Chromium, every image loaded.

A script added to a copy of the page marks ``<body data-images-loaded="N/M">`` once the window
has loaded (N images with a natural width above zero, of M); Chromium's ``--dump-dom`` prints the
DOM after that. Skipped, with the reason, only where no Chromium is installed (``.ci/run``
installs Debian's ``chromium`` when it runs as root).
"""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from physics_core.adapters.reports.mismatch_report import write_report
from physics_core.mismatch.analysis import analyse
from physics_core.mismatch.baseline import identify_baseline

from ._cases import cases

pytest.importorskip("matplotlib")

CHROMIUM = next((p for p in (shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")) if p), None)

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium on this machine (apt-get install chromium)")

_PROBE = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  document.body.setAttribute('data-images-loaded', ok + '/' + imgs.length);
});
</script></body>"""


def test_report_renders_in_chromium_with_every_image_loaded(tmp_path):
    case = cases.build_cases(names=("elevator_friction_noise",))[0]
    result = analyse(case.real, identify_baseline(case.sim))
    assert result.findings, result.verdict
    files = write_report(result, tmp_path / "report")
    page = (tmp_path / "report" / "report.html").read_text(encoding="utf-8")
    probe = tmp_path / "report" / "probe.html"
    probe.write_text(page.replace("</body>", _PROBE), encoding="utf-8")
    done = subprocess.run(
        [
            CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
            "--virtual-time-budget=5000", "--dump-dom", probe.as_uri(),
        ],
        capture_output=True, text=True, timeout=120,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    dom = done.stdout
    assert "Simulation versus reality" in dom and 'id="verdict"' in dom
    found = re.search(r'data-images-loaded="(\d+)/(\d+)"', dom)
    assert found, dom[-2000:]
    loaded, total = int(found.group(1)), int(found.group(2))
    pngs = [name for name in files if name.endswith(".png")]
    assert total == len(pngs) >= 3  # velocity, residual and one signature per finding
    assert loaded == total
