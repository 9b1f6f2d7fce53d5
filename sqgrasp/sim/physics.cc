#include "sqgrasp/sim/physics.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/geometry/pose.h"
#include "sqgrasp/sim/arm.h"
#include "sqgrasp/sim/internal/mjcf.h"
#include "sqgrasp/sim/internal/mujoco_pose.h"
#include "sqgrasp/sim/internal/world.h"
#include "sqgrasp/sim/internal/world_layout.h"

// The world and its stepping: PhysicsOptions, SimWorld's construction and
// state, settling and removal. Scenes are in scene_generation.cc, the hand
// and the grasp protocol in hand.cc, the MJCF text in mjcf.cc.

namespace sqgrasp::sim {
namespace {

using internal::FreePose;
using internal::ParkingSpot;
using internal::SetFreePose;

// At rest: every object below these speeds for kRestWindow_s.
constexpr double kRestSpeed_m_s = 1e-3;
constexpr double kRestAngularSpeed_rad_s = 0.01;
constexpr double kRestWindow_s = 0.1;

}  // namespace

namespace internal {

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

}  // namespace internal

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
  if (arm) {
    // The arm's motion checks use the hand it was loaded with: it must be
    // this hand.
    const HandBoxes now = HandBoxesOf(*this);
    const HandBoxes& mounted = arm->hand();
    if (now.palm_half != mounted.palm_half || now.finger_depth_m != mounted.finger_depth_m ||
        now.finger_width_m != mounted.finger_width_m ||
        now.finger_thickness_m != mounted.finger_thickness_m ||
        now.tcp_from_fingertip_m != mounted.tcp_from_fingertip_m ||
        now.max_opening_m != mounted.max_opening_m) {
      throw std::invalid_argument(
          "PhysicsOptions: the hand's dimensions changed after the arm was loaded "
          "(SimArm::Load, set_arm); load the arm again after setting them.");
    }
  }
}

SimWorld::Impl::Impl(std::vector<ObjectType> objects_in, const std::vector<Eigen::Isometry3d>& X_WO,
                     const PhysicsOptions& options_in, bool walls)
    : options(options_in), objects(std::move(objects_in)) {
  model = internal::CompileMjcf(internal::WorldMjcf(objects, X_WO, options, walls));
  data = mj_makeData(model);
  if (data == nullptr) {
    mj_deleteModel(model);
    throw std::runtime_error("SimWorld: MuJoCo could not allocate its data.");
  }
  object_of_body.assign(model->nbody, -1);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string name = internal::ObjectBodyName(i);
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
  for (int w = 0; walls && w < internal::kNumWalls; ++w) {
    wall_geoms.push_back(mj_name2id(model, mjOBJ_GEOM, internal::WallGeomName(w).c_str()));
  }
  hand_body = mj_name2id(model, mjOBJ_BODY, internal::kHandBody);
  arm = options.arm;
  if (!arm) {
    hand_qpos = model->jnt_qposadr[model->body_jntadr[hand_body]];
    hand_dof = model->jnt_dofadr[model->body_jntadr[hand_body]];
    hand_mocap = model->body_mocapid[mj_name2id(model, mjOBJ_BODY, internal::kHandTargetBody)];
  }
  table_geom = mj_name2id(model, mjOBJ_GEOM, "table");
  arm_geom.assign(model->ngeom, 0);
  if (arm) {
    for (int j = 0; j < arm->dof(); ++j) {
      const std::string name = internal::ArmBodyName(j);
      const int joint = mj_name2id(model, mjOBJ_JOINT, name.c_str());
      arm_qpos.push_back(model->jnt_qposadr[joint]);
      arm_dof.push_back(model->jnt_dofadr[joint]);
      arm_actuator.push_back(mj_name2id(model, mjOBJ_ACTUATOR, name.c_str()));
      const int body = mj_name2id(model, mjOBJ_BODY, name.c_str());
      // Gravity compensation, as for the hand.
      data->xfrc_applied[6 * body + 2] = model->body_mass[body] * internal::kGravity_m_s2;
    }
    for (std::size_t c = 0; c < arm->body_capsules().size(); ++c) {
      arm_geom[mj_name2id(model, mjOBJ_GEOM, internal::ArmGeomName(static_cast<int>(c)).c_str())] =
          1;
    }
  }
  geom_contype.assign(model->geom_contype, model->geom_contype + model->ngeom);
  geom_conaffinity.assign(model->geom_conaffinity, model->geom_conaffinity + model->ngeom);
  for (int side = 0; side < 2; ++side) {
    const char* finger = internal::kFingerNames[side];
    finger_body[side] = mj_name2id(model, mjOBJ_BODY, finger);
    const int joint = mj_name2id(model, mjOBJ_JOINT, finger);
    finger_qpos[side] = model->jnt_qposadr[joint];
    finger_dof[side] = model->jnt_dofadr[joint];
    finger_actuator[side] = mj_name2id(model, mjOBJ_ACTUATOR, finger);
  }
  // Gravity compensation of the hand's bodies (each at its own centre of mass).
  for (const int body : {hand_body, finger_body[0], finger_body[1]}) {
    data->xfrc_applied[6 * body + 2] = model->body_mass[body] * internal::kGravity_m_s2;
  }
  SetFingers(0.5 * options.max_opening_m);
  if (arm) SetArm(arm->home());
  mj_forward(model, data);
}

