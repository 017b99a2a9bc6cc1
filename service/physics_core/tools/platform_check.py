"""What this machine lacks for Physics Core: the system libraries the wheels load, and glibc.

The wheels carry their own code but not the runtimes a slim or minimal Linux image leaves out:
the atomics runtime (robotpy's aarch64 ``ntcore`` links it; without it nothing that speaks NT
starts), the OpenMP runtime (pinocchio's wheels link it) and, on x86_64, the quad-precision
maths runtime (the Boost pinocchio bundles loads it); without either of the last two the mass
tree and planning cannot load. The check is the one the dynamic loader makes: ``dlopen`` of the soname.
It imports nothing but the standard library, so it runs on the machine that cannot start ntcore.
"""

from __future__ import annotations

import ctypes
import os
import platform
import re
from dataclasses import dataclass

__all__ = [
    "MIN_GLIBC_AARCH64",
    "SYSTEM_LIBRARIES",
    "SystemLibrary",
    "explain_import_failure",
    "glibc_problem",
    "glibc_version",
    "missing_libraries",
    "platform_problems",
]


@dataclass(frozen=True, slots=True)
class SystemLibrary:
    """A shared library a wheel loads from the system, and the Debian/Ubuntu package holding it."""

    soname: str
    apt_package: str
    needed_by: str
    #: the ``platform.machine()`` values whose wheels link it; empty: every machine
    machines: tuple[str, ...] = ()

    @property
    def fix(self) -> str:
        return f"sudo apt install {self.apt_package}"


SYSTEM_LIBRARIES: tuple[SystemLibrary, ...] = (
    SystemLibrary("libatomic.so.1", "libatomic1", "pyntcore on aarch64: NetworkTables, so the daemon, sim and demo",
                  ("aarch64", "arm64")),
    SystemLibrary("libgomp.so.1", "libgomp1", "pinocchio: the mass tree and planning"),
    SystemLibrary("libquadmath.so.0", "libquadmath0",
                  "the Boost pinocchio bundles on x86_64: the mass tree and planning", ("x86_64", "amd64")),
)

#: The oldest glibc robotpy's aarch64 wheels (pyntcore, wpimath, wpiutil) install on.
MIN_GLIBC_AARCH64 = (2, 35)

#: A Python module a part imports -> the pip distribution that provides it.
_PIP_DISTRIBUTIONS = {
    "pinocchio": "pin",
    "ntcore": "pyntcore",
    "wpimath": "robotpy-wpimath",
    "wpiutil": "robotpy-wpiutil",
    "numpy": "numpy",
    "structlog": "structlog",
}

_SONAME = re.compile(r"(lib[\w.+-]*\.so(?:\.\d+)*): cannot open shared object file")


def missing_libraries(machine: str | None = None) -> list[SystemLibrary]:
    """The system libraries this machine's wheels need that the loader cannot find, in
    ``SYSTEM_LIBRARIES`` order."""
    machine = machine or platform.machine()
    missing = []
    for library in SYSTEM_LIBRARIES:
        if library.machines and machine not in library.machines:
            continue
        try:
            ctypes.CDLL(library.soname)
        except OSError:
            missing.append(library)
    return missing


def glibc_version() -> tuple[int, int] | None:
    """This machine's glibc as (major, minor), or None on a libc that is not glibc (musl)."""
    try:
        text = os.confstr("CS_GNU_LIBC_VERSION") or ""
    except (ValueError, OSError):
        text = ""
    match = re.match(r"glibc (\d+)\.(\d+)", text)
    return (int(match.group(1)), int(match.group(2))) if match else None


def glibc_problem(machine: str, found: tuple[int, int] | None) -> str | None:
    """One line when a machine (``platform.machine()``) with this glibc (None: not glibc) cannot
    take the aarch64 wheels, else None."""
    if machine not in ("aarch64", "arm64"):
        return None
    need = ".".join(map(str, MIN_GLIBC_AARCH64))
    if found is None:
        return (f"platform: no glibc found (musl?); the aarch64 wheels need glibc >= {need}: "
                "use Debian 12, Ubuntu 22.04 or newer (docs/install-coprocessor.md)")
    if found < MIN_GLIBC_AARCH64:
        have = ".".join(map(str, found))
        return (f"platform: glibc {have} is older than the {need} the aarch64 wheels need: "
                "move to Debian 12, Ubuntu 22.04 or newer (docs/install-coprocessor.md)")
    return None


def platform_problems() -> list[str]:
    """Every platform problem, one line each with its fix; empty when the machine is ready."""
    lines = [
        f"platform: {lib.soname} missing (needed by {lib.needed_by}): {lib.fix}" for lib in missing_libraries()
    ]
    glibc = glibc_problem(platform.machine(), glibc_version())
    if glibc is not None:
        lines.append(glibc)
    return lines


def explain_import_failure(error: BaseException) -> tuple[str, str]:
    """(short reason, fix) for a module that failed to import: a missing system library names its
    apt package, a missing Python module its pip distribution."""
    text = str(error)
    soname = _SONAME.search(text)
    if soname is not None:
        name = soname.group(1)
        known = next((lib for lib in SYSTEM_LIBRARIES if lib.soname == name), None)
        fix = known.fix if known else f"install the system package that provides {name} (apt-file search {name})"
        return f"{name} missing", fix
    if isinstance(error, ModuleNotFoundError) and error.name:
        top = error.name.split(".")[0]
        if top == "physics_core":
            return f"no module {error.name}", "reinstall Physics Core (pip install --force-reinstall physics-core)"
        dist = _PIP_DISTRIBUTIONS.get(top, top)
        return f"no module {top}", f"pip install {dist} into Physics Core's venv"
    first_line = text.splitlines()[0] if text else type(error).__name__
    return first_line[:80], "reinstall Physics Core in a fresh venv (docs/install-coprocessor.md)"
