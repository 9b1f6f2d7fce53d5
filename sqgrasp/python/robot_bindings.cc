// Robots, inverse kinematics, reachability maps and base placement
// (sqgrasp/robot): Robot, ReachMapOptions, ReachabilityMap,
// BasePlacementOptions, BasePlacement and rank_base_placements().

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/atomic_file.h"
#include "sqgrasp/common/parallel.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/python/bindings.h"
#include "sqgrasp/robot/base_placement.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/robot/robot_model.h"

namespace sqgrasp::python {
namespace {

using RobotPtr = std::shared_ptr<RobotModel>;
using MapPtr = std::shared_ptr<ReachabilityMap>;

// Vectorised calls below this many items run inline (starting the worker
// threads costs milliseconds).
constexpr std::size_t kPoseGrain = 65536;
constexpr std::size_t kIkGrain = 256;

DoubleArray EnsureDoubles(const py::handle& object, const std::string& what,
                          const std::string& expected) {
  DoubleArray array = DoubleArray::ensure(object);
  if (!array) {
    PyErr_Clear();
    throw py::value_error(what + " must be " + expected + " of numbers.");
  }
  return array;
}

const char* SolverName(IkSolverKind kind) {
  switch (kind) {
    case IkSolverKind::kUr:
      return "ur";
    case IkSolverKind::kPanda:
      return "panda";
    case IkSolverKind::kKdl:
      return "kdl";
  }
  return "unknown";
}

// Joint angles: one configuration (dof,) or a batch (M, dof), radians.
struct JointsView {
  DoubleArray array;
  std::size_t count = 0;
  bool batched = false;
  const double* row(std::size_t i) const {
    return array.data() + i * array.shape(array.ndim() - 1);
  }
};

JointsView ToJoints(const py::handle& object, const RobotModel& robot, const char* what,
                    bool allow_batch) {
  const std::string expected =
      "a (" + std::to_string(robot.dof()) + ",) array" +
      (allow_batch ? " or an (M, " + std::to_string(robot.dof()) + ")" + " array" : "");
  JointsView view;
  view.array = EnsureDoubles(object, what, expected);
  const DoubleArray& a = view.array;
  const bool single = a.ndim() == 1 && a.shape(0) == robot.dof();
  const bool batch = allow_batch && a.ndim() == 2 && a.shape(1) == robot.dof();
  if (!single && !batch) {
    throw py::value_error(std::string(what) + " must be " + expected +
                          " of joint angles (radians) for " + robot.name() + " (" +
                          std::to_string(robot.dof()) + " joints); got shape " + ShapeText(a) +
                          ".");
  }
  view.batched = batch;
  view.count = batch ? static_cast<std::size_t>(a.shape(0)) : 1;
  const double* data = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(data[i])) {
      const std::string where = batch ? " row " + std::to_string(i / robot.dof()) : std::string();
      throw py::value_error(std::string(what) + where +
                            " is not finite; pass finite joint angles.");
    }
  }
  return view;
}

Eigen::VectorXd JointsRow(const JointsView& view, std::size_t i, int dof) {
  return Eigen::Map<const Eigen::VectorXd>(view.row(i), dof);
}

// An optional IK seed: None or (dof,) finite joint angles.
std::optional<Eigen::VectorXd> ToSeed(const py::handle& seed, const RobotModel& robot) {
  if (seed.is_none()) return std::nullopt;
  const JointsView view = ToJoints(seed, robot, "seed", false);
  return JointsRow(view, 0, robot.dof());
}

py::array_t<double> SolutionsToArray(const std::vector<Eigen::VectorXd>& solutions, int dof) {
  py::array_t<double> out({static_cast<py::ssize_t>(solutions.size()), py::ssize_t{dof}});
  double* data = out.mutable_data();
  for (std::size_t s = 0; s < solutions.size(); ++s) {
    for (int j = 0; j < dof; ++j) data[s * dof + j] = solutions[s][j];
  }
  return out;
}

// Poses as a (N, 4, 4) (or one (4, 4)) C-contiguous float64 array, read in
// place: the vectorised map queries check each pose without building an
// Eigen::Isometry3d and without messages unless one fails.
struct PosesView {
  DoubleArray array;
  std::size_t count = 0;
  bool single = false;
  const double* pose(std::size_t i) const { return array.data() + 16 * i; }
};

PosesView ToPoses(const py::handle& object, const char* what) {
  PosesView view;
  view.array = EnsureDoubles(object, what, "an (N, 4, 4) array");
  const DoubleArray& a = view.array;
  view.single = a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4;
  if (!view.single && !(a.ndim() == 3 && a.shape(1) == 4 && a.shape(2) == 4)) {
    throw py::value_error(std::string(what) +
                          " must be an (N, 4, 4) array of poses (or one 4 x 4 "
                          "pose); got shape " +
                          ShapeText(a) + ".");
  }
  view.count = view.single ? 1 : static_cast<std::size_t>(a.shape(0));
  return view;
}

