"""Arm-versus-vehicle collision checks (Pinocchio's geometry model, coal).

Pairs are every arm geometry against every root-link geometry (the body box, the rotor
disks), except the link jointed directly to the root (adjacent links touch at their mount
by construction). Lengths in m.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from amdesign.robot import Robot


class CollisionChecker:
    """Arm-vs-vehicle collision checks on a private copy of the robot's geometry model."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        gm = robot.collision_model.copy()
        gm.removeAllCollisionPairs()
        objs = list(gm.geometryObjects)
        adjacent = {j for j in range(1, self.model.njoints) if self.model.parents[j] == 0}
        root = [i for i, g in enumerate(objs) if g.parentJoint == 0]
        arm = [i for i, g in enumerate(objs) if g.parentJoint != 0
               and g.parentJoint not in adjacent]
        for a in arm:
            for b in root:
                gm.addCollisionPair(pin.CollisionPair(b, a))
        self.geometry_model = gm
        self.geometry_data = pin.GeometryData(gm)
        self.pairs = [(objs[b].name, objs[a].name) for a in arm for b in root]

    def collides(self, q) -> bool:
        """True when any arm geometry touches or penetrates any vehicle geometry at ``q``."""
        if not self.pairs:
            return False
        return bool(pin.computeCollisions(self.model, self.data, self.geometry_model,
                                          self.geometry_data, np.asarray(q, dtype=float), True))

    def min_distance(self, q) -> float:
        """Smallest arm-to-vehicle distance at ``q``, m (inf when no pairs)."""
        if not self.pairs:
            return math.inf
        pin.computeDistances(self.model, self.data, self.geometry_model, self.geometry_data,
                             np.asarray(q, dtype=float))
        return float(min(r.min_distance for r in self.geometry_data.distanceResults))
