#include "sqgrasp/sim/internal/mjcf.h"

#include <array>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/geometry/mesh.h"
#include "sqgrasp/sim/arm.h"
#include "sqgrasp/sim/internal/mujoco_pose.h"
#include "sqgrasp/sim/internal/world_layout.h"

namespace sqgrasp::sim::internal {
namespace {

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

// The pile's box (GIGA): walls around the middle of the workspace.
constexpr double kWallInnerHalf_m = 0.12;
constexpr double kWallHeight_m = 0.15;
constexpr double kWallThickness_m = 0.01;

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

// The arm (docs/sim.md "An arm in the loop"): nested bodies, one per joint,
// its capsules as geoms (MuJoCo infers the masses at water's density),
// hinge joints with the robot's limits, position servos with feed-forward
// (SimWorld::Impl::TrackArm) and gravity compensation. Armature 1 kg·m²
// (about a geared motor's reflected inertia) keeps the stiff servos stable
// at the 2 ms step: ω·dt = √(kp/armature)·dt ≈ 0.14; the joint damping is
// critical for it (implicit in MuJoCo's Euler step). The servo force is
// capped at kArmMaxTorque_nm.
constexpr double kArmArmature = 1.0;

constexpr double kArmMaxTorque_nm = 150.0;
constexpr double kArmMass_kg = 0.1;  // bodies without a capsule

// Collision bits (contype / conaffinity): objects 1/3, the table 1/5, the
// hand and the walls 1/1; arm capsules 2/0, those RobotModel checks against
// the table 6/0. So the arm touches objects (bit 2) and, with its
// table-checked capsules only (bit 4), the table, but neither the hand, the
// walls nor itself (self-collision is RobotModel's, checked when planning).
constexpr const char* kObjectBits = "contype=\"1\" conaffinity=\"3\"";
constexpr const char* kTableBits = "contype=\"1\" conaffinity=\"5\"";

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
  sizes.contacts = static_cast<int>(120 + 40 * objects.size() + parts);
  sizes.rows = 4 * sizes.contacts;
  const int nv = static_cast<int>(6 * objects.size() + 8 + 7);  // + an arm's joints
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

// The compiler, the solver's options, the buffers and the default contact.
void WriteOptions(const std::vector<ObjectType>& objects, const PhysicsOptions& options, Xml* x) {
  const double dt = options.timestep_s;
  const int condim = options.rolling_friction > 0.0 ? 6 : 4;
  const BufferSizes buffers = Buffers(objects);
  *x << "  <compiler angle=\"radian\" inertiafromgeom=\"true\"/>\n"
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
}

// One mesh asset "o<i>_p<k>" per convex part.
void WriteMeshAssets(const std::vector<ObjectType>& objects, Xml* x) {
  *x << "  <asset>\n";
  for (std::size_t i = 0; i < objects.size(); ++i) {
    for (std::size_t k = 0; k < objects[i].collision_parts.size(); ++k) {
      *x << "    <mesh name=\"o" << i << "_p" << k << "\" vertex=\"";
      for (const Eigen::Vector3d& v : objects[i].collision_parts[k].vertices) x->Vec(v) << ' ';
      *x << "\"/>\n";
    }
  }
  *x << "  </asset>\n";
}

// The table plane and, for a pile, the four walls of its box.
void WriteTable(bool walls, Xml* x) {
  *x << "    <geom name=\"table\" type=\"plane\" " << kTableBits << " size=\"" << kTableHalfSize_m
     << ' ' << kTableHalfSize_m << " 0.01\"/>\n";
  if (!walls) return;
  const double offset = kWallInnerHalf_m + 0.5 * kWallThickness_m;
  const double length = kWallInnerHalf_m + kWallThickness_m;
  for (int w = 0; w < kNumWalls; ++w) {
    const bool along_x = w < 2;
    const double sign = (w % 2 == 0) ? 1.0 : -1.0;
    *x << "    <geom name=\"" << WallGeomName(w) << "\" type=\"box\" size=\""
       << (along_x ? length : 0.5 * kWallThickness_m) << ' '
       << (along_x ? 0.5 * kWallThickness_m : length) << ' ' << 0.5 * kWallHeight_m << "\" pos=\""
       << (along_x ? 0.0 : sign * offset) << ' ' << (along_x ? sign * offset : 0.0) << ' '
       << 0.5 * kWallHeight_m << "\"/>\n";
  }
}

// Every object a free body at X_WO, its mass shared by its parts' volumes.
void WriteObjectBodies(const std::vector<ObjectType>& objects,
                       const std::vector<Eigen::Isometry3d>& X_WO, Xml* x) {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const ObjectType& type = objects[i];
    std::vector<double> volumes;
    double total = 0.0;
    for (const TriangleMesh& part : type.collision_parts) {
      volumes.push_back(std::abs(MeshVolume(part)));
      total += volumes.back();
    }
    *x << "    <body name=\"" << ObjectBodyName(i) << "\" pos=\"";
    x->Vec(X_WO[i].translation()) << "\" quat=\"";
    x->Quat(X_WO[i].linear()) << "\">\n      <freejoint/>\n";
    for (std::size_t k = 0; k < type.collision_parts.size(); ++k) {
      // Mass shared by volume (equally if the parts' volumes are unknown).
      const double share = total > 0.0 ? volumes[k] / total : 1.0 / volumes.size();
      *x << "      <geom type=\"mesh\" " << kObjectBits << " mesh=\"o" << i << "_p" << k
         << "\" mass=\"" << type.mass_kg * share << "\"/>\n";
    }
    *x << "    </body>\n";
  }
}

// Finger `side` (0: +y of G, 1: −y): a body on a slide joint whose geoms are
// kFingerSegments boxes along its depth, the fingertip at z = tip of G.
void WriteFinger(const PhysicsOptions& options, int side, Xml* x) {
  const double dt = options.timestep_s;
  const double tip = options.tcp_from_fingertip_m;
  const double depth = options.finger_depth_m;
  const double half_stroke = 0.5 * options.max_opening_m;
  const double sign = side == 0 ? 1.0 : -1.0;
  const char* name = kFingerNames[side];
  *x << "      <body name=\"" << name << "\">\n"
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
    *x << "        <geom name=\"" << name << '_' << k << "\" type=\"box\" size=\""
       << 0.5 * options.finger_width_m << ' ' << 0.5 * options.finger_thickness_m << ' '
       << 0.5 * segment << "\" pos=\"0 " << sign * 0.5 * options.finger_thickness_m << ' '
       << tip - (k + 0.5) * segment << "\" mass=\"" << kFingerMass_kg / kFingerSegments
       << "\" priority=\"1\" solimp=\"" << kFingerSolimp << "\" solref=\""
       << kFingerTimeConstTimesteps * dt << " 1\"/>\n";
  }
  *x << "      </body>\n";
}

