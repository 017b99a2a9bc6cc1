"""Seeded synthetic mechanism recordings with known gains, in SysId JSON, CSV or .wpilog form."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

DT_S = 0.005


def simulate(
    volts: np.ndarray,
    ks: float,
    kv: float,
    ka: float,
    kg: float = 0.0,
    kind: str = "simple",
    angle0_rad: float = 0.0,
    dt_s: float = DT_S,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact-step simulation of V = kS sgn(v) + kV v + kA a + gravity; returns (position, velocity)."""
    n = volts.size
    v = np.zeros(n)
    x = np.zeros(n)
    x[0] = angle0_rad
    for k in range(n - 1):
        gravity = kg if kind == "elevator" else (kg * math.cos(x[k]) if kind == "arm" else 0.0)
        drive = volts[k] - gravity
        if v[k] == 0.0 and abs(drive) <= ks:
            v[k + 1] = 0.0
        else:
            direction = math.copysign(1.0, v[k]) if v[k] != 0.0 else math.copysign(1.0, drive)
            target = (drive - ks * direction) / kv
            nxt = target + (v[k] - target) * math.exp(-kv * dt_s / ka)
            if v[k] != 0.0 and nxt * v[k] < 0.0 and abs(drive) <= ks:
                nxt = 0.0
            v[k + 1] = nxt
        x[k + 1] = x[k] + 0.5 * (v[k] + v[k + 1]) * dt_s
    return x, v


def sysid_tests(
    ks: float, kv: float, ka: float, kg: float = 0.0, kind: str = "simple",
    ramp_v_per_s: float = 0.5, step_v: float = 6.0, seconds: tuple[float, float] = (10.0, 2.0),
    noise: float = 0.0, seed: int = 0, include_steps: bool = True,
) -> dict[str, np.ndarray]:
    """The four SysId tests as arrays of rows [t, V, position, velocity]."""
    rng = np.random.default_rng(seed)
    out = {}
    t0 = 0.0
    tests = [("slow-forward", 1), ("slow-backward", -1)]
    if include_steps:
        tests += [("fast-forward", 1), ("fast-backward", -1)]
    for name, direction in tests:
        slow = name.startswith("slow")
        n = int((seconds[0] if slow else seconds[1]) / DT_S)
        t = t0 + DT_S * np.arange(n)
        volts = direction * (ramp_v_per_s * (t - t0) if slow else np.full(n, step_v))
        start = 0.3 if kind == "arm" and direction < 0 else (-0.3 if kind == "arm" else 0.0)
        x, v = simulate(volts, ks, kv, ka, kg, kind, angle0_rad=start)
        v_meas = v + noise * rng.standard_normal(n)
        out[name] = np.column_stack([t, volts, x, v_meas])
        t0 = t[-1] + 5.0
    return out


def write_sysid_json(path: Path, tests: dict[str, np.ndarray], test: str = "Simple", units: str = "Radians") -> Path:
    doc = {k: v.tolist() for k, v in tests.items()}
    doc.update({"sysid": True, "test": test, "units": units, "unitsPerRotation": 1.0})
    path.write_text(json.dumps(doc))
    return path


def write_csv(path: Path, rows: np.ndarray) -> Path:
    lines = ["time,voltage,position,velocity"] + [",".join(f"{v:.9g}" for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_wpilog(path: Path, name: str, rows: np.ndarray) -> Path:
    import wpiutil
    from wpiutil.log import DoubleLogEntry

    writer = wpiutil.DataLogWriter(str(path))
    entries = [DoubleLogEntry(writer, f"NT:/Catalyst/{name}/{s}") for s in ("Voltage", "Position", "Velocity")]
    for t, volts, pos, vel in rows:
        stamp = int(round(t * 1e6))
        for entry, value in zip(entries, (volts, pos, vel)):
            entry.append(float(value), stamp)
    writer.flush()
    writer.stop()
    return path
