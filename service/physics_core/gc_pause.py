"""Pause Python's cycle collector around work that makes many objects and no garbage cycles."""

from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator

__all__ = ["one_shot_heap", "without_gc_passes"]


@contextmanager
def without_gc_passes() -> Iterator[None]:
    """Pause the cycle collector, restored after (also on an error). Reading, assembling and
    replaying a long recording make and keep hundreds of thousands of small objects (events,
    frames, states) with almost no cycles among them, so the collector's passes over that growing
    heap find nothing. Reference counting still frees everything else as usual."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


@contextmanager
def one_shot_heap() -> Iterator[None]:
    """``without_gc_passes`` for a one-shot process (``physics-core replay``: load, runs, their
    frees), with what it made handed to the oldest generation at the end without a pass over it.

    Re-enabling the collector after a load or a run is followed by a pass over every object made
    while it was paused (the frames, states and analyses) that finds no garbage. ``gc.freeze()``
    then ``gc.unfreeze()`` moves them all to the oldest generation unexamined instead; nothing
    stays frozen, and a garbage cycle made inside is found by the next full collection rather than
    a young one. An application that
    froze objects itself (a freeze count) keeps them frozen: the collector is only paused then."""
    nothing_frozen = gc.get_freeze_count() == 0
    with without_gc_passes():
        try:
            yield
        finally:
            if nothing_frozen:  # (before the collector is back on, as without_gc_passes restores it)
                gc.freeze()
                gc.unfreeze()
