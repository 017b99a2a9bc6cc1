"""The identifiers on the daemon's loop, without NT: the extension fed frame by frame through the
same FrameContext the daemon builds, with a real PhysicsCore."""

from __future__ import annotations

import math

import numpy as np
import pytest

from physics_core.config import parse_config
from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, PhysicsSample, Pose2, Vector2
from physics_core.extensions import FrameContext
from physics_core.identification.extension import IdentificationExtension, extensions_from_config

LOOP_S = 0.02


def config(identifiers, battery=True):
    inputs = {} if battery else {"battery_voltage": "", "total_current": ""}
    return parse_config(
        {"robot": {"mass_kg": 50.0}, "identifier": identifiers, "inputs": inputs}, "ident-test.toml"
    )


def flywheel_volts(t_s: np.ndarray) -> np.ndarray:
    return 6.0 * np.sin(0.7 * t_s) + 2.0 * np.sin(2.3 * t_s)


def simulate(volts_of_t, seconds: float, ks=0.25, kv=1.0, ka=0.2, v0=0.0, kg=0.0):
    """1 ms exact steps of V = kS sgn(v) + kV v + kA a + kG; returns the 20 ms frames (t, V, v)."""
    sub = 20
    dt = LOOP_S / sub
    frames = []
    v = v0
    t = 0.0
    for k in range(int(seconds / LOOP_S)):
        volts = float(volts_of_t(np.array([t]))[0])
        frames.append((t, volts, v))
        for _ in range(sub):
            drive = volts - kg
            if v == 0.0 and abs(drive) <= ks:
                continue
            direction = math.copysign(1.0, v) if v != 0.0 else math.copysign(1.0, drive)
            target = (drive - ks * direction) / kv
            v = target + (v - target) * math.exp(-kv * dt / ka)
        t += dt * sub
    return frames


def run_frames(extension, frames, name="Flywheel", battery=None):
    core = PhysicsCore(parse_config({"robot": {"mass_kg": 50.0}}).robot_model())
    published = []
    for i, (t, volts, velocity) in enumerate(frames):
        sample = PhysicsSample(t + 1.0, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(0.0, 0.0, 0.0), None, Vector2(0.0, 0.0), 0.0)
        state = core.update(sample)
        inputs = {f"{name} voltage": volts, f"{name} velocity": velocity, "battery_voltage": None, "total_current": None}
        if battery is not None:
            inputs["battery_voltage"], inputs["total_current"] = battery(i)
        frame = FrameContext(sample, state, core.analyze(), inputs, core)
        published.append({v.suffix: v.value for v in extension.step(frame)})
    return published


def test_a_varied_drive_gets_a_recommendation_near_the_true_gains():
    ext = extensions_from_config(config([{"name": "Flywheel"}], battery=False))[0]
    assert [t.key for t in ext.input_topics()] == ["Flywheel voltage", "Flywheel velocity"]
    assert [t.topic for t in ext.input_topics()] == ["/Catalyst/Flywheel/Voltage", "/Catalyst/Flywheel/Velocity"]
    out = run_frames(ext, simulate(flywheel_volts, 30.0))
    first = next(i for i, o in enumerate(out) if o["Identify/Flywheel/PinnedDown"])
    assert first < len(out) // 2
    last = out[-1]
    assert last["Identify/Flywheel/kV"] == pytest.approx(1.0, rel=0.05)
    assert last["Identify/Flywheel/kA"] == pytest.approx(0.2, rel=0.15)
    assert last["Identify/Flywheel/kS"] == pytest.approx(0.25, abs=0.08)
    assert last["Identify/Flywheel/Describe"].startswith("Flywheel measured gains after")
    assert "Identify/Flywheel/kG" not in last
    assert isinstance(last["Identify/Flywheel/Samples"], int) and last["Identify/Flywheel/Samples"] > 1000


def test_a_mechanism_at_one_constant_speed_never_gets_one():
    ext = IdentificationExtension.from_config(config([{"name": "Flywheel"}], battery=False))
    rng = np.random.default_rng(8)
    frames = [(t, volts + 0.02 * rng.standard_normal(), v + 0.01 * rng.standard_normal())
              for t, volts, v in simulate(lambda t: np.full_like(t, 6.25), 60.0, v0=6.0)]
    out = run_frames(ext, frames)
    assert out[-1]["Identify/Flywheel/Samples"] > 2900  # every noisy frame was fed
    assert not any(o["Identify/Flywheel/PinnedDown"] for o in out)
    assert "not pinned down" in out[-1]["Identify/Flywheel/Describe"]


def test_an_elevator_identifier_publishes_kg():
    ext = IdentificationExtension.from_config(config([{"name": "Elevator", "kind": "elevator"}], battery=False))
    out = run_frames(ext, simulate(flywheel_volts, 30.0, kg=0.6), name="Elevator")
    assert out[-1]["Identify/Elevator/kG"] == pytest.approx(0.6, abs=0.1)
    assert out[-1]["Identify/Elevator/PinnedDown"]


