#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <initializer_list>
#include <iomanip>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {
namespace {

/// The enum value whose ToString() is `value`, else ValueError naming the
/// option and the accepted names (the library's own names, as the CLI's).
template <typename Enum>
Enum ParseEnum(const char* option, std::initializer_list<Enum> values, const std::string& value) {
  std::string accepted;
  for (const Enum item : values) {
    if (value == ToString(item)) return item;
    accepted += std::string(accepted.empty() ? "'" : "', '") + ToString(item);
  }
  throw py::value_error(std::string("FitOptions.") + option + " must be one of " + accepted +
                        "'; got '" + value + "'.");
}

std::string SummaryRepr(const FitSummary& s) {
  std::ostringstream out;
  out << std::setprecision(6) << "FitSummary(termination='" << ToString(s.termination)
      << "', iterations=" << s.iterations << ", rms_radial_m=" << s.rms_radial_m
      << ", num_points=" << s.num_points << ", time_ms=" << s.time_ms << ")";
  return out.str();
}

}  // namespace

void BindFitting(py::module_& m) {
  py::class_<FitOptions> options(
      m, "FitOptions",
      "Every parameter of fit_superquadric() (docs/fitting.md), with the library's "
      "defaults (the CLI's). mode: 'full' or 'shape'; mirror: 'none', 'bbox' or "
      "'estimated'; residual: 'radial' or 'solina'; table: a Plane or None; "
      "sensor_origin: (3,) in the points' frame.");
  DefOptionsInit<FitOptions>(options, "FitOptions");
  options
      .def_property(
          "mode", [](const FitOptions& o) { return ToString(o.mode); },
          [](FitOptions& o, const std::string& name) {
            o.mode = ParseEnum("mode", {FitMode::kFull, FitMode::kShape}, name);
          },
          "'full' (all 11 parameters) or 'shape' (a1..a3, e1, e2 at the initial pose).")
      .def_property(
          "mirror", [](const FitOptions& o) { return ToString(o.mirror); },
          [](FitOptions& o, const std::string& name) {
            o.mirror = ParseEnum(
                "mirror", {MirrorMode::kNone, MirrorMode::kBoundingBox, MirrorMode::kEstimated},
                name);
          },
          "How the occluded back is filled: 'none', 'bbox' (through the box centre) or "
          "'estimated' (through an estimated true centre, then refined).")
      .def_property(
          "residual", [](const FitOptions& o) { return ToString(o.residual); },
          [](FitOptions& o, const std::string& name) {
            o.residual =
                ParseEnum("residual", {ResidualKind::kRadial, ResidualKind::kSolina}, name);
          },
          "'radial' (signed radial distance, metres) or 'solina' (Solina & Bajcsy 1990).")
      .def_property(
          "table",
          [](const FitOptions& o) -> py::object {
            if (!o.table) return py::none();
            return py::cast(*o.table);
          },
          [](FitOptions& o, const py::object& plane) {
            if (plane.is_none()) {
              o.table.reset();
            } else if (py::isinstance<Plane>(plane)) {
              o.table = plane.cast<Plane>();
            } else {
              throw py::type_error("FitOptions.table must be a Plane or None.");
            }
          },
          "The support plane (a Plane, normal up towards the camera) in the points' frame, "
          "or None.")
      .def_property(
          "sensor_origin", [](const FitOptions& o) { return Eigen::Vector3d(o.sensor_origin); },
          [](FitOptions& o, const py::handle& v) {
            o.sensor_origin = ToVector3(v, "FitOptions.sensor_origin");
          },
          "The camera centre in the points' frame, (3,), metres.")
      .def_readwrite("min_exponent", &FitOptions::min_exponent,
                     "Smallest exponent the solver allows (>= 0.1).")
      .def_readwrite("max_exponent", &FitOptions::max_exponent,
                     "Largest exponent the solver allows (<= 2).")
      .def_readwrite("min_semi_axis_m", &FitOptions::min_semi_axis_m,
                     "Smallest semi-axis the solver allows, metres (>= 1e-4).")
      .def_readwrite("max_semi_axis_m", &FitOptions::max_semi_axis_m,
                     "Largest semi-axis the solver allows, metres (<= 10).")
      .def_readwrite("loss_scale_m", &FitOptions::loss_scale_m,
                     "Scale of the Cauchy loss, metres; 0 disables it.")
      .def_readwrite(
          "axis_restarts", &FitOptions::axis_restarts,
          "Restart over the three assignments of the box axes to z, each also turned 45 degrees.")
      .def_readwrite(
          "subsample_size", &FitOptions::subsample_size,
          "Points in the screening subsample; 0 (or >= the cloud) fits all points throughout.")
      .def_readwrite("screening_iterations", &FitOptions::screening_iterations,
                     "Iterations of every start on the subsample.")
      .def_readwrite("num_finalists", &FitOptions::num_finalists,
                     "Starts (best by score) that run on to max_iterations.")
      .def_readwrite("max_iterations", &FitOptions::max_iterations,
                     "Iteration limit of the finalists.")
      .def_readwrite("max_refine_iterations", &FitOptions::max_refine_iterations,
                     "Iteration limit of the winner's refinement on all points.")
      .def_readwrite("function_tolerance", &FitOptions::function_tolerance,
                     "Stop when the relative cost decrease falls below this (> 0).")
      .def_readwrite("outlier_voxel_m", &FitOptions::outlier_voxel_m,
                     "Voxel side of the density filter against isolated outliers, metres.")
      .def_readwrite("outlier_min_neighbors", &FitOptions::outlier_min_neighbors,
                     "Points a point's voxel and its 26 neighbours must hold besides it; 0 "
                     "disables the filter.")
      .def_readwrite("below_table_margin_m", &FitOptions::below_table_margin_m,
                     "With a table: points further below it than this are dropped, metres.")
      .def_readwrite("table_contact_margin_m", &FitOptions::table_contact_margin_m,
                     "With a table: held in contact when the lowest point is this close, metres.")
      .def_readwrite("seed", &FitOptions::seed, "Seed of the subsampling.")
      .def("validate", &FitOptions::Validate, "Raises ValueError naming the first bad field.")
      .def("__repr__", [](const FitOptions& o) {
        return std::string("FitOptions(mode='") + ToString(o.mode) + "', mirror='" +
               ToString(o.mirror) + "', residual='" + ToString(o.residual) +
               "', table=" + (o.table ? "Plane" : "None") + ", ...)";
      });

  py::class_<FitSummary>(m, "FitSummary", "How a fit went (Ceres Solver::Summary style).")
      .def_property_readonly(
          "termination", [](const FitSummary& s) { return ToString(s.termination); },
          "'converged', 'max_iterations' (still usable) or 'failed' (no usable model).")
      .def_readonly("message", &FitSummary::message, "Why it stopped (or failed), in words.")
      .def_readonly("iterations", &FitSummary::iterations, "Solver iterations, all stages.")
      .def_readonly("final_cost", &FitSummary::final_cost,
                    "Final robust cost per point (metres^2 for the radial residual).")
      .def_readonly("rms_radial_m", &FitSummary::rms_radial_m,
                    "RMS radial distance of the kept points to the fitted surface, metres.")
      .def_readonly("time_ms", &FitSummary::time_ms, "Wall time of the fit, milliseconds.")
      .def_readonly("num_points", &FitSummary::num_points,
                    "Points fitted (after the density and table filters).")
      .def_readonly("num_outliers_removed", &FitSummary::num_outliers_removed,
                    "Finite points the density and below-table filters dropped.")
      .def("__repr__", &SummaryRepr);

  py::class_<FitResult>(m, "FitResult",
                        "fit_superquadric()'s result: the superquadric (in the points' frame) "
                        "and the summary; the model is usable when ok.")
      .def_readonly("superquadric", &FitResult::superquadric,
                    "The fitted Superquadric, in the points' frame.")
      .def_readonly("summary", &FitResult::summary, "The FitSummary.")
      .def_property_readonly(
          "ok", [](const FitResult& r) { return r.summary.termination != FitTermination::kFailed; },
          "False when the fit failed (summary.message says why); then superquadric is only "
          "the initial guess.")
      .def("__repr__", [](const FitResult& r) {
        return "FitResult(ok=" +
               std::string(r.summary.termination != FitTermination::kFailed ? "True" : "False") +
               ", " + SummaryRepr(r.summary) + ")";
      });

  m.def(
      "_fit_superquadric",
      [](const py::handle& points, const FitOptions& options) {
        DoubleArray keep;
        const Span<const Eigen::Vector3d> view = PointsView(points, "points", &keep);
        const std::vector<Eigen::Vector3d> copy(view.begin(), view.end());
        py::gil_scoped_release release;
        return FitSuperquadric(copy, options);
      },
      py::arg("points"), py::arg("options"));
}

}  // namespace sqgrasp::python
