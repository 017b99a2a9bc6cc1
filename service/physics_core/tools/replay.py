"""``physics-core replay LOG``: run a recording's inputs through a fresh core, offline.

The recording's entries become input events (``adapters/recordings/wpilog_reader.py``), the events go
through the same ``SampleAssembler`` the daemon uses (the one seam), and the frames through a
fresh PhysicsCore built from the config. ``--vs OTHER`` replays the same frames with another
config and prints the reference's comparison line; ``--without INPUT`` replays without one sensor
to show what it was worth; ``--out OUT.wpilog`` writes the replayed outputs for AdvantageScope.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from physics_core.adapters.recordings.errors import RecordingError
from physics_core.core.health import DegradedInput
from physics_core.config import ConfigError, PhysicsConfig, default_config, load_config
from physics_core.errors import ConfigurationError
from physics_core.tools.wiring import build_assembler, build_core, build_extensions, expected_inputs
from physics_core.gc_pause import one_shot_heap, without_gc_passes
from physics_core.simulation.replay import WITHOUT_INPUTS, PhysicsReplay, ReplayResult, without

#: Frames above which a progress bar is drawn (when stderr is a terminal).
PROGRESS_MIN_FRAMES = 2000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("log", metavar="LOG", help="the .wpilog recording to replay")
    parser.add_argument("--config", metavar="FILE", help="the robot's TOML config (default: the guide's example robot)")
    parser.add_argument("--vs", metavar="OTHER", help="a second config to replay the same inputs with, for comparison")
    parser.add_argument(
        "--without", metavar="INPUT", action="append", choices=sorted(WITHOUT_INPUTS), default=[],
        help="also replay without this input, to see what it was worth: " + ", ".join(WITHOUT_INPUTS),
    )
    parser.add_argument("--out", metavar="OUT.wpilog", help="write the replayed outputs to this .wpilog")
    parser.add_argument("--list-entries", action="store_true",
                        help="list the recording's entries (name, type, values) to map them in [inputs], and stop")


def core_factory(config: PhysicsConfig, drop: tuple[str, ...] = ()) -> Callable[[], object]:
    """A factory of fresh cores for ``config``; ``drop`` removes inputs from what health expects."""
    dropped = {name.replace("-", " ") for name in drop}
    expected = expected_inputs(config) - dropped
    return lambda: build_core(config, expected)


def extensions_for(config: PhysicsConfig) -> list:
    """Fresh frame extensions for ``config`` (the mass tree, identifiers ...), as the daemon builds."""
    return build_extensions(config)


def extension_topics(extensions) -> dict[str, tuple[str, str]]:
    """topic -> (key, NT type) of every extra input the extensions read."""
    return {t.topic: (t.key, t.nt_type) for e in extensions for t in e.input_topics()}


@dataclass
class LoadedRecording:
    """A recording's frames for one config, with where each input came from and what was missing."""

    path: str
    replay: PhysicsReplay | None
    sources: dict[str, str]
    missing: dict[str, str]
    problems: list[str]
    degraded: tuple[DegradedInput, ...]
    outputs: dict


def load_recording(path: str | Path, config: PhysicsConfig) -> LoadedRecording:
    """Read, assemble and wrap a recording; ``replay`` is None when it holds no drivetrain sample."""
    with without_gc_passes():  # read + assemble make many objects and no cycles
        return _load_recording(path, config)


def assemble_events(assembler, events: list, batch_ends: list[int]) -> tuple[list, list[str]]:
    """The frames and the problems (as lines) of a recording's events, pushed and assembled at
    each daemon batch marker, so a daemon recording assembles exactly where the daemon did (a
    recording without them: all at once)."""
    frames: list = []
    problems: list[str] = []
    start = 0
    ends = batch_ends or [len(events)]
    if ends[-1] != len(events):
        ends = [*ends, len(events)]
    for end in ends:
        assembler.push_all(events[start:end])
        assembly = assembler.assemble()
        frames.extend(assembly.frames)
        problems.extend(p.describe() for p in assembly.problems)
        start = end
    return frames, problems


def _load_recording(path: str | Path, config: PhysicsConfig) -> LoadedRecording:
    from physics_core.adapters.events import input_name
    from physics_core.adapters.recordings.wpilog_reader import read_inputs

    topics = extension_topics(extensions_for(config))
    recorded = read_inputs(path, config, extra_topics=topics)
    extension_inputs = {key: nt_type for key, nt_type in topics.values()}
    pending = 2000 if recorded.batch_ends else max(2000, recorded.event_count + 1)
    assembler = build_assembler(config, extension_inputs, max_pending=pending)
    frames, problems = assemble_events(assembler, recorded.events, recorded.batch_ends)
    degraded = frames[-1].degraded if frames else ()
    sources = {input_name(k): v for k, v in recorded.sources.items()}
    return LoadedRecording(
        str(path),
        PhysicsReplay(frames) if frames else None,
        sources,
        dict(recorded.missing),
        problems,
        degraded,
        recorded.outputs,
    )


def run_like_the_daemon(replay: PhysicsReplay, config: PhysicsConfig, *, drop: tuple[str, ...] = (),
                        keep_telemetry: bool = False, progress=None) -> ReplayResult:
    """One replay with a fresh core and fresh extensions for ``config``; ``drop`` removes inputs."""
    return replay.run(
        core_factory(config, drop=drop),
        without(*drop) if drop else None,
        keep_telemetry=keep_telemetry,
        extensions=extensions_for(config),
        flight_time_s=config.launch.flight_time_s,
        progress=progress,
    )


