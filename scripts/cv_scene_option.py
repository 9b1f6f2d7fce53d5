#!/usr/bin/python3
"""Cross-validates one option of the model-based split or merge.

  scripts/cv_scene_option.py --option merge-min-explained \\
      --values 0.25 0.375 0.5 0.625 0.75 \\
      --learn ../shared/data/mosd/learn --views DIR [DIR ...] [--folds 5] [-o OUT.json]
  scripts/cv_scene_option.py --self-test   check the fold arithmetic (make test)

sqgrasp-bench-segment --model-based scores every scene once per value (the
learn scenes of mOSD and any folders of rendered views, sqgrasp-sim
--views-dir). The folds are then sums over that table, as in the C++
`--cv` mode (docs/perception.md, "Cross-validation"):

- category-stratified K-fold: the scenes of each category (mOSD's boxes,
  stacked, occluded, cylinders; each views folder one category) dealt to the
  folds in name order;
- leave-one-category-out: each category held out in turn.

On each training set the value is chosen by plateau: a value's merit is
its lowest pooled F1 over itself and its neighbours on the grid, so a value
beside a cliff loses to one on a plateau. Reported: the held-out F1 pooled
over the folds, the mean and the worst fold, the same for
leave-one-category-out, and the F1 of every value per category.

The figures are the benchmark's own (IoU >= 0.5 matcher); this script only
adds the fold arithmetic.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor


def f1(tp, fp, fn):
    return 2.0 * tp / max(1, 2 * tp + fp + fn)


def run_bench(bench, option, value, source, is_views, extra):
    """Per-scene (category, tp, fp, fn) of one benchmark run."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.json")
        cmd = [bench, "--mode", "touching", "--model-based", f"--{option}", str(value),
               "--repeats", "1", "-o", out] + extra
        cmd += ["--views", source] if is_views else ["--data", source]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"cv_scene_option: {' '.join(cmd)} failed:\n{done.stderr}")
        with open(out) as f:
            report = json.load(f)
    mode = report["modes"]["touching"]
    category = os.path.basename(os.path.normpath(source))
    rows = []
    for scene in mode["views"] if is_views else mode["scenes"]:
        name = scene.get("view", scene.get("scene"))
        rows.append({"name": f"{category}/{name}",
                     "category": category if is_views else scene["category"],
                     "counts": (scene["true_positives"], scene["false_positives"],
                                scene["false_negatives"])})
    return rows


def pooled(table, names, v):
    tp = fp = fn = 0
    for n in names:
        a, b, c = table[n][v]
        tp, fp, fn = tp + a, fp + b, fn + c
    return f1(tp, fp, fn), (tp, fp, fn)


def choose(table, names, num_values):
    """Index of the value of highest plateau merit on `names` (ties: lower index)."""
    scores = [pooled(table, names, v)[0] for v in range(num_values)]
    merits = [min(scores[max(0, v - 1):v + 2]) for v in range(num_values)]
    return max(range(num_values), key=lambda v: (merits[v], -v))


def evaluate(table, folds, num_values):
    """Held-out results of choosing on the complement of each fold."""
    all_names = [n for fold in folds for n in fold]
    results, totals = [], [0, 0, 0]
    for fold in folds:
        held = set(fold)
        train = [n for n in all_names if n not in held]
        v = choose(table, train, num_values)
        score, counts = pooled(table, fold, v)
        totals = [t + c for t, c in zip(totals, counts)]
        results.append({"chosen": v, "f1": score})
    return {"pooled_f1": f1(*totals),
            "mean_fold_f1": sum(r["f1"] for r in results) / len(results),
            "worst_fold_f1": min(r["f1"] for r in results), "folds": results}


def deal_folds(names, category_of, num_folds):
    """Category-stratified folds: each category's scenes dealt in name order."""
    folds = [[] for _ in range(num_folds)]
    for category in sorted(set(category_of.values())):
        for i, n in enumerate(n for n in sorted(names) if category_of[n] == category):
            folds[i % num_folds].append(n)
    return [fold for fold in folds if fold]


def self_test():
    """The plateau choice, the held-out sums and the folds on a made-up table."""
    assert abs(f1(8, 1, 1) - 16 / 18) < 1e-12 and f1(0, 0, 0) == 0.0
    # One scene: value 2 is the peak, but beside value 3's cliff; values 0
    # and 1 tie on the plateau, and ties go to the lower index.
    table = {"a": {0: (8, 2, 2), 1: (9, 1, 1), 2: (10, 0, 0), 3: (1, 9, 9)}}
    assert choose(table, ["a"], 4) == 0
    assert pooled(table, ["a"], 2) == (1.0, (10, 0, 0))
    # Three scenes. Without "c", value 2 is the plateau and c scores 0 there;
    # without "a" (or "b"), every value's merit is 2/3 and the tie goes to
    # value 0, where a scores 0.5. Pooled: (5+5+0, 5+5+5, 5+5+5) → 0.4.
    table = {"a": {0: (5, 5, 5), 1: (10, 0, 0), 2: (10, 0, 0)},
             "b": {0: (5, 5, 5), 1: (10, 0, 0), 2: (10, 0, 0)},
             "c": {0: (5, 0, 0), 1: (5, 0, 0), 2: (0, 5, 5)}}
    result = evaluate(table, [["a"], ["b"], ["c"]], 3)
    assert [r["chosen"] for r in result["folds"]] == [0, 0, 2], result
    assert [r["f1"] for r in result["folds"]] == [0.5, 0.5, 0.0], result
    assert abs(result["pooled_f1"] - 0.4) < 1e-12 and result["worst_fold_f1"] == 0.0
    assert abs(result["mean_fold_f1"] - 1.0 / 3.0) < 1e-12
    category_of = {"x1": "x", "x2": "x", "x3": "x", "y1": "y", "y2": "y"}
    assert deal_folds(list(category_of), category_of, 2) == [["x1", "x3", "y1"], ["x2", "y2"]]
    assert deal_folds(["x1"], {"x1": "x"}, 3) == [["x1"]]
    print("cv_scene_option self-test: ok")


