#include "sqgrasp/sim/physics.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/option_checks.h"

namespace sqgrasp::sim {
namespace {

constexpr double kGravity_m_s2 = 9.81;

// The world (DESIGN.md §7): the table's top is z = 0 of W, the workspace a
// 0.3 m square around the origin. The table is a MuJoCo plane (drawn 1 m
// square, colliding everywhere): against a box every convex part of every
// object is a narrow-phase candidate at every step (the box's bounding
// sphere holds them all), while a plane is tested per geom in O(1) and gives
// several contact points per part. Objects leave the workspace, and are
// removed, long before the plane's edge.
constexpr double kTableHalfSize_m = 0.5;
constexpr double kWorkspaceHalf_m = 0.15;
// An object whose origin ends below this height fell off the table.
constexpr double kFallenHeight_m = -0.02;

// Contacts: a time constant of 5 timesteps (MuJoCo's default is 0.02 s).
// MuJoCo softens a contact in proportion to the inverse mass of what it
// touches, so the 70 N squeeze sinks into light objects: with impedance 0.99
// a 10 g marker is squashed by several millimetres a side. Finger contacts
// (the finger geoms have priority) therefore use impedance up to 0.999
// (stiffer still makes grasps chatter and MuJoCo unstable); everything else
// keeps 0.95–0.99, with which piles of light YCB objects stay stable (0.999
// there threw a 50 g banana out of a pile in 2 of 40 scenes). Elliptic cones
// with impratio 10 make friction stiff, so held objects do not creep out of
// the grasp; multiccd gives flat faces several contact points on convex
// meshes (one per pair otherwise, which makes boxes rock).
constexpr double kContactTimeConstTimesteps = 5.0;
constexpr const char* kContactSolimp = "0.95 0.99 0.001";
constexpr const char* kFingerSolimp = "0.99 0.999 0.001";
constexpr int kFingerSegments = 5;
// The pads' contacts are stiffer than the others (time constant 2 steps,
// MuJoCo's stability limit, against 5): MuJoCo's contact stiffness scales
// with the effective mass, so at 5 steps a 70 N squeeze sank the pads
// 2–5 mm into a 2 g die and the opening fell below the "held" threshold.
constexpr double kFingerTimeConstTimesteps = 2.0;
constexpr double kImpRatio = 10.0;

// Scenes (GIGA): packed objects upright without overlapping footprints,
// pile objects dropped from 0.2 m into a box around the middle third.
constexpr double kPackedGap_m = 0.004;
constexpr int kPlacementAttempts = 200;
constexpr double kDropHeight_m = 0.2;
constexpr double kDropHalfRange_m = 0.05;
constexpr double kDropClearance_m = 0.01;
constexpr double kDropTimeout_s = 1.0;
constexpr double kWallInnerHalf_m = 0.12;
constexpr double kWallHeight_m = 0.15;
constexpr double kWallThickness_m = 0.01;

// At rest: every object below these speeds for kRestWindow_s.
constexpr double kRestSpeed_m_s = 1e-3;
constexpr double kRestAngularSpeed_rad_s = 0.01;
constexpr double kRestWindow_s = 0.1;

// The hand: a free body (gravity compensated) welded to a mocap target, so
// that it pushes objects with a bounded, stiff spring instead of infinite
// force. Fingers on slide joints, closed by position servos whose force
// saturates at finger_force_n (kp: saturated 2 mm from the target); joint
// damping sets the closing speed (finger_force_n / damping ≈ 0.1 m/s) and the
// armature keeps the servo stable at the timestep.
constexpr double kPalmMass_kg = 0.6;
constexpr double kFingerMass_kg = 0.05;
constexpr double kFingerArmature_kg = 0.2;
constexpr double kFingerKp_n_m = 35000.0;
constexpr double kFingerClosingSpeed_m_s = 0.1;
constexpr double kWeldTimeConstTimesteps = 2.5;
// Stall: both fingers slower than this for kStallWindow_s (at most kCloseTimeout_s).
constexpr double kStallSpeed_m_s = 2e-3;
constexpr double kStallWindow_s = 0.02;
constexpr double kCloseTimeout_s = 1.0;
// Grasp protocol (VGN): lift 0.1 m, vertically when the approach is more
// than 60° from straight down; held when touching an object and open more
// than 10 % of the maximum.
constexpr double kLift_m = 0.1;
constexpr double kSideGraspAngle_rad = kPi / 3.0;
constexpr double kHeldOpeningShare = 0.1;
// ... and the held object must have risen by this share of the lift.
constexpr double kLiftedShare = 0.5;
// After a move the weld spring catches up for this long; after the lift the
// object must stay held for kHoldCheck_s.
constexpr double kMoveSettle_s = 0.02;
constexpr double kMaxHandLag_m = 0.003;
constexpr double kBlockedMove_s = 0.1;
constexpr double kHoldCheck_s = 0.1;
// After an attempt the other objects settle for at most this long.
constexpr double kAfterGraspSettle_s = 1.0;

const Eigen::Vector3d kHandParking_W(0.0, 0.0, 1.0);

// Removed objects are kept here (no collisions, pinned every step).
Eigen::Vector3d ParkingSpot(int object) { return {100.0 + 1.0 * object, 100.0, 10.0}; }

// MuJoCo found bad accelerations and reset its state.
class SimulationUnstable : public std::runtime_error {
 public:
  SimulationUnstable()
      : std::runtime_error(
            "SimWorld: the simulation became unstable (MuJoCo reported bad accelerations and "
            "reset its state); a smaller timestep_s may avoid it.") {}
};

// A scene that makes MuJoCo unstable is drawn again, from these seeds.
constexpr int kGenerateAttempts = 3;
std::uint64_t DerivedSeed(std::uint64_t seed, int attempt) {
  return attempt == 0 ? seed : seed ^ (0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(attempt));
}

bool IsRigid(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  return X.matrix().allFinite() &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         R.determinant() > 0.0;
}

// MuJoCo order w x y z.
std::array<double, 4> ToMjQuat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {q.w(), q.x(), q.y(), q.z()};
}

Eigen::Quaterniond FromMjQuat(const double* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

// Pose of a free joint's body from its 7 qpos values.
Eigen::Isometry3d FreePose(const double* qpos) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(qpos[0], qpos[1], qpos[2]);
  X.linear() = FromMjQuat(qpos + 3).toRotationMatrix();
  return X;
}

void SetFreePose(const Eigen::Isometry3d& X, double* qpos) {
  const std::array<double, 4> q = ToMjQuat(X.linear());
  for (int k = 0; k < 3; ++k) qpos[k] = X.translation()[k];
  for (int k = 0; k < 4; ++k) qpos[3 + k] = q[k];
}

void CheckObject(const ObjectType& type, int index) {
  const std::string where = "SimWorld: object " + std::to_string(index) + " ('" + type.name + "')";
  if (!std::isfinite(type.mass_kg) || type.mass_kg <= 0.0) {
    throw std::invalid_argument(where + " has mass " + std::to_string(type.mass_kg) +
                                " kg; it must be positive.");
  }
  if (type.collision_parts.empty()) {
    throw std::invalid_argument(where +
                                " has no collision part; give it at least one convex mesh.");
  }
  for (const TriangleMesh& part : type.collision_parts) {
    if (part.vertices.size() < 4) {
      throw std::invalid_argument(where + " has a collision part with " +
                                  std::to_string(part.vertices.size()) +
                                  " vertices; a convex part needs at least 4.");
    }
    for (const Eigen::Vector3d& v : part.vertices) {
      if (!v.allFinite()) throw std::invalid_argument(where + " has a non-finite vertex.");
    }
  }
}

// Lowest z of the object's collision vertices in W when posed by R_WO (m,
// relative to the origin of O).
double LowestPoint(const ObjectType& type, const Eigen::Matrix3d& R_WO) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const TriangleMesh& part : type.collision_parts) {
    for (const Eigen::Vector3d& v : part.vertices) lowest = std::min(lowest, (R_WO * v).z());
  }
  return lowest;
}

