// libFuzzer target for robot descriptions: RobotModel::FromYaml(). The first
// byte picks what the rest of the input is and which bundled robot supplies
// the other file: bit 0 clear, a robot YAML whose `urdf` (any path) reads as
// the bundled robot's URDF; bit 0 set, a URDF, read with the bundled robot's
// YAML; bit 1 clear the UR5, set the Panda. FromYaml() may reject either only
// with std::invalid_argument. A model it accepts must give tool poses,
// collision checks and closed-form IK without a crash. Anything else (another
// exception, a crash, a sanitizer report, a timeout, running out of memory)
// is a finding. Run it with scripts/fuzz.sh.

#include <console_bridge/console.h>

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/robot/robot_model.h"

namespace {

using sqgrasp::RobotModel;

// A broken invariant: report it and abort, so libFuzzer saves the input.
void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "robot_yaml_fuzzer: check failed: %s\n", what);
    std::abort();
  }
}

// The YAML and URDF of the bundled UR5 or Panda.
const std::pair<std::string, std::string>& BundledFiles(bool panda) {
  static const std::pair<std::string, std::string> ur5 = RobotModel::BundledRobotFiles("ur5");
  static const std::pair<std::string, std::string> franka = RobotModel::BundledRobotFiles("panda");
  return panda ? franka : ur5;
}

void Exercise(const RobotModel& robot) {
  Check(robot.dof() >= 1 && robot.lower().size() == robot.dof() &&
            robot.upper().size() == robot.dof(),
        "dof() limits");
  const Eigen::VectorXd q = 0.5 * (robot.lower() + robot.upper());
  const Eigen::Isometry3d X_BT = robot.ToolPose(q);
  robot.InSelfCollision(q);
  robot.InPlaneCollision(q, {sqgrasp::Plane(Eigen::Vector3d::UnitZ(), -0.1)});
  // KDL's cost is the YAML's restarts × max_iterations (up to 10⁹ iterations
  // for an unreachable pose), so only the closed forms are solved here.
  if (robot.ik_solver() != sqgrasp::IkSolverKind::kKdl && X_BT.matrix().allFinite()) {
    for (const Eigen::VectorXd& solution : robot.InverseKinematics(X_BT)) {
      Check(solution.size() == robot.dof(), "an IK solution has dof() angles");
    }
    robot.CollisionFreeSolution(X_BT);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  // urdfdom logs every reason it refuses a URDF; at fuzzing speed that is noise.
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool urdf_input = (data[0] & 1) != 0;
  const std::pair<std::string, std::string>& bundled = BundledFiles((data[0] & 2) != 0);
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::string& yaml = urdf_input ? bundled.first : text;
  const std::string& urdf = urdf_input ? text : bundled.second;
  std::optional<RobotModel> robot;
  try {
    robot.emplace(RobotModel::FromYaml(yaml, "fuzz", [&urdf](const std::string&) { return urdf; }));
  } catch (const std::invalid_argument&) {
    return 0;  // the one documented way to reject an input
  }
  Exercise(*robot);
  return 0;
}
