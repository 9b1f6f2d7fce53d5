#include "sqgrasp/grasp/gripper.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/geometry/pose.h"

namespace sqgrasp {
namespace {

void CheckLength(const std::string& gripper, const char* field, double value, bool allow_zero) {
  const bool ok = std::isfinite(value) && (allow_zero ? value >= 0.0 : value > 0.0) && value < 2.0;
  CheckOption(ok, "GripperSpec '" + gripper + "'", field, value,
              std::string("it must be a finite length in metres, ") +
                  (allow_zero ? "at least 0" : "greater than 0") + " and below 2 m");
}

Eigen::Isometry3d TcpOffset(double x, double y, double z, double roll, double pitch, double yaw) {
  Eigen::Isometry3d X_FG = Eigen::Isometry3d::Identity();
  X_FG.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  X_FG.translation() = Eigen::Vector3d(x, y, z);
  return X_FG;
}

// YAML readers: every message names the source, the key and what is wanted.
double ReadScalar(const std::string& source, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) {
    throw std::invalid_argument("gripper " + source + ": '" + key + "' must be a number in metres" +
                                (key.find("rpy") != std::string::npos ? " or radians" : "") + ".");
  }
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument("gripper " + source + ": '" + key + "' is '" + node.Scalar() +
                                "', not a number.");
  }
}

Eigen::Vector3d ReadTriple(const std::string& source, const YAML::Node& node,
                           const std::string& key) {
  if (!node.IsSequence() || node.size() != 3) {
    throw std::invalid_argument("gripper " + source + ": '" + key +
                                "' must be a list of 3 numbers, e.g. [0.06, 0.2, 0.06].");
  }
  Eigen::Vector3d value;
  for (int i = 0; i < 3; ++i) value[i] = ReadScalar(source, node[i], key);
  return value;
}

}  // namespace

void GripperSpec::Validate() const {
  const std::string& n = name;
  CheckLength(n, "max_opening_m", max_opening_m, false);
  CheckLength(n, "min_opening_m", min_opening_m, true);
  if (min_opening_m >= max_opening_m) {
    throw std::invalid_argument("GripperSpec '" + n + "': min_opening_m " +
                                FormatNumber(min_opening_m) + " is not below max_opening_m " +
                                FormatNumber(max_opening_m) + ".");
  }
  CheckLength(n, "finger_depth_m", finger_depth_m, false);
  CheckLength(n, "finger_width_m", finger_width_m, false);
  CheckLength(n, "finger_thickness_m", finger_thickness_m, false);
  CheckLength(n, "palm_size_m[0]", palm_size_m.x(), false);
  CheckLength(n, "palm_size_m[1]", palm_size_m.y(), false);
  CheckLength(n, "palm_size_m[2]", palm_size_m.z(), false);
  CheckLength(n, "tcp_from_fingertip_m", tcp_from_fingertip_m, true);
  if (tcp_from_fingertip_m >= finger_depth_m) {
    throw std::invalid_argument("GripperSpec '" + n + "': tcp_from_fingertip_m " +
                                FormatNumber(tcp_from_fingertip_m) +
                                " is not below finger_depth_m " + FormatNumber(finger_depth_m) +
                                "; the TCP must lie between the fingertips and the palm.");
  }
  if (!IsRigidTransform(X_FG)) {
    throw std::invalid_argument("GripperSpec '" + n +
                                "': X_FG (the TCP offset) is not a finite rigid transform.");
  }
}

std::vector<std::string> GripperPresetNames() { return {"franka", "robotiq-2f85", "pr2"}; }

GripperSpec GripperPreset(const std::string& name) {
  GripperSpec g;
  g.name = name;
  if (name == "franka") {
    // Franka Hand: 80 mm stroke; TCP 0.1034 m from the flange, turned −π/4
    // about z (DESIGN.md §6); with these fingers their roots are 0.0634 m
    // from the flange (the hand's body ends at about 0.058 m).
    g.max_opening_m = 0.08;
    g.finger_depth_m = 0.05;
    g.finger_width_m = 0.02;
    g.finger_thickness_m = 0.012;
    g.palm_size_m = {0.063, 0.204, 0.063};
    g.tcp_from_fingertip_m = 0.01;
    g.X_FG = TcpOffset(0, 0, 0.1034, 0, 0, -kPi / 4);
  } else if (name == "robotiq-2f85") {
    // Robotiq 2F-85: 85 mm stroke, 22 mm wide pads, about 0.15 m from the
    // coupling to the pad centres; the open linkage is counted in the palm.
    g.max_opening_m = 0.085;
    g.finger_depth_m = 0.04;
    g.finger_width_m = 0.022;
    g.finger_thickness_m = 0.015;
    g.palm_size_m = {0.075, 0.15, 0.12};
    g.tcp_from_fingertip_m = 0.01;
    g.X_FG = TcpOffset(0, 0, 0.15, 0, 0, 0);
  } else if (name == "pr2") {
    // PR2 gripper: about 90 mm opening; tool frame 0.18 m beyond the wrist
    // roll link.
    g.max_opening_m = 0.09;
    g.finger_depth_m = 0.04;
    g.finger_width_m = 0.02;
    g.finger_thickness_m = 0.015;
    g.palm_size_m = {0.05, 0.12, 0.08};
    g.tcp_from_fingertip_m = 0.01;
    g.X_FG = TcpOffset(0, 0, 0.18, 0, 0, 0);
  } else {
    std::string known;
    for (const std::string& preset : GripperPresetNames()) {
      known += (known.empty() ? "" : ", ") + preset;
    }
    throw std::invalid_argument("GripperPreset(): unknown gripper '" + name +
                                "'; the built-in ones are " + known +
                                ", or pass a YAML file (docs/grasps.md).");
  }
  g.Validate();
  return g;
}

