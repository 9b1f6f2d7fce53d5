"""Robots, inverse kinematics, reachability maps and base placement.

The classes and functions are the C++ core's (sqgrasp/robot), re-exported:

  Robot                 Robot.load("ur5" | "ur5e" | "panda" | "robot.yaml"): fk, ik,
                        ik_batch, collision_free_ik, in_collision, in_self_collision
  ReachMapOptions       how a map is sampled (`sqgrasp reach build`'s defaults)
  ReachabilityMap       build / load / save / to_bytes / from_bytes, reachability,
                        vectorised query and pose_reachable, nearest_seed, histogram
  BasePlacementOptions  where rank_base_placements() searches
  BasePlacement         one ranked base pose
  rank_base_placements  inverse reachability, as `sqgrasp reach base`
  bundled_robot_names   the names Robot.load() knows without a file

Frames (docs/robots.md): B the robot's base, T its tool frame (the flange for
the bundled arms). Poses are 4 x 4 float64 arrays in metres, joint angles in
radians.
"""

from ._sqgrasp import (  # noqa: F401
    BasePlacement,
    BasePlacementOptions,
    ReachabilityMap,
    ReachMapOptions,
    Robot,
    bundled_robot_names,
    rank_base_placements,
)

__all__ = [
    "BasePlacement",
    "BasePlacementOptions",
    "ReachabilityMap",
    "ReachMapOptions",
    "Robot",
    "bundled_robot_names",
    "rank_base_placements",
]
