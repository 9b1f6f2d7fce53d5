#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/common/shard.h"

namespace sqgrasp {

/// How a reachability map is sampled (thesis ch. 4.3, Algorithm 1;
/// Reuleaux): the cube of half-side radius_m around the base origin is cut
/// into voxels of resolution_m; around each voxel centre c, poses on a sphere
/// of radius resolution_m / 2 point at c (their z axis towards c), at
/// azimuth_samples × elevation_samples directions (Reuleaux: 10 × 5 = 50),
/// each with roll_samples rolls about z.
struct ReachMapOptions {
  double resolution_m = 0.08;
  double radius_m = 1.0;
  int azimuth_samples = 10;
  int elevation_samples = 5;
  int roll_samples = 1;
  /// Threads for the build (0: all cores).
  int num_threads = 0;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
  int poses_per_sphere() const { return azimuth_samples * elevation_samples * roll_samples; }
};

/// The pose set of a map's sphere: unit directions u (from the centre to the
/// pose; the pose's z axis is −u) and rolls, in the order the map stores them.
/// Elevations are at the centres of equal bands of (−π/2, π/2), azimuths at
/// k·2π/azimuth_samples, rolls at k·2π/roll_samples.
struct SpherePose {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double roll_rad = 0.0;
};
std::vector<SpherePose> SpherePoses(const ReachMapOptions& options);

/// The tip pose X_B6 of pose `k` on the sphere around `center_B`.
Eigen::Isometry3d SpherePoseTransform(const ReachMapOptions& options, const SpherePose& pose,
                                      const Eigen::Vector3d& center_B);

/// A reachability map: per voxel the reachability index RI = 100·R/N (R of
/// the N poses on its sphere have an IK solution within the joint limits)
/// and, for each reachable pose, one joint solution. Immutable; queries are
/// O(1) and thread-safe.
class ReachabilityMap {
 public:
  ReachabilityMap() = default;

  const std::string& robot() const { return robot_; }
  const ReachMapOptions& options() const { return options_; }
  /// Voxels per axis, and their count.
  int cells_per_axis() const { return n_; }
  std::size_t num_voxels() const { return ri_.size(); }
  std::size_t num_reachable_poses() const { return pose_index_.size(); }
  /// Joints per stored solution.
  int dof() const { return dof_; }
  /// Whether the map's build checked self-collision (and the robot's floor,
  /// when it has one).
  bool self_collision_checked() const { return self_collision_checked_; }
  /// The voxels this map was built for: {0, 1} for a whole map. A shard
  /// (Build() with a shard) has the whole grid, but its other voxels hold
  /// nothing; it is for saving and Merge(), not for queries.
  const Shard& shard() const { return shard_; }
  /// Whether this is a shard of a map, not a whole one.
  bool is_shard() const { return !shard_.whole(); }

  /// Centre of voxel (i, j, k), base frame, metres.
  Eigen::Vector3d VoxelCenter(int i, int j, int k) const;
  /// RI (0–100) of the voxel that holds p_B; 0 outside the map.
  double Reachability(const Eigen::Vector3d& p_B) const;

  /// The stored pose nearest in orientation to X_B6 on the sphere X_B6
  /// points at (its position plus resolution/2 along its z axis, as the map
  /// files poses), and its joint solution (an IK seed); empty when that
  /// voxel has none.
  struct Seed {
    int pose = -1;      ///< index in SpherePoses()
    Eigen::VectorXd q;  ///< dof() joint angles
  };
  std::optional<Seed> NearestSeed(const Eigen::Isometry3d& X_B6) const;

  /// Whether X_BT, quantised to the map's pose set (the sphere it points at,
  /// the nearest of its SpherePoses() in orientation), is a reachable pose.
  /// O(poses per sphere).
  bool PoseReachable(const Eigen::Isometry3d& X_BT) const;

  /// Calls visit(center_B, X_B6, q) for every reachable pose, in voxel order:
  /// the sphere's centre, the stored pose and its joint solution.
  void VisitReachablePoses(
      const std::function<void(const Eigen::Vector3d& center_B, const Eigen::Isometry3d& X_B6,
                               const Eigen::VectorXd& q)>& visit) const;

  /// RI histogram: counts of voxels with RI in [0, 10), [10, 20), ...,
  /// [90, 100]; voxels with RI = 0 in the first bin.
  std::vector<std::size_t> Histogram() const;

