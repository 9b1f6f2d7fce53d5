#include "sqgrasp/robot/base_placement.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/common/parallel.h"

namespace sqgrasp {
namespace {

// Best first: IK count (unverified last), map count, mean RI, grid order.
bool Better(const BasePlacement& a, std::size_t ia, const BasePlacement& b, std::size_t ib) {
  if (a.ik_reachable != b.ik_reachable) return a.ik_reachable > b.ik_reachable;
  if (a.map_reachable != b.map_reachable) return a.map_reachable > b.map_reachable;
  if (a.mean_ri != b.mean_ri) return a.mean_ri > b.mean_ri;
  return ia < ib;
}

}  // namespace

void BasePlacementOptions::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    CheckOption(false, "BasePlacementOptions", field, value, rule);
  };
  if (!std::isfinite(floor_z_m) || std::abs(floor_z_m) > 100.0) {
    fail("floor_z_m", floor_z_m, "it must be a finite height within 100 m");
  }
  if (!(resolution_m >= 0.005 && resolution_m <= 1.0)) {
    fail("resolution_m", resolution_m, "it must be in [0.005, 1] m");
  }
  if (yaw_samples < 1 || yaw_samples > 720) fail("yaw_samples", yaw_samples, "use 1-720");
  if (verify_candidates < 0 || verify_candidates > 100000) {
    fail("verify_candidates", verify_candidates, "use 0-100000");
  }
  if (top < 1 || top > 100000) fail("top", top, "use 1-100000");
  if (num_threads < 0) fail("num_threads", num_threads, "it must be >= 0 (0: all cores)");
}

std::vector<BasePlacement> RankBasePlacements(const ReachabilityMap& map, const RobotModel& robot,
                                              const std::vector<Eigen::Isometry3d>& X_WT,
                                              const BasePlacementOptions& options) {
  options.Validate();
  if (X_WT.empty()) {
    throw std::invalid_argument("RankBasePlacements(): no task poses; give at least one.");
  }
  if (map.robot() != robot.name() || map.dof() != robot.dof()) {
    throw std::invalid_argument("RankBasePlacements(): the map is for " + map.robot() +
                                ", the robot is " + robot.name() + "; build the map for it.");
  }
  // Candidate positions: the grid over the tasks' xy box grown by the reach
  // (a base farther than max_reach from every task reaches none of them).
  const double reach = robot.max_reach_m() + robot.reach_center_B().norm();
  Eigen::Vector2d lo = X_WT.front().translation().head<2>(), hi = lo;
  for (const Eigen::Isometry3d& X : X_WT) {
    if (!X.matrix().allFinite()) {
      throw std::invalid_argument("RankBasePlacements(): a task pose is not finite.");
    }
    lo = lo.cwiseMin(X.translation().head<2>());
    hi = hi.cwiseMax(X.translation().head<2>());
  }
  lo.array() -= reach;
  hi.array() += reach;
  const int nx = static_cast<int>(std::floor((hi.x() - lo.x()) / options.resolution_m)) + 1;
  const int ny = static_cast<int>(std::floor((hi.y() - lo.y()) / options.resolution_m)) + 1;
  if (static_cast<double>(nx) * ny * options.yaw_samples > 5e7) {
    throw std::invalid_argument("RankBasePlacements(): " + std::to_string(nx) + " x " +
                                std::to_string(ny) + " positions x " +
                                std::to_string(options.yaw_samples) +
                                " headings is too many; use a coarser resolution.");
  }
  const std::size_t num_candidates = static_cast<std::size_t>(nx) * ny * options.yaw_samples;
  auto base_pose = [&](std::size_t c) {
    const int yaw_k = static_cast<int>(c % options.yaw_samples);
    const std::size_t cell = c / options.yaw_samples;
    const int i = static_cast<int>(cell % nx), j = static_cast<int>(cell / nx);
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    const double yaw = 2.0 * kPi * yaw_k / options.yaw_samples;
    X_WB.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WB.translation() = Eigen::Vector3d(lo.x() + i * options.resolution_m,
                                         lo.y() + j * options.resolution_m, options.floor_z_m);
    return std::make_pair(X_WB, yaw);
  };

  // Map scores of every candidate (cheap: a voxel lookup per task).
  std::vector<int> map_count(num_candidates, 0);
  std::vector<float> mean_ri(num_candidates, 0.0f);
  ParallelFor(num_candidates, options.num_threads, 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c != end; ++c) {
      const Eigen::Isometry3d X_BW = base_pose(c).first.inverse();
      int count = 0;
      double ri = 0.0;
      for (const Eigen::Isometry3d& X : X_WT) {
        const Eigen::Isometry3d X_BT = X_BW * X;
        ri += map.Reachability(X_BT.translation());
        count += map.PoseReachable(X_BT);
      }
      map_count[c] = count;
      mean_ri[c] = static_cast<float>(ri / X_WT.size());
    }
  });

  // The best by the map, then the exact check of the leading ones.
  std::vector<std::size_t> order(num_candidates);
  std::iota(order.begin(), order.end(), 0);
  auto map_better = [&](std::size_t a, std::size_t b) {
    if (map_count[a] != map_count[b]) return map_count[a] > map_count[b];
    if (mean_ri[a] != mean_ri[b]) return mean_ri[a] > mean_ri[b];
    return a < b;
  };
  const std::size_t keep = std::min(
      num_candidates, static_cast<std::size_t>(std::max(options.top, options.verify_candidates)));
  std::partial_sort(order.begin(), order.begin() + keep, order.end(), map_better);
  order.resize(keep);

  std::vector<BasePlacement> placements(keep);
  const std::vector<Plane> no_obstacles;
  ParallelForEach(keep, options.num_threads, [&](std::size_t r) {
    const std::size_t c = order[r];
    BasePlacement& placement = placements[r];
    std::tie(placement.X_WB, placement.yaw_rad) = base_pose(c);
    placement.map_reachable = map_count[c];
    placement.mean_ri = mean_ri[c];
    const Eigen::Isometry3d X_BW = placement.X_WB.inverse();
    const bool verify = static_cast<int>(r) < options.verify_candidates;
    int reached = 0;
    for (const Eigen::Isometry3d& X : X_WT) {
      const Eigen::Isometry3d X_BT = X_BW * X;
      placement.task_ri.push_back(map.Reachability(X_BT.translation()));
      if (verify) {
        std::optional<ReachabilityMap::Seed> seed = map.NearestSeed(X_BT);
        const bool ok =
            robot.CollisionFreeSolution(X_BT, no_obstacles, seed ? &seed->q : nullptr).has_value();
        placement.task_reached.push_back(ok);
        reached += ok;
      }
    }
    placement.ik_reachable = verify ? reached : -1;
  });
  std::vector<std::size_t> rank(keep);
  std::iota(rank.begin(), rank.end(), 0);
  std::sort(rank.begin(), rank.end(), [&](std::size_t a, std::size_t b) {
    return Better(placements[a], order[a], placements[b], order[b]);
  });
  std::vector<BasePlacement> result;
  for (std::size_t r = 0; r < rank.size() && static_cast<int>(r) < options.top; ++r) {
    result.push_back(std::move(placements[rank[r]]));
  }
  return result;
}

}  // namespace sqgrasp
