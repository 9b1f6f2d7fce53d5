#!/usr/bin/python3
"""Clear a simulated table with sqgrasp's planner called from Python.

  PYTHONPATH=build/python /usr/bin/python3 examples/python/clear_table.py \
      [--objects ../shared/data/ycb] [--scenario pile] [--rounds 2] [--seed 1]

Steps sqgrasp.sim.ClutterRemoval by hand — observe, plan, execute — the way a
learned or any other Python planner would be driven, then benchmarks the
same planner under the protocol with run(), which returns the RESULTS.json
document `sqgrasp-sim` writes (planner "python").
"""

import argparse

import sqgrasp
import sqgrasp.sim


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--objects", default="primitives",
                        help="a YCB-style folder, or 'primitives' (the default)")
    parser.add_argument("--scenario", default="pile", choices=["packed", "pile"])
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    planner = sqgrasp.Planner(num_threads=1)

    def plan(observation):
        """Grasps best first in the world frame: (X_WG, width) pairs."""
        result = planner.plan(observation.cloud, camera_pose=observation.camera_pose)
        return list(zip(result.poses, result.widths))

    env = sqgrasp.sim.ClutterRemoval(scenario=args.scenario, objects=args.objects,
                                     seed=args.seed)
    placed = env.reset()
    print(f"round 0: {', '.join(placed['objects'])}")
    while not env.done:
        grasps = plan(env.observe())
        if not grasps:
            env.no_grasp()
            break
        X_WG, width = grasps[0]
        outcome = env.execute(X_WG, width=width)
        print(f"  {outcome.result}: {outcome.object or '-'}")
    print(f"round 0 ended: {env.end_reason}")

    results = env.run(plan, rounds=args.rounds)
    totals = results["totals"]
    print(f"{args.rounds} rounds: GSR {results['gsr']:.3f}, DR {results['dr']:.3f} "
          f"({totals['successes']}/{totals['attempts']} grasps, "
          f"{totals['objects_removed']}/{totals['objects_placed']} objects)")


if __name__ == "__main__":
    main()