SimWorld::Impl::~Impl() {
  mj_deleteData(data);
  mj_deleteModel(model);
}

void SimWorld::Impl::SetCollisions(int body, bool on) {
  for (int g = model->body_geomadr[body]; g < model->body_geomadr[body] + model->body_geomnum[body];
       ++g) {
    model->geom_contype[g] = on ? geom_contype[g] : 0;
    model->geom_conaffinity[g] = on ? geom_conaffinity[g] : 0;
  }
}

void SimWorld::Impl::Park(int i) {
  parked[i] = 1;
  SetCollisions(ids[i].body, false);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = ParkingSpot(i);
  SetFreePose(X, data->qpos + ids[i].qpos);
  std::fill_n(data->qvel + ids[i].dof, 6, 0.0);
}

void SimWorld::Impl::Unpark(int i, const Eigen::Isometry3d& X_WO) {
  parked[i] = 0;
  SetCollisions(ids[i].body, true);
  SetFreePose(X_WO, data->qpos + ids[i].qpos);
  std::fill_n(data->qvel + ids[i].dof, 6, 0.0);
}

void SimWorld::Impl::Step() {
  mj_step(model, data);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!parked[i]) continue;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = ParkingSpot(static_cast<int>(i));
    SetFreePose(X, data->qpos + ids[i].qpos);
    std::fill_n(data->qvel + ids[i].dof, 6, 0.0);
  }
  // MuJoCo resets its state on bad accelerations: the world is lost.
  if (data->warning[mjWARN_BADQACC].number > 0) throw internal::SimulationUnstable();
}

bool SimWorld::Impl::AtRest() const {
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

double SimWorld::Impl::StepUntilRest(double max_seconds) {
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

void SimWorld::Impl::RemoveFallen() {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (parked[i]) continue;
    const double* p = data->qpos + ids[i].qpos;
    if (std::abs(p[0]) > internal::kWorkspaceHalf_m ||
        std::abs(p[1]) > internal::kWorkspaceHalf_m || p[2] < internal::kFallenHeight_m) {
      Remove(static_cast<int>(i));
    }
  }
}

void SimWorld::Impl::Remove(int i) {
  removed[i] = 1;
  Park(i);
}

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
    internal::CheckObject(objects[i], static_cast<int>(i));
    if (!IsRigidTransform(X_WO[i])) {
      throw std::invalid_argument("SimWorld::Create(): pose " + std::to_string(i) +
                                  " is not a finite rigid transform.");
    }
  }
  return std::unique_ptr<SimWorld>(
      new SimWorld(std::make_unique<Impl>(objects, X_WO, options, /*walls=*/false)));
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

double SimWorld::time_s() const { return impl_->data->time; }

void SimWorld::SetObservedPoints(const std::vector<Eigen::Vector3d>& points_W) {
  if (impl_->arm) impl_->observed = ObstaclePoints(points_W);
}

Eigen::Isometry3d SimWorld::HandPose() const {
  const int body = impl_->hand_body;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const double* m = impl_->data->xmat + 9 * body;
  X.linear() << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  X.translation() = Eigen::Vector3d(impl_->data->xpos + 3 * body);
  return X;
}

Eigen::VectorXd SimWorld::ArmConfiguration() const {
  return impl_->arm ? impl_->ArmQ() : Eigen::VectorXd();
}

}  // namespace sqgrasp::sim
