"""Open a report page in headless Chromium and count the images that loaded (shared by the report tests).

A script added to a copy of the page marks ``<body data-images-loaded="N/M">`` once the window has
loaded (N images with a natural width above zero, of M); Chromium's ``--dump-dom`` prints the DOM
after that. ``CHROMIUM`` is ``None`` where none is installed (``.ci/run`` installs Debian's).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

CHROMIUM = next((p for p in (shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")) if p), None)

_PROBE = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  document.body.setAttribute('data-images-loaded', ok + '/' + imgs.length);
});
</script></body>"""


def render(page: Path, scratch: Path) -> tuple[str, int, int]:
    """(the DOM after load, images loaded, images on the page) of ``page`` in headless Chromium."""
    assert CHROMIUM is not None, "no chromium on this machine"
    probe = page.with_name("probe.html")
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", _PROBE), encoding="utf-8")
    done = subprocess.run(
        [
            CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--no-first-run", f"--user-data-dir={scratch / 'chromium-profile'}",
            "--virtual-time-budget=5000", "--dump-dom", probe.as_uri(),
        ],
        capture_output=True, text=True, timeout=120,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    found = re.search(r'data-images-loaded="(\d+)/(\d+)"', done.stdout)
    assert found, done.stdout[-2000:]
    return done.stdout, int(found.group(1)), int(found.group(2))
