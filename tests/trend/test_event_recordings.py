"""Where a recording sits in an event, from its name: DataLogManager's and the daemon's, AdvantageKit's."""

from __future__ import annotations

from datetime import datetime, timezone

from physics_core.adapters.recordings.event_recordings import find_recordings, match_from_name, time_from_name


def test_times_and_matches_from_the_names_teams_have():
    utc = timezone.utc
    assert time_from_name("FRC_20240910_002841.wpilog") == datetime(2024, 9, 10, 0, 28, 41, tzinfo=utc)
    assert time_from_name("FRC_20250322_143012_CASJ_Q31.wpilog") == datetime(2025, 3, 22, 14, 30, 12, tzinfo=utc)
    assert time_from_name("akit_25-03-22_14-30-12_casj_q31.wpilog") == datetime(2025, 3, 22, 14, 30, 12, tzinfo=utc)
    assert match_from_name("FRC_20250322_143012_CASJ_Q31.wpilog") == ("Q", 31)
    assert match_from_name("FRC_20250322_143012_2025-casj_E4.wpilog") == ("E", 4)
    assert match_from_name("akit_25-03-22_14-30-12_casj_p2.wpilog") == ("P", 2)
    assert match_from_name("FRC_20250322_143012.wpilog") is None
    assert time_from_name("elevator_test.wpilog") is None and match_from_name("q31.wpilog") is None
    assert time_from_name("FRC_20251399_250000.wpilog") is None  # no such date: not a time


def test_folders_give_their_recordings_once_and_say_what_is_missing(tmp_path):
    (tmp_path / "a.wpilog").write_bytes(b"")
    (tmp_path / "b.json").write_text("{}")
    (tmp_path / "notes.txt").write_text("not a recording")
    (tmp_path / "empty").mkdir()
    found, problems = find_recordings([tmp_path, tmp_path / "a.wpilog", tmp_path / "empty", tmp_path / "gone.wpilog"])
    assert [p.name for p in found] == ["a.wpilog", "b.json"]
    assert [(p.rsplit("/", 1)[-1], r.split(" (")[0]) for p, r in problems] == [
        ("empty", "folder holds no recording"), ("gone.wpilog", "no such file or folder")]
