"""The closed-form worst-case tipping limit is the same float as the minimum over the four axis
rays, for seeded random centres of mass inside, on and outside the footprint, and odd heights."""

from __future__ import annotations

import math
import random

from physics_core.models.mass_tree import ArticulatedRobotModel
from physics_core.models.robot import RobotModel
from physics_core.models.stability import _AXIS_DIRECTIONS, StabilityModel


class _MovedTree:
    """The chassis-only tree of a real robot model with its centre of mass set by the test."""

    def __init__(self, tree: ArticulatedRobotModel) -> None:
        self._tree = tree
        self.chassis = tree.chassis
        self.com = tree.center_of_mass_m()

    def total_mass_kg(self) -> float:
        return self._tree.total_mass_kg()

    def center_of_mass_m(self):
        return self.com


def test_closed_form_matches_the_four_rays_bit_for_bit():
    tree = _MovedTree(ArticulatedRobotModel.of_chassis_only(RobotModel(54.0, 0.58, 0.62, com_height_m=0.3)))
    stability = StabilityModel(tree)
    a, b = stability.half_length_m(), stability.half_width_m()
    rng = random.Random(3)
    specials = [(a, 0.0, 0.4), (-a, b, 0.4), (0.0, 0.0, 0.0), (0.0, 0.0, 1e-10), (0.0, 0.0, -0.2),
                (math.nan, 0.0, 0.4), (0.0, math.inf, 0.4), (0.0, 0.0, math.nan), (a * 1.01, 0.0, 0.3)]
    coms = specials + [
        (rng.uniform(-1.3 * a, 1.3 * a), rng.uniform(-1.3 * b, 1.3 * b), rng.uniform(-0.05, 1.5))
        for _ in range(20_000)
    ]
    for com in coms:
        tree.com = com
        rays = min(stability.max_acceleration_mps2(d) for d in _AXIS_DIRECTIONS)
        fast = stability.worst_case_acceleration_mps2()
        assert fast == rays or (math.isnan(fast) and math.isnan(rays)), com
