#include "sqgrasp/robot/reach_map.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/assert.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/common/hash.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/common/parallel.h"

namespace sqgrasp {
namespace {

constexpr char kMagic[8] = {'S', 'Q', 'G', 'R', 'M', 'A', 'P', '\0'};
// A shard of a map (Build() with a shard): the same layout with the shard's
// index and count after the version.
constexpr char kShardMagic[8] = {'S', 'Q', 'G', 'R', 'S', 'H', 'D', '\0'};
// Version 2: the joint count in the header (any arm, not only six joints).
constexpr std::uint32_t kFormatVersion = 2;

// The grid of a map: cells per axis, and the lower corner on every axis,
// metres (the cube of half-side radius_m, rounded up to whole voxels).
int CellsPerAxis(const ReachMapOptions& options) {
  return static_cast<int>(std::ceil(2.0 * options.radius_m / options.resolution_m - 1e-9));
}
double GridMin(const ReachMapOptions& options, int cells_per_axis) {
  return -0.5 * cells_per_axis * options.resolution_m;
}

// RI = 100·R/N of a voxel with R of its N poses reachable, as a map stores it.
float ReachabilityIndex(std::size_t reachable, int poses_per_sphere) {
  return static_cast<float>(100.0 * reachable / poses_per_sphere);
}

template <typename T>
void Put(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
void PutArray(std::string* out, const std::vector<T>& values) {
  out->append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

// Reads fixed-size fields from a byte string; every read is bounds-checked.
class Reader {
 public:
  Reader(const std::string& bytes, std::size_t end, const std::string& source)
      : bytes_(bytes), end_(end), source_(source) {}
  template <typename T>
  T Get(const char* what) {
    T value;
    Need(sizeof(T), what);
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  template <typename T>
  std::vector<T> GetArray(std::uint64_t count, const char* what) {
    if (count > (end_ - at_) / sizeof(T)) Truncated(what);
    std::vector<T> values(count);
    // An empty vector's data() may be null, which memcpy() must not get.
    if (count > 0) std::memcpy(values.data(), bytes_.data() + at_, count * sizeof(T));
    at_ += count * sizeof(T);
    return values;
  }
  std::string GetString(std::uint32_t size, const char* what) {
    Need(size, what);
    std::string value = bytes_.substr(at_, size);
    at_ += size;
    return value;
  }
  std::size_t position() const { return at_; }

 private:
  void Need(std::size_t size, const char* what) {
    if (size > end_ - at_) Truncated(what);
  }
  [[noreturn]] void Truncated(const char* what) {
    throw std::invalid_argument("reachability map " + source_ + ": truncated in the " + what +
                                "; the file is incomplete, build it again.");
  }
  const std::string& bytes_;
  std::size_t end_;
  std::size_t at_ = 0;
  std::string source_;
};

// Throws the reader's error for a map that is not sound.
struct CorruptMap {
  const std::string& source;
  [[noreturn]] void operator()(const std::string& problem) const {
    throw std::invalid_argument("reachability map " + source + ": " + problem);
  }
};

// What a map file's header says, checked against itself: the sampling
// options, the grid they make (exactly as Build() makes it) and the counts.
struct MapHeader {
  std::string robot;
  ReachMapOptions options;
  int cells_per_axis = 0;
  int dof = 0;
  double grid_min_m = 0.0;
  bool self_collision_checked = false;
  Shard shard;
  std::uint64_t num_voxels = 0;
  std::uint64_t num_poses = 0;
};

MapHeader ReadMapHeader(Reader* in, bool shard, const CorruptMap& bad) {
  in->GetString(sizeof(kMagic), "header");
  const auto version = in->Get<std::uint32_t>("header");
  if (version != kFormatVersion) {
    bad("format version " + std::to_string(version) + ", this sqgrasp reads version " +
        std::to_string(kFormatVersion) + "; build the map again.");
  }
  MapHeader header;
  if (shard) {
    const auto index = in->Get<std::uint32_t>("header");
    const auto count = in->Get<std::uint32_t>("header");
    if (count < 2 || count > 100000 || index >= count) {
      bad("corrupt header (shard " + std::to_string(index) + " of " + std::to_string(count) + ").");
    }
    header.shard = Shard{static_cast<int>(index), static_cast<int>(count)};
  }
  const auto name_size = in->Get<std::uint32_t>("header");
  if (name_size > 256) bad("robot name of " + std::to_string(name_size) + " bytes; corrupt file.");
  header.robot = in->GetString(name_size, "header");
  header.options.resolution_m = in->Get<double>("header");
  header.options.radius_m = in->Get<double>("header");
  header.options.azimuth_samples = in->Get<std::int32_t>("header");
  header.options.elevation_samples = in->Get<std::int32_t>("header");
  header.options.roll_samples = in->Get<std::int32_t>("header");
  header.cells_per_axis = in->Get<std::int32_t>("header");
  header.dof = in->Get<std::int32_t>("header");
  header.grid_min_m = in->Get<double>("header");
  const auto collision_checked = in->Get<std::uint8_t>("header");
  header.num_voxels = in->Get<std::uint64_t>("header");
  header.num_poses = in->Get<std::uint64_t>("header");
  const ReachMapOptions& options = header.options;
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    bad(std::string("corrupt header (") + e.what() + ")");
  }
  if (header.dof < 1 || header.dof > 32) {
    bad("corrupt header (" + std::to_string(header.dof) + " joints).");
  }
  if (collision_checked > 1) {
    bad("corrupt header (collision flag " + std::to_string(collision_checked) + ", not 0 or 1).");
  }
  header.self_collision_checked = collision_checked == 1;
  const int n = header.cells_per_axis;
  const int cells = CellsPerAxis(options);
  if (n != cells || header.grid_min_m != GridMin(options, cells)) {
    bad("corrupt header (a grid of " + std::to_string(n) + " cells per axis from " +
        FormatNumber(header.grid_min_m) + " m; radius " + FormatNumber(options.radius_m) +
        " m and resolution " + FormatNumber(options.resolution_m) + " m make " +
        std::to_string(cells) + " from " + FormatNumber(GridMin(options, cells)) + " m).");
  }
  if (header.num_voxels != static_cast<std::uint64_t>(n) * n * n ||
      header.num_poses >
          header.num_voxels * static_cast<std::uint64_t>(options.poses_per_sphere())) {
    bad("corrupt header (grid of " + std::to_string(n) + " per axis, " +
        std::to_string(header.num_voxels) + " voxels, " + std::to_string(header.num_poses) +
        " poses).");
  }
  return header;
}

// The arrays must agree with each other (a checksum only guards against
// accidents): offsets that cover the poses, an RI per voxel that matches its
// count, increasing pose indices in range, finite joint solutions (Build()
// stores only those: they are IK seeds).
void CheckMapArrays(const std::vector<float>& ri, const std::vector<std::uint32_t>& first_pose,
                    const std::vector<std::uint16_t>& pose_index, const std::vector<float>& joints,
                    int per_sphere, std::uint64_t num_poses, int dof, const CorruptMap& bad) {
  const std::size_t num_voxels = ri.size();
  if (first_pose.front() != 0 || first_pose.back() != num_poses) {
    bad("pose offsets do not cover the poses; corrupt file.");
  }
  for (std::size_t v = 0; v < num_voxels; ++v) {
    const std::uint32_t count = first_pose[v + 1] - first_pose[v];
    if (first_pose[v + 1] < first_pose[v] || count > static_cast<std::uint32_t>(per_sphere) ||
        ri[v] != ReachabilityIndex(count, per_sphere)) {
      bad("voxel " + std::to_string(v) + " is inconsistent; corrupt file.");
    }
  }
  for (std::size_t v = 0; v < num_voxels; ++v) {
    for (std::uint32_t i = first_pose[v]; i < first_pose[v + 1]; ++i) {
      if (pose_index[i] >= per_sphere) bad("a pose index is out of range; corrupt file.");
      if (i > first_pose[v] && pose_index[i] <= pose_index[i - 1]) {
        bad("voxel " + std::to_string(v) + "'s pose indices are not increasing; corrupt file.");
      }
    }
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (!std::isfinite(joints[i])) {
      bad("joint angle " + std::to_string(i % dof) + " of reachable pose " +
          std::to_string(i / dof) + " is not finite; corrupt file.");
    }
  }
}

}  // namespace

void ReachMapOptions::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    CheckOption(false, "ReachMapOptions", field, value, rule);
  };
  if (!(resolution_m >= 0.005 && resolution_m <= 1.0)) {
    fail("resolution_m", resolution_m, "it must be in [0.005, 1] m");
  }
  if (!(radius_m >= resolution_m && radius_m <= 5.0)) {
    fail("radius_m", radius_m, "it must be in [resolution_m, 5] m");
  }
  if (std::ceil(2.0 * radius_m / resolution_m) > 1000) {
    fail("radius_m / resolution_m", radius_m / resolution_m,
         "the grid may have at most 1000 "
         "voxels per axis");
  }
  if (azimuth_samples < 1 || azimuth_samples > 360) {
    fail("azimuth_samples", azimuth_samples, "it must be in [1, 360]");
  }
  if (elevation_samples < 1 || elevation_samples > 180) {
    fail("elevation_samples", elevation_samples, "it must be in [1, 180]");
  }
  if (roll_samples < 1 || roll_samples > 36)
    fail("roll_samples", roll_samples, "it must be in [1, 36]");
  if (poses_per_sphere() > 65535) {
    fail("poses per sphere", poses_per_sphere(), "it must be at most 65535");
  }
  if (num_threads < 0) fail("num_threads", num_threads, "it must be >= 0 (0: all cores)");
}

std::vector<SpherePose> SpherePoses(const ReachMapOptions& options) {
  std::vector<SpherePose> poses;
  for (int e = 0; e < options.elevation_samples; ++e) {
    const double elevation = -0.5 * kPi + (e + 0.5) * kPi / options.elevation_samples;
    for (int a = 0; a < options.azimuth_samples; ++a) {
      const double azimuth = a * 2.0 * kPi / options.azimuth_samples;
      const Eigen::Vector3d u(std::cos(elevation) * std::cos(azimuth),
                              std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      for (int r = 0; r < options.roll_samples; ++r) {
        poses.push_back({u, r * 2.0 * kPi / options.roll_samples});
      }
    }
  }
  return poses;
}

Eigen::Isometry3d SpherePoseTransform(const ReachMapOptions& options, const SpherePose& pose,
                                      const Eigen::Vector3d& center_B) {
  const Eigen::Vector3d z = -pose.direction;
  // x: the base's z projected normal to the approach (x along the world
  // x when the approach is vertical), then the roll about z.
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - z.z() * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX() - z.x() * z;
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R * Eigen::AngleAxisd(pose.roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = center_B + 0.5 * options.resolution_m * pose.direction;
  return X;
}

Eigen::Vector3d ReachabilityMap::VoxelCenter(int i, int j, int k) const {
  const double res = options_.resolution_m;
  return Eigen::Vector3d(min_ + (i + 0.5) * res, min_ + (j + 0.5) * res, min_ + (k + 0.5) * res);
}

int ReachabilityMap::VoxelIndex(const Eigen::Vector3d& p_B) const {
  if (n_ == 0 || !p_B.allFinite()) return -1;
  const Eigen::Vector3d cell = (p_B.array() - min_) / options_.resolution_m;
  if ((cell.array() < 0.0).any() || (cell.array() >= n_).any()) return -1;
  const int i = static_cast<int>(cell.x()), j = static_cast<int>(cell.y()),
            k = static_cast<int>(cell.z());
  return (k * n_ + j) * n_ + i;
}

double ReachabilityMap::Reachability(const Eigen::Vector3d& p_B) const {
  const int v = VoxelIndex(p_B);
  return v < 0 ? 0.0 : ri_[v];
}

std::optional<ReachabilityMap::Seed> ReachabilityMap::NearestSeed(
    const Eigen::Isometry3d& X_B6) const {
  // The map files a pose under the sphere it points at.
  const int v = VoxelIndex(X_B6.translation() + 0.5 * options_.resolution_m * X_B6.linear().col(2));
  if (v < 0 || first_pose_[v] == first_pose_[v + 1]) return std::nullopt;
  // At most poses_per_sphere() candidates: constant time for a given map.
  const Eigen::Matrix3d R = X_B6.linear();
  double best = -1e9;
  Seed seed;
  for (std::uint32_t i = first_pose_[v]; i < first_pose_[v + 1]; ++i) {
    const Eigen::Matrix3d& S = sphere_rotations_[pose_index_[i]];
    const double alignment = (R.array() * S.array()).sum();  // trace(Rᵀ S)
    if (alignment > best) {
      best = alignment;
      seed.pose = pose_index_[i];
      seed.q.resize(dof_);
      for (int j = 0; j < dof_; ++j) seed.q[j] = joints_[std::size_t{i} * dof_ + j];
    }
  }
  return seed;
}

bool ReachabilityMap::PoseReachable(const Eigen::Isometry3d& X_BT) const {
  const int v = VoxelIndex(X_BT.translation() + 0.5 * options_.resolution_m * X_BT.linear().col(2));
  if (v < 0 || first_pose_[v] == first_pose_[v + 1]) return false;
  const Eigen::Matrix3d R = X_BT.linear();
  double best = -1e9;
  std::uint16_t nearest = 0;
  for (std::size_t k = 0; k < sphere_rotations_.size(); ++k) {
    const double alignment = (R.array() * sphere_rotations_[k].array()).sum();  // trace(Rᵀ S)
    if (alignment > best) {
      best = alignment;
      nearest = static_cast<std::uint16_t>(k);
    }
  }
  // A voxel's pose indices are stored in increasing order.
  return std::binary_search(pose_index_.begin() + first_pose_[v],
                            pose_index_.begin() + first_pose_[v + 1], nearest);
}

void ReachabilityMap::VisitReachablePoses(
    const std::function<void(const Eigen::Vector3d&, const Eigen::Isometry3d&,
                             const Eigen::VectorXd&)>& visit) const {
  Eigen::VectorXd q(dof_);
  for (std::size_t v = 0; v < ri_.size(); ++v) {
    if (first_pose_[v] == first_pose_[v + 1]) continue;
    const int i = static_cast<int>(v % n_), j = static_cast<int>((v / n_) % n_),
              k = static_cast<int>(v / (static_cast<std::size_t>(n_) * n_));
    const Eigen::Vector3d c = VoxelCenter(i, j, k);
    for (std::uint32_t p = first_pose_[v]; p < first_pose_[v + 1]; ++p) {
      for (int a = 0; a < dof_; ++a) q[a] = joints_[std::size_t{p} * dof_ + a];
      visit(c, SpherePoseTransform(options_, sphere_poses_[pose_index_[p]], c), q);
    }
  }
}

std::vector<std::size_t> ReachabilityMap::Histogram() const {
  std::vector<std::size_t> bins(10, 0);
  for (const float ri : ri_) bins[std::min(9, static_cast<int>(ri / 10.0f))]++;
  return bins;
}

ReachabilityMap ReachabilityMap::Build(const Arm& arm, const ReachMapOptions& options,
                                       const Progress& progress, const Shard& shard) {
  options.Validate();
  shard.Validate("ReachabilityMap::Build()");
  if (arm.name.empty() || arm.name.size() > 256) {
    throw std::invalid_argument(
        "ReachabilityMap::Build(): the arm's name must have 1-256 "
        "characters.");
  }
  if (arm.dof < 1 || arm.dof > 32 || !arm.solve || !arm.reach_center_B.allFinite() ||
      !(arm.max_reach_m > 0.0 && std::isfinite(arm.max_reach_m))) {
    throw std::invalid_argument("ReachabilityMap::Build(): arm " + arm.name +
                                " needs 1-32 joints, a solver and a finite positive reach.");
  }
  ReachabilityMap map;
  map.robot_ = arm.name;
  map.options_ = options;
  map.dof_ = arm.dof;
  map.self_collision_checked_ = arm.collision_checked;
  map.shard_ = shard;
  map.n_ = CellsPerAxis(options);
  map.min_ = GridMin(options, map.n_);
  map.sphere_poses_ = SpherePoses(options);
  for (const SpherePose& pose : map.sphere_poses_) {
    map.sphere_rotations_.push_back(
        SpherePoseTransform(options, pose, Eigen::Vector3d::Zero()).linear());
  }
  const std::size_t num_voxels = static_cast<std::size_t>(map.n_) * map.n_ * map.n_;
  const int per_sphere = options.poses_per_sphere();
  // A voxel whose every sphere pose is out of reach is skipped.
  const double skip_beyond =
      arm.max_reach_m + 0.5 * options.resolution_m + 0.5 * std::sqrt(3.0) * options.resolution_m;

  // Per voxel: the reachable pose indices and their first solution.
  std::vector<std::vector<std::uint16_t>> reachable(num_voxels);
  std::vector<std::vector<float>> joints(num_voxels);
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  const std::size_t shard_voxels = shard.Size(num_voxels);
  auto build_voxel = [&](std::size_t v, Eigen::VectorXd* q) {
    const int i = static_cast<int>(v % map.n_), j = static_cast<int>((v / map.n_) % map.n_),
              k = static_cast<int>(v / (static_cast<std::size_t>(map.n_) * map.n_));
    const Eigen::Vector3d c = map.VoxelCenter(i, j, k);
    if ((c - arm.reach_center_B).norm() <= skip_beyond) {
      for (int p = 0; p < per_sphere; ++p) {
        if (!arm.solve(SpherePoseTransform(options, map.sphere_poses_[p], c), q)) continue;
        SQGRASP_DEMAND(q->size() == arm.dof && q->allFinite(),
                       "the IK solver of " << arm.name << " returned " << q->size()
                                           << " joint angles (finite: " << q->allFinite()
                                           << ") for an arm of " << arm.dof << " joints");
        reachable[v].push_back(static_cast<std::uint16_t>(p));
        for (int a = 0; a < arm.dof; ++a) joints[v].push_back(static_cast<float>((*q)[a]));
      }
    }
    const std::size_t count = ++done;
    if (progress && (count % 256 == 0 || count == shard_voxels)) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(count, shard_voxels);
    }
  };
  // The shard's voxels: shard.index + s·shard.count for s < shard_voxels.
  const std::size_t stride = static_cast<std::size_t>(shard.count);
  ParallelFor(shard_voxels, options.num_threads, 16, [&](std::size_t begin, std::size_t end) {
    Eigen::VectorXd q(arm.dof);
    for (std::size_t s = begin; s != end; ++s) build_voxel(shard.index + s * stride, &q);
  });
  // Merge in voxel order: the same map whatever the scheduling.
  map.ri_.resize(num_voxels);
  map.first_pose_.assign(num_voxels + 1, 0);
  for (std::size_t v = 0; v < num_voxels; ++v) {
    map.ri_[v] = ReachabilityIndex(reachable[v].size(), per_sphere);
    map.first_pose_[v + 1] = map.first_pose_[v] + static_cast<std::uint32_t>(reachable[v].size());
    map.pose_index_.insert(map.pose_index_.end(), reachable[v].begin(), reachable[v].end());
    map.joints_.insert(map.joints_.end(), joints[v].begin(), joints[v].end());
  }
  return map;
}

std::string ReachabilityMap::Serialize() const {
  std::string out(is_shard() ? kShardMagic : kMagic, sizeof(kMagic));
  Put(&out, kFormatVersion);
  if (is_shard()) {
    Put(&out, static_cast<std::uint32_t>(shard_.index));
    Put(&out, static_cast<std::uint32_t>(shard_.count));
  }
  Put(&out, static_cast<std::uint32_t>(robot_.size()));
  out += robot_;
  Put(&out, options_.resolution_m);
  Put(&out, options_.radius_m);
  Put(&out, static_cast<std::int32_t>(options_.azimuth_samples));
  Put(&out, static_cast<std::int32_t>(options_.elevation_samples));
  Put(&out, static_cast<std::int32_t>(options_.roll_samples));
  Put(&out, static_cast<std::int32_t>(n_));
  Put(&out, static_cast<std::int32_t>(dof_));
  Put(&out, min_);
  Put(&out, static_cast<std::uint8_t>(self_collision_checked_));
  Put(&out, static_cast<std::uint64_t>(ri_.size()));
  Put(&out, static_cast<std::uint64_t>(pose_index_.size()));
  PutArray(&out, ri_);
  PutArray(&out, first_pose_);
  PutArray(&out, pose_index_);
  PutArray(&out, joints_);
  Put(&out, Fnv1a(out.data(), out.size()));
  return out;
}

ReachabilityMap ReachabilityMap::Deserialize(const std::string& bytes, const std::string& source) {
  return ReadMap(bytes, source, false);
}

ReachabilityMap ReachabilityMap::DeserializeShard(const std::string& bytes,
                                                  const std::string& source) {
  return ReadMap(bytes, source, true);
}

ReachabilityMap ReachabilityMap::ReadMap(const std::string& bytes, const std::string& source,
                                         bool shard) {
  const CorruptMap bad{source};
  const bool map_magic =
      bytes.size() >= sizeof(kMagic) && std::memcmp(bytes.data(), kMagic, 8) == 0;
  const bool shard_magic =
      bytes.size() >= sizeof(kMagic) && std::memcmp(bytes.data(), kShardMagic, 8) == 0;
  if (shard && map_magic) {
    bad("a whole map, not a shard of one (SQGRMAP, not SQGRSHD); merge only the shards of "
        "`sqgrasp reach build --shard I/N`.");
  }
  if (!shard && shard_magic) {
    std::uint32_t index = 0, count = 0;
    if (bytes.size() >= sizeof(kMagic) + 12) {
      std::memcpy(&index, bytes.data() + sizeof(kMagic) + 4, 4);
      std::memcpy(&count, bytes.data() + sizeof(kMagic) + 8, 4);
    }
    bad("shard " + std::to_string(index) + "/" + std::to_string(count) +
        " of a map, not a whole map; merge all shards with `sqgrasp reach merge -o MAP "
        "PART...` and use the merged map.");
  }
  if (bytes.size() < sizeof(kMagic) + 4 + 8 || !(shard ? shard_magic : map_magic)) {
    bad(shard ? "not a shard of an sqgrasp reachability map (no SQGRSHD header); build shards "
                "with `sqgrasp reach build --shard I/N`."
              : "not an sqgrasp reachability map (no SQGRMAP header); build one with `sqgrasp "
                "reach build`.");
  }
  const std::size_t body = bytes.size() - sizeof(std::uint64_t);
  Reader in(bytes, body, source);
  const MapHeader header = ReadMapHeader(&in, shard, bad);
  std::uint64_t stored_checksum;
  std::memcpy(&stored_checksum, bytes.data() + body, sizeof(stored_checksum));
  if (Fnv1a(bytes.data(), body) != stored_checksum) {
    bad("checksum mismatch; the file is corrupt or incomplete, build it again.");
  }
  ReachabilityMap map;
  map.robot_ = header.robot;
  map.options_ = header.options;
  map.n_ = header.cells_per_axis;
  map.dof_ = header.dof;
  map.min_ = header.grid_min_m;
  map.self_collision_checked_ = header.self_collision_checked;
  map.shard_ = header.shard;
  map.ri_ = in.GetArray<float>(header.num_voxels, "RI array");
  map.first_pose_ = in.GetArray<std::uint32_t>(header.num_voxels + 1, "pose offsets");
  map.pose_index_ = in.GetArray<std::uint16_t>(header.num_poses, "pose indices");
  map.joints_ = in.GetArray<float>(map.dof_ * header.num_poses, "joint solutions");
  if (in.position() != body) bad("trailing bytes after the arrays; corrupt file.");
  CheckMapArrays(map.ri_, map.first_pose_, map.pose_index_, map.joints_,
                 map.options_.poses_per_sphere(), header.num_poses, map.dof_, bad);
  // A shard holds poses only in its own voxels, as Build() writes it.
  for (std::size_t v = 0; v < map.ri_.size(); ++v) {
    if (!map.shard_.Holds(v) && map.first_pose_[v + 1] != map.first_pose_[v]) {
      bad("voxel " + std::to_string(v) + " is not in shard " + map.shard_.Name() +
          " but has poses; corrupt file.");
    }
  }
  map.sphere_poses_ = SpherePoses(map.options_);
  for (const SpherePose& pose : map.sphere_poses_) {
    map.sphere_rotations_.push_back(
        SpherePoseTransform(map.options_, pose, Eigen::Vector3d::Zero()).linear());
  }
  return map;
}

ReachabilityMap ReachabilityMap::Load(const std::string& path) {
  return Deserialize(ReadMapFile(path), path);
}

ReachabilityMap ReachabilityMap::LoadShard(const std::string& path) {
  return DeserializeShard(ReadMapFile(path), path);
}

std::string ReachabilityMap::ReadMapFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::invalid_argument("reachability map " + path + ": cannot be opened; check the path.");
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw std::invalid_argument("reachability map " + path + ": cannot be read.");
  return bytes.str();
}

ReachabilityMap ReachabilityMap::Merge(const std::vector<ReachabilityMap>& parts,
                                       const std::vector<std::string>& names) {
  if (!names.empty() && names.size() != parts.size()) {
    throw std::invalid_argument("ReachabilityMap::Merge(): " + std::to_string(names.size()) +
                                " names for " + std::to_string(parts.size()) + " parts.");
  }
  auto name = [&names](std::size_t k) {
    return names.empty() ? "part " + std::to_string(k) : names[k];
  };
  auto fail = [](const std::string& problem) {
    throw std::invalid_argument("ReachabilityMap::Merge(): " + problem);
  };
  if (parts.empty()) fail("no parts; pass every shard of the map.");
  const ReachabilityMap& first = parts.front();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const ReachabilityMap& part = parts[k];
    if (!part.is_shard()) fail(name(k) + " is a whole map, not a shard; merge only shards.");
    auto differs = [&](const std::string& what, const std::string& a, const std::string& b) {
      fail(name(k) + " and " + name(0) + " are shards of different builds: " + what + " " + a +
           " and " + b + "; merge the shards of one build.");
    };
    const ReachMapOptions &o = part.options_, &o0 = first.options_;
    if (part.robot_ != first.robot_) differs("robot", part.robot_, first.robot_);
    if (o.resolution_m != o0.resolution_m || o.radius_m != o0.radius_m) {
      differs("resolution and radius",
              FormatNumber(o.resolution_m) + " m, " + FormatNumber(o.radius_m) + " m",
              FormatNumber(o0.resolution_m) + " m, " + FormatNumber(o0.radius_m) + " m");
    }
    if (o.azimuth_samples != o0.azimuth_samples || o.elevation_samples != o0.elevation_samples ||
        o.roll_samples != o0.roll_samples) {
      auto sampling = [](const ReachMapOptions& x) {
        return std::to_string(x.azimuth_samples) + "x" + std::to_string(x.elevation_samples) + "x" +
               std::to_string(x.roll_samples);
      };
      differs("poses per sphere (azimuths x elevations x rolls)", sampling(o), sampling(o0));
    }
    if (part.dof_ != first.dof_) {
      differs("joints", std::to_string(part.dof_), std::to_string(first.dof_));
    }
    if (part.self_collision_checked_ != first.self_collision_checked_) {
      differs("collision checks", part.self_collision_checked_ ? "on" : "off",
              first.self_collision_checked_ ? "on" : "off");
    }
    if (part.shard_.count != first.shard_.count) {
      differs("shard counts", std::to_string(part.shard_.count),
              std::to_string(first.shard_.count));
    }
  }
  const int count = first.shard_.count;
  std::vector<const ReachabilityMap*> by_index(count, nullptr);
  std::vector<std::size_t> part_of(count, 0);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const int index = parts[k].shard_.index;
    if (by_index[index] != nullptr) {
      fail(name(part_of[index]) + " and " + name(k) + " are both shard " + parts[k].shard_.Name() +
           "; pass each shard once.");
    }
    by_index[index] = &parts[k];
    part_of[index] = k;
  }
  for (int i = 0; i < count; ++i) {
    if (by_index[i] == nullptr) {
      fail("shard " + Shard{i, count}.Name() + " is missing; pass all " + std::to_string(count) +
           " shards.");
    }
  }
  // Voxel by voxel from the shard that built it, in voxel order as Build().
  ReachabilityMap map = first;
  map.shard_ = Shard{};
  const std::size_t num_voxels = first.ri_.size();
  map.first_pose_.assign(num_voxels + 1, 0);
  map.pose_index_.clear();
  map.joints_.clear();
  for (std::size_t v = 0; v < num_voxels; ++v) {
    const ReachabilityMap& part = *by_index[v % count];
    const std::uint32_t begin = part.first_pose_[v], end = part.first_pose_[v + 1];
    map.ri_[v] = part.ri_[v];
    map.first_pose_[v + 1] = map.first_pose_[v] + (end - begin);
    map.pose_index_.insert(map.pose_index_.end(), part.pose_index_.begin() + begin,
                           part.pose_index_.begin() + end);
    map.joints_.insert(map.joints_.end(), part.joints_.begin() + std::size_t{begin} * map.dof_,
                       part.joints_.begin() + std::size_t{end} * map.dof_);
  }
  return map;
}

}  // namespace sqgrasp