GripperSpec ParseGripperYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("gripper " + source + ": not valid YAML (" + e.what() + ").");
  }
  if (!root.IsMap()) {
    throw std::invalid_argument("gripper " + source +
                                ": expected a map of keys such as max_opening_m, "
                                "finger_depth_m (docs/grasps.md).");
  }
  static const std::set<std::string> kKeys = {
      "name",           "max_opening_m",        "min_opening_m",
      "finger_depth_m", "finger_width_m",       "finger_thickness_m",
      "palm_size_m",    "tcp_from_fingertip_m", "tcp_offset"};
  static const std::set<std::string> kRequired = {"max_opening_m",  "finger_depth_m",
                                                  "finger_width_m", "finger_thickness_m",
                                                  "palm_size_m",    "tcp_from_fingertip_m"};
  std::set<std::string> seen;
  for (const auto& entry : root) {
    const std::string key = entry.first.Scalar();
    if (!kKeys.count(key)) {
      throw std::invalid_argument("gripper " + source + ": unknown key '" + key +
                                  "'; the keys are name, max_opening_m, min_opening_m, "
                                  "finger_depth_m, finger_width_m, finger_thickness_m, "
                                  "palm_size_m, tcp_from_fingertip_m, tcp_offset.");
    }
    if (!seen.insert(key).second) {
      throw std::invalid_argument("gripper " + source + ": key '" + key + "' appears twice.");
    }
  }
  for (const std::string& key : kRequired) {
    if (!seen.count(key)) {
      throw std::invalid_argument("gripper " + source + ": missing key '" + key + "'.");
    }
  }
  GripperSpec g;
  if (root["name"] && !root["name"].IsScalar()) {
    throw std::invalid_argument("gripper " + source + ": 'name' must be a single word or string.");
  }
  g.name = root["name"] ? root["name"].Scalar() : source;
  g.max_opening_m = ReadScalar(source, root["max_opening_m"], "max_opening_m");
  g.min_opening_m =
      root["min_opening_m"] ? ReadScalar(source, root["min_opening_m"], "min_opening_m") : 0.0;
  g.finger_depth_m = ReadScalar(source, root["finger_depth_m"], "finger_depth_m");
  g.finger_width_m = ReadScalar(source, root["finger_width_m"], "finger_width_m");
  g.finger_thickness_m = ReadScalar(source, root["finger_thickness_m"], "finger_thickness_m");
  g.palm_size_m = ReadTriple(source, root["palm_size_m"], "palm_size_m");
  g.tcp_from_fingertip_m = ReadScalar(source, root["tcp_from_fingertip_m"], "tcp_from_fingertip_m");
  if (const YAML::Node offset = root["tcp_offset"]) {
    if (!offset.IsMap()) {
      throw std::invalid_argument("gripper " + source +
                                  ": 'tcp_offset' must be a map with xyz_m and rpy_rad.");
    }
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
    for (const auto& entry : offset) {
      const std::string key = entry.first.Scalar();
      if (key == "xyz_m") {
        xyz = ReadTriple(source, entry.second, "tcp_offset.xyz_m");
      } else if (key == "rpy_rad") {
        rpy = ReadTriple(source, entry.second, "tcp_offset.rpy_rad");
      } else {
        throw std::invalid_argument("gripper " + source + ": unknown key 'tcp_offset." + key +
                                    "'; use xyz_m and rpy_rad.");
      }
    }
    g.X_FG = TcpOffset(xyz.x(), xyz.y(), xyz.z(), rpy.x(), rpy.y(), rpy.z());
  }
  try {
    g.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("gripper " + source + ": " + e.what());
  }
  return g;
}

GripperSpec LoadGripper(const std::string& name_or_path) {
  for (const std::string& preset : GripperPresetNames()) {
    if (name_or_path == preset) return GripperPreset(preset);
  }
  std::ifstream in(name_or_path, std::ios::binary);
  if (!in) {
    std::string known;
    for (const std::string& preset : GripperPresetNames()) {
      known += (known.empty() ? "" : ", ") + preset;
    }
    throw std::invalid_argument("gripper '" + name_or_path + "' is neither a built-in gripper (" +
                                known + ") nor a readable YAML file.");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw std::invalid_argument("gripper " + name_or_path + ": cannot be read.");
  }
  return ParseGripperYaml(text.str(), name_or_path);
}

std::array<GripperBox, 3> GripperBodies(const GripperSpec& g, double opening_m,
                                        double sweep_back_m) {
  const double tip = g.tcp_from_fingertip_m;
  const double root = tip - g.finger_depth_m;  // z of the finger roots (< 0)
  std::array<GripperBox, 3> bodies;
  const double finger_z0 = root - sweep_back_m;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == kLeftFinger ? 1.0 : -1.0;
    GripperBox& finger = bodies[side];
    finger.center_G = Eigen::Vector3d(0.0, sign * (0.5 * opening_m + 0.5 * g.finger_thickness_m),
                                      0.5 * (finger_z0 + tip));
    finger.half_extents_m = Eigen::Vector3d(0.5 * g.finger_width_m, 0.5 * g.finger_thickness_m,
                                            0.5 * (tip - finger_z0));
  }
  GripperBox& palm = bodies[kPalm];
  const double palm_z0 = root - g.palm_size_m.z() - sweep_back_m;
  palm.center_G = Eigen::Vector3d(0.0, 0.0, 0.5 * (palm_z0 + root));
  palm.half_extents_m =
      Eigen::Vector3d(0.5 * g.palm_size_m.x(), 0.5 * g.palm_size_m.y(), 0.5 * (root - palm_z0));
  return bodies;
}

}  // namespace sqgrasp