// An oriented rectangle in the table plane: centre, unit axis u (v = u
// turned by 90°) and half extents.
struct Footprint {
  Eigen::Vector2d center;
  Eigen::Vector2d u;
  Eigen::Vector2d half;
};

bool Overlap(const Footprint& a, const Footprint& b, double gap) {
  // Separating axis test on the four edge normals.
  const auto perp = [](const Eigen::Vector2d& u) { return Eigen::Vector2d(-u.y(), u.x()); };
  const Eigen::Vector2d d = b.center - a.center;
  const std::array<Eigen::Vector2d, 4> axes = {a.u, perp(a.u), b.u, perp(b.u)};
  for (const Eigen::Vector2d& axis : axes) {
    const double ra =
        a.half.x() * std::abs(axis.dot(a.u)) + a.half.y() * std::abs(axis.dot(perp(a.u)));
    const double rb =
        b.half.x() * std::abs(axis.dot(b.u)) + b.half.y() * std::abs(axis.dot(perp(b.u)));
    if (std::abs(axis.dot(d)) > ra + rb + gap) return false;
  }
  return true;
}

// Uniform random rotation (Shoemake 1992).
Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double u1 = unit(rng);
  const double u2 = unit(rng);
  const double u3 = unit(rng);
  const double a = std::sqrt(1.0 - u1);
  const double b = std::sqrt(u1);
  const Eigen::Quaterniond q(b * std::cos(2.0 * kPi * u3), a * std::sin(2.0 * kPi * u2),
                             a * std::cos(2.0 * kPi * u2), b * std::sin(2.0 * kPi * u3));
  return q.normalized().toRotationMatrix();
}

// Buffer sizes. MuJoCo 2.2 allocates njmax² numbers (efc_AR) whatever the
// solver, and its automatic stack is about 5·njmax²: both take hundreds of
// megabytes and seconds to clear unless kept small. Peak use in piles of 5
// YCB objects (about 115 convex parts) is about 110 contacts, 650 rows and
// 10 k stack numbers; an overflow drops contacts and makes MuJoCo print a
// warning on stdout (physics_test checks that none is printed).
struct BufferSizes {
  int contacts;
  int rows;
  int stack;
};
BufferSizes Buffers(const std::vector<ObjectType>& objects) {
  std::size_t parts = 0;
  for (const ObjectType& type : objects) parts += type.collision_parts.size();
  BufferSizes sizes;
  sizes.contacts = static_cast<int>(100 + 40 * objects.size() + parts);
  sizes.rows = 4 * sizes.contacts;
  const int nv = static_cast<int>(6 * objects.size() + 8);
  sizes.stack = 100000 + 50 * sizes.rows + 20 * nv * nv;
  return sizes;
}

