#!/usr/bin/python3
"""Plan grasps on a depth image held in a numpy array.

  PYTHONPATH=build/python /usr/bin/python3 examples/python/plan_depth.py \
      --png depth.png --intrinsics camera.yaml
  PYTHONPATH=build/python /usr/bin/python3 examples/python/plan_depth.py \
      --from-pcd ../shared/data/mosd/learn/learn3.pcd

With --png the image and its intrinsics YAML (width, height, fx, fy, cx, cy,
depth_scale) are read by sqgrasp. With --from-pcd the example makes its own
depth array from an organised cloud's z channel (NaN where there is no
return) and plans on it with the intrinsics given by --fx --fy --cx --cy
(defaults: the Kinect's nominal 525 / 319.5 / 239.5): a stand-in for the
array a camera driver hands you.
"""

import argparse

import numpy as np

import sqgrasp


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--png")
    parser.add_argument("--intrinsics")
    parser.add_argument("--from-pcd")
    parser.add_argument("--fx", type=float, default=525.0)
    parser.add_argument("--fy", type=float, default=525.0)
    parser.add_argument("--cx", type=float, default=319.5)
    parser.add_argument("--cy", type=float, default=239.5)
    args = parser.parse_args()

    if args.png:
        cloud = sqgrasp.read_depth_image(args.png, args.intrinsics)
    elif args.from_pcd:
        organised = sqgrasp.read_point_cloud(args.from_pcd)
        depth = np.full(organised.height * organised.width, np.nan)
        depth[organised.source_indices] = organised.points[:, 2]
        depth = depth.reshape(organised.height, organised.width)  # metres
        K = np.array([[args.fx, 0.0, args.cx], [0.0, args.fy, args.cy], [0.0, 0.0, 1.0]])
        cloud = sqgrasp.PointCloud.from_depth(depth, K, depth_scale=1.0)
    else:
        parser.error("pass --png with --intrinsics, or --from-pcd")

    result = sqgrasp.Planner().plan(cloud)
    print(f"{cloud.width} x {cloud.height} depth image, {len(cloud)} valid pixels, "
          f"{len(result.objects)} objects, {len(result)} grasps")
    if len(result):
        print("best grasp X_CG:\n" + np.array2string(result.poses[0], precision=3))


if __name__ == "__main__":
    main()
