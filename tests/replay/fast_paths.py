"""The check behind the replay fast paths: a recording read by the scanner and by WPILib's reader,
and assembled whole and event by event, must agree on everything, frame by frame."""

from __future__ import annotations

import math

from physics_core.adapters.assembly import DecodedFinite, event_columns
from physics_core.adapters.recordings import wpilog
from physics_core.adapters.recordings.wpilog import read_inputs
from physics_core.tools.replay import extension_topics, extensions_for, load_recording
from physics_core.tools.wiring import build_assembler

RECORDED_FIELDS = ("events", "batch_ends", "sources", "missing", "outputs", "undecodable", "record_count",
                   "modules_seen")


def drive_loop(log, i: int) -> int:
    """Loop ``i`` of a straight 2 m/s drive at 50 Hz into ``log`` (a ``WpilogRecorder``): the pose
    at its time and the chassis speeds 100 us after, as a robot publishes them; returns the
    loop's time in us, for the test's own entries of that loop."""
    t_us = 1_000_000 + 20_000 * i
    log.append_struct("NT:/Catalyst/Swerve/Pose", t_us, "struct:Pose2d", (0.04 * i, 0.0, 0.0))
    log.append_struct("NT:/Catalyst/Swerve/ChassisSpeeds", t_us + 100, "struct:ChassisSpeeds", (2.0, 0.0, 0.0))
    return t_us


def _finite_floats(value) -> bool:
    """Every number in ``value`` (a float, or tuples of them nested) a finite float."""
    if isinstance(value, tuple):
        return all(map(_finite_floats, value))
    return type(value) is float and math.isfinite(value)


def assert_fast_paths_agree(path, config, *, scanned: bool = True, whole: bool = True) -> None:
    """The scanner reads ``path`` as the reader does, and ``assemble_recording`` gives what
    ``push_all`` + ``assemble`` give; ``scanned``/``whole`` say whether each fast path is expected
    to take the recording (False: it must hand it to the general path)."""
    topics = extension_topics(extensions_for(config))
    general = read_inputs(path, config, extra_topics=topics, scanner=False)
    fast = read_inputs(path, config, extra_topics=topics)
    for name in RECORDED_FIELDS:
        assert repr(getattr(fast, name)) == repr(getattr(general, name)), f"{path}: {name} differ"
    assert (wpilog._scan(path, wpilog._Plan(config, topics, True)) is not None) == scanned
    # the columns a fresh read hands the assembly (its events not made yet) are the events' own
    columns = read_inputs(path, config, extra_topics=topics).input_columns()
    assert repr(sorted(columns.items())) == repr(sorted(event_columns(general.events).items())), (
        f"{path}: input columns differ")
    for key, column in columns.items():
        for part in column[1:]:  # a column handed over as checked holds only finite floats
            if type(part) is DecodedFinite:
                assert all(map(_finite_floats, part)), f"{path}: {key} handed over as checked, not finite"
    quick_columns = build_assembler(config, {key: nt_type for key, nt_type in topics.values()},
                                    max_pending=max(2000, len(general.events) + 1)).assemble_columns(columns)

    events = general.events
    extension_inputs = {key: nt_type for key, nt_type in topics.values()}
    pending = max(2000, len(events) + 1)
    assembler = build_assembler(config, extension_inputs, max_pending=pending)
    assembler.push_all(events)
    slow = assembler.assemble()
    quick = build_assembler(config, extension_inputs, max_pending=pending).assemble_recording(events)
    assert (quick is not None) == whole, f"{path}: the whole-recording assembly was {'not ' if whole else ''}taken"
    assert repr(quick) == repr(quick_columns), f"{path}: the assembly of the columns differs"
    if quick is not None:
        assert len(quick.frames) == len(slow.frames)
        for index, (a, b) in enumerate(zip(quick.frames, slow.frames)):
            assert repr(a) == repr(b), f"{path}: frame {index} differs"
        assert repr(quick.problems) == repr(slow.problems)

    a, b = load_recording(path, config), load_recording(path, config, whole=False)
    assert (a.replay is None) == (b.replay is None)
    if a.replay is not None:
        assert repr(a.replay.frames) == repr(b.replay.frames)
    assert (a.problems, a.degraded, a.sources, a.missing) == (b.problems, b.degraded, b.sources, b.missing)