// Writes numbers with enough digits for millimetre-exact meshes and poses.
class Xml {
 public:
  Xml() { out_ << std::setprecision(10); }
  template <typename T>
  Xml& operator<<(const T& value) {
    out_ << value;
    return *this;
  }
  Xml& Vec(const Eigen::Vector3d& v) {
    out_ << v.x() << ' ' << v.y() << ' ' << v.z();
    return *this;
  }
  Xml& Quat(const Eigen::Matrix3d& R) {
    const std::array<double, 4> q = ToMjQuat(R);
    out_ << q[0] << ' ' << q[1] << ' ' << q[2] << ' ' << q[3];
    return *this;
  }
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

// The MJCF text of a world: table, optional pile walls, the objects as free
// bodies at X_WO (each convex part a mesh geom whose hull MuJoCo computes)
// and the hand, parked.
std::string WorldMjcf(const std::vector<ObjectType>& objects,
                      const std::vector<Eigen::Isometry3d>& X_WO, const PhysicsOptions& options,
                      bool walls) {
  const double dt = options.timestep_s;
  const int condim = options.rolling_friction > 0.0 ? 6 : 4;
  const BufferSizes buffers = Buffers(objects);
  Xml x;
  x << "<mujoco model=\"sqgrasp_world\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"true\"/>\n"
    << "  <option timestep=\"" << dt << "\" iterations=\"" << options.solver_iterations
    << "\" cone=\"elliptic\" impratio=\"" << kImpRatio << "\" gravity=\"0 0 " << -kGravity_m_s2
    << "\">\n"
    << "    <flag multiccd=\"enable\"/>\n"
    << "  </option>\n"
    << "  <size nconmax=\"" << buffers.contacts << "\" njmax=\"" << buffers.rows << "\" nstack=\""
    << buffers.stack << "\"/>\n"
    << "  <default>\n"
    << "    <geom condim=\"" << condim << "\" friction=\"" << options.sliding_friction << ' '
    << options.torsional_friction << ' ' << options.rolling_friction << "\" solref=\""
    << kContactTimeConstTimesteps * dt << " 1\" solimp=\"" << kContactSolimp << "\"/>\n"
    << "  </default>\n";

  x << "  <asset>\n";
  for (std::size_t i = 0; i < objects.size(); ++i) {
    for (std::size_t k = 0; k < objects[i].collision_parts.size(); ++k) {
      x << "    <mesh name=\"o" << i << "_p" << k << "\" vertex=\"";
      for (const Eigen::Vector3d& v : objects[i].collision_parts[k].vertices) x.Vec(v) << ' ';
      x << "\"/>\n";
    }
  }
  x << "  </asset>\n";

  x << "  <worldbody>\n"
    << "    <geom name=\"table\" type=\"plane\" size=\"" << kTableHalfSize_m << ' '
    << kTableHalfSize_m << " 0.01\"/>\n";
  if (walls) {
    const double offset = kWallInnerHalf_m + 0.5 * kWallThickness_m;
    const double length = kWallInnerHalf_m + kWallThickness_m;
    for (int w = 0; w < 4; ++w) {
      const bool along_x = w < 2;
      const double sign = (w % 2 == 0) ? 1.0 : -1.0;
      x << "    <geom name=\"wall" << w << "\" type=\"box\" size=\""
        << (along_x ? length : 0.5 * kWallThickness_m) << ' '
        << (along_x ? 0.5 * kWallThickness_m : length) << ' ' << 0.5 * kWallHeight_m << "\" pos=\""
        << (along_x ? 0.0 : sign * offset) << ' ' << (along_x ? sign * offset : 0.0) << ' '
        << 0.5 * kWallHeight_m << "\"/>\n";
    }
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const ObjectType& type = objects[i];
    std::vector<double> volumes;
    double total = 0.0;
    for (const TriangleMesh& part : type.collision_parts) {
      volumes.push_back(std::abs(MeshVolume(part)));
      total += volumes.back();
    }
    x << "    <body name=\"o" << i << "\" pos=\"";
    x.Vec(X_WO[i].translation()) << "\" quat=\"";
    x.Quat(X_WO[i].linear()) << "\">\n      <freejoint/>\n";
    for (std::size_t k = 0; k < type.collision_parts.size(); ++k) {
      // Mass shared by volume (equally if the parts' volumes are unknown).
      const double share = total > 0.0 ? volumes[k] / total : 1.0 / volumes.size();
      x << "      <geom type=\"mesh\" mesh=\"o" << i << "_p" << k << "\" mass=\""
        << type.mass_kg * share << "\"/>\n";
    }
    x << "    </body>\n";
  }

  // The hand, frame G: fingertips at z = tip, fingers back to the palm.
  const double tip = options.tcp_from_fingertip_m;
  const double depth = options.finger_depth_m;
  const double half_stroke = 0.5 * options.max_opening_m;
  const Eigen::Vector3d palm_half = 0.5 * options.palm_size_m;
  x << "    <body name=\"hand_target\" mocap=\"true\" pos=\"";
  x.Vec(kHandParking_W) << "\"/>\n";
  x << "    <body name=\"hand\" pos=\"";
  x.Vec(kHandParking_W) << "\">\n"
                        << "      <freejoint/>\n"
                        << "      <geom name=\"palm\" type=\"box\" size=\"";
  x.Vec(palm_half) << "\" pos=\"0 0 " << tip - depth - palm_half.z() << "\" mass=\"" << kPalmMass_kg
                   << "\"/>\n";
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    const char* name = side == 0 ? "finger_l" : "finger_r";
    x << "      <body name=\"" << name << "\">\n"
      << "        <joint name=\"" << name << "\" type=\"slide\" axis=\"0 " << sign
      << " 0\" limited=\"true\" solreflimit=\"" << 2 * dt << " 1\" range=\"0 " << half_stroke
      << "\" damping=\"" << options.finger_force_n / kFingerClosingSpeed_m_s << "\" armature=\""
      << kFingerArmature_kg << "\"/>\n";
    // The finger as kFingerSegments boxes along its depth: MuJoCo's
    // box–mesh collider (MPR) takes the contact normal roughly along the
    // line between the two geoms' centres, so one 5 cm box closing on a
    // small object near the fingertips pushed it down into the table
    // instead of squeezing it (a die at scale 0.8 was never held).
    const double segment = depth / kFingerSegments;
    for (int k = 0; k < kFingerSegments; ++k) {
      x << "        <geom name=\"" << name << '_' << k << "\" type=\"box\" size=\""
        << 0.5 * options.finger_width_m << ' ' << 0.5 * options.finger_thickness_m << ' '
        << 0.5 * segment << "\" pos=\"0 " << sign * 0.5 * options.finger_thickness_m << ' '
        << tip - (k + 0.5) * segment << "\" mass=\"" << kFingerMass_kg / kFingerSegments
        << "\" priority=\"1\" solimp=\"" << kFingerSolimp << "\" solref=\""
        << kFingerTimeConstTimesteps * dt << " 1\"/>\n";
    }
    x << "      </body>\n";
  }
  x << "    </body>\n"
    << "  </worldbody>\n"
    << "  <equality>\n"
    << "    <weld body1=\"hand_target\" body2=\"hand\" solref=\"" << kWeldTimeConstTimesteps * dt
    << " 1\"/>\n"
    << "  </equality>\n"
    << "  <contact>\n"
    << "    <exclude body1=\"finger_l\" body2=\"finger_r\"/>\n"
    << "  </contact>\n"
    << "  <actuator>\n";
  for (const char* name : {"finger_l", "finger_r"}) {
    x << "    <position name=\"" << name << "\" joint=\"" << name << "\" kp=\"" << kFingerKp_n_m
      << "\" ctrllimited=\"true\" ctrlrange=\"0 " << half_stroke
      << "\" forcelimited=\"true\" forcerange=\"" << -options.finger_force_n << ' '
      << options.finger_force_n << "\"/>\n";
  }
  x << "  </actuator>\n"
    << "</mujoco>\n";
  return x.str();
}

