"""Try, as the service's user, what each hardening line of systemd/physics-core.service forbids,
for deploy/check.sh. Run once with the unit's hardening lines (a transient unit) and once without
(the control, same user): a setting is in force where the hardened run is refused what the
control was allowed; where both are refused, this machine cannot tell.

    python hardening_probe.py WRITABLE_DIR OUTSIDE_DIR MARKER_TMP_FILE MARKER_DEVICE

Prints one JSON object: {probe: "allowed" | "refused: <why>"}.
"""

from __future__ import annotations

import ctypes
import json
import os
import socket
import sys
from pathlib import Path

_LIBC = ctypes.CDLL(None, use_errno=True)
_CLONE_NEWUSER = 0x10000000
_PER_LINUX32 = 0x0008


def _errno_call(result: int) -> str:
    if result == -1:
        return f"refused: {os.strerror(ctypes.get_errno())}"
    return "allowed"


def _try(action) -> str:
    try:
        outcome = action()
    except OSError as error:
        return f"refused: {error.strerror or error}"
    return "refused: not there" if outcome is False else "allowed"


def _status_field(name: str) -> str:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(name + ":"):
            return line.split(":", 1)[1].strip()
    return "?"


def probes(writable: Path, outside: Path, marker_tmp: Path, marker_device: Path) -> dict[str, str]:
    """Each probe's outcome, keyed by the probe's name (check.sh maps names to unit settings)."""
    results: dict[str, str] = {}
    results["write outside ReadWritePaths"] = _try(lambda: (outside / "probe").write_text("x") and None)
    results["write in ReadWritePaths"] = _try(lambda: (writable / "probe").write_text("x") and None)
    results["list /home"] = _try(lambda: os.listdir("/home") and None)
    results["see the host's /tmp"] = _try(lambda: marker_tmp.exists())
    results["see a host device node"] = _try(lambda: marker_device.exists())
    results["see PID 1 in /proc"] = _try(lambda: Path("/proc/1").exists())
    results["unshare a user namespace"] = _errno_call(_LIBC.unshare(_CLONE_NEWUSER))
    results["open an AF_NETLINK socket"] = _try(lambda: socket.socket(socket.AF_NETLINK, socket.SOCK_RAW, 0).close())
    results["change personality"] = _errno_call(_LIBC.personality(_PER_LINUX32))
    _LIBC.personality(0)

    def setuid_bit() -> None:
        path = writable / "probe-suid"
        path.write_text("x")
        os.chmod(path, 0o4750)

    results["set the setuid bit"] = _try(setuid_bit)
    made = writable / "probe-umask"
    made.unlink(missing_ok=True)
    made.write_text("x")
    results["new file readable by others"] = "allowed" if made.stat().st_mode & 0o004 else "refused: umask"
    results["gain privileges (NoNewPrivs 0)"] = "allowed" if _status_field("NoNewPrivs") == "0" else "refused: NoNewPrivs 1"
    results["capability bounding set non-empty"] = (
        "allowed" if int(_status_field("CapBnd"), 16) != 0 else "refused: CapBnd 0"
    )
    results["seccomp filters"] = _status_field("Seccomp_filters")
    return results


def main(argv: list[str]) -> int:
    writable, outside, marker_tmp, marker_device = (Path(a) for a in argv)
    print(json.dumps(probes(writable, outside, marker_tmp, marker_device)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
