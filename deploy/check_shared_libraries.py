"""Fail when a shared object an installed wheel carries needs a system library that is not there.

The Dockerfile runs it after ``pip install``: Pinocchio's wheels link ``libgomp.so.1`` and
robotpy's aarch64 ones ``libatomic.so.1``, which slim and minimal Debian roots leave out, and
without them the mass tree, planning or ``ntcore`` fail only when first imported. ``ldd`` lists
what the dynamic loader cannot find; one line per missing library, then exit 1. A library that
another installed wheel ships (robotpy's ``libwpiutil.so``, loaded by its package before the
extension that needs it) is found: ``ldd`` searches every directory that holds one.

    python deploy/check_shared_libraries.py [SITE_PACKAGES ...]
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import sysconfig
from pathlib import Path

_SHARED_OBJECT = re.compile(r"\.so(\.\d+)*$")
_NOT_FOUND = re.compile(r"^\s*(\S+)\s+=>\s+not found\s*$")


def shared_objects(roots: list[Path]) -> list[Path]:
    """Every regular file under ``roots`` named like a shared object (``x.so``, ``x.so.1.2``)."""
    found: set[Path] = set()
    for root in roots:
        for directory, _, names in os.walk(root):
            for name in names:
                path = Path(directory, name)
                if _SHARED_OBJECT.search(name) and path.is_file() and not path.is_symlink():
                    found.add(path)
    return sorted(found)


def missing_libraries(path: Path, wheel_library_dirs: list[Path]) -> list[str]:
    """The sonames ``ldd`` reports as ``not found`` for one shared object."""
    env = dict(os.environ, LD_LIBRARY_PATH=os.pathsep.join(map(str, wheel_library_dirs)))
    result = subprocess.run(["ldd", str(path)], capture_output=True, text=True, check=False, env=env)
    return [m.group(1) for line in result.stdout.splitlines() if (m := _NOT_FOUND.match(line))]


def main(argv: list[str]) -> int:
    roots = [Path(a) for a in argv] or sorted({Path(sysconfig.get_path("purelib")), Path(sysconfig.get_path("platlib"))})
    objects = shared_objects(roots)
    wheel_library_dirs = sorted({path.parent for path in objects})
    needed_by: dict[str, list[Path]] = {}
    for path in objects:
        for soname in missing_libraries(path, wheel_library_dirs):
            needed_by.setdefault(soname, []).append(path)
    for soname, users in sorted(needed_by.items()):
        print(
            f"{soname}: not found, needed by {users[0]}"
            + (f" and {len(users) - 1} more" if len(users) > 1 else "")
            + "; install the Debian package that ships it (apt-file search " + soname + ")",
            file=sys.stderr,
        )
    if needed_by:
        return 1
    print(f"shared libraries: all found for {len(objects)} shared objects under {', '.join(map(str, roots))}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