// Compiles MJCF text from memory (MuJoCo's virtual file system; nothing is
// written to disk).
mjModel* CompileMjcf(const std::string& text) {
  static constexpr const char* kFileName = "sqgrasp_world.xml";
  auto vfs = std::make_unique<mjVFS>();  // about 2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kFileName, static_cast<int>(text.size())) != 0) {
    throw std::runtime_error("SimWorld: MuJoCo's virtual file system refused the scene file.");
  }
  const int file = mj_findFileVFS(vfs.get(), kFileName);
  std::memcpy(vfs->filedata[file], text.data(), text.size());
  char error[1024] = "";
  mjModel* model = mj_loadXML(kFileName, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (model == nullptr) {
    throw std::runtime_error(std::string("SimWorld: MuJoCo could not compile the scene: ") + error);
  }
  return model;
}

}  // namespace

void PhysicsOptions::Validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  CheckOption(positive(timestep_s) && timestep_s <= 0.01, "PhysicsOptions", "timestep_s",
              timestep_s, "it must be in (0, 0.01] s");
  CheckOption(solver_iterations >= 1, "PhysicsOptions", "solver_iterations", solver_iterations,
              "it must be >= 1");
  CheckOption(positive(sliding_friction), "PhysicsOptions", "sliding_friction", sliding_friction,
              "it must be positive");
  CheckOption(std::isfinite(torsional_friction) && torsional_friction >= 0.0, "PhysicsOptions",
              "torsional_friction", torsional_friction, "it must be >= 0 m");
  CheckOption(std::isfinite(rolling_friction) && rolling_friction >= 0.0, "PhysicsOptions",
              "rolling_friction", rolling_friction, "it must be >= 0 m");
  CheckOption(positive(finger_force_n), "PhysicsOptions", "finger_force_n", finger_force_n,
              "it must be positive");
  CheckOption(positive(max_opening_m) && max_opening_m <= 0.5, "PhysicsOptions", "max_opening_m",
              max_opening_m, "it must be in (0, 0.5] m");
  CheckOption(positive(finger_depth_m), "PhysicsOptions", "finger_depth_m", finger_depth_m,
              "it must be positive");
  CheckOption(positive(finger_width_m), "PhysicsOptions", "finger_width_m", finger_width_m,
              "it must be positive");
  CheckOption(positive(finger_thickness_m), "PhysicsOptions", "finger_thickness_m",
              finger_thickness_m, "it must be positive");
  CheckOption(std::isfinite(tcp_from_fingertip_m) && tcp_from_fingertip_m >= 0.0 &&
                  tcp_from_fingertip_m < finger_depth_m,
              "PhysicsOptions", "tcp_from_fingertip_m", tcp_from_fingertip_m,
              "it must be in [0, finger_depth_m) (the TCP lies between the pads)");
  for (int k = 0; k < 3; ++k) {
    CheckOption(positive(palm_size_m[k]), "PhysicsOptions",
                "palm_size_m[" + std::to_string(k) + "]", palm_size_m[k], "it must be positive");
  }
  CheckOption(positive(hand_speed_m_s), "PhysicsOptions", "hand_speed_m_s", hand_speed_m_s,
              "it must be positive");
}

const char* GraspResultName(GraspResult result) {
  switch (result) {
    case GraspResult::kSuccess:
      return "success";
    case GraspResult::kCollisionAtPregrasp:
      return "collision_at_pregrasp";
    case GraspResult::kMissed:
      return "missed";
    case GraspResult::kSlipped:
      return "slipped";
  }
  return "unknown";
}

struct SimWorld::Impl {
  PhysicsOptions options;
  std::vector<ObjectType> objects;
  mjModel* model = nullptr;
  mjData* data = nullptr;

  struct ObjectIds {
    int body = -1;
    int qpos = -1;
    int dof = -1;
  };
  std::vector<ObjectIds> ids;
  std::vector<char> removed;
  std::vector<char> parked;  // removed, or not yet dropped (pile)
  std::vector<int> object_of_body;
  std::vector<int> wall_geoms;
  int hand_body = -1;
  int finger_body[2] = {-1, -1};
  int hand_qpos = -1;
  int hand_dof = -1;
  int hand_mocap = -1;
  int finger_qpos[2] = {-1, -1};
  int finger_dof[2] = {-1, -1};
  int finger_actuator[2] = {-1, -1};

