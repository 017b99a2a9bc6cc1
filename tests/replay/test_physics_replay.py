"""PhysicsReplay: counterfactual re-runs of the same samples (spec section 4)."""

from __future__ import annotations

import pytest

from physics_core.core.physics_core import PhysicsCore
from physics_core.core.types import ChassisSpeeds, ModuleState, PhysicsSample, Pose2, PoseObservation, Vector2
from physics_core.models.robot import RobotModel
from physics_core.simulation.injector import DisturbanceInjector
from physics_core.simulation.replay import PhysicsReplay, ReplayFrame, without

ROBOT = RobotModel(60.0, 0.8, 0.8, 0.0508, 0.25, 1.0)
MODULES = ((0.4, 0.4), (0.4, -0.4), (-0.4, 0.4), (-0.4, -0.4))


def samples(n=12, accel=Vector2(0.0, 0.0)):
    return [
        PhysicsSample(0.02 * i, Pose2(0.0, 0.0, 0.0), ChassisSpeeds(3.0, 0.0, 0.0),
                      tuple(ModuleState(3.0, 0.0) for _ in range(4)), accel, 0.0)
        for i in range(n)
    ]


def blind_core():
    return PhysicsCore(ROBOT, MODULES)


def fixed_core():
    core = PhysicsCore(ROBOT, MODULES)
    core.observe(PoseObservation(0.0, Pose2(0.0, 0.0, 0.0)))
    return core


def test_the_reference_summary_and_comparison_lines():
    replay = PhysicsReplay.of(samples())
    fixed = replay.run(fixed_core)
    blind = replay.run(blind_core)
    assert fixed.describe() == (
        "12 samples: peak slip 0.00, 0 collision(s), confidence mean 0.99 / min 0.97, peak traction 0.00"
    )
    assert blind.describe().endswith("confidence mean 0.60 / min 0.60, peak traction 0.00")
    assert fixed.compare_to(blind) == "peak slip 0.00 vs 0.00; 0 vs 0 collision(s); mean confidence 0.99 vs 0.60"
    assert fixed.peak_speed_mps() == pytest.approx(3.0, abs=0.01)


def test_the_same_samples_twice_give_identical_numbers_and_fresh_cores():
    built = []

    def factory():
        core = blind_core()
        built.append(core)
        return core

    replay = PhysicsReplay.of(samples())
    a = replay.run(factory, keep_telemetry=True)
    b = replay.run(factory, keep_telemetry=True)
    assert built[0] is not built[1]
    assert a.states == b.states and a.analyses == b.analyses and a.telemetry == b.telemetry


def test_a_transform_removes_the_accelerometer():
    replay = PhysicsReplay.of(samples(accel=Vector2(0.5, 0.0)))
    with_imu = replay.run(blind_core)
    no_imu = replay.run(blind_core, without("accelerometer"))
    assert no_imu.analyses[11].disturbance_mps2 == pytest.approx(0.0, abs=1e-12)
    assert with_imu.analyses[11].disturbance_mps2 >= 0.0


def test_without_vision_drops_the_pose_observations_only():
    frames = [ReplayFrame(s, (PoseObservation(s.timestamp_s, s.pose),)) for s in samples()]
    replay = PhysicsReplay(frames)
    seen = replay.run(blind_core)
    blind = replay.run(blind_core, without("vision"))
    assert seen.mean_confidence() > blind.mean_confidence() + 0.3
    with pytest.raises(ValueError, match="unknown input 'gps'; expected one of accelerometer"):
        without("gps")


def test_an_injected_differential_slip_is_detected_and_clears_when_it_stops():
    injector = DisturbanceInjector().slip_module(2, 2.5)
    frames = samples(30)
    slipped = [injector.apply(s) if i < 8 else s for i, s in enumerate(frames)]
    result = PhysicsReplay.of(slipped).run(blind_core)
    assert result.analyses[7].is_slipping and result.analyses[7].worst_module == 2
    assert not result.analyses[-1].is_slipping
    assert result.peak_slip_factor() > 0.5


def test_an_injected_impact_becomes_one_collision():
    injector = DisturbanceInjector().impact(0.0, -16.0)
    frames = [PhysicsSample(s.timestamp_s, s.pose, ChassisSpeeds(2.0, 0.0, 0.0),
                            tuple(ModuleState(2.0, 0.0) for _ in range(4)), Vector2(0.0, 0.0), 0.0)
              for s in samples(20)]
    hit = [injector.apply(s) if 5 <= i < 11 else s for i, s in enumerate(frames)]
    assert PhysicsReplay.of(hit).run(blind_core).collisions == 1


def test_nothing_to_replay_is_refused():
    with pytest.raises(ValueError, match="nothing to replay"):
        PhysicsReplay.of([])
    with pytest.raises(ValueError, match="samples are required"):
        PhysicsReplay.of(None)


def test_the_progress_bar_draws_in_place_and_ends_the_line():
    import io

    from physics_core.tools.replay import _ProgressBar

    stream = io.StringIO()
    bar = _ProgressBar("replaying", stream)
    bar(0, 4)
    bar(2, 4)
    bar(4, 4)
    text = stream.getvalue()
    assert text.count("\r") == 3 and text.endswith("100.0%\n")
    assert "[###############               ]  50.0%" in text


def test_a_replay_reports_progress_to_the_end():
    seen = []
    PhysicsReplay.of(samples(12)).run(blind_core, progress=lambda done, total: seen.append((done, total)))
    assert seen[0] == (0, 12) and seen[-1] == (12, 12)
