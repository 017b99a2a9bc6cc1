"""The one error a recording reader raises: the file, and what was wrong with it, in one line."""

from __future__ import annotations


class RecordingError(Exception):
    """A recording that cannot be read as described; ``str()`` is one line naming the file."""

    def __init__(self, path: str, problem: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")