  Impl(std::vector<ObjectType> objects_in, const std::vector<Eigen::Isometry3d>& X_WO,
       const PhysicsOptions& options_in, bool walls)
      : options(options_in), objects(std::move(objects_in)) {
    model = CompileMjcf(WorldMjcf(objects, X_WO, options, walls));
    data = mj_makeData(model);
    if (data == nullptr) {
      mj_deleteModel(model);
      throw std::runtime_error("SimWorld: MuJoCo could not allocate its data.");
    }
    object_of_body.assign(model->nbody, -1);
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const std::string name = "o" + std::to_string(i);
      ObjectIds id;
      id.body = mj_name2id(model, mjOBJ_BODY, name.c_str());
      const int joint = model->body_jntadr[id.body];
      id.qpos = model->jnt_qposadr[joint];
      id.dof = model->jnt_dofadr[joint];
      ids.push_back(id);
      object_of_body[id.body] = static_cast<int>(i);
    }
    removed.assign(objects.size(), 0);
    parked.assign(objects.size(), 0);
    for (int w = 0; walls && w < 4; ++w) {
      wall_geoms.push_back(mj_name2id(model, mjOBJ_GEOM, ("wall" + std::to_string(w)).c_str()));
    }
    hand_body = mj_name2id(model, mjOBJ_BODY, "hand");
    hand_qpos = model->jnt_qposadr[model->body_jntadr[hand_body]];
    hand_dof = model->jnt_dofadr[model->body_jntadr[hand_body]];
    hand_mocap = model->body_mocapid[mj_name2id(model, mjOBJ_BODY, "hand_target")];
    const char* fingers[2] = {"finger_l", "finger_r"};
    for (int side = 0; side < 2; ++side) {
      finger_body[side] = mj_name2id(model, mjOBJ_BODY, fingers[side]);
      const int joint = mj_name2id(model, mjOBJ_JOINT, fingers[side]);
      finger_qpos[side] = model->jnt_qposadr[joint];
      finger_dof[side] = model->jnt_dofadr[joint];
      finger_actuator[side] = mj_name2id(model, mjOBJ_ACTUATOR, fingers[side]);
    }
    // Gravity compensation of the hand's bodies (each at its own centre of mass).
    for (const int body : {hand_body, finger_body[0], finger_body[1]}) {
      data->xfrc_applied[6 * body + 2] = model->body_mass[body] * kGravity_m_s2;
    }
    SetFingers(0.5 * options.max_opening_m);
    mj_forward(model, data);
  }

  ~Impl() {
    mj_deleteData(data);
    mj_deleteModel(model);
  }

  double dt() const { return model->opt.timestep; }
  int Steps(double seconds) const {
    return std::max(1, static_cast<int>(std::ceil(seconds / dt())));
  }

  void SetCollisions(int body, bool on) {
    for (int g = model->body_geomadr[body];
         g < model->body_geomadr[body] + model->body_geomnum[body]; ++g) {
      model->geom_contype[g] = on ? 1 : 0;
      model->geom_conaffinity[g] = on ? 1 : 0;
    }
  }

  void Park(int i) {
    parked[i] = 1;
    SetCollisions(ids[i].body, false);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = ParkingSpot(i);
    SetFreePose(X, data->qpos + ids[i].qpos);
    std::fill_n(data->qvel + ids[i].dof, 6, 0.0);
  }

  void Unpark(int i, const Eigen::Isometry3d& X_WO) {
    parked[i] = 0;
    SetCollisions(ids[i].body, true);
    SetFreePose(X_WO, data->qpos + ids[i].qpos);
    std::fill_n(data->qvel + ids[i].dof, 6, 0.0);
  }

  void Step() {
    mj_step(model, data);
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (!parked[i]) continue;
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = ParkingSpot(static_cast<int>(i));
      SetFreePose(X, data->qpos + ids[i].qpos);
      std::fill_n(data->qvel + ids[i].dof, 6, 0.0);
    }
    // MuJoCo resets its state on bad accelerations: the world is lost.
    if (data->warning[mjWARN_BADQACC].number > 0) throw SimulationUnstable();
  }

  bool AtRest() const {
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (parked[i]) continue;
      const double* v = data->qvel + ids[i].dof;
      if (Eigen::Vector3d(v[0], v[1], v[2]).norm() > kRestSpeed_m_s ||
          Eigen::Vector3d(v[3], v[4], v[5]).norm() > kRestAngularSpeed_rad_s) {
        return false;
      }
    }
    return true;
  }

  // Steps until at rest for kRestWindow_s or max_seconds; simulated seconds.
  double StepUntilRest(double max_seconds) {
    const double start = data->time;
    const int window = Steps(kRestWindow_s);
    int rest = 0;
    const int limit = Steps(max_seconds);
    for (int step = 0; step < limit && rest < window; ++step) {
      Step();
      rest = AtRest() ? rest + 1 : 0;
    }
    return data->time - start;
  }

  void RemoveFallen() {
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (parked[i]) continue;
      const double* p = data->qpos + ids[i].qpos;
      if (std::abs(p[0]) > kWorkspaceHalf_m || std::abs(p[1]) > kWorkspaceHalf_m ||
          p[2] < kFallenHeight_m) {
        Remove(static_cast<int>(i));
      }
    }
  }

  void Remove(int i) {
    removed[i] = 1;
    Park(i);
  }

  // Fingers: opening (pad distance) now and as the servo target.
  void SetFingers(double opening_m) {
    for (int side = 0; side < 2; ++side) {
      data->qpos[finger_qpos[side]] = 0.5 * opening_m;
      data->qvel[finger_dof[side]] = 0.0;
      data->ctrl[finger_actuator[side]] = 0.5 * opening_m;
    }
  }
  double Opening() const { return data->qpos[finger_qpos[0]] + data->qpos[finger_qpos[1]]; }

  // Teleports the hand (and its target) to X_WG, no velocity.
  void PlaceHand(const Eigen::Isometry3d& X_WG) {
    SetFreePose(X_WG, data->qpos + hand_qpos);
    std::fill_n(data->qvel + hand_dof, 6, 0.0);
    const std::array<double, 4> q = ToMjQuat(X_WG.linear());
    for (int k = 0; k < 3; ++k) data->mocap_pos[3 * hand_mocap + k] = X_WG.translation()[k];
    for (int k = 0; k < 4; ++k) data->mocap_quat[4 * hand_mocap + k] = q[k];
  }

  void ParkHand() {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = kHandParking_W;
    PlaceHand(X);
    SetFingers(options.max_opening_m);
  }

  Eigen::Vector3d HandPosition() const { return Eigen::Vector3d(data->qpos + hand_qpos); }

  // Moves the hand's target in a straight line to p_W at hand_speed_m_s.
  // The target waits while the hand trails it by kMaxHandLag_m (the weld's
  // pull is then about kMaxHandLag_m·k ≈ 100 N): a hand pressing an object
  // into the table stalls instead of crushing it. A move blocked for
  // kBlockedMove_s ends where the hand is; so does, with stop_at_contact,
  // a move once the hand touches anything.
  void MoveHand(const Eigen::Vector3d& p_W, bool stop_at_contact = false) {
    Eigen::Vector3d target(data->mocap_pos + 3 * hand_mocap);
    const double step_length = options.hand_speed_m_s * dt();
    const int blocked_limit = Steps(kBlockedMove_s);
    int blocked = 0;
    const Eigen::Vector3d direction = (p_W - target).normalized();
    while ((p_W - target).norm() > 1e-12 && blocked < blocked_limit) {
      // Lag: how far the hand trails the target along the move.
      if ((target - HandPosition()).dot(direction) < kMaxHandLag_m) {
        const Eigen::Vector3d remaining = p_W - target;
        target =
            remaining.norm() <= step_length ? p_W : target + step_length * remaining.normalized();
        blocked = 0;
      } else {
        ++blocked;
      }
      for (int k = 0; k < 3; ++k) data->mocap_pos[3 * hand_mocap + k] = target[k];
      Step();
      if (stop_at_contact && CurrentHandContacts().any) {
        blocked = blocked_limit;
        break;
      }
    }
    if (blocked >= blocked_limit) {
      // Stop where the hand is, so that it does not keep pushing.
      const Eigen::Vector3d p = HandPosition();
      for (int k = 0; k < 3; ++k) data->mocap_pos[3 * hand_mocap + k] = p[k];
    }
    for (int step = Steps(kMoveSettle_s); step > 0; --step) Step();
  }

  bool IsHandBody(int body) const {
    return body == hand_body || body == finger_body[0] || body == finger_body[1];
  }

  // Contacts of the hand in the current contact list. `object` is the object
  // touched by the most finger contacts (both fingers first), or by the palm;
  // -1 when the hand touches no object.
  struct HandContacts {
    bool any = false;
    int object = -1;
  };
  HandContacts CurrentHandContacts() const {
    HandContacts result;
    std::vector<std::array<int, 3>> touches(objects.size(), {0, 0, 0});  // left, right, palm
    for (int c = 0; c < data->ncon; ++c) {
      const mjContact& contact = data->contact[c];
      const int b1 = model->geom_bodyid[contact.geom1];
      const int b2 = model->geom_bodyid[contact.geom2];
      const bool hand1 = IsHandBody(b1);
      const bool hand2 = IsHandBody(b2);
      if (hand1 == hand2) continue;
      result.any = true;
      const int hand = hand1 ? b1 : b2;
      const int object = object_of_body[hand1 ? b2 : b1];
      if (object < 0) continue;
      const int slot = hand == finger_body[0] ? 0 : hand == finger_body[1] ? 1 : 2;
      ++touches[object][slot];
    }
    long best = 0;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const std::array<int, 3>& t = touches[i];
      // Both fingers outrank one finger, which outranks the palm alone.
      const long rank = (t[0] > 0 && t[1] > 0 ? 1000000L : 0L) + 1000L * (t[0] + t[1]) + t[2];
      if (rank > best) {
        best = rank;
        result.object = static_cast<int>(i);
      }
    }
    return result;
  }

  // Held: touching an object with the fingers open over 10 % of the maximum.
  bool Held(int* object) const {
    const HandContacts contacts = CurrentHandContacts();
    *object = contacts.object;
    return contacts.object >= 0 && Opening() > kHeldOpeningShare * options.max_opening_m;
  }
};

