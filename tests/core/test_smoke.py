"""The API other parts code against: one update gives a state and the CONTRACT 4.1 topic set."""

from physics_core.core.physics_core import PhysicsCore

from corekit import SQUARE_035, sample

EXPECTED_TYPES = {
    "Pose": "struct:Pose2d", "PoseArray": "double[]", "Velocity/X": "double",
    "Velocity/Y": "double", "Speed": "double", "Acceleration": "double",
    "Quality/Confidence": "double", "Quality/Level": "string",
    "Quality/TranslationStdDev": "double", "Quality/Reason": "string", "Slip/Factor": "double",
    "Slip/Peak": "double", "Slip/WorstModule": "int", "Slip/ModuleScores": "double[]",
    "TractionUsage": "double", "TippingUsage": "double", "Disturbance/MpsSq": "double",
    "Disturbance/Fraction": "double", "Disturbance/Degrees": "double",
    "SensorDisagreement": "double", "Status": "string",
}


def test_one_update_publishes_the_reference_topic_set_in_order(core_robot):
    core = PhysicsCore(core_robot, SQUARE_035)
    assert core.telemetry() == []  # nothing before the first update
    state = core.update(sample(0.0, 3.0))
    assert state.field_velocity.vx_mps == 3.0
    values = core.telemetry()
    assert [v.suffix for v in values] == list(EXPECTED_TYPES)
    assert all(v.nt_type == EXPECTED_TYPES[v.suffix] for v in values)
    assert isinstance(dict((v.suffix, v.value) for v in values)["Slip/WorstModule"], int)
