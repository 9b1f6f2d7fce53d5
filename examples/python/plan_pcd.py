#!/usr/bin/python3
"""Plan grasps on a PCD scene and print the best ones.

  PYTHONPATH=build/python /usr/bin/python3 examples/python/plan_pcd.py \
      ../shared/data/mosd/learn/learn3.pcd [--gripper robotiq-2f85] [-o grasps.json]
"""

import argparse

import sqgrasp


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scene", help="a .pcd or .ply scene in the camera frame, metres")
    parser.add_argument("--gripper", default="franka")
    parser.add_argument("--top", type=int, default=5, help="grasps printed")
    parser.add_argument("-o", "--output", help="also write the sqgrasp/1 JSON here")
    args = parser.parse_args()

    cloud = sqgrasp.read_point_cloud(args.scene)
    result = sqgrasp.Planner(gripper=args.gripper).plan(cloud)
    print(f"{len(cloud)} points, {len(result.objects)} objects, {len(result)} grasps "
          f"in {result.timing_ms['total']:.1f} ms")
    for obj in result.objects:
        status = f"{obj.num_grasps} grasps" if obj.num_grasps else obj.no_grasp_reason
        print(f"  object {obj.id}: {obj.num_points} points, {status}")
    for k in range(min(args.top, len(result))):
        x, y, z = result.poses[k][:3, 3]
        print(f"  #{k + 1} object {result.object_ids[k]}: score {result.scores[k]:.3f}, "
              f"width {result.widths[k] * 100:.1f} cm, TCP ({x:.3f}, {y:.3f}, {z:.3f}) m")
    if args.output:
        with open(args.output, "w") as out:
            out.write(result.to_json())


if __name__ == "__main__":
    main()