// The hand's bodies in frame G (the palm behind the fingers: fingertips at
// z = tip, fingers back to the palm, and the fingers), inside a body at G.
void WriteHandGeoms(const PhysicsOptions& options, Xml* x) {
  const double tip = options.tcp_from_fingertip_m;
  const double depth = options.finger_depth_m;
  const Eigen::Vector3d palm_half = 0.5 * options.palm_size_m;
  *x << "      <geom name=\"palm\" type=\"box\" size=\"";
  x->Vec(palm_half) << "\" pos=\"0 0 " << tip - depth - palm_half.z() << "\" mass=\""
                    << kPalmMass_kg << "\"/>\n";
  for (int side = 0; side < 2; ++side) WriteFinger(options, side, x);
}

// The free hand, parked: its mocap target and the hand on a free joint.
void WriteHand(const PhysicsOptions& options, Xml* x) {
  *x << "    <body name=\"" << kHandTargetBody << "\" mocap=\"true\" pos=\"";
  x->Vec(kHandParking_W) << "\"/>\n";
  *x << "    <body name=\"" << kHandBody << "\" pos=\"";
  x->Vec(kHandParking_W) << "\">\n"
                         << "      <freejoint/>\n";
  WriteHandGeoms(options, x);
  *x << "    </body>\n";
}

void WriteArmCapsule(const SimArm::BodyCapsule& c, int index, const Eigen::Isometry3d& X, Xml* x) {
  *x << "      <geom name=\"" << ArmGeomName(index) << "\" type=\"capsule\" contype=\""
     << (c.plane_checked ? 6 : 2) << "\" conaffinity=\"0\" size=\"" << c.radius << "\" fromto=\"";
  x->Vec(X * c.a) << ' ';
  x->Vec(X * c.b) << "\"/>\n";
}