def write_outputs(path: str | Path, result: ReplayResult, replay: PhysicsReplay, output_root: str) -> None:
    """Every replayed frame's telemetry under ``NT:<output_root>/``, stamped with its sample time."""
    from physics_core.adapters.recordings.wpilog_writer import WpilogRecorder, seconds_to_us

    prefix = "NT:" + output_root
    with WpilogRecorder(path, extra_header="physics-core replay") as recorder:
        for frame, values in zip(replay.frames, result.telemetry):
            t_us = seconds_to_us(frame.sample.timestamp_s)
            recorder.append_double(f"{prefix}/SampleTimestamp", t_us, frame.sample.timestamp_s)
            for value in values:
                recorder.append_telemetry(prefix, t_us, value)


class _ProgressBar:
    """A one-line bar on stderr, redrawn in place; only used when stderr is a terminal."""

    def __init__(self, label: str, stream=sys.stderr) -> None:
        self.label = label
        self.stream = stream

    def __call__(self, done: int, total: int) -> None:
        width = 30
        fraction = done / total if total else 1.0
        filled = int(width * fraction)
        self.stream.write(f"\r{self.label} [{'#' * filled}{' ' * (width - filled)}] {fraction * 100:5.1f}%")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def _list_entries(path: str) -> int:
    from physics_core.adapters.recordings.wpilog_reader import read_entries

    try:
        entries = read_entries(path)
    except RecordingError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    width = min(60, max((len(e.name) for e in entries), default=4))
    for entry in sorted(entries, key=lambda e: e.name):
        print(f"{entry.name:<{width}}  {entry.type_string:<28} {entry.count:>7}")
    return 0


def no_samples_line(log: str, config: PhysicsConfig, loaded: LoadedRecording) -> str:
    """The one line for a recording that gave no drivetrain sample: which of pose and chassis
    speeds had no entry (with the topic looked for), or, when both were there, why every sample
    was dropped; the other inputs are left out, as none of them can make a sample."""
    from physics_core.adapters.events import DRIVETRAIN_KEYS, input_name

    absent = [f"{input_name(key)} ({config.inputs[key]})" for key in DRIVETRAIN_KEYS
              if input_name(key) in loaded.missing]
    if absent:
        return (f"{log}: no drivetrain samples to replay: no entry for {' or '.join(absent)}; expected "
                "both pose and chassis speeds at the [inputs] topics (--list-entries shows the recording's entries)")
    first = f"; first: {loaded.problems[0]}" if loaded.problems else ""
    return (f"{log}: no drivetrain samples to replay: the pose and chassis speeds entries are there but every "
            f"sample was dropped ({len(loaded.problems)} problem(s){first})")


def _load_config(path: str | None) -> PhysicsConfig:
    return load_config(path) if path else default_config()


def run(args: argparse.Namespace) -> int:
    try:
        config = _load_config(args.config)
        other = load_config(args.vs) if args.vs else None
        factory = core_factory(config)
        factory()  # a model the core refuses is a bad config, said before reading the log
        other_factory = core_factory(other) if other else None
        if other_factory:
            other_factory()
    except ConfigError as exc:
        for line in exc.problems:
            print(line, file=sys.stderr)
        return 2
    except (ConfigurationError, ValueError) as exc:
        print(f"{args.config or 'built-in example robot'}: {exc}", file=sys.stderr)
        return 2
    if args.list_entries:
        return _list_entries(args.log)
    with one_shot_heap():  # the frames, states and analyses live to the end of this process
        return _replay(args, config, other, other_factory)


def _replay(args: argparse.Namespace, config: PhysicsConfig, other: PhysicsConfig | None, other_factory) -> int:
    """``run`` after the configs: load the recording, replay it (and its comparisons), print."""
    try:
        loaded = load_recording(args.log, config)
    except RecordingError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    name = Path(args.log).name
    if loaded.replay is None:
        print(no_samples_line(args.log, config, loaded), file=sys.stderr)
        return 2
    replay = loaded.replay
    print(
        f"{name}: {replay.sample_count} samples over {replay.duration_s():.1f} s, "
        f"config {config.source}, profile {config.core.profile}"
    )
    for key, source in loaded.sources.items():
        print(f"  input {key}: {source}")
    for key, reason in loaded.missing.items():
        print(f"  degraded input {key}: {reason}")
    if loaded.problems:
        print(f"  {len(loaded.problems)} value(s) dropped while assembling, first: {loaded.problems[0]}")

    progress = _ProgressBar("replaying") if sys.stderr.isatty() and replay.sample_count >= PROGRESS_MIN_FRAMES else None
    result = run_like_the_daemon(replay, config, keep_telemetry=bool(args.out), progress=progress)
    print(result.describe())
    print(f"health at the end: {result.health_status}")
    if other_factory is not None:
        other_result = run_like_the_daemon(replay, other)
        print(f"vs {other.source}: {other_result.describe()}")
        print(result.compare_to(other_result))
    for name_without in args.without:
        without_result = run_like_the_daemon(replay, config, drop=(name_without,))
        print(f"without {name_without}: {without_result.describe()}")
        print(f"with vs without {name_without}: {result.compare_to(without_result)}")
    if args.out:
        try:
            write_outputs(args.out, result, replay, config.network.output_root)
        except RecordingError as exc:
            print(str(exc), file=sys.stderr)
            return 2
        print(f"replayed outputs written to {args.out}")
    if not all(math.isfinite(s.quality.confidence) for s in result.states):
        print("the replayed confidence went non-finite; this is a bug", file=sys.stderr)
        return 1
    return 0
