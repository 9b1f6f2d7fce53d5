#!/usr/bin/python3
"""Build a reachability map and keep only the grasps a UR5 can execute.

  PYTHONPATH=build/python /usr/bin/python3 examples/python/reach_filter.py \
      ../shared/data/mosd/learn/learn3.pcd [--resolution 0.15] [--map ur5.sqrm]

The arm stands on the table top 30 cm below the camera's optical axis and
1 m in front of it (its base z axis is the camera's -y, up). The example
plans robot-agnostic grasps, asks the map for the RI of each grasp's tool
pose in one vectorised call, then plans again with the arm in the loop (IK
for the grasp and the pre-grasp, collision-free; the map's RI in the score),
as `sqgrasp plan --robot ur5 --robot-base ... --reach MAP` does. A coarse
map (--resolution 0.15 m) builds in seconds; the CLI's default is 0.08 m.
"""

import argparse
import os

import numpy as np

import sqgrasp


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scene")
    parser.add_argument("--resolution", type=float, default=0.15, help="map voxel, metres")
    parser.add_argument("--map", help="load this map if it exists, else build and save it here")
    args = parser.parse_args()

    robot = sqgrasp.Robot.load("ur5")
    if args.map and os.path.exists(args.map):
        reach = sqgrasp.ReachabilityMap.load(args.map)
    else:
        reach = sqgrasp.ReachabilityMap.build(robot, resolution_m=args.resolution)
        if args.map:
            reach.save(args.map)
    print(f"map: {reach.num_voxels} voxels, {reach.num_reachable_poses} reachable poses")

    X_CB = np.eye(4)  # the base in the camera frame
    X_CB[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    X_CB[:3, 3] = [0.0, 0.3, 1.0]

    cloud = sqgrasp.read_point_cloud(args.scene)
    # No wall-time budget, so that the two plans compare like with like.
    free = sqgrasp.Planner(grasp_budget_ms=0).plan(cloud)
    # Tool poses of the free hand's grasps in the base frame: X_BT = X_BC X_CG X_GT,
    # with X_GT = X_FG^-1 (the gripper's TCP offset; the UR5's tool is its flange).
    X_FG = free.gripper.X_FG
    X_BT = np.linalg.inv(X_CB) @ free.poses @ np.linalg.inv(X_FG)
    ri = reach.query(X_BT) if len(free) else np.zeros(0)
    print(f"free hand: {len(free)} grasps; RI of their tool voxels: "
          f"{np.array2string(ri, precision=0)}")

    arm = sqgrasp.Planner(robot=robot, robot_base=X_CB, reach=reach, grasp_budget_ms=0).plan(cloud)
    print(f"UR5 in the loop: {len(arm)} grasps the arm can execute")
    for k in range(min(3, len(arm))):
        print(f"  #{k + 1} object {arm.object_ids[k]} score {arm.scores[k]:.3f}")


if __name__ == "__main__":
    main()