  /// The map in sqgrasp's own binary format: magic, format version,
  /// header (robot, sampling, grid), the arrays, and an FNV-1a checksum.
  /// A shard has its own magic (SQGRSHD) and its index and count after the
  /// version, so that it cannot be read as a map.
  /// Write it with an atomic writer (the CLI does).
  std::string Serialize() const;
  /// Reads bytes written by Serialize() for a whole map; `source` names
  /// them in messages.
  /// @throws std::invalid_argument naming the source for a foreign,
  /// truncated, corrupt or newer-version map, and for a shard (merge the
  /// shards first).
  static ReachabilityMap Deserialize(const std::string& bytes, const std::string& source);
  /// Deserialize() of a file.
  /// @throws std::invalid_argument also for a missing or unreadable file.
  static ReachabilityMap Load(const std::string& path);
  /// Reads bytes written by Serialize() for a shard.
  /// @throws std::invalid_argument as Deserialize(), and for a whole map or
  /// a shard with poses in voxels that are not its own.
  static ReachabilityMap DeserializeShard(const std::string& bytes, const std::string& source);
  /// DeserializeShard() of a file.
  static ReachabilityMap LoadShard(const std::string& path);

  /// Progress of a build: voxels done, voxels in all.
  using Progress = std::function<void(std::size_t done, std::size_t total)>;
  /// The per-pose test of a build: true when the tool pose X_BT has an
  /// admissible joint solution (within limits and, if the build checks it,
  /// collision-free), written to *q. Called from several threads at once.
  using PoseSolver = std::function<bool(const Eigen::Isometry3d& X_BT, Eigen::VectorXd* q)>;
  /// What a build needs to know of the arm: its name, joint count, the
  /// per-pose test, and a sphere outside which no tool position is
  /// reachable (voxels farther out are skipped without a call).
  struct Arm {
    std::string name;
    int dof = 0;
    PoseSolver solve;
    Eigen::Vector3d reach_center_B = Eigen::Vector3d::Zero();
    double max_reach_m = 0.0;
    bool collision_checked = false;
  };
  /// Thesis Algorithm 1: every pose of every sphere through arm.solve, RI =
  /// 100·R/N per voxel, the first solution of each reachable pose stored.
  /// Deterministic for given options and a deterministic solver, whatever
  /// the thread count. With a `shard` other than {0, 1}, only the voxels v
  /// (index (k·n + j)·n + i) with v % shard.count == shard.index are built
  /// (progress counts those): Merge() of all shards is the whole map, byte
  /// for byte.
  /// @throws std::invalid_argument for bad options, a bad arm description
  /// or a shard that does not exist.
  static ReachabilityMap Build(const Arm& arm, const ReachMapOptions& options,
                               const Progress& progress = {}, const Shard& shard = {});
  /// The whole map from all shards of one build, in any order: what Build()
  /// without a shard makes. `names` (one per part, or none) name the parts
  /// in messages.
  /// @throws std::invalid_argument naming the part for a whole map, shards of
  /// different builds (robot, sampling, joints, collision checks, shard
  /// count), a shard given twice or a missing one.
  static ReachabilityMap Merge(const std::vector<ReachabilityMap>& parts,
                               const std::vector<std::string>& names = {});

 private:
  int VoxelIndex(const Eigen::Vector3d& p_B) const;  // −1 outside
  // Deserialize() (shard false) and DeserializeShard() (shard true).
  static ReachabilityMap ReadMap(const std::string& bytes, const std::string& source, bool shard);
  // A map file's bytes.
  static std::string ReadMapFile(const std::string& path);

  std::string robot_;
  ReachMapOptions options_;
  int n_ = 0;
  int dof_ = 0;
  double min_ = 0.0;  // lower corner on every axis, metres
  bool self_collision_checked_ = false;
  Shard shard_;
  std::vector<float> ri_;                  // per voxel
  std::vector<std::uint32_t> first_pose_;  // per voxel + 1: [first, next) in pose_index_
  std::vector<std::uint16_t> pose_index_;  // per reachable pose: index in SpherePoses()
  std::vector<float> joints_;              // dof_ per reachable pose
  std::vector<SpherePose> sphere_poses_;
  std::vector<Eigen::Matrix3d> sphere_rotations_;  // per sphere pose: independent of the centre
};

}  // namespace sqgrasp
