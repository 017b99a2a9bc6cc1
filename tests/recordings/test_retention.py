"""Recordings named and kept as DataLogManager does: a full directory loses its oldest files, the
newest and the one being written stay whole; a recording is renamed for its match once FMSInfo
names one (the daemon against a real NT server on 127.0.0.1)."""

from __future__ import annotations

import os
from datetime import datetime, timezone
from pathlib import Path

from structlog.testing import capture_logs

from physics_core.adapters.recordings.retention import (
    FREE_SPACE_KEEP_FILES,
    match_file_name,
    prune,
    start_file_name,
    unused_path,
)
from physics_core.config import parse_config
from physics_core.tools.daemon import Service
from loopback import free_port, start_server, stop_server, wait_for

WHEN = datetime(2024, 9, 10, 0, 28, 41, tzinfo=timezone.utc)
PLENTY = lambda place: 10**12  # noqa: E731 - a disk with room to spare


def _fill(directory: Path, count: int, size_bytes: int) -> list[Path]:
    """``count`` recordings, oldest first, each ``size_bytes`` of a distinct byte."""
    paths = []
    for i in range(count):
        path = directory / f"FRC_202409{10 + i:02d}_000000.wpilog"
        path.write_bytes(bytes([i]) * size_bytes)
        os.utime(path, ns=(1_700_000_000_000_000_000 + i * 10**9,) * 2)
        paths.append(path)
    return paths


def test_names_follow_data_log_manager():
    assert start_file_name(WHEN) == "FRC_20240910_002841.wpilog"  # the real team302 file's name at its source
    assert match_file_name(WHEN, "CASJ", 2, 12) == "FRC_20240910_002841_CASJ_Q12.wpilog"
    assert match_file_name(WHEN, "2024 txhou", 3, 4) == "FRC_20240910_002841_2024txhou_E4.wpilog"
    assert match_file_name(WHEN, "../../etc", 1, 1) == "FRC_20240910_002841_etc_P1.wpilog"
    assert match_file_name(WHEN, "CASJ", 0, 12) is None and match_file_name(WHEN, "CASJ", 2, 0) is None


def test_a_full_directory_loses_its_oldest_and_keeps_the_newest_and_the_open_one_whole(tmp_path):
    paths = _fill(tmp_path, 6, 100_000)
    writing = paths[0]  # the open file is the oldest by mtime (a long run): still never deleted
    other = tmp_path / "notes.txt"
    other.write_bytes(b"x" * 500_000)  # not a recording: never counted, never deleted
    gone = prune(tmp_path, writing=writing, max_total_bytes=350_000, min_free_bytes=0, free_bytes=PLENTY)
    assert [g.path for g in gone] == paths[1:4]
    assert all(g.size_bytes == 100_000 and "more than 0.35 MB" in g.reason for g in gone)
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == sorted([writing.name, paths[4].name, paths[5].name, "notes.txt"])
    for i in (0, 4, 5):
        assert paths[i].read_bytes() == bytes([i]) * 100_000  # whole
    assert prune(tmp_path, writing=writing, max_total_bytes=350_000, min_free_bytes=0, free_bytes=PLENTY) == []


def test_control_a_directory_within_its_limits_loses_nothing(tmp_path):
    paths = _fill(tmp_path, 4, 10_000)
    assert prune(tmp_path, writing=None, max_total_bytes=40_000, min_free_bytes=1000, free_bytes=PLENTY) == []
    assert all(p.exists() for p in paths)


def test_the_free_space_floor_deletes_oldest_until_met_but_leaves_ten(tmp_path):
    paths = _fill(tmp_path, 14, 1000)
    disk = {"free": 500}

    def free(place):
        return disk["free"]

    gone = prune(tmp_path, writing=paths[-1], max_total_bytes=10**9, min_free_bytes=2500, free_bytes=free)
    # 500 free + 1000 per file: two files reach 2500
    assert [g.path for g in gone] == paths[:2] and "less than 0.0025 MB free" in gone[0].reason
    gone = prune(tmp_path, writing=paths[-1], max_total_bytes=10**9, min_free_bytes=10**9, free_bytes=free)
    assert [g.path for g in gone] == paths[2:4]  # another program's space: stops with ten left
    assert len(list(tmp_path.glob("FRC_*.wpilog"))) == FREE_SPACE_KEEP_FILES


def test_a_restart_within_the_same_second_never_overwrites(tmp_path):
    first = tmp_path / start_file_name(WHEN)
    first.write_bytes(b"kept")
    assert unused_path(tmp_path, first.name).name == "FRC_20240910_002841_2.wpilog"


def test_the_daemon_prunes_at_start_and_renames_its_recording_for_the_match(tmp_path):
    record_dir = tmp_path / "recordings"
    record_dir.mkdir()
    old = _fill(record_dir, 3, 400_000)
    config = parse_config({"recording": {"max_total_mb": 1.0, "min_free_mb": 0},
                           "service": {"heartbeat_file": str(tmp_path / "hb")}})
    port = free_port()
    server = start_server(port)
    fms = {name: server.getIntegerTopic(f"/FMSInfo/{name}").publish() for name in
           ("MatchType", "MatchNumber", "FMSControlData")}
    event = server.getStringTopic("/FMSInfo/EventName").publish()
    service = Service(config, server="127.0.0.1", port=port, record_dir=record_dir, extensions=[])
    try:
        with capture_logs() as logs, service.run_in_thread():
            assert service.recording_path.name.startswith("FRC_") and service.recording_path.exists()
            # the oldest went to fit 1 MB with the new file; the two newest stayed whole
            assert [p.exists() for p in old] == [False, True, True]
            assert old[2].read_bytes() == bytes([2]) * 400_000
            event.set("CASJ")
            fms["MatchType"].set(2)
            fms["MatchNumber"].set(12)
            fms["FMSControlData"].set(0x10 | 0x20)  # FMS and DS attached
            server.flush()
            assert wait_for(lambda: service.recording_path.name.endswith("_CASJ_Q12.wpilog"), 10.0)
            renamed = service.recording_path
        assert renamed.exists() and renamed.stat().st_size > 0
        assert [p.name for p in record_dir.glob("FRC_*.wpilog")].count(renamed.name) == 1
    finally:
        for publisher in (*fms.values(), event):
            publisher.close()
        stop_server(server)
    deleted = [e for e in logs if e["event"] == "recording_deleted"]
    assert [e["path"] for e in deleted] == [str(old[0])]
    assert [e["event"] for e in logs if e["event"].startswith("recording_renamed")] == ["recording_renamed"]


def test_control_without_an_fms_the_recording_keeps_its_start_name(tmp_path):
    config = parse_config({"service": {"heartbeat_file": str(tmp_path / "hb")}})
    port = free_port()
    server = start_server(port)
    mode = server.getIntegerTopic("/FMSInfo/FMSControlData").publish()
    kind = server.getIntegerTopic("/FMSInfo/MatchType").publish()
    number = server.getIntegerTopic("/FMSInfo/MatchNumber").publish()
    service = Service(config, server="127.0.0.1", port=port, record_dir=tmp_path, extensions=[])
    try:
        with service.run_in_thread():
            start_name = service.recording_path.name
            mode.set(0x20)  # DS attached, no FMS: a practice session at home
            kind.set(1)
            number.set(3)
            server.flush()
            assert not wait_for(lambda: service.recording_path.name != start_name, 2.5)
    finally:
        for publisher in (mode, kind, number):
            publisher.close()
        stop_server(server)
