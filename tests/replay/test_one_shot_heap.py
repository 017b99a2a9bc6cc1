"""The CLI's one_shot_heap: no collector pass over what a replay made, and nothing left frozen."""

from __future__ import annotations

import gc

from physics_core.tools.replay import one_shot_heap


class _Node:
    """A gc-tracked object, as a replay's frames and states are."""

    __slots__ = ("value",)

    def __init__(self, value: int) -> None:
        self.value = value


def _passes_over(make_inside: int, make_after: int) -> tuple[int, list[_Node]]:
    passes: list[int] = []

    def count(phase: str, info: dict) -> None:
        if phase == "start":
            passes.append(info["generation"])

    gc.collect()
    gc.callbacks.append(count)
    try:
        with one_shot_heap():
            kept = [_Node(i) for i in range(make_inside)]
        after = [_Node(i) for i in range(make_after)]
    finally:
        gc.callbacks.remove(count)
    del after
    return len(passes), kept


def test_leaving_it_makes_no_pass_over_what_was_made_inside():
    was_enabled = gc.isenabled()
    gc.enable()
    try:
        passes, kept = _passes_over(20_000, 100)
        assert passes == 0  # a plain gc.enable() at the end is followed by a pass at the next allocation
        assert gc.isenabled() and gc.get_freeze_count() == 0
        oldest = {id(o) for o in gc.get_objects(generation=2)}
        assert all(id(node) in oldest for node in kept[::1000])
    finally:
        if not was_enabled:
            gc.disable()


def test_the_collector_state_is_restored_and_an_applications_freeze_kept():
    was_enabled = gc.isenabled()
    try:
        gc.disable()
        with one_shot_heap():
            assert not gc.isenabled()
        assert not gc.isenabled()
        gc.enable()
        gc.freeze()
        frozen = gc.get_freeze_count()
        with one_shot_heap():
            made = [_Node(i) for i in range(1000)]
        assert gc.get_freeze_count() == frozen and gc.isenabled()
        del made
    finally:
        gc.unfreeze()
        if not was_enabled:
            gc.disable()