// The test ToIsometry() applies (finite, rotation orthonormal to 1e-6 with
// determinant > 0, last row 0 0 0 1 to 1e-12), on row-major entries.
bool IsRigid(const double* m) {
  for (int e = 0; e < 16; ++e) {
    if (!std::isfinite(m[e])) return false;
  }
  if (std::abs(m[12]) > 1e-12 || std::abs(m[13]) > 1e-12 || std::abs(m[14]) > 1e-12 ||
      std::abs(m[15] - 1.0) > 1e-12) {
    return false;
  }
  // Columns c0, c1, c2 of the rotation block (entries m[4 r + c]).
  const double* r0 = m;
  const double* r1 = m + 4;
  const double* r2 = m + 8;
  for (int a = 0; a < 3; ++a) {
    for (int b = a; b < 3; ++b) {
      const double dot = r0[a] * r0[b] + r1[a] * r1[b] + r2[a] * r2[b];
      if (std::abs(dot - (a == b ? 1.0 : 0.0)) > 1e-6) return false;
    }
  }
  const double det = r0[0] * (r1[1] * r2[2] - r1[2] * r2[1]) -
                     r0[1] * (r1[0] * r2[2] - r1[2] * r2[0]) +
                     r0[2] * (r1[0] * r2[1] - r1[1] * r2[0]);
  return det >= 0.0;
}

// Raises ToIsometry()'s ValueError for pose `index`, the first that failed.
[[noreturn]] void ThrowBadPose(const PosesView& poses, std::size_t index, const char* what) {
  py::array_t<double> copy({py::ssize_t{4}, py::ssize_t{4}}, poses.pose(index));
  const std::string name =
      poses.single ? std::string(what) : std::string(what) + "[" + std::to_string(index) + "]";
  ToIsometry(copy, name.c_str());
  throw py::value_error(name + " is not a rigid transform.");  // not reached
}

// A pose from the row-major entries of a checked 4 x 4 matrix.
Eigen::Isometry3d PoseFromRows(const double* m) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = m[4 * r + c];
    X.translation()[r] = m[4 * r + 3];
  }
  return X;
}

// Runs query(X index, pose rows) over every pose with the GIL released, on
// num_threads threads, after checking each pose; raises the first bad pose's
// ValueError.
template <typename Output, typename Query>
py::object VectorisedPoseQuery(const py::handle& object, const char* what, int num_threads,
                               const Query& query) {
  if (num_threads < 0) {
    throw py::value_error("num_threads is " + std::to_string(num_threads) +
                          "; use 0 (all cores) or a positive count.");
  }
  const PosesView poses = ToPoses(object, what);
  py::array_t<Output> out(static_cast<py::ssize_t>(poses.count));
  Output* result = out.mutable_data();
  std::atomic<std::size_t> first_bad{std::numeric_limits<std::size_t>::max()};
  {
    py::gil_scoped_release release;
    ParallelFor(poses.count, num_threads, kPoseGrain, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        const double* m = poses.pose(i);
        if (!IsRigid(m)) {
          std::size_t seen = first_bad.load();
          while (i < seen && !first_bad.compare_exchange_weak(seen, i)) {
          }
          result[i] = Output{};
          continue;
        }
        result[i] = query(m);
      }
    });
  }
  if (first_bad.load() != std::numeric_limits<std::size_t>::max()) {
    ThrowBadPose(poses, first_bad.load(), what);
  }
  if (poses.single) return py::cast(result[0]);
  return std::move(out);
}

template <typename Options>
Options MergeOptions(const py::object& options, const py::kwargs& kwargs, const char* type,
                     const char* name) {
  Options merged;
  if (!options.is_none()) {
    if (!py::isinstance<Options>(options)) {
      throw py::type_error(std::string(name) + " must be a " + type + " or None, got " +
                           std::string(py::str(options.get_type().attr("__name__"))) + ".");
    }
    merged = options.cast<Options>();
  }
  py::object self = py::cast(merged);
  SetOptions(self, kwargs, type);
  return self.cast<Options>();
}

std::string ReachOptionsRepr(const ReachMapOptions& o) {
  std::ostringstream out;
  out << "ReachMapOptions(resolution_m=" << o.resolution_m << ", radius_m=" << o.radius_m
      << ", azimuth_samples=" << o.azimuth_samples << ", elevation_samples=" << o.elevation_samples
      << ", roll_samples=" << o.roll_samples << ", num_threads=" << o.num_threads << ")";
  return out.str();
}

std::string BaseOptionsRepr(const BasePlacementOptions& o) {
  std::ostringstream out;
  out << "BasePlacementOptions(floor_z_m=" << o.floor_z_m << ", resolution_m=" << o.resolution_m
      << ", yaw_samples=" << o.yaw_samples << ", verify_candidates=" << o.verify_candidates
      << ", top=" << o.top << ", num_threads=" << o.num_threads << ")";
  return out.str();
}

