// The simulator (sim/): object sets, the clutter-removal options, a session
// stepping one round at a time, the built-in planners and RESULTS.json.
// sqgrasp/sim.py builds the environment ClutterRemoval on these.

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/python/bindings.h"
#include "sqgrasp/robot/reach_map.h"
#include "sqgrasp/sim/arm.h"
#include "sqgrasp/sim/clutter_removal.h"
#include "sqgrasp/sim/clutter_session.h"
#include "sqgrasp/sim/depth_renderer.h"
#include "sqgrasp/sim/object_set.h"
#include "sqgrasp/sim/physics.h"
#include "sqgrasp/sim/results.h"

namespace sqgrasp::python {
namespace {

using sim::ClutterOptions;
using sim::ClutterSession;
using sim::DepthView;

// An object set and what RESULTS.json records of it.
struct SimObjectSet {
  std::shared_ptr<const std::vector<sim::ObjectType>> types;
  sim::ObjectSetInfo info;
};

// A view handed to Python: the depth image, and its cloud made when first asked for.
struct Observation {
  std::shared_ptr<const DepthView> view;
  mutable std::shared_ptr<PointCloud> cloud;
  mutable std::mutex cloud_mutex;

  std::shared_ptr<PointCloud> Cloud() const {
    std::lock_guard<std::mutex> lock(cloud_mutex);
    if (!cloud) cloud = std::make_shared<PointCloud>(sim::ViewCloud(*view));
    return cloud;
  }
};

// A planner callable from Python and usable by the C++ loop.
struct Planner {
  std::string name;
  sim::SimPlanner plan;
  bool python = false;  // calls back into Python (takes the GIL)
};

// A session with the object set it reads kept alive, one call at a time.
struct Session {
  std::shared_ptr<const std::vector<sim::ObjectType>> types;
  std::unique_ptr<ClutterSession> session;
  std::mutex mutex;
};

sim::Scenario ParseScenario(const std::string& name) {
  if (name == "packed") return sim::Scenario::kPacked;
  if (name == "pile") return sim::Scenario::kPile;
  throw py::value_error("scenario '" + name + "' is unknown, use packed or pile.");
}

const char* ScenarioName(sim::Scenario scenario) {
  return scenario == sim::Scenario::kPacked ? "packed" : "pile";
}

// The set the CLI loads for --objects and --max-object-width.
SimObjectSet LoadSimObjects(const std::string& objects, const std::string& scenario_name,
                            double max_object_width_m) {
  const sim::Scenario scenario = ParseScenario(scenario_name);
  if (!(max_object_width_m >= 0.0) || !std::isfinite(max_object_width_m)) {
    throw py::value_error("max_object_width_m " + std::to_string(max_object_width_m) +
                          " is not a width; give metres > 0 (e.g. 0.08, the hand's opening) or "
                          "0 to keep every object.");
  }
  SimObjectSet set;
  std::vector<sim::ObjectType> types;
  {
    py::gil_scoped_release release;
    types = objects == "primitives" ? sim::PrimitiveObjectSet() : sim::LoadObjectSet(objects);
    if (max_object_width_m > 0.0) {
      types = sim::ObjectsThatFit(types, scenario, max_object_width_m, &set.info.excluded);
    }
  }
  if (types.empty()) {
    throw py::value_error("max_object_width_m " + std::to_string(max_object_width_m) +
                          " leaves no object of '" + objects + "'; raise it or pass 0.");
  }
  set.info.dir = objects;
  set.info.max_object_width_m = max_object_width_m;
  for (const sim::ObjectType& type : types) set.info.types.push_back(type.name);
  set.types = std::make_shared<const std::vector<sim::ObjectType>>(std::move(types));
  return set;
}

py::dict ProposalDict(const sim::GraspProposal& proposal) {
  py::dict grasp;
  grasp["X_WG"] = IsometryToArray(proposal.X_WG);
  grasp["width_m"] = proposal.width_m;
  grasp["score"] = proposal.score;
  return grasp;
}

// Grasps from Python: items (X_WG, width_m or None, score), as sim.py's
// adapter returns them; no width: the hand opens fully.
std::vector<sim::GraspProposal> ToProposals(const py::handle& items, double max_opening_m) {
  std::vector<sim::GraspProposal> proposals;
  std::size_t index = 0;
  for (const py::handle item : items) {
    const py::tuple fields = py::reinterpret_borrow<py::tuple>(item);
    const std::string what = "grasp " + std::to_string(index++) + " (X_WG)";
    sim::GraspProposal proposal;
    proposal.X_WG = ToIsometry(fields[0], what.c_str());
    if (fields[1].is_none()) {
      proposal.width_m = max_opening_m;
    } else {
      proposal.width_m = fields[1].cast<double>();
      proposal.pre_shape = true;
    }
    proposal.score = fields[2].cast<double>();
    proposals.push_back(proposal);
  }
  return proposals;
}

// A Python planner as a SimPlanner: `adapter(observation)` (sim.py) returns
// the grasps as ToProposals() reads them. Called without the GIL; the
// function is released with the Planner, from Python (with the GIL).
Planner PythonPlanner(py::function adapter, double max_opening_m) {
  auto shared = std::make_shared<py::function>(std::move(adapter));
  Planner planner;
  planner.name = "python";
  planner.python = true;
  planner.plan = [shared, max_opening_m](const sim::PlannerInput& input) {
    py::gil_scoped_acquire acquire;
    auto observation = std::make_shared<Observation>();
    observation->view = std::make_shared<const DepthView>(*input.view);
    const py::object grasps = (*shared)(observation);
    return ToProposals(grasps, max_opening_m);
  };
  return planner;
}

// With physics that carry an arm, "sqgrasp" is the arm-aware planner
// (sqgrasp-sim --robot) unless robot_filter is false (--no-robot-filter).
Planner BuiltinPlanner(const std::string& name, const std::optional<sim::PhysicsOptions>& physics,
                       bool robot_filter, const std::optional<ReachabilityMap>& reach) {
  const std::shared_ptr<const sim::SimArm> arm = physics ? physics->arm : nullptr;
  if (reach && !(name == "sqgrasp" && arm && robot_filter)) {
    throw py::value_error(
        "reach adds a map's index to the arm-aware sqgrasp planner: pass physics with an arm "
        "(PhysicsOptions.set_arm) and robot_filter=True.");
  }
  if (name == "sqgrasp" && arm && robot_filter) {
    std::shared_ptr<const ReachabilityMap> map;
    if (reach) map = std::make_shared<const ReachabilityMap>(*reach);
    try {
      return {reach ? "sqgrasp+ik-filter+reach" : "sqgrasp+ik-filter",
              sim::SqgraspPlanner(arm, map), false};
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
  }
  if (name == "sqgrasp") return {name, sim::SqgraspPlanner(), false};
  if (name == "baseline") return {name, sim::BaselinePlanner(), false};
  throw py::value_error("planner '" + name +
                        "' is unknown, use sqgrasp or baseline (or a Python callable).");
}

// Runs a session member without the GIL, one call at a time; a call out of
// turn (no round running) is a ValueError.
template <typename F>
auto Locked(Session& s, F&& f) {
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(s.mutex);
  try {
    return f(*s.session);
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::out_of_range&) {
    throw;
  } catch (const std::logic_error& e) {
    throw py::value_error(e.what());
  }
}

py::dict RoundDict(const sim::RoundRecord& round) {
  py::dict d;
  d["seed"] = round.seed;
  d["objects"] = round.objects;
  d["scales"] = round.scales;
  d["removed"] = round.removed;
  d["end"] = round.end_reason;
  d["attempts"] = round.attempts.size();
  return d;
}

py::object AttemptDict(const std::optional<sim::AttemptRecord>& attempt) {
  if (!attempt) return py::none();
  py::dict d;
  d["result"] = sim::GraspResultName(attempt->outcome.result);
  d["object"] = attempt->target;
  d["touched"] = attempt->outcome.object >= 0;
  d["opening_m"] = attempt->outcome.opening_m;
  d["approach_shortfall_m"] = attempt->outcome.approach_shortfall_m;
  d["grasp"] = ProposalDict(attempt->grasp);
  return std::move(d);
}

template <typename T>
py::array ReadOnlyImage(const T* data, int height, int width, py::handle owner) {
  py::array_t<T> image({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width)}, data,
                       owner);
  py::detail::array_proxy(image.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return std::move(image);
}

void BindOptions(py::module_& m) {
  py::class_<sim::PhysicsOptions> physics(
      m, "PhysicsOptions",
      "MuJoCo settings and the Franka hand's dimensions (docs/sim.md, \"Physics\"); keyword "
      "arguments set fields, the rest keep the C++ defaults.");
  DefOptionsInit<sim::PhysicsOptions>(physics, "PhysicsOptions");
  physics.def_readwrite("timestep_s", &sim::PhysicsOptions::timestep_s)
      .def_readwrite("solver_iterations", &sim::PhysicsOptions::solver_iterations)
      .def_readwrite("sliding_friction", &sim::PhysicsOptions::sliding_friction,
                     "Sliding friction coefficient of every contact (the CLI's --friction).")
      .def_readwrite("torsional_friction", &sim::PhysicsOptions::torsional_friction, "m.")
      .def_readwrite("rolling_friction", &sim::PhysicsOptions::rolling_friction, "m.")
      .def_readwrite("finger_force_n", &sim::PhysicsOptions::finger_force_n,
                     "Force limit per finger, N (the CLI's --finger-force).")
      .def_readwrite("max_opening_m", &sim::PhysicsOptions::max_opening_m)
      .def_readwrite("finger_depth_m", &sim::PhysicsOptions::finger_depth_m)
      .def_readwrite("finger_width_m", &sim::PhysicsOptions::finger_width_m)
      .def_readwrite("finger_thickness_m", &sim::PhysicsOptions::finger_thickness_m)
      .def_readwrite("tcp_from_fingertip_m", &sim::PhysicsOptions::tcp_from_fingertip_m)
      .def_readwrite("palm_size_m", &sim::PhysicsOptions::palm_size_m)
      .def_readwrite("hand_speed_m_s", &sim::PhysicsOptions::hand_speed_m_s)
      .def_readwrite("stop_approach_at_contact", &sim::PhysicsOptions::stop_approach_at_contact,
                     "VGN's rule (default True); False pushes on until blocked (the CLI's "
                     "--push-through).")
      .def(
          "set_arm",
          [](sim::PhysicsOptions& self, const std::optional<std::string>& robot,
             const py::handle& robot_base) {
            if (!robot) {
              if (!robot_base.is_none()) throw py::value_error("robot_base needs robot");
              self.arm = nullptr;
              return;
            }
            std::optional<Eigen::Isometry3d> X_WB;
            if (!robot_base.is_none()) X_WB = ToIsometry(robot_base, "robot_base");
            try {
              self.arm = sim::SimArm::Load(*robot, X_WB, sim::HandBoxesOf(self));
            } catch (const std::invalid_argument& e) {
              throw py::value_error(e.what());
            }
          },
          py::arg("robot"), py::arg("robot_base") = py::none(),
          "Carry the hand on an arm (sqgrasp-sim --robot): a bundled name (ur5, ur5e, panda) or "
          "a robot YAML, robot_base its (4, 4) pose in W (default: 0.5 m from the workspace "
          "centre along -x, on the table); None: the free hand. Raises ValueError for an "
          "unknown robot or a base below the table.")
      .def_property_readonly(
          "arm",
          [](const sim::PhysicsOptions& self) -> py::object {
            if (!self.arm) return py::none();
            py::dict d;
            d["robot"] = self.arm->spec();
            d["X_WB"] = IsometryToArray(self.arm->X_WB());
            d["home_rad"] = Eigen::VectorXd(self.arm->home());
            return std::move(d);
          },
          "None (the free hand) or {'robot', 'X_WB' (4, 4), 'home_rad'} of the arm carrying it.")
      .def("validate", &sim::PhysicsOptions::Validate,
           "Raises ValueError naming the first bad field.");

  py::class_<sim::CameraModel> camera(
      m, "CameraModel",
      "The simulated depth camera: intrinsics (PinholeCamera, GIGA's 640 x 480, fx = fy = 540 by "
      "default) and the depth range [min_depth_m, max_depth_m] it returns.");
  DefOptionsInit<sim::CameraModel>(camera, "CameraModel");
  camera.def_readwrite("intrinsics", &sim::CameraModel::intrinsics)
      .def_readwrite("min_depth_m", &sim::CameraModel::min_depth_m)
      .def_readwrite("max_depth_m", &sim::CameraModel::max_depth_m)
      .def("validate", &sim::CameraModel::Validate,
           "Raises ValueError naming the first bad field.");

  py::class_<sim::DepthNoise> noise(
      m, "DepthNoise",
      "Depth sensor noise: Gaussian along the ray with sigma = sigma_at_1m_m * z^2, dropout at "
      "depth edges (edge_jump_m, edge_dropout) and grazing angles (grazing_angle_rad). "
      "DepthNoise.none() is exact depth.");
  DefOptionsInit<sim::DepthNoise>(noise, "DepthNoise");
  noise.def_readwrite("sigma_at_1m_m", &sim::DepthNoise::sigma_at_1m_m)
      .def_readwrite("edge_jump_m", &sim::DepthNoise::edge_jump_m)
      .def_readwrite("edge_dropout", &sim::DepthNoise::edge_dropout)
      .def_readwrite("grazing_angle_rad", &sim::DepthNoise::grazing_angle_rad)
      .def_static("none", &sim::DepthNoise::None, "No noise and no dropout.")
      .def("validate", &sim::DepthNoise::Validate, "Raises ValueError naming the first bad field.");

  py::class_<ClutterOptions> clutter(
      m, "ClutterOptions",
      "The clutter-removal protocol (VGN/GIGA, docs/sim.md) with sqgrasp-sim's defaults: "
      "scenario ('packed' or 'pile'), rounds, objects_per_round, seed, the round limits, "
      "physics (PhysicsOptions), camera (CameraModel), noise (DepthNoise), the camera's "
      "distance and elevation, and views_dir (keep every view as PCD; '' keeps none).");
  DefOptionsInit<ClutterOptions>(clutter, "ClutterOptions");
  clutter
      .def_property(
          "scenario", [](const ClutterOptions& o) { return std::string(ScenarioName(o.scenario)); },
          [](ClutterOptions& o, const std::string& name) { o.scenario = ParseScenario(name); },
          "'packed' or 'pile'.")
      .def_readwrite("rounds", &ClutterOptions::rounds)
      .def_readwrite("objects_per_round", &ClutterOptions::objects_per_round)
      .def_readwrite("seed", &ClutterOptions::seed,
                     "The run seed: round r is seeded round_seed(seed, r).")
      .def_readwrite("max_attempts_per_round", &ClutterOptions::max_attempts_per_round)
      .def_readwrite("max_consecutive_failures", &ClutterOptions::max_consecutive_failures)
      .def_readwrite("physics", &ClutterOptions::physics)
      .def_readwrite("camera", &ClutterOptions::camera)
      .def_readwrite("noise", &ClutterOptions::noise)
      .def_readwrite("camera_distance_m", &ClutterOptions::camera_distance_m)
      .def_readwrite("camera_elevation_rad", &ClutterOptions::camera_elevation_rad)
      .def_readwrite("views_dir", &ClutterOptions::views_dir)
      .def("validate", &ClutterOptions::Validate, "Raises ValueError naming the first bad field.");
}

}  // namespace

void BindSim(py::module_& m) {
  BindOptions(m);

  m.def("round_seed", &sim::RoundSeed, py::arg("run_seed"), py::arg("round_index"),
        "The seed of round `round_index` of a run seeded `run_seed` (RESULTS.json's per-round "
        "`seed`): MixSeed(run_seed * 1000003 + round_index), as sqgrasp-sim --seed.");

  py::class_<SimObjectSet>(m, "SimObjectSet",
                           "A simulator object set (load_sim_objects()): the object types and "
                           "what RESULTS.json records of the set.")
      .def_property_readonly(
          "names", [](const SimObjectSet& s) { return s.info.types; },
          "The types kept, in the set's order.")
      .def_property_readonly(
          "dir", [](const SimObjectSet& s) { return s.info.dir; },
          "Where the set came from: a directory, or 'primitives'.")
      .def_property_readonly(
          "excluded", [](const SimObjectSet& s) { return s.info.excluded; },
          "The types max_object_width_m left out.")
      .def_property_readonly("max_object_width_m",
                             [](const SimObjectSet& s) { return s.info.max_object_width_m; })
      .def("__len__", [](const SimObjectSet& s) { return s.types->size(); })
      .def("__repr__", [](const SimObjectSet& s) {
        return "SimObjectSet('" + s.info.dir + "', " + std::to_string(s.types->size()) + " types)";
      });

  m.def("load_sim_objects", &LoadSimObjects, py::arg("objects"), py::arg("scenario") = "packed",
        py::arg("max_object_width_m") = 0.0,
        "The object set as sqgrasp-sim --objects loads it: a directory of YCB-style folders "
        "(textured.obj, textured_vhacd.stl, object.urdf) or 'primitives'; max_object_width_m > "
        "0 leaves out the types whose upright footprint at the scenario's largest scale is "
        "wider (--max-object-width). Raises ValueError naming the folder and file for a bad "
        "set.");

  py::class_<Observation, std::shared_ptr<Observation>>(
      m, "Observation",
      "One depth view of the scene (a new one per attempt):\n"
      "  depth        (H, W) float32 read-only, metres along the optical axis, 0 = no return\n"
      "  cloud        PointCloud: the returns, organised (pixel v * W + u), camera frame C\n"
      "               (x right, y down, z forward), sensor at the origin (made when first read)\n"
      "  intrinsics   PinholeCamera;  K: its 3 x 3 matrix\n"
      "  camera_pose  (4, 4) X_WC, the camera in the simulator's world frame W (table top z = 0)\n"
      "  labels       (H, W) int32 ground truth for training/evaluation only: the index of the\n"
      "               object hit among those rendered, -1 table, -2 no return")
      .def_property_readonly(
          "depth",
          [](py::object self) {
            const Observation& o = self.cast<const Observation&>();
            return ReadOnlyImage(o.view->depth_m.data(), o.view->camera.intrinsics.height,
                                 o.view->camera.intrinsics.width, self);
          },
          "(H, W) float32 read-only, metres (z in the camera frame); 0 where nothing returned.")
      .def_property_readonly(
          "labels",
          [](py::object self) {
            const Observation& o = self.cast<const Observation&>();
            return ReadOnlyImage(o.view->labels.data(), o.view->camera.intrinsics.height,
                                 o.view->camera.intrinsics.width, self);
          },
          "(H, W) int32 ground truth (not for planners under test): index of the object hit "
          "among those rendered, -1 table, -2 no return.")
      .def_property_readonly(
          "cloud",
          [](const Observation& o) {
            py::gil_scoped_release release;
            return o.Cloud();
          },
          "The view as the pipeline's input: an organised PointCloud in the camera frame.")
      .def_property_readonly(
          "intrinsics", [](const Observation& o) { return o.view->camera.intrinsics; },
          "PinholeCamera of the view.")
      .def_property_readonly(
          "K",
          [](const Observation& o) {
            const PinholeCamera& c = o.view->camera.intrinsics;
            Eigen::Matrix3d K;
            K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
            return K;
          },
          "The 3 x 3 intrinsic matrix.")
      .def_property_readonly(
          "camera_pose", [](const Observation& o) { return IsometryToArray(o.view->X_WC); },
          "(4, 4) X_WC: the camera frame in the world frame W.")
      .def_property_readonly("min_depth_m",
                             [](const Observation& o) { return o.view->camera.min_depth_m; })
      .def_property_readonly("max_depth_m",
                             [](const Observation& o) { return o.view->camera.max_depth_m; })
      .def("__repr__", [](const Observation& o) {
        return "Observation(" + std::to_string(o.view->camera.intrinsics.width) + " x " +
               std::to_string(o.view->camera.intrinsics.height) + " depth)";
      });

  py::class_<Planner>(m, "SimPlanner",
                      "A planner the simulator runs in process: builtin_planner('sqgrasp' or "
                      "'baseline'). Call it on an Observation for its grasps, best first.")
      .def_readonly("name", &Planner::name)
      .def(
          "__call__",
          [](const Planner& p, const Observation& observation) {
            std::vector<sim::GraspProposal> proposals;
            {
              std::optional<py::gil_scoped_release> release;
              if (!p.python) release.emplace();
              proposals = p.plan({observation.view.get(), ""});
            }
            py::list grasps;
            for (const sim::GraspProposal& proposal : proposals) {
              grasps.append(ProposalDict(proposal));
            }
            return grasps;
          },
          py::arg("observation"),
          "The grasps on the view, best first: dicts with X_WG ((4, 4) in the world frame), "
          "width_m and score.")
      .def("__repr__", [](const Planner& p) { return "SimPlanner('" + p.name + "')"; });

  m.def("builtin_planner", &BuiltinPlanner, py::arg("name"), py::arg("physics") = py::none(),
        py::arg("robot_filter") = true, py::arg("reach") = py::none(),
        "sqgrasp-sim's planner of that name: 'sqgrasp' (the library's Planner with the Franka "
        "hand and default options) or 'baseline' (largest cluster, straight down). With "
        "`physics` carrying an arm (PhysicsOptions.set_arm), 'sqgrasp' keeps the grasps the arm "
        "can execute (sqgrasp-sim --robot; robot_filter=False: the robot-agnostic ranking) and "
        "`reach` (a ReachabilityMap of the same arm) adds its index to the score.");
  m.def("_python_planner", &PythonPlanner, py::arg("adapter"), py::arg("max_opening_m"),
        "A SimPlanner calling adapter(observation) -> [(X_WG, width_m or None, score), ...] "
        "(sim.py's wrapper of a user's planner).");

  py::class_<Session>(m, "_ClutterSession",
                      "One clutter-removal round at a time (sim::ClutterSession); "
                      "sqgrasp.sim.ClutterRemoval is the public face.")
      .def(py::init([](const SimObjectSet& objects, const ClutterOptions& options) {
             auto s = std::make_unique<Session>();
             s->types = objects.types;
             s->session = std::make_unique<ClutterSession>(*s->types, options);
             return s;
           }),
           py::arg("objects"), py::arg("options"))
      .def(
          "start",
          [](Session& s, int round_index) {
            Locked(s, [&](ClutterSession& c) {
              c.Start(round_index);
              return 0;
            });
          },
          py::arg("round_index"), "Starts that round of the run (its world generated).")
      .def(
          "observe",
          [](Session& s) {
            auto observation = std::make_shared<Observation>();
            observation->view = Locked(s, [](ClutterSession& c) {
              return std::make_shared<const DepthView>(c.Observe());
            });
            return observation;
          },
          "The current view (rendered on first call after an attempt).")
      .def(
          "execute",
          [](Session& s, const py::handle& X_WG, const py::handle& width_m, double score,
             double planning_ms) {
            sim::GraspProposal proposal;
            proposal.X_WG = ToIsometry(X_WG, "X_WG");
            proposal.score = score;
            proposal.width_m = s.session->options().physics.max_opening_m;
            if (!width_m.is_none()) {
              proposal.width_m = width_m.cast<double>();
              proposal.pre_shape = true;
            }
            const std::optional<sim::AttemptRecord> attempt =
                Locked(s, [&](ClutterSession& c) { return c.Execute(proposal, planning_ms); });
            return AttemptDict(attempt);
          },
          py::arg("X_WG"), py::arg("width_m") = py::none(), py::arg("score") = 0.0,
          py::arg("planning_ms") = 0.0,
          "Executes a grasp; its attempt as a dict, or None when MuJoCo diverged.")
      .def(
          "no_grasp",
          [](Session& s, double planning_ms) {
            Locked(s, [&](ClutterSession& c) {
              c.NoGrasp(planning_ms);
              return 0;
            });
          },
          py::arg("planning_ms") = 0.0, "Ends the round as no_grasp.")
      // Read under the session's lock, like every step: another thread may be
      // inside Start() or Execute() (which run without the GIL).
      .def_property_readonly(
          "started",
          [](Session& s) { return Locked(s, [](ClutterSession& c) { return c.started(); }); })
      .def_property_readonly(
          "done", [](Session& s) { return Locked(s, [](ClutterSession& c) { return c.done(); }); })
      .def_property_readonly(
          "round_index",
          [](Session& s) { return Locked(s, [](ClutterSession& c) { return c.round_index(); }); })
      .def_property_readonly(
          "view_index",
          [](Session& s) { return Locked(s, [](ClutterSession& c) { return c.view_index(); }); })
      .def_property_readonly("record",
                             [](Session& s) {
                               const sim::RoundRecord record =
                                   Locked(s, [](ClutterSession& c) { return c.record(); });
                               return RoundDict(record);
                             })
      .def_property_readonly(
          "remaining_objects",
          [](Session& s) {
            return Locked(s, [](ClutterSession& c) {
              std::vector<std::string> names;
              if (!c.started()) return names;
              const sim::SimWorld& world = c.world();
              for (const int i : world.RemainingObjects()) names.push_back(world.object(i).name);
              return names;
            });
          },
          "The names of the objects still on the table.");

  m.def(
      "_run_clutter_removal",
      [](const SimObjectSet& objects, const Planner& planner, const ClutterOptions& options,
         const std::string& planner_name, const py::object& progress) {
        std::function<void(int, int)> report = [&progress](int done, int total) {
          py::gil_scoped_acquire acquire;
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          if (!progress.is_none()) progress(done, total);
        };
        py::gil_scoped_release release;
        const Stopwatch stopwatch;
        const std::vector<sim::RoundRecord> rounds =
            sim::RunClutterRemoval(*objects.types, planner.plan, options, report);
        const double wall_s = stopwatch.ElapsedSeconds();
        return sim::ResultsJson(rounds, options, planner_name, objects.info, wall_s);
      },
      py::arg("objects"), py::arg("planner"), py::arg("options"), py::arg("planner_name"),
      py::arg("progress") = py::none(),
      "sim::RunClutterRemoval with the planner, then sim::ResultsJson (wall time measured as "
      "sqgrasp-sim measures it): the RESULTS.json text.");
  m.attr("PRE_SHAPE_MARGIN_M") = sim::SimWorld::kPreShapeMargin_m;
}

}  // namespace sqgrasp::python
