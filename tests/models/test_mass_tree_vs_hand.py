"""Pinocchio's centre of mass and link placements against an independent hand computation.

The hand side composes 4x4 homogeneous transforms with Rodrigues rotation matrices in numpy, from
the link descriptions alone; it shares no code with the model. Random trees (seeded): random
masses, mounts, axes, CoM offsets and live positions, linear, rotational and fixed links, with
chains up to three links deep.
"""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from physics_core.models.mass_tree import (
    FIXED,
    LINEAR,
    ROTATIONAL,
    ArticulatedRobotModel,
    MechanismModel,
    compose_field_pose,
)
from physics_core.models.robot import RobotModel


def rodrigues(axis, angle):
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * kx + (1.0 - math.cos(angle)) * (kx @ kx)


def transform(rotation, translation):
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def local_transform(spec):
    """Parent frame -> link frame, from the description."""
    mount = np.asarray(spec["mount"], dtype=float)
    if spec["kind"] == LINEAR:
        axis = np.asarray(spec["axis"], dtype=float)
        return transform(np.eye(3), mount + axis / np.linalg.norm(axis) * spec["q"])
    if spec["kind"] == ROTATIONAL:
        return transform(rodrigues(spec["axis"], spec["q"]), mount)
    return transform(np.eye(3), mount)


def hand_solution(chassis_mass, chassis_com, specs):
    by_name = {s["name"]: s for s in specs}
    frames: dict[str, np.ndarray] = {}

    def frame(name):
        if name not in frames:
            spec = by_name[name]
            parent = np.eye(4) if spec["parent"] is None else frame(spec["parent"])
            frames[name] = parent @ local_transform(spec)
        return frames[name]

    weighted = chassis_mass * np.asarray(chassis_com, dtype=float)
    total = chassis_mass
    for spec in specs:
        f = frame(spec["name"])
        com = f[:3, 3] + f[:3, :3] @ np.asarray(spec["com"], dtype=float)
        weighted = weighted + spec["mass"] * com
        total += spec["mass"]
    return weighted / total, frames


def random_vector(rng, scale):
    return tuple(rng.uniform(-scale, scale) for _ in range(3))


def random_axis(rng):
    while True:
        v = random_vector(rng, 1.0)
        if math.sqrt(sum(c * c for c in v)) > 0.2:
            # Magnitude is irrelevant to the model; keep it unnormalised on purpose.
            return tuple(c * rng.uniform(0.3, 3.0) for c in v)


def random_tree(rng):
    """Up to six links; each parent is the chassis or an earlier link at depth < 3."""
    specs = []
    depth: dict[str, int] = {}
    for i in range(rng.randint(1, 6)):
        name = f"L{i}"
        candidates = [None] + [s["name"] for s in specs if depth[s["name"]] < 3]
        parent = rng.choice(candidates)
        depth[name] = 1 if parent is None else depth[parent] + 1
        kind = rng.choice((LINEAR, ROTATIONAL, ROTATIONAL, FIXED))
        spec = {
            "name": name,
            "kind": kind,
            "parent": parent,
            "mass": rng.uniform(0.5, 15.0),
            "mount": random_vector(rng, 0.5),
            "axis": random_axis(rng),
            "com": (0.0, 0.0, 0.0) if kind == FIXED else random_vector(rng, 0.4),
            "q": rng.uniform(-1.5, 1.5) if kind == LINEAR else rng.uniform(-math.pi, math.pi),
        }
        specs.append(spec)
    rng.shuffle(specs)  # declaration order must not matter
    return specs


def build_model(chassis, chassis_com, specs):
    live = {s["name"]: s["q"] for s in specs}
    links = []
    for s in specs:
        name = s["name"]
        if s["kind"] == LINEAR:
            link = MechanismModel.linear(
                name, s["mass"], lambda n=name: live[n], along=s["axis"], mount_m=s["mount"],
                com_m=s["com"], child_of=s["parent"],
            )
        elif s["kind"] == ROTATIONAL:
            link = MechanismModel.rotational(
                name, s["mass"], lambda n=name: live[n], about=s["axis"], mount_m=s["mount"],
                com_m=s["com"], child_of=s["parent"],
            )
        else:
            link = MechanismModel.fixed(name, s["mass"], s["mount"], child_of=s["parent"])
        links.append(link)
    return ArticulatedRobotModel(chassis, links, chassis_com), live


def quaternion_matrix(qw, qx, qy, qz):
    return np.array(
        [
            [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
            [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
            [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
        ]
    )


@pytest.mark.parametrize("seed", range(40))
def test_random_trees_match_the_hand_computation(seed):
    rng = random.Random(seed)
    chassis = RobotModel(rng.uniform(20.0, 60.0), 0.7, 0.7, com_height_m=rng.uniform(0.1, 0.4))
    chassis_com = (rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), chassis.com_height_m)
    specs = random_tree(rng)
    tree, live = build_model(chassis, chassis_com, specs)

    for _ in range(3):  # the build-time positions, then two fresh sets through update()
        com, frames = hand_solution(chassis.mass_kg, chassis_com, specs)
        np.testing.assert_allclose(tree.center_of_mass_m(), com, atol=1e-12)
        for s in specs:
            pose = tree.pose_of(s["name"])
            np.testing.assert_allclose(pose[:3], frames[s["name"]][:3, 3], atol=1e-12)
            np.testing.assert_allclose(quaternion_matrix(*pose[3:]), frames[s["name"]][:3, :3], atol=1e-12)
            np.testing.assert_allclose(tree.rotation_of(s["name"]), frames[s["name"]][:3, :3], atol=1e-12)
        for s in specs:
            if s["kind"] == LINEAR:
                s["q"] = rng.uniform(-1.5, 1.5)
            elif s["kind"] == ROTATIONAL:
                s["q"] = rng.uniform(-math.pi, math.pi)
            live[s["name"]] = s["q"]
        tree.update()


@pytest.mark.parametrize("seed", range(10))
def test_random_field_poses_match_the_hand_computation(seed):
    rng = random.Random(1000 + seed)
    chassis = RobotModel(40.0, 0.7, 0.7, com_height_m=0.2)
    specs = random_tree(rng)
    tree, _ = build_model(chassis, None, specs)
    x, y, heading = rng.uniform(0, 16), rng.uniform(0, 8), rng.uniform(-4, 4)
    robot_on_field = transform(rodrigues((0, 0, 1), heading), (x, y, 0.0))
    _, frames = hand_solution(chassis.mass_kg, (0, 0, 0.2), specs)
    for s in specs:
        expected = robot_on_field @ frames[s["name"]]
        pose = tree.field_pose_tuple_of(s["name"], (x, y, heading))
        np.testing.assert_allclose(pose[:3], expected[:3, 3], atol=1e-12)
        np.testing.assert_allclose(quaternion_matrix(*pose[3:]), expected[:3, :3], atol=1e-12)
        assert math.isclose(sum(c * c for c in pose[3:]), 1.0, abs_tol=1e-12)


def test_compose_field_pose_leaves_the_identity_at_the_robot_pose():
    pose = compose_field_pose((2.0, 3.0, math.pi / 2), (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0))
    assert pose == pytest.approx((2.0, 3.0, 0.0, math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4)), abs=1e-15)