const char kRobotDoc[] =
    "An arm from a robot YAML and its URDF (docs/robots.md): the base->tip chain with joint "
    "limits, a tool frame T on the tip, an IK solver ('ur' / 'panda' closed form, 'kdl' "
    "numeric) and a capsule model for self-collision and the floor.\n\n"
    "Robot.load('ur5' | 'ur5e' | 'panda' | 'path/to/robot.yaml'). Poses are tool poses X_BT "
    "(4 x 4, metres) in the base frame B; joint angles are radians (metres for prismatic "
    "joints). Immutable and safe to share between threads.";

const char kMapDoc[] =
    "A reachability map (thesis ch. 4.3, Reuleaux): per voxel of a cube around the base, "
    "RI = 100 R / N of the N sampled poses on its sphere that have an admissible IK "
    "solution, and one joint solution per reachable pose.\n\n"
    "Build one with ReachabilityMap.build(robot, ...) (what `sqgrasp reach build` does) or "
    "read one with ReachabilityMap.load(path). Immutable; queries are O(1) and vectorised.";

}  // namespace

void BindRobot(py::module_& m) {
  // --- Robot -------------------------------------------------------------
  py::class_<RobotModel, RobotPtr> robot_class(m, "Robot", kRobotDoc);
  robot_class
      .def_static(
          "load",
          [](const std::string& name_or_path) {
            py::gil_scoped_release release;
            return std::make_shared<RobotModel>(RobotModel::Load(name_or_path));
          },
          py::arg("name_or_path"),
          "A bundled robot by name (bundled_robot_names(): ur5, ur5e, panda) or a robot YAML "
          "file (its `urdf` relative to the YAML's folder). Raises ValueError naming the file, "
          "the key and the fix.")
      .def_static("bundled_robot_names", &RobotModel::BundledRobotNames,
                  "The names Robot.load() accepts without a file.")
      .def_static("bundled_files", &RobotModel::BundledRobotFiles, py::arg("name"),
                  "(yaml_text, urdf_text) of a bundled robot, e.g. to write an edited copy "
                  "(another IK solver, tool offset or capsules). ValueError for an unknown name.")
      .def_property_readonly("name", &RobotModel::name, "The robot's name (stored in maps).")
      .def_property_readonly("dof", &RobotModel::dof, "Number of joints.")
      .def_property_readonly(
          "lower", [](const RobotModel& r) { return Eigen::VectorXd(r.lower()); },
          "(dof,) lower joint limits, radians (metres for prismatic joints).")
      .def_property_readonly(
          "upper", [](const RobotModel& r) { return Eigen::VectorXd(r.upper()); },
          "(dof,) upper joint limits.")
      .def_property_readonly(
          "ik_solver", [](const RobotModel& r) { return std::string(SolverName(r.ik_solver())); },
          "'ur' (closed form, all <= 8 solutions), 'panda' (closed form, q7 swept) or 'kdl' "
          "(KDL Levenberg-Marquardt with restarts).")
      .def_property_readonly(
          "tool_offset", [](const RobotModel& r) { return IsometryToArray(r.X_tip_tool()); },
          "4 x 4 pose of the tool frame T in the tip (flange) frame; identity for the bundled "
          "arms.")
      .def_property_readonly("max_reach_m", &RobotModel::max_reach_m,
                             "Radius around reach_center outside which no tool position is "
                             "reachable, metres.")
      .def_property_readonly(
          "reach_center", [](const RobotModel& r) { return Eigen::Vector3d(r.reach_center_B()); },
          "(3,) centre of the reach sphere in B, metres.")
      .def_property_readonly("collision_margin_m", &RobotModel::collision_margin_m,
                             "Capsules closer than this collide, metres.")
      .def_property_readonly(
          "floor", [](const RobotModel& r) { return r.floor(); },
          "The floor plane in B (free side up) the arm must stay above, or None.")
      .def(
          "fk",
          [](const RobotModel& r, const py::handle& q) -> py::object {
            const JointsView joints = ToJoints(q, r, "q", true);
            if (!joints.batched) return IsometryToArray(r.ToolPose(JointsRow(joints, 0, r.dof())));
            py::array_t<double> out(
                {static_cast<py::ssize_t>(joints.count), py::ssize_t{4}, py::ssize_t{4}});
            double* data = out.mutable_data();
            {
              py::gil_scoped_release release;
              for (std::size_t i = 0; i < joints.count; ++i) {
                const Eigen::Isometry3d X = r.ToolPose(JointsRow(joints, i, r.dof()));
                for (int row = 0; row < 4; ++row) {
                  for (int c = 0; c < 4; ++c) data[16 * i + 4 * row + c] = X.matrix()(row, c);
                }
              }
            }
            return std::move(out);
          },
          py::arg("q"),
          "Tool pose X_BT for joint angles: q (dof,) -> (4, 4); q (M, dof) -> (M, 4, 4).")
      .def(
          "ik",
          [](const RobotModel& r, const py::handle& X_BT, const py::handle& seed) {
            const Eigen::Isometry3d X = ToIsometry(X_BT, "X_BT");
            const std::optional<Eigen::VectorXd> s = ToSeed(seed, r);
            std::vector<Eigen::VectorXd> solutions;
            {
              py::gil_scoped_release release;
              solutions = r.InverseKinematics(X, s ? &*s : nullptr);
            }
            return SolutionsToArray(solutions, r.dof());
          },
          py::arg("X_BT"), py::arg("seed") = py::none(),
          "Every solution of fk(q) = X_BT within the joint limits, as a (K, dof) array (K = 0 "
          "when unreachable): all closed-form branches for 'ur', all branches over the q7 "
          "sweep for 'panda', the solver's for 'kdl' (from `seed` (dof,) first when given; the "
          "closed forms ignore it). Not checked for collision.")
      .def(
          "ik_batch",
          [](const RobotModel& r, const py::handle& X, int num_threads, bool flat) -> py::object {
            if (num_threads < 0) {
              throw py::value_error("num_threads is " + std::to_string(num_threads) +
                                    "; use 0 (all cores) or a positive count.");
            }
            // Checked in place (the message only for a bad pose), then solved
            // block by block into packed rows: each pose's solutions are freed
            // right after, so the working set stays small and in cache.
            const PosesView view = ToPoses(X, "X");
            for (std::size_t i = 0; i < view.count; ++i) {
              if (!IsRigid(view.pose(i))) ThrowBadPose(view, i, "X");
            }
            const int dof = r.dof();
            struct Packed {
              std::size_t begin = 0;
              std::vector<double> rows;
            };
            std::vector<std::int64_t> counts(view.count);
            std::vector<Packed> packed;
            std::mutex packed_mutex;
            {
              py::gil_scoped_release release;
              ParallelFor(
                  view.count, num_threads, kIkGrain, [&](std::size_t begin, std::size_t end) {
                    // Blocks of kIkGrain poses, each packed into a buffer sized
                    // for 8 solutions a pose (grown when a pose has more).
                    for (std::size_t block = begin; block < end; block += kIkGrain) {
                      Packed part;
                      part.begin = block;
                      part.rows.reserve(kIkGrain * 8 * static_cast<std::size_t>(dof));
                      for (std::size_t i = block; i < std::min(end, block + kIkGrain); ++i) {
                        const std::vector<Eigen::VectorXd> solutions =
                            r.InverseKinematics(PoseFromRows(view.pose(i)));
                        counts[i] = static_cast<std::int64_t>(solutions.size());
                        for (const Eigen::VectorXd& q : solutions) {
                          part.rows.insert(part.rows.end(), q.data(), q.data() + dof);
                        }
                      }
                      const std::lock_guard<std::mutex> lock(packed_mutex);
                      packed.push_back(std::move(part));
                    }
                  });
            }
            std::sort(packed.begin(), packed.end(),
                      [](const Packed& a, const Packed& b) { return a.begin < b.begin; });
            py::array_t<std::int64_t> offsets(static_cast<py::ssize_t>(view.count + 1));
            std::int64_t* o = offsets.mutable_data();
            o[0] = 0;
            for (std::size_t i = 0; i < view.count; ++i) o[i + 1] = o[i] + counts[i];
            py::array_t<double> all({static_cast<py::ssize_t>(o[view.count]), py::ssize_t{dof}});
            double* data = all.mutable_data();
            for (const Packed& part : packed) {
              std::copy(part.rows.begin(), part.rows.end(), data);
              data += part.rows.size();
            }
            if (!flat) {
              // Row slices of the one array: a numpy view costs less than half
              // a new array, which would dominate a closed-form IK call.
              py::list out(view.count);
              for (std::size_t i = 0; i < view.count; ++i) {
                const py::slice rows(static_cast<py::ssize_t>(o[i]),
                                     static_cast<py::ssize_t>(o[i + 1]), 1);
                PyObject* view = PyObject_GetItem(all.ptr(), rows.ptr());
                if (view == nullptr) throw py::error_already_set();
                PyList_SET_ITEM(out.ptr(), static_cast<py::ssize_t>(i), view);
              }
              return std::move(out);
            }
            return py::make_tuple(all, offsets);
          },
          py::arg("X"), py::arg("num_threads") = 0, py::arg("flat") = false,
          "ik() of every pose of X (M, 4, 4), in one C++ loop with the GIL released on "
          "num_threads threads (0: all cores; batches under 256 poses run on the caller). "
          "Returns a list of M (K_i, dof) arrays (row views of one array); with flat=True "
          "instead (solutions (S, dof), offsets (M + 1,) int64): pose i's solutions are "
          "solutions[offsets[i]:offsets[i+1]].")
      .def(
          "collision_free_ik",
          [](const RobotModel& r, const py::handle& X_BT, const std::vector<Plane>& obstacles,
             const py::handle& seed) -> py::object {
            const Eigen::Isometry3d X = ToIsometry(X_BT, "X_BT");
            const std::optional<Eigen::VectorXd> s = ToSeed(seed, r);
            std::optional<Eigen::VectorXd> q;
            {
              py::gil_scoped_release release;
              q = r.CollisionFreeSolution(X, obstacles, s ? &*s : nullptr);
            }
            if (!q) return py::none();
            return py::cast(*q);
          },
          py::arg("X_BT"), py::arg("obstacles") = std::vector<Plane>{},
          py::arg("seed") = py::none(),
          "The first IK solution (dof,) free of self-collision, of the floor and of `obstacles` "
          "(Planes in B the moving links must stay above, e.g. a table), or None.")
      .def(
          "in_collision",
          [](const RobotModel& r, const py::handle& q,
             const std::vector<Plane>& obstacles) -> py::object {
            const JointsView joints = ToJoints(q, r, "q", true);
            if (!joints.batched)
              return py::bool_(r.InCollision(JointsRow(joints, 0, r.dof()), obstacles));
            py::array_t<bool> out(static_cast<py::ssize_t>(joints.count));
            bool* data = out.mutable_data();
            py::gil_scoped_release release;
            for (std::size_t i = 0; i < joints.count; ++i) {
              data[i] = r.InCollision(JointsRow(joints, i, r.dof()), obstacles);
            }
            return std::move(out);
          },
          py::arg("q"), py::arg("obstacles") = std::vector<Plane>{},
          "Self-collision, or a moving capsule within the margin of the floor or one of "
          "`obstacles` (Planes in B): q (dof,) -> bool; q (M, dof) -> (M,) bool.")
      .def(
          "in_self_collision",
          [](const RobotModel& r, const py::handle& q) -> py::object {
            const JointsView joints = ToJoints(q, r, "q", true);
            if (!joints.batched) return py::bool_(r.InSelfCollision(JointsRow(joints, 0, r.dof())));
            py::array_t<bool> out(static_cast<py::ssize_t>(joints.count));
            bool* data = out.mutable_data();
            py::gil_scoped_release release;
            for (std::size_t i = 0; i < joints.count; ++i) {
              data[i] = r.InSelfCollision(JointsRow(joints, i, r.dof()));
            }
            return std::move(out);
          },
          py::arg("q"),
          "Whether a checked capsule pair is closer than the margin: q (dof,) -> bool; q (M, "
          "dof) -> (M,) bool.")
      .def("__repr__", [](const RobotModel& r) {
        return "Robot('" + r.name() + "', dof=" + std::to_string(r.dof()) + ", ik_solver='" +
               SolverName(r.ik_solver()) + "')";
      });
  m.def("bundled_robot_names", &RobotModel::BundledRobotNames,
        "The robot names Robot.load() accepts without a file: ur5, ur5e, panda.");

  // --- ReachMapOptions ---------------------------------------------------
  py::class_<ReachMapOptions> reach_options(
      m, "ReachMapOptions",
      "How a reachability map is sampled: the cube of half-side radius_m around the base cut "
      "into voxels of resolution_m; around each voxel centre azimuth_samples x "
      "elevation_samples directions (Reuleaux: 10 x 5 = 50) pointing at it, each with "
      "roll_samples rolls. num_threads: threads for the build (0: all cores). The defaults are "
      "`sqgrasp reach build`'s.");
  DefOptionsInit<ReachMapOptions>(reach_options, "ReachMapOptions");
  reach_options.def_readwrite("resolution_m", &ReachMapOptions::resolution_m, "Voxel side, metres.")
      .def_readwrite("radius_m", &ReachMapOptions::radius_m,
                     "Half-side of the cube around the base, metres.")
      .def_readwrite("azimuth_samples", &ReachMapOptions::azimuth_samples)
      .def_readwrite("elevation_samples", &ReachMapOptions::elevation_samples)
      .def_readwrite("roll_samples", &ReachMapOptions::roll_samples)
      .def_readwrite("num_threads", &ReachMapOptions::num_threads, "0: all cores.")
      .def_property_readonly("poses_per_sphere", &ReachMapOptions::poses_per_sphere,
                             "azimuth_samples * elevation_samples * roll_samples.")
      .def("validate", &ReachMapOptions::Validate, "Raises ValueError naming the first bad field.")
      .def("__repr__", &ReachOptionsRepr);

  // --- ReachabilityMap ---------------------------------------------------
  py::class_<ReachabilityMap, MapPtr> map_class(m, "ReachabilityMap", kMapDoc);
  map_class
      .def_static(
          "build",
          [](const RobotModel& r, const py::object& options, bool check_collision,
             const py::kwargs& kwargs) {
            const ReachMapOptions o =
                MergeOptions<ReachMapOptions>(options, kwargs, "ReachMapOptions", "options");
            py::gil_scoped_release release;
            return std::make_shared<ReachabilityMap>(
                ReachabilityMap::Build(r.MapArm(check_collision), o));
          },
          py::arg("robot"), py::arg("options") = py::none(), py::arg("check_collision") = true,
          "Builds the map of `robot` as `sqgrasp reach build` does (same options, same bytes): "
          "options a ReachMapOptions (default: the CLI's), and/or its fields as keyword "
          "arguments: resolution_m=0.08, radius_m=1.0, azimuth_samples=10, "
          "elevation_samples=5, roll_samples=1, num_threads=0 (all cores). check_collision: "
          "each pose needs a solution free of self-collision and the floor (the CLI's default; "
          "False = --no-self-collision). Deterministic whatever the thread count. Runs with the "
          "GIL released and cannot be interrupted: the Reuleaux default takes seconds to "
          "minutes per robot. ValueError for bad options; TypeError for an unknown keyword.")
      .def_static(
          "load",
          [](const std::string& path) {
            py::gil_scoped_release release;
            return std::make_shared<ReachabilityMap>(ReachabilityMap::Load(path));
          },
          py::arg("path"),
          "Reads a map written by save() or `sqgrasp reach build`; ValueError with the "
          "library's message for a missing, foreign, truncated, corrupt or other-version file.")
      .def_static(
          "from_bytes",
          [](const py::bytes& bytes, const std::string& source) {
            std::string data = bytes;
            py::gil_scoped_release release;
            return std::make_shared<ReachabilityMap>(ReachabilityMap::Deserialize(data, source));
          },
          py::arg("data"), py::arg("source") = "<bytes>",
          "A map from to_bytes() output; `source` names it in messages.")
      .def(
          "to_bytes", [](const ReachabilityMap& map) { return py::bytes(map.Serialize()); },
          "The map in sqgrasp's binary format, the bytes save() writes.")
      .def(
          "save",
          [](const ReachabilityMap& map, const std::string& path) {
            py::gil_scoped_release release;
            WriteFileAtomically("ReachabilityMap.save()", path, map.Serialize());
          },
          py::arg("path"),
          "Writes the map to `path` atomically (a temporary file renamed over it), the same "
          "bytes as `sqgrasp reach build -o`. ValueError for a path that cannot be written.")
      .def_property_readonly("robot", &ReachabilityMap::robot, "The name of the map's robot.")
      .def_property_readonly("options", &ReachabilityMap::options,
                             "The ReachMapOptions it was built with (a copy).")
      .def_property_readonly("cells_per_axis", &ReachabilityMap::cells_per_axis, "Voxels per axis.")
      .def_property_readonly("num_voxels", &ReachabilityMap::num_voxels, "cells_per_axis ** 3.")
      .def_property_readonly("num_reachable_poses", &ReachabilityMap::num_reachable_poses,
                             "Stored (reachable) poses over all voxels.")
      .def_property_readonly("dof", &ReachabilityMap::dof, "Joints per stored solution.")
      .def_property_readonly("self_collision_checked", &ReachabilityMap::self_collision_checked,
                             "Whether the build checked self-collision and the floor.")
      .def(
          "reachability",
          [](const ReachabilityMap& map, const py::handle& points) -> py::object {
            DoubleArray keep;
            const py::array probe = py::array::ensure(points);
            if (probe && probe.ndim() == 1) {
              return py::float_(map.Reachability(ToVector3(points, "points")));
            }
            if (!probe) PyErr_Clear();
            const Span<const Eigen::Vector3d> p = PointsView(points, "points", &keep);
            py::array_t<double> out(static_cast<py::ssize_t>(p.size()));
            double* data = out.mutable_data();
            py::gil_scoped_release release;
            for (std::size_t i = 0; i < p.size(); ++i) data[i] = map.Reachability(p[i]);
            return std::move(out);
          },
          py::arg("points"),
          "RI (0-100) of the voxel holding each point: points (N, 3) in B, metres -> (N,) "
          "float64; one (3,) point -> float. 0 outside the map and for non-finite rows of an (N, "
          "3) array; a non-finite single point is a ValueError.")
      .def(
          "query",
          [](const ReachabilityMap& map, const py::handle& poses, int num_threads) {
            return VectorisedPoseQuery<double>(
                poses, "poses", num_threads, [&map](const double* x) {
                  return map.Reachability(Eigen::Vector3d(x[3], x[7], x[11]));
                });
          },
          py::arg("poses"), py::arg("num_threads") = 1,
          "RI of each tool pose as `sqgrasp reach query` reports it (the voxel holding its "
          "position, whatever the orientation): poses (N, 4, 4) -> (N,) float64; one (4, 4) "
          "-> float. A tight C++ loop with the GIL released; every pose is checked to be a "
          "rigid transform (as everywhere else: ValueError naming the first bad index). "
          "num_threads: 1 (default), 0 = all cores (used from 65,536 poses on).")
      .def(
          "pose_reachable",
          [](const ReachabilityMap& map, const py::handle& poses, int num_threads) {
            return VectorisedPoseQuery<bool>(poses, "poses", num_threads, [&map](const double* x) {
              return map.PoseReachable(PoseFromRows(x));
            });
          },
          py::arg("poses"), py::arg("num_threads") = 1,
          "Whether each tool pose, quantised to the map's pose set (the sphere it points at, "
          "the nearest sampled orientation), is a stored reachable pose: poses (N, 4, 4) -> "
          "(N,) bool; one (4, 4) -> bool. Cost O(poses per sphere) each; checked and threaded "
          "as query().")
      .def(
          "nearest_seed",
          [](const ReachabilityMap& map, const py::handle& pose) -> py::object {
            const std::optional<ReachabilityMap::Seed> seed =
                map.NearestSeed(ToIsometry(pose, "pose"));
            if (!seed) return py::none();
            return py::make_tuple(seed->pose, seed->q);
          },
          py::arg("pose"),
          "The stored pose nearest in orientation on the sphere `pose` (4 x 4) points at, as "
          "(pose_index, q (dof,)) - `sqgrasp reach query`'s seed, an IK seed - or None when "
          "that voxel has none.")
      .def(
          "histogram",
          [](const ReachabilityMap& map) {
            const std::vector<std::size_t> h = map.Histogram();
            py::array_t<std::int64_t> out(static_cast<py::ssize_t>(h.size()));
            for (std::size_t i = 0; i < h.size(); ++i) out.mutable_data()[i] = h[i];
            return out;
          },
          "(10,) int64 voxel counts with RI in [0, 10), [10, 20), ..., [90, 100] (RI 0 in the "
          "first bin), as `sqgrasp reach info` lists them.")
      .def(
          "voxel_centers",
          [](const ReachabilityMap& map) {
            const int n = map.cells_per_axis();
            py::array_t<double> out({n, n, n, 3});
            double* data = out.mutable_data();
            for (int i = 0; i < n; ++i) {
              for (int j = 0; j < n; ++j) {
                for (int k = 0; k < n; ++k) {
                  const Eigen::Vector3d c = map.VoxelCenter(i, j, k);
                  double* d = data + 3 * ((static_cast<std::size_t>(i) * n + j) * n + k);
                  d[0] = c.x();
                  d[1] = c.y();
                  d[2] = c.z();
                }
              }
            }
            return out;
          },
          "(n, n, n, 3) voxel centres in B, metres, indexed [i, j, k] along x, y, z "
          "(n = cells_per_axis).")
      .def(
          "ri_grid",
          [](const ReachabilityMap& map) {
            const int n = map.cells_per_axis();
            py::array_t<double> out({n, n, n});
            double* data = out.mutable_data();
            for (int i = 0; i < n; ++i) {
              for (int j = 0; j < n; ++j) {
                for (int k = 0; k < n; ++k) {
                  data[(static_cast<std::size_t>(i) * n + j) * n + k] =
                      map.Reachability(map.VoxelCenter(i, j, k));
                }
              }
            }
            return out;
          },
          "(n, n, n) float64 RI per voxel, indexed [i, j, k] as voxel_centers().")
      .def(
          "reachable_poses",
          [](const ReachabilityMap& map) {
            std::vector<Eigen::Vector3d> centers;
            std::vector<Eigen::Isometry3d> poses;
            std::vector<Eigen::VectorXd> joints;
            map.VisitReachablePoses([&](const Eigen::Vector3d& c, const Eigen::Isometry3d& X,
                                        const Eigen::VectorXd& q) {
              centers.push_back(c);
              poses.push_back(X);
              joints.push_back(q);
            });
            return py::make_tuple(PointsToArray(centers), IsometriesToArray(poses),
                                  SolutionsToArray(joints, map.dof()));
          },
          "Every stored pose, in voxel order: (centers (P, 3), poses (P, 4, 4) tool poses, "
          "joints (P, dof) their stored solutions).")
      .def(py::pickle([](const ReachabilityMap& map) { return py::bytes(map.Serialize()); },
                      [](const py::bytes& bytes) {
                        return std::make_shared<ReachabilityMap>(
                            ReachabilityMap::Deserialize(bytes, "<pickle>"));
                      }))
      .def("__repr__", [](const ReachabilityMap& map) {
        std::ostringstream out;
        out << "ReachabilityMap(robot='" << map.robot()
            << "', resolution_m=" << map.options().resolution_m
            << ", radius_m=" << map.options().radius_m
            << ", cells_per_axis=" << map.cells_per_axis()
            << ", reachable_poses=" << map.num_reachable_poses() << ")";
        return out.str();
      });

  // --- Base placement ----------------------------------------------------
  py::class_<BasePlacementOptions> base_options(
      m, "BasePlacementOptions",
      "Where rank_base_placements() searches: upright bases on the floor z = floor_z_m of the "
      "task frame, on a grid of resolution_m around the tasks, at yaw_samples headings; the "
      "best verify_candidates by the map are checked with IK and collisions; top are "
      "returned. num_threads 0: all cores. The defaults are `sqgrasp reach base`'s.");
  DefOptionsInit<BasePlacementOptions>(base_options, "BasePlacementOptions");
  base_options.def_readwrite("floor_z_m", &BasePlacementOptions::floor_z_m)
      .def_readwrite("resolution_m", &BasePlacementOptions::resolution_m,
                     "Grid step of base positions, metres.")
      .def_readwrite("yaw_samples", &BasePlacementOptions::yaw_samples)
      .def_readwrite("verify_candidates", &BasePlacementOptions::verify_candidates)
      .def_readwrite("top", &BasePlacementOptions::top)
      .def_readwrite("num_threads", &BasePlacementOptions::num_threads)
      .def("validate", &BasePlacementOptions::Validate,
           "Raises ValueError naming the first bad field.")
      .def("__repr__", &BaseOptionsRepr);

  py::class_<BasePlacement>(m, "BasePlacement",
                            "A candidate base pose X_WB (upright on the floor) and how well it "
                            "serves the tasks.")
      .def_property_readonly(
          "pose", [](const BasePlacement& p) { return IsometryToArray(p.X_WB); },
          "4 x 4 base pose X_WB in the task frame W.")
      .def_property_readonly(
          "X_WB", [](const BasePlacement& p) { return IsometryToArray(p.X_WB); },
          "The same as pose.")
      .def_readonly("yaw_rad", &BasePlacement::yaw_rad, "Heading about W's z axis, radians.")
      .def_readonly("map_reachable", &BasePlacement::map_reachable,
                    "Tasks whose quantised tool pose is a stored reachable pose.")
      .def_property_readonly(
          "ik_reachable",
          [](const BasePlacement& p) -> py::object {
            if (p.ik_reachable < 0) return py::none();
            return py::int_(p.ik_reachable);
          },
          "Tasks with a collision-free IK solution from this base, or None when not verified "
          "(outside the best verify_candidates).")
      .def_readonly("mean_ri", &BasePlacement::mean_ri,
                    "Mean RI over the tasks of the voxels holding their tool positions.")
      .def_property_readonly(
          "task_ri",
          [](const BasePlacement& p) {
            return py::array_t<double>(static_cast<py::ssize_t>(p.task_ri.size()),
                                       p.task_ri.data());
          },
          "(M,) float64 RI per task.")
      .def_property_readonly(
          "task_reached",
          [](const BasePlacement& p) -> py::object {
            if (p.ik_reachable < 0) return py::none();
            py::array_t<bool> out(static_cast<py::ssize_t>(p.task_reached.size()));
            for (std::size_t i = 0; i < p.task_reached.size(); ++i) {
              out.mutable_data()[i] = p.task_reached[i];
            }
            return std::move(out);
          },
          "(M,) bool: whether IK reached each task, or None when not verified.")
      .def("__repr__", [](const BasePlacement& p) {
        std::ostringstream out;
        const Eigen::Vector3d t = p.X_WB.translation();
        out << "BasePlacement(position=[" << t.x() << ", " << t.y() << ", " << t.z()
            << "], yaw_rad=" << p.yaw_rad << ", ik_reachable="
            << (p.ik_reachable < 0 ? std::string("None") : std::to_string(p.ik_reachable))
            << ", map_reachable=" << p.map_reachable << ", mean_ri=" << p.mean_ri << ")";
        return out.str();
      });

  m.def(
      "rank_base_placements",
      [](const ReachabilityMap& map, const RobotModel& r, const py::handle& task_poses,
         const py::object& options, const py::kwargs& kwargs) {
        const BasePlacementOptions o =
            MergeOptions<BasePlacementOptions>(options, kwargs, "BasePlacementOptions", "options");
        const std::vector<Eigen::Isometry3d> X_WT = ToIsometries(task_poses, "task_poses");
        py::gil_scoped_release release;
        return RankBasePlacements(map, r, X_WT, o);
      },
      py::arg("map"), py::arg("robot"), py::arg("task_poses"), py::arg("options") = py::none(),
      "Inverse reachability, as `sqgrasp reach base`: ranks upright base poses on the floor "
      "for the tool poses task_poses (M, 4, 4) in a world frame W with z up. options a "
      "BasePlacementOptions and/or its fields as keywords: floor_z_m=0, resolution_m=0.05, "
      "yaw_samples=36, verify_candidates=64, top=10, num_threads=0. Returns up to `top` "
      "BasePlacements, best first (IK count, map count, mean RI). ValueError for bad options, "
      "no tasks or a map built for another robot.");
}

}  // namespace sqgrasp::python