SimWorld::SimWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimWorld::~SimWorld() = default;

std::unique_ptr<SimWorld> SimWorld::Create(const std::vector<ObjectType>& objects,
                                           const std::vector<Eigen::Isometry3d>& X_WO,
                                           const PhysicsOptions& options) {
  options.Validate();
  if (objects.size() != X_WO.size()) {
    throw std::invalid_argument("SimWorld::Create(): " + std::to_string(objects.size()) +
                                " objects but " + std::to_string(X_WO.size()) +
                                " poses; give one pose X_WO per object.");
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    CheckObject(objects[i], static_cast<int>(i));
    if (!IsRigid(X_WO[i])) {
      throw std::invalid_argument("SimWorld::Create(): pose " + std::to_string(i) +
                                  " is not a finite rigid transform.");
    }
  }
  return std::unique_ptr<SimWorld>(
      new SimWorld(std::make_unique<Impl>(objects, X_WO, options, /*walls=*/false)));
}

std::unique_ptr<SimWorld> SimWorld::Generate(Scenario scenario, const std::vector<ObjectType>& set,
                                             int count, std::uint64_t seed,
                                             const PhysicsOptions& options) {
  options.Validate();
  if (set.empty()) {
    throw std::invalid_argument(
        "SimWorld::Generate(): the object set is empty; load one with "
        "LoadObjectSet() or use PrimitiveObjectSet().");
  }
  if (count < 0) {
    throw std::invalid_argument("SimWorld::Generate(): count is " + std::to_string(count) +
                                "; it must be >= 0.");
  }
  for (std::size_t i = 0; i < set.size(); ++i) CheckObject(set[i], static_cast<int>(i));
  for (int attempt = 0;; ++attempt) {
    try {
      return GenerateOnce(scenario, set, count, DerivedSeed(seed, attempt), options);
    } catch (const SimulationUnstable&) {
      if (attempt + 1 == kGenerateAttempts) throw;
    }
  }
}

