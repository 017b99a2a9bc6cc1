"""Compare a replay of a daemon recording with the outputs the daemon recorded, bit for bit."""

from __future__ import annotations

from physics_core.adapters import structs

__all__ = ["NOT_FROM_INPUTS", "compare_with_recording", "wire"]

#: Outputs that come from the service's wall clock or counters, not from the inputs.
NOT_FROM_INPUTS = {"Heartbeat", "Health/LatencyMs"}


def wire(value):
    """A telemetry value as the recording holds it (structs as bytes, arrays as tuples)."""
    if value.nt_type.startswith("struct:"):
        return structs.ENCODERS[value.nt_type](value.value)
    if value.nt_type in ("double[]", "string[]"):
        return tuple(value.value)
    if value.nt_type == "double":
        return float(value.value)
    return value.value


def compare_with_recording(loaded, result) -> tuple[int, set[str]]:
    """Assert every replayed output of every frame was published at that frame's time with the
    same bytes; returns how many values were compared and which topics."""
    recorded = {suffix: dict(series) for suffix, series in loaded.outputs.items()}
    compared, suffixes = 0, set()
    for frame, values in zip(loaded.replay.frames, result.telemetry):
        t_us = round(frame.sample.timestamp_s * 1e6)
        for value in values:
            if value.suffix in NOT_FROM_INPUTS:
                continue
            assert t_us in recorded[value.suffix], f"{value.suffix} at {t_us} was not published"
            assert repr(recorded[value.suffix][t_us]) == repr(wire(value)), (value.suffix, t_us)
            compared += 1
            suffixes.add(value.suffix)
    return compared, suffixes
