"""The fast paths behind replay's read + assemble speed give exactly what the general paths give:
decode_wire's struct decoders against the ``structs`` decoders, on seeded random payloads with
NaN, infinities and wrong sizes mixed in, and the assembler's kept values against rebuilt ones."""

from __future__ import annotations

import math
import random
import struct

from physics_core.adapters import structs
from physics_core.adapters.assembly import InputEvent, Invalid, SampleAssembler, decode_wire
from physics_core.core.types import ModuleState, Pose2

CASES = {
    "pose": ("struct:Pose2d", structs.decode_pose2d, 24),
    "chassis_speeds": ("struct:ChassisSpeeds", structs.decode_chassis_speeds, 24),
    "acceleration": ("struct:Translation2d", structs.decode_translation2d, 16),
    "module_states": ("struct:SwerveModuleState[]", structs.decode_module_states, 64),
}
ODD = (math.nan, math.inf, -math.inf, -0.0, 0.0, 1e308, -1e308, 5e-324)


def payloads(rng: random.Random, size: int):
    for _ in range(400):
        count = size // 8
        values = [rng.uniform(-50, 50) for _ in range(count)]
        if rng.random() < 0.4:
            values[rng.randrange(count)] = rng.choice(ODD)
        data = struct.pack(f"<{count}d", *values)
        if rng.random() < 0.1:
            data = data[: rng.randrange(len(data) + 1)]  # a wrong size
        yield data


def general(key: str, t: float, data: bytes):
    """What decode_wire gave before its fast path: the structs decoder, errors as Invalid."""
    type_string, decoder, _ = CASES[key]
    try:
        return InputEvent(key, t, decoder(data))
    except structs.StructDecodeError as error:
        return InputEvent(key, t, Invalid(str(error)))


def test_decode_wire_fast_paths_equal_the_structs_decoders_bit_for_bit():
    rng = random.Random(20261217)
    checked = invalid = 0
    for key, (type_string, _, size) in CASES.items():
        for data in payloads(rng, size):
            fast = decode_wire(key, 1.5, type_string, data)
            slow = general(key, 1.5, data)
            assert repr(fast) == repr(slow), (key, data)
            checked += 1
            invalid += isinstance(fast.value, Invalid)
    assert checked == 1600 and 200 < invalid < 1000  # both kinds were exercised


def test_the_assembler_keeps_decoded_values_equal_to_rebuilt_ones():
    a = SampleAssembler(module_count=2, optional_keys=("module_states",))
    for i in range(3):
        t = 1.0 + 0.02 * i
        a.push(InputEvent("pose", t, Pose2(1.0, -0.0, 3.0)))
        a.push(InputEvent("chassis_speeds", t, [1, 2.0, 0]))  # a list of ints: rebuilt as floats
        a.push(InputEvent("module_states", t, (ModuleState(1.0, 0.5), (2, 0.0))))
    a.push(InputEvent("pose", 1.1, Pose2(math.nan, 0.0, 0.0)))
    assembly = a.assemble()
    sample = assembly.frames[0].sample
    assert repr(sample.pose) == "Pose2(x_m=1.0, y_m=-0.0, heading_rad=3.0)"
    assert type(sample.robot_speeds[0]) is float and sample.robot_speeds == (1.0, 2.0, 0.0)
    assert sample.module_states == (ModuleState(1.0, 0.5), ModuleState(2.0, 0.0))
    assert all(type(m) is ModuleState for m in sample.module_states)
    assert any("expected a finite pose" in p.reason for p in assembly.problems)