def main():
    if sys.argv[1:] == ["--self-test"]:
        self_test()
        return
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    parser.add_argument("--bench", default="build/bin/sqgrasp-bench-segment")
    parser.add_argument("--option", required=True,
                        help="a --model-based option of sqgrasp-bench-segment, without the dashes "
                             "(merge-min-explained, split-min-rms, split-max-ratio)")
    parser.add_argument("--values", type=float, nargs="+", required=True,
                        help="the grid, in increasing order")
    parser.add_argument("--learn", help="folder of mOSD learnN.pcd scenes")
    parser.add_argument("--views", nargs="*", default=[], help="folders of rendered views")
    parser.add_argument("--folds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("-o", "--output")
    args = parser.parse_args()
    if sorted(args.values) != args.values or len(set(args.values)) != len(args.values):
        sys.exit("cv_scene_option: --values must be strictly increasing")
    if args.folds < 2:
        sys.exit(f"cv_scene_option: --folds is {args.folds}; give at least 2")
    sources = ([(args.learn, False)] if args.learn else []) + [(d, True) for d in args.views]
    if not sources:
        sys.exit("cv_scene_option: give --learn and/or --views")
    for source, _ in sources:
        if not os.path.isdir(source):
            sys.exit(f"cv_scene_option: '{source}' is not a directory")
    out_dir = os.path.dirname(os.path.abspath(args.output)) if args.output else None
    if out_dir and not os.path.isdir(out_dir):
        sys.exit(f"cv_scene_option: the directory of -o '{args.output}' does not exist; "
                 "create it first")
    names = [os.path.basename(os.path.normpath(s)) for s, is_views in sources if is_views]
    if len(set(names)) != len(names):
        sys.exit("cv_scene_option: two --views folders have the same name; each folder's name "
                 "is its category, so give folders of different names")

    jobs = [(v, s, is_views) for v in range(len(args.values)) for s, is_views in sources]
    with ThreadPoolExecutor(args.jobs) as pool:
        runs = list(pool.map(
            lambda job: (job[0], run_bench(args.bench, args.option, args.values[job[0]], job[1],
                                           job[2], [])), jobs))
    table, category_of = {}, {}
    for v, rows in runs:
        for row in rows:
            table.setdefault(row["name"], {})[v] = row["counts"]
            category_of[row["name"]] = row["category"]
    categories = sorted(set(category_of.values()))
    names = sorted(table)

    folds = deal_folds(names, category_of, args.folds)
    kfold = evaluate(table, folds, len(args.values))
    loco = evaluate(table, [[n for n in names if category_of[n] == c] for c in categories],
                    len(args.values))
    chosen_all = choose(table, names, len(args.values))

    print(f"{args.option}: grid {args.values}")
    print(f"{'value':>8} {'all':>6} " + " ".join(f"{c[:10]:>10}" for c in categories))
    sensitivity = []
    for v, value in enumerate(args.values):
        per = {c: pooled(table, [n for n in names if category_of[n] == c], v)[0]
               for c in categories}
        overall = pooled(table, names, v)[0]
        sensitivity.append({"value": value, "f1": overall, "categories": per})
        print(f"{value:8.4g} {overall:6.3f} " + " ".join(f"{per[c]:10.3f}" for c in categories))
    print(f"{len(folds)}-fold CV: pooled F1 {kfold['pooled_f1']:.3f}, mean fold "
          f"{kfold['mean_fold_f1']:.3f}, worst fold {kfold['worst_fold_f1']:.3f}; chosen "
          f"{[args.values[r['chosen']] for r in kfold['folds']]}")
    print(f"leave-one-category-out: pooled F1 {loco['pooled_f1']:.3f}, worst category "
          f"{loco['worst_fold_f1']:.3f} "
          + " ".join(f"{c}:{r['f1']:.3f}@{args.values[r['chosen']]}"
                     for c, r in zip(categories, loco["folds"])))
    print(f"chosen on all scenes: {args.values[chosen_all]}")
    if args.output:
        for fold in kfold["folds"] + loco["folds"]:
            fold["chosen"] = args.values[fold["chosen"]]
        # Written whole or not at all: a temporary file beside it, renamed.
        partial = args.output + ".partial"
        with open(partial, "w") as f:
            json.dump({"option": args.option, "values": args.values, "scenes": len(names),
                       "categories": categories, "kfold": kfold,
                       "leave_one_category_out": dict(loco, categories=categories),
                       "chosen_on_all": args.values[chosen_all], "sensitivity": sensitivity},
                      f, indent=1)
        os.replace(partial, args.output)


if __name__ == "__main__":
    main()