def test_the_battery_is_identified_from_varying_load_and_never_from_a_steady_one():
    ext = IdentificationExtension.from_config(config([]))
    varying = run_frames(ext, [(0.02 * i, 0.0, 0.0) for i in range(800)], battery=lambda i: (12.8 - 0.0185 * (30 + 25 * math.sin(0.08 * i)), 30 + 25 * math.sin(0.08 * i)))
    assert varying[-1]["Identify/Battery/PinnedDown"]
    assert varying[-1]["Identify/Battery/ResistanceOhms"] == pytest.approx(0.0185, abs=1e-4)
    ext = IdentificationExtension.from_config(config([]))
    steady = run_frames(ext, [(0.02 * i, 0.0, 0.0) for i in range(2000)], battery=lambda i: (12.3 + 0.001 * (i % 2), 25.0))
    assert not any(o["Identify/Battery/PinnedDown"] for o in steady)
    assert steady[-1]["Identify/Battery/Samples"] == 2000


def test_gaps_and_bad_values_never_reach_the_fit():
    ext = IdentificationExtension.from_config(config([{"name": "Flywheel"}], battery=False))
    frames = simulate(flywheel_volts, 4.0)
    spoiled = [(t, math.nan if i % 7 == 0 else volts, v) for i, (t, volts, v) in enumerate(frames)]
    out = run_frames(ext, spoiled)
    assert all(math.isfinite(out[-1][f"Identify/Flywheel/{k}"]) for k in ("kS", "kV", "kA"))


def test_no_identifiers_and_no_power_inputs_means_no_extension():
    assert extensions_from_config(config([], battery=False)) == []


@pytest.mark.parametrize("form, fed", [("voltage", 0), ("sysid", 25)])
def test_a_held_value_is_not_fed_for_long(form, fed):
    ext = IdentificationExtension.from_config(config([{"name": "Flywheel", "form": form}], battery=False))
    frames = simulate(flywheel_volts, 2.0)
    # The publisher stops mid-run: its last value is held for 200 frames (4 s). The voltage form
    # feeds none of them; SysId's form feeds 0.5 s of them (a slow sensor repeats) and then stops.
    held = frames + [(frames[-1][0] + 0.02 * (k + 1), frames[-1][1], frames[-1][2]) for k in range(200)]
    out = run_frames(ext, held)
    assert out[-1]["Identify/Flywheel/Samples"] - out[len(frames) - 1]["Identify/Flywheel/Samples"] == fed


def test_the_sysid_form_is_chosen_by_config_and_recovers_ka_through_velocity_noise():
    rng = np.random.default_rng(21)
    frames = [(t, volts, v + 0.1 * rng.standard_normal()) for t, volts, v in simulate(flywheel_volts, 40.0)]
    results = {}
    for form in ("voltage", "sysid"):
        ext = IdentificationExtension.from_config(config([{"name": "Flywheel", "form": form}], battery=False))
        results[form] = run_frames(ext, frames)[-1]
    sysid, reference = results["sysid"], results["voltage"]
    # 0.177: SysId's fit has the noisy v[k] as a regressor too, and reads kA 12% low at this
    # noise (0.1 rad/s on 50 Hz frames); docs/identification.md gives the figures.
    assert sysid["Identify/Flywheel/kA"] == pytest.approx(0.2, rel=0.15)
    assert sysid["Identify/Flywheel/kV"] == pytest.approx(1.0, rel=0.05)
    # The reference's form takes the noisy acceleration as a regressor: it calls itself pinned
    # down on a kA 40% low. That is why the daemon's default form is "sysid".
    assert reference["Identify/Flywheel/PinnedDown"] and reference["Identify/Flywheel/kA"] < 0.7 * 0.2
    default = IdentificationExtension.from_config(config([{"name": "Flywheel"}], battery=False))
    assert type(default.channels[0].identifier).__name__ == "SysIdIdentifier"


def test_the_daemons_identifier_fed_a_real_recording_frame_by_frame_gives_identifys_gains():
    from physics_core.adapters.recordings.mechanism_log import load_mechanism_recordings
    from physics_core.identification.offline import fit_feedforward

    from shared_data import REAL_DATA

    # The shooter (5 ms rows, a velocity that changes every sixth row); a frame with no velocity
    # between tests is a gap, as on the robot. Same pairs, same OLS: the gains to 1e-6.
    rec = load_mechanism_recordings(REAL_DATA / "stma7028-2022-shooter-sysid.json")[0]
    frames = []
    for _, start, stop in rec.segments:
        rows = zip(rec.time_s[start:stop].tolist(), rec.voltage_v[start:stop].tolist(), rec.velocity[start:stop].tolist())
        frames += list(rows)
        frames.append((float(rec.time_s[stop - 1]) + 1.0, None, None))
    ext = IdentificationExtension.from_config(
        config([{"name": "Shooter", "velocity_deadband": 0.08}], battery=False)
    )
    last = run_frames(ext, frames, name="Shooter")[-1]
    batch = fit_feedforward([rec], motion_floor=0.08)
    for k in ("kS", "kV", "kA"):
        assert last[f"Identify/Shooter/{k}"] == pytest.approx(batch.gains[k], rel=1e-6), k
    assert last["Identify/Shooter/Samples"] == batch.sample_count and last["Identify/Shooter/PinnedDown"]
