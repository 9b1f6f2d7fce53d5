#pragma once

// The Python module's translation units (docs/python.md): one Bind function
// per library module, called in layer order by module.cc, and the numpy
// conversions they share (numpy_convert.cc).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "sqgrasp/common/span.h"
#include "sqgrasp/perception/point_cloud.h"

namespace sqgrasp::python {

namespace py = pybind11;

/// A C-contiguous float64 array, the layout the zero-copy paths need.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

void BindGeometry(py::module_& m);
void BindPerception(py::module_& m);
void BindFitting(py::module_& m);
void BindGrasp(py::module_& m);
void BindRobot(py::module_& m);
void BindPipeline(py::module_& m);
/// Only when the simulator is built (SQGRASP_PYTHON_HAS_SIM).
void BindSim(py::module_& m);

/// An array's shape as Python prints it: "(3,)", "(10, 2)".
std::string ShapeText(const py::array& array);

/// Raises ValueError "`what` must be ...; got shape (...)." unless `array`
/// is two-dimensional with `columns` columns.
void RequireColumns(const py::array& array, py::ssize_t columns, const char* what);

/// The rows of an (N, 3) float64 array as N points, without copying when the
/// array is C-contiguous float64 (any other dtype or layout is converted
/// once into `*keep_alive`, which must outlive the span).
/// @throws py::value_error naming `what` for another shape.
Span<const Eigen::Vector3d> PointsView(const py::handle& array, const char* what,
                                       DoubleArray* keep_alive);

/// Copies points into a new (N, 3) float64 array.
py::array_t<double> PointsToArray(const std::vector<Eigen::Vector3d>& points);
py::array_t<double> PointsToArray(const Eigen::Vector3d* points, std::size_t count);

/// A 4 × 4 homogeneous matrix as a rigid transform.
/// @throws py::value_error naming `what` unless it is 4 × 4, finite, with a
/// rotation block orthonormal to 1e-6 and a last row (0, 0, 0, 1).
Eigen::Isometry3d ToIsometry(const py::handle& matrix, const char* what);
/// A rigid transform as a new 4 × 4 float64 array.
py::array_t<double> IsometryToArray(const Eigen::Isometry3d& X);
/// Rigid transforms as a new (M, 4, 4) float64 array.
py::array_t<double> IsometriesToArray(const std::vector<Eigen::Isometry3d>& X);
/// An (M, 4, 4) float64 array as M rigid transforms (each checked as
/// ToIsometry() does; the message names the index).
std::vector<Eigen::Isometry3d> ToIsometries(const py::handle& matrices, const char* what);

/// A 3-vector from any sequence or array of three finite numbers.
/// @throws py::value_error naming `what` otherwise.
Eigen::Vector3d ToVector3(const py::handle& value, const char* what);

/// Sets every keyword argument as an attribute of `self`, an options object.
/// @throws py::type_error naming `type`, the key and the known options for a
/// key `self` does not have (a typo must not pass silently).
void SetOptions(py::object self, const py::kwargs& kwargs, const char* type);

/// Binds `py::init(**kwargs)` for an options struct: the C++ defaults, then
/// SetOptions(). The C++ Validate() runs where the options are used.
template <typename Options, typename Class>
void DefOptionsInit(Class& cls, const char* type) {
  cls.def(py::init([type](const py::kwargs& kwargs) {
            py::object self = py::cast(Options());
            SetOptions(self, kwargs, type);
            return self.cast<Options>();
          }),
          "The C++ defaults, with any option given as a keyword argument.");
}

/// What the pipeline entry points accept as a cloud: a PointCloud, or an
/// (N, 3) array (read without copying when C-contiguous float64), or an
/// organised (H, W, 3) array (non-finite rows are pixels without a return).
/// `sensor_origin` (None: the cloud's own, else zero) overrides the origin.
struct CloudInput {
  CloudView view;
  std::shared_ptr<const PointCloud> owned;  ///< when converted (or the PointCloud passed)
  DoubleArray keep_alive;                   ///< the caller's buffer, for the zero-copy path
  py::object keep_cloud;                    ///< the caller's PointCloud, when one was passed
};
CloudInput ToCloudInput(const py::handle& cloud, const py::handle& sensor_origin, const char* what);

}  // namespace sqgrasp::python
