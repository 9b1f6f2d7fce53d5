#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "sqgrasp/grasp/gripper.h"
#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {
namespace {

std::string GripperRepr(const GripperSpec& g) {
  std::ostringstream out;
  out << std::setprecision(6) << "GripperSpec(name='" << g.name
      << "', max_opening_m=" << g.max_opening_m << ", min_opening_m=" << g.min_opening_m
      << ", finger_depth_m=" << g.finger_depth_m << ", finger_width_m=" << g.finger_width_m
      << ", finger_thickness_m=" << g.finger_thickness_m << ", palm_size_m=[" << g.palm_size_m.x()
      << ", " << g.palm_size_m.y() << ", " << g.palm_size_m.z()
      << "], tcp_from_fingertip_m=" << g.tcp_from_fingertip_m << ")";
  return out.str();
}

// The three boxes as ((3, 3) centres in G, (3, 3) half extents), rows left
// finger, right finger, palm.
py::tuple GripperBodiesArrays(const GripperSpec& gripper, double opening_m, double sweep_back_m) {
  gripper.Validate();
  if (!(std::isfinite(opening_m) && opening_m >= 0.0 && opening_m <= gripper.max_opening_m)) {
    std::ostringstream message;
    message << "gripper_bodies(): opening_m " << opening_m << " must be between 0 and the "
            << "gripper's max_opening_m " << gripper.max_opening_m << ".";
    throw py::value_error(message.str());
  }
  if (!(std::isfinite(sweep_back_m) && sweep_back_m >= 0.0)) {
    std::ostringstream message;
    message << "gripper_bodies(): sweep_back_m " << sweep_back_m << " must be finite and >= 0.";
    throw py::value_error(message.str());
  }
  const std::array<GripperBox, 3> boxes = GripperBodies(gripper, opening_m, sweep_back_m);
  Eigen::Matrix3d centers;
  Eigen::Matrix3d half_extents;
  for (int i = 0; i < 3; ++i) {
    centers.row(i) = boxes[i].center_G.transpose();
    half_extents.row(i) = boxes[i].half_extents_m.transpose();
  }
  return py::make_tuple(centers, half_extents);
}

}  // namespace

void BindGrasp(py::module_& m) {
  py::class_<GripperSpec> gripper(
      m, "GripperSpec",
      "A parallel-jaw gripper (docs/grasps.md), metres, in the gripper frame G: origin at "
      "the tool centre point midway between the pads, +z the approach, +-y the closing "
      "direction. Fingertips at z = tcp_from_fingertip_m; each finger reaches "
      "finger_depth_m back to the palm, a box of palm_size_m (x, y, z). X_FG is the pose "
      "of G in the robot's flange frame. Keyword arguments set fields over the defaults; "
      "validate() checks them.");
  DefOptionsInit<GripperSpec>(gripper, "GripperSpec");
  gripper.def_readwrite("name", &GripperSpec::name, "A name for messages.")
      .def_readwrite("max_opening_m", &GripperSpec::max_opening_m,
                     "Largest distance between the finger pads.")
      .def_readwrite("min_opening_m", &GripperSpec::min_opening_m,
                     "Smallest distance between the finger pads.")
      .def_readwrite("finger_depth_m", &GripperSpec::finger_depth_m,
                     "Finger length along z, fingertip to palm.")
      .def_readwrite("finger_width_m", &GripperSpec::finger_width_m, "Finger extent along x.")
      .def_readwrite("finger_thickness_m", &GripperSpec::finger_thickness_m,
                     "Finger extent along y, behind the pad.")
      .def_property(
          "palm_size_m", [](const GripperSpec& g) { return Eigen::Vector3d(g.palm_size_m); },
          [](GripperSpec& g, const py::handle& v) {
            g.palm_size_m = ToVector3(v, "GripperSpec.palm_size_m");
          },
          "Palm box extent along x, y, z, (3,).")
      .def_readwrite("tcp_from_fingertip_m", &GripperSpec::tcp_from_fingertip_m,
                     "How far the TCP lies behind the fingertips.")
      .def_property(
          "X_FG", [](const GripperSpec& g) { return IsometryToArray(g.X_FG); },
          [](GripperSpec& g, const py::handle& X) { g.X_FG = ToIsometry(X, "GripperSpec.X_FG"); },
          "Pose of the TCP frame G in the flange frame F, 4 x 4.")
      .def("validate", &GripperSpec::Validate,
           "Raises ValueError naming the first bad field, its value and the rule.")
      .def("__repr__", &GripperRepr);

  m.def("gripper_preset_names", &GripperPresetNames,
        "Names of the built-in grippers: 'franka', 'robotiq-2f85', 'pr2'.");
  m.def("gripper_preset", &GripperPreset, py::arg("name"),
        "A built-in gripper; raises ValueError for an unknown name, listing the known ones.");
  m.def(
      "load_gripper",
      [](const std::string& name_or_path) {
        py::gil_scoped_release release;
        return LoadGripper(name_or_path);
      },
      py::arg("name_or_path"),
      "A preset name, or else a path to a YAML description (docs/grasps.md), as the "
      "CLI's --gripper; raises ValueError for an unknown name that is not a readable file, "
      "or a bad file.");
  m.def("parse_gripper_yaml", &ParseGripperYaml, py::arg("text"), py::arg("source") = "<string>",
        "Parses a gripper YAML text (keys as GripperSpec's; docs/grasps.md); `source` names "
        "it in messages. Raises ValueError for bad YAML, an unknown or missing key, or a "
        "spec that fails validate().");
  m.def("gripper_bodies", &GripperBodiesArrays, py::arg("gripper"), py::arg("opening_m"),
        py::arg("sweep_back_m") = 0.0,
        "The gripper's three bodies as boxes axis-aligned in G, fingers opened to opening_m "
        "(pads at y = +-opening_m/2) and every body stretched back along -z by "
        "sweep_back_m: (centers_G (3, 3), half_extents_m (3, 3)), rows left finger (+y), "
        "right finger (-y), palm.");
}

}  // namespace sqgrasp::python
