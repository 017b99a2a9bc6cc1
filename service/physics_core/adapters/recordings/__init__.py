"""Recordings in and out: .wpilog, WPILib SysId JSON and CSV."""