// The arm: its base's capsules in the world body, then one nested body per
// joint (at X_PJ of its parent, B's at X_WB for the first), the hand mounted
// in the last at X_JlastG.
void WriteArm(const PhysicsOptions& options, const SimArm& arm, Xml* x) {
  const std::vector<SimArm::BodyCapsule>& capsules = arm.body_capsules();
  for (std::size_t c = 0; c < capsules.size(); ++c) {
    if (capsules[c].joint < 0) WriteArmCapsule(capsules[c], static_cast<int>(c), arm.X_WB(), x);
  }
  const std::vector<ChainJoint>& joints = arm.robot().chain().joints();
  const double damping = 2.0 * std::sqrt(kArmKp_n_m_rad * kArmArmature);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const Eigen::Isometry3d X = j == 0 ? arm.X_WB() * joints[j].X_PJ : joints[j].X_PJ;
    *x << "    <body name=\"" << ArmBodyName(static_cast<int>(j)) << "\" pos=\"";
    x->Vec(X.translation()) << "\" quat=\"";
    x->Quat(X.linear()) << "\">\n";
    *x << "      <joint name=\"" << ArmBodyName(static_cast<int>(j)) << "\" type=\""
       << (joints[j].type == JointType::kPrismatic ? "slide" : "hinge") << "\" axis=\"";
    x->Vec(joints[j].axis_J) << "\" limited=\""
                             << (joints[j].type == JointType::kContinuous ? "false" : "true")
                             << "\" range=\"" << joints[j].lower << ' ' << joints[j].upper
                             << "\" armature=\"" << kArmArmature << "\" damping=\"" << damping
                             << "\"/>\n";
    bool any = false;
    for (std::size_t c = 0; c < capsules.size(); ++c) {
      if (capsules[c].joint != static_cast<int>(j)) continue;
      WriteArmCapsule(capsules[c], static_cast<int>(c), Eigen::Isometry3d::Identity(), x);
      any = true;
    }
    if (!any) {
      *x << "      <inertial pos=\"0 0 0\" mass=\"" << kArmMass_kg
         << "\" diaginertia=\"0.001 0.001 0.001\"/>\n";
    }
  }
  const Eigen::Isometry3d X_JG = arm.X_JlastG();
  *x << "    <body name=\"" << kHandBody << "\" pos=\"";
  x->Vec(X_JG.translation()) << "\" quat=\"";
  x->Quat(X_JG.linear()) << "\">\n";
  WriteHandGeoms(options, x);
  *x << "    </body>\n";
  for (std::size_t j = 0; j < joints.size(); ++j) *x << "    </body>\n";
}

// The weld of the free hand to its target, the fingers' mutual exclusion,
// their position servos and the arm's.
void WriteConstraintsAndActuators(const PhysicsOptions& options, Xml* x) {
  const double half_stroke = 0.5 * options.max_opening_m;
  if (!options.arm) {
    *x << "  <equality>\n"
       << "    <weld body1=\"" << kHandTargetBody << "\" body2=\"" << kHandBody << "\" solref=\""
       << kWeldTimeConstTimesteps * options.timestep_s << " 1\"/>\n"
       << "  </equality>\n";
  }
  *x << "  <contact>\n"
     << "    <exclude body1=\"" << kFingerNames[0] << "\" body2=\"" << kFingerNames[1] << "\"/>\n"
     << "  </contact>\n"
     << "  <actuator>\n";
  for (const char* name : kFingerNames) {
    *x << "    <position name=\"" << name << "\" joint=\"" << name << "\" kp=\"" << kFingerKp_n_m
       << "\" ctrllimited=\"true\" ctrlrange=\"0 " << half_stroke
       << "\" forcelimited=\"true\" forcerange=\"" << -options.finger_force_n << ' '
       << options.finger_force_n << "\"/>\n";
  }
  for (int j = 0; options.arm && j < options.arm->dof(); ++j) {
    *x << "    <position name=\"" << ArmBodyName(j) << "\" joint=\"" << ArmBodyName(j) << "\" kp=\""
       << kArmKp_n_m_rad << "\" forcelimited=\"true\" forcerange=\"" << -kArmMaxTorque_nm << ' '
       << kArmMaxTorque_nm << "\"/>\n";
  }
  *x << "  </actuator>\n";
}

}  // namespace

std::string WorldMjcf(const std::vector<ObjectType>& objects,
                      const std::vector<Eigen::Isometry3d>& X_WO, const PhysicsOptions& options,
                      bool walls) {
  Xml x;
  x << "<mujoco model=\"sqgrasp_world\">\n";
  WriteOptions(objects, options, &x);
  WriteMeshAssets(objects, &x);
  x << "  <worldbody>\n";
  WriteTable(walls, &x);
  WriteObjectBodies(objects, X_WO, &x);
  if (options.arm) {
    WriteArm(options, *options.arm, &x);
  } else {
    WriteHand(options, &x);
  }
  x << "  </worldbody>\n";
  WriteConstraintsAndActuators(options, &x);
  x << "</mujoco>\n";
  return x.str();
}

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

}  // namespace sqgrasp::sim::internal
