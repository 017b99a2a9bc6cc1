"""NtOutputs over a real loopback server: every finite value crosses exactly as given, and a value
NT cannot carry is skipped by name without costing the rest of the frame."""

from __future__ import annotations

import math

import ntcore
from loopback import OutputRecorder, wait_for

from physics_core.adapters import structs
from physics_core.adapters.nt.outputs import NtOutputs
from physics_core.core.telemetry import TelemetryValue as V


def _client(port: int) -> ntcore.NetworkTableInstance:
    inst = ntcore.NetworkTableInstance.create()
    inst.startClient4("outputs-test")
    inst.setServer("127.0.0.1", port)
    assert wait_for(lambda: inst.getServerTimeOffset() is not None, 5.0)
    return inst


FRAME = [
    V("D", "double", 1.25, "m"),
    V("DInt", "double", 3),
    V("I", "int", 7),
    V("B", "boolean", True),
    V("S", "string", "ok"),
    V("SA", "string[]", ("a", "b")),
    V("DA", "double[]", (1.0, 2, -0.5)),
    V("P", "struct:Pose2d", (1.0, 2.0, 0.5)),
    V("P3", "struct:Pose3d", [0.1, 0.2, 0.3, 1.0, 0.0, 0.0, 0.0]),
]

BAD = [
    V("NaN", "double", math.nan),
    V("Inf", "double[]", (1.0, math.inf)),
    V("Bool", "double", True),
    V("BoolInStruct", "struct:Translation2d", (True, 1.0)),
    V("HugeInt", "int", 1 << 70),  # past 64 bits: pyntcore raised TypeError and lost the frame
    V("Surrogate", "string", "bad \ud800"),  # not UTF-8: pyntcore raised TypeError
    V("ShortStruct", "struct:Pose2d", (1.0, 2.0)),  # struct.pack raised struct.error
    V("Unknown", "float[]", (1.0,)),
]


def test_finite_values_cross_unchanged_and_unpublishable_ones_are_skipped_by_name(nt_server):
    server, port = nt_server
    recorder = OutputRecorder(server, "/T/")
    inst = _client(port)
    outputs = NtOutputs(inst, "/T")
    try:
        skipped = outputs.publish(FRAME + BAD, 0)
        outputs.flush()
        assert skipped == [v.suffix for v in BAD]
        assert wait_for(lambda: all(recorder.series(v.suffix) for v in FRAME), 5.0)
        assert recorder.last("D") == 1.25 and recorder.last("DInt") == 3.0
        assert recorder.last("I") == 7 and recorder.last("B") is True and recorder.last("S") == "ok"
        assert list(recorder.last("SA")) == ["a", "b"] and list(recorder.last("DA")) == [1.0, 2.0, -0.5]
        assert bytes(recorder.last("P")) == structs.ENCODERS["struct:Pose2d"]((1.0, 2.0, 0.5))
        assert bytes(recorder.last("P3")) == structs.ENCODERS["struct:Pose3d"](FRAME[-1].value)
        assert recorder.types["/T/P"] == "struct:Pose2d"
        # A topic whose first value is not finite is never announced.
        assert "/T/NaN" not in outputs.topics and "/T/Unknown" not in outputs.topics

        # A later frame: a known topic going non-finite, or changing type, is skipped alone.
        second = [V("D", "double", math.inf), V("I", "double", 1.0), V("S", "string", "again")]
        assert outputs.publish(second, 0) == ["D", "I"]
        outputs.flush()
        assert wait_for(lambda: recorder.last("S") == "again", 5.0)
        assert [v for _, v in recorder.series("D")] == [1.25]
    finally:
        recorder.close()
        outputs.close()
        inst.stopClient()
        ntcore.NetworkTableInstance.destroy(inst)
