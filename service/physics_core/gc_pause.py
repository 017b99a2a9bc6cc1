"""Pause Python's cycle collector around work that makes many objects and no garbage cycles."""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator

__all__ = ["without_gc_passes"]


@contextmanager
def without_gc_passes() -> Iterator[None]:
    """Pause the cycle collector, restored after (also on an error). Reading, assembling and
    replaying a long recording make and keep hundreds of thousands of small objects (events,
    frames, states) with almost no cycles among them (135 garbage cycles in a 15,000-loop read,
    none in a core run): the collector's passes over that growing heap find nothing yet cost up
    to a third of the time. Reference counting still frees everything else as usual."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()
