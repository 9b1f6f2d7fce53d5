#pragma once

// Not installed: the robot descriptions in robots/, compiled into the
// library (robot/CMakeLists.txt generates the definition).

#include <vector>

namespace sqgrasp::internal {

struct BundledRobot {
  const char* name;
  const char* yaml;
  const char* urdf;
};

/// ur5, ur5e and panda, each with its robot YAML and URDF text.
const std::vector<BundledRobot>& BundledRobots();

}  // namespace sqgrasp::internal