std::unique_ptr<SimWorld> SimWorld::GenerateOnce(Scenario scenario,
                                                 const std::vector<ObjectType>& set, int count,
                                                 std::uint64_t seed,
                                                 const PhysicsOptions& options) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, set.size() - 1);
  const bool packed = scenario == Scenario::kPacked;
  const ScaleRange scales = ScenarioScales(scenario);
  std::uniform_real_distribution<double> scale(scales.min, scales.max);
  std::vector<ObjectType> drawn;
  for (int i = 0; i < count; ++i) {
    const std::size_t type = pick(rng);
    drawn.push_back(set[type].Scaled(scale(rng)));
  }

  if (packed) {
    // Upright, random yaw, footprints (oriented xy bounding rectangles of the
    // collision parts) inside the workspace and apart by kPackedGap_m. An
    // object that finds no free place in kPlacementAttempts is left out.
    std::uniform_real_distribution<double> yaw(0.0, 2.0 * kPi);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::vector<ObjectType> placed;
    std::vector<Eigen::Isometry3d> poses;
    std::vector<Footprint> footprints;
    for (const ObjectType& type : drawn) {
      Eigen::Vector2d lo(INFINITY, INFINITY);
      Eigen::Vector2d hi(-INFINITY, -INFINITY);
      for (const TriangleMesh& part : type.collision_parts) {
        for (const Eigen::Vector3d& v : part.vertices) {
          lo = lo.cwiseMin(v.head<2>());
          hi = hi.cwiseMax(v.head<2>());
        }
      }
      const Eigen::Vector2d center_O = 0.5 * (lo + hi);
      const Eigen::Vector2d half = 0.5 * (hi - lo);
      for (int attempt = 0; attempt < kPlacementAttempts; ++attempt) {
        const double angle = yaw(rng);
        const Eigen::Rotation2Dd R(angle);
        const Eigen::Vector2d u = R * Eigen::Vector2d::UnitX();
        // Half extents of the turned rectangle's axis-aligned box.
        const Eigen::Vector2d reach(std::abs(u.x()) * half.x() + std::abs(u.y()) * half.y(),
                                    std::abs(u.y()) * half.x() + std::abs(u.x()) * half.y());
        const Eigen::Vector2d room =
            (Eigen::Vector2d::Constant(kWorkspaceHalf_m) - reach).cwiseMax(Eigen::Vector2d::Zero());
        const Eigen::Vector2d center(unit(rng) * room.x(), unit(rng) * room.y());
        const Footprint footprint{center, u, half};
        bool free = true;
        for (const Footprint& other : footprints)
          free = free && !Overlap(footprint, other, kPackedGap_m);
        if (!free) continue;
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        const Eigen::Vector2d origin = center - R * center_O;
        X.translation() = Eigen::Vector3d(origin.x(), origin.y(), -LowestPoint(type, X.linear()));
        footprints.push_back(footprint);
        poses.push_back(X);
        placed.push_back(type);
        break;
      }
    }
    std::unique_ptr<SimWorld> world(
        new SimWorld(std::make_unique<Impl>(std::move(placed), poses, options, false)));
    world->Settle();
    return world;
  }

  // Pile: every object parked, then dropped one by one (random orientation,
  // xy in the middle third, 0.2 m up or higher above the pile) into the box,
  // each until at rest or kDropTimeout_s; then the walls go and all settle.
  std::vector<Eigen::Isometry3d> parking(drawn.size(), Eigen::Isometry3d::Identity());
  for (std::size_t i = 0; i < drawn.size(); ++i) parking[i].translation() = ParkingSpot(i);
  auto impl = std::make_unique<Impl>(std::move(drawn), parking, options, /*walls=*/true);
  Impl& w = *impl;
  for (std::size_t i = 0; i < w.objects.size(); ++i) w.Park(static_cast<int>(i));
  std::uniform_real_distribution<double> drop_xy(-kDropHalfRange_m, kDropHalfRange_m);
  for (std::size_t i = 0; i < w.objects.size(); ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = RandomRotation(rng);
    const double x = drop_xy(rng);
    const double y = drop_xy(rng);
    // Top of what is already in the box.
    double top = 0.0;
    for (std::size_t j = 0; j < i; ++j) {
      const Eigen::Isometry3d X_WO = FreePose(w.data->qpos + w.ids[j].qpos);
      top = std::max(top, X_WO.translation().z() - LowestPoint(w.objects[j], -X_WO.linear()));
    }
    const double lowest = LowestPoint(w.objects[i], X.linear());
    X.translation() =
        Eigen::Vector3d(x, y, std::max(kDropHeight_m, top + kDropClearance_m - lowest));
    w.Unpark(static_cast<int>(i), X);
    w.StepUntilRest(kDropTimeout_s);
  }
  for (const int g : w.wall_geoms) {
    w.model->geom_contype[g] = 0;
    w.model->geom_conaffinity[g] = 0;
  }
  std::unique_ptr<SimWorld> world(new SimWorld(std::move(impl)));
  world->Settle();
  return world;
}

int SimWorld::num_objects() const { return static_cast<int>(impl_->objects.size()); }

const ObjectType& SimWorld::object(int i) const {
  if (i < 0 || i >= num_objects()) {
    throw std::out_of_range("SimWorld::object(): index " + std::to_string(i) + " is not in [0, " +
                            std::to_string(num_objects()) + ").");
  }
  return impl_->objects[i];
}

Eigen::Isometry3d SimWorld::ObjectPose(int i) const {
  object(i);  // range check
  return FreePose(impl_->data->qpos + impl_->ids[i].qpos);
}

bool SimWorld::removed(int i) const {
  object(i);
  return impl_->removed[i] != 0;
}

std::vector<int> SimWorld::RemainingObjects() const {
  std::vector<int> remaining;
  for (int i = 0; i < num_objects(); ++i) {
    if (!impl_->removed[i]) remaining.push_back(i);
  }
  return remaining;
}

double SimWorld::Settle(double max_seconds) {
  if (!std::isfinite(max_seconds) || max_seconds < 0.0) {
    throw std::invalid_argument("SimWorld::Settle(): max_seconds is " +
                                std::to_string(max_seconds) + "; it must be >= 0.");
  }
  const double taken = max_seconds > 0.0 ? impl_->StepUntilRest(max_seconds) : 0.0;
  impl_->RemoveFallen();
  return taken;
}

void SimWorld::Advance(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) {
    throw std::invalid_argument("SimWorld::Advance(): seconds is " + std::to_string(seconds) +
                                "; it must be >= 0.");
  }
  for (int step = static_cast<int>(std::lround(seconds / impl_->dt())); step > 0; --step) {
    impl_->Step();
  }
}

void SimWorld::RemoveObject(int i) {
  object(i);
  impl_->Remove(i);
  mj_forward(impl_->model, impl_->data);
}

ScaleRange ScenarioScales(Scenario scenario) {
  return scenario == Scenario::kPacked ? ScaleRange{0.7, 0.9} : ScaleRange{0.8, 1.0};
}

std::vector<ObjectType> ObjectsThatFit(const std::vector<ObjectType>& set, Scenario scenario,
                                       double max_width_m, std::vector<std::string>* excluded) {
  if (!std::isfinite(max_width_m) || max_width_m <= 0.0) {
    throw std::invalid_argument("ObjectsThatFit(): max_width_m is " + std::to_string(max_width_m) +
                                "; it must be positive (the hand's maximum opening).");
  }
  const double largest = ScenarioScales(scenario).max;
  std::vector<ObjectType> kept;
  for (const ObjectType& type : set) {
    if (largest * NarrowestFootprintWidth(type) <= max_width_m) {
      kept.push_back(type);
    } else if (excluded != nullptr) {
      excluded->push_back(type.name);
    }
  }
  return kept;
}

GraspOutcome SimWorld::ExecuteGrasp(const Eigen::Isometry3d& X_WG, double pregrasp_m) {
  if (!IsRigid(X_WG)) {
    throw std::invalid_argument("SimWorld::ExecuteGrasp(): X_WG is not a finite rigid transform.");
  }
  if (!std::isfinite(pregrasp_m) || pregrasp_m < 0.0) {
    throw std::invalid_argument("SimWorld::ExecuteGrasp(): pregrasp_m is " +
                                std::to_string(pregrasp_m) + "; it must be >= 0.");
  }
  Impl& w = *impl_;
  const Eigen::Vector3d approach_W = X_WG.linear().col(2);
  Eigen::Isometry3d X_WP = X_WG;  // the pre-grasp
  X_WP.translation() -= pregrasp_m * approach_W;
  const double angle_from_down = std::acos(std::clamp(-approach_W.z(), -1.0, 1.0));
  const Eigen::Vector3d lift_W = angle_from_down > kSideGraspAngle_rad
                                     ? Eigen::Vector3d(0.0, 0.0, kLift_m)
                                     : -kLift_m * approach_W;

  GraspOutcome outcome;
  const auto finish = [&](GraspResult result, int object) {
    outcome.result = result;
    outcome.object = object;
    outcome.opening_m = w.Opening();
    w.ParkHand();
    w.StepUntilRest(kAfterGraspSettle_s);
    w.RemoveFallen();
    mj_forward(w.model, w.data);
    return outcome;
  };

  // Open at the pre-grasp; abort when anything touches the hand there.
  w.SetFingers(w.options.max_opening_m);
  w.PlaceHand(X_WP);
  mj_forward(w.model, w.data);
  const Impl::HandContacts at_pregrasp = w.CurrentHandContacts();
  if (at_pregrasp.any) return finish(GraspResult::kCollisionAtPregrasp, at_pregrasp.object);

  // Approach (to the first contact, or pushing), close until the fingers stall.
  w.MoveHand(X_WG.translation(), w.options.stop_approach_at_contact);
  outcome.approach_shortfall_m =
      std::max(0.0, (X_WG.translation() - w.HandPosition()).dot(approach_W));
  for (int side = 0; side < 2; ++side) w.data->ctrl[w.finger_actuator[side]] = 0.0;
  const int window = w.Steps(kStallWindow_s);
  int stalled = 0;
  for (int step = w.Steps(kCloseTimeout_s); step > 0 && stalled < window; --step) {
    w.Step();
    const bool still = std::abs(w.data->qvel[w.finger_dof[0]]) < kStallSpeed_m_s &&
                       std::abs(w.data->qvel[w.finger_dof[1]]) < kStallSpeed_m_s;
    stalled = still ? stalled + 1 : 0;
  }
  int object = -1;
  if (!w.Held(&object)) return finish(GraspResult::kMissed, object);

  // Lift, hold, check: the held object must also have come up with the
  // hand (a lift blocked by a neighbour leaves it touching on the table).
  std::vector<Eigen::Vector3d> before_lift;
  for (int i = 0; i < num_objects(); ++i) before_lift.push_back(ObjectPose(i).translation());
  w.MoveHand(X_WG.translation() + lift_W);
  for (int step = w.Steps(kHoldCheck_s); step > 0; --step) w.Step();
  int held = -1;
  if (!w.Held(&held) || (ObjectPose(held).translation() - before_lift[held]).dot(lift_W) <
                            kLiftedShare * kLift_m * kLift_m) {
    return finish(GraspResult::kSlipped, object);
  }
  w.Remove(held);
  return finish(GraspResult::kSuccess, held);
}

double SimWorld::time_s() const { return impl_->data->time; }

}  // namespace sqgrasp::sim
