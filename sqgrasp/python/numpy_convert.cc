#include <pybind11/eigen.h>

#include <cmath>
#include <sstream>
#include <string>

#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {
std::string ShapeText(const py::array& array) {
  std::ostringstream out;
  out << '(';
  for (py::ssize_t d = 0; d < array.ndim(); ++d) out << (d > 0 ? ", " : "") << array.shape(d);
  if (array.ndim() == 1) out << ',';
  out << ')';
  return out.str();
}

namespace {

Eigen::Isometry3d IsometryFromRows(const double* m, const std::string& what) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) M(r, c) = m[4 * r + c];
  }
  if (!M.allFinite()) throw py::value_error(what + " has a non-finite entry; pass a finite pose.");
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double orthonormality =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double bottom = (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
  if (orthonormality > 1e-6 || R.determinant() < 0.0 || bottom > 1e-12) {
    std::ostringstream message;
    message << what << " is not a rigid transform (rotation block orthonormal with determinant "
            << "+1 to 1e-6, last row 0 0 0 1); got\n"
            << M << "\nPass a homogeneous 4 x 4 pose in metres.";
    throw py::value_error(message.str());
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = M.topRightCorner<3, 1>();
  return X;
}

}  // namespace

void RequireColumns(const py::array& array, py::ssize_t columns, const char* what) {
  if (array.ndim() != 2 || array.shape(1) != columns) {
    throw py::value_error(std::string(what) + " must be an (N, " + std::to_string(columns) +
                          ") array; got shape " + ShapeText(array) + ".");
  }
}

Span<const Eigen::Vector3d> PointsView(const py::handle& object, const char* what,
                                       DoubleArray* keep_alive) {
  // Eigen::Vector3d is three packed doubles (no padding, 8-byte alignment), so
  // a C-contiguous (N, 3) float64 buffer is N of them in memory.
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
  *keep_alive = DoubleArray::ensure(object);
  if (!*keep_alive) {
    PyErr_Clear();
    throw py::value_error(std::string(what) + " must be an (N, 3) array of numbers.");
  }
  RequireColumns(*keep_alive, 3, what);
  return Span<const Eigen::Vector3d>(reinterpret_cast<const Eigen::Vector3d*>(keep_alive->data()),
                                     static_cast<std::size_t>(keep_alive->shape(0)));
}

py::array_t<double> PointsToArray(const Eigen::Vector3d* points, std::size_t count) {
  py::array_t<double> out({static_cast<py::ssize_t>(count), py::ssize_t{3}});
  double* data = out.mutable_data();
  for (std::size_t i = 0; i < count; ++i) {
    data[3 * i] = points[i].x();
    data[3 * i + 1] = points[i].y();
    data[3 * i + 2] = points[i].z();
  }
  return out;
}

py::array_t<double> PointsToArray(const std::vector<Eigen::Vector3d>& points) {
  return PointsToArray(points.data(), points.size());
}

Eigen::Isometry3d ToIsometry(const py::handle& object, const char* what) {
  DoubleArray matrix = DoubleArray::ensure(object);
  if (!matrix) {
    PyErr_Clear();
    throw py::value_error(std::string(what) + " must be a 4 x 4 array of numbers.");
  }
  if (matrix.ndim() != 2 || matrix.shape(0) != 4 || matrix.shape(1) != 4) {
    throw py::value_error(std::string(what) + " must be a 4 x 4 homogeneous pose; got shape " +
                          ShapeText(matrix) + ".");
  }
  return IsometryFromRows(matrix.data(), what);
}

py::array_t<double> IsometryToArray(const Eigen::Isometry3d& X) {
  py::array_t<double> out({py::ssize_t{4}, py::ssize_t{4}});
  double* data = out.mutable_data();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) data[4 * r + c] = X.matrix()(r, c);
  }
  return out;
}

py::array_t<double> IsometriesToArray(const std::vector<Eigen::Isometry3d>& X) {
  py::array_t<double> out({static_cast<py::ssize_t>(X.size()), py::ssize_t{4}, py::ssize_t{4}});
  double* data = out.mutable_data();
  for (std::size_t i = 0; i < X.size(); ++i) {
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) data[16 * i + 4 * r + c] = X[i].matrix()(r, c);
    }
  }
  return out;
}

std::vector<Eigen::Isometry3d> ToIsometries(const py::handle& object, const char* what) {
  DoubleArray matrices = DoubleArray::ensure(object);
  if (!matrices) {
    PyErr_Clear();
    throw py::value_error(std::string(what) + " must be an (M, 4, 4) array of numbers.");
  }
  if (matrices.ndim() == 2 && matrices.shape(0) == 4 && matrices.shape(1) == 4) {
    return {IsometryFromRows(matrices.data(), what)};
  }
  if (matrices.ndim() != 3 || matrices.shape(1) != 4 || matrices.shape(2) != 4) {
    throw py::value_error(std::string(what) + " must be an (M, 4, 4) array of poses; got shape " +
                          ShapeText(matrices) + ".");
  }
  std::vector<Eigen::Isometry3d> out;
  out.reserve(static_cast<std::size_t>(matrices.shape(0)));
  for (py::ssize_t i = 0; i < matrices.shape(0); ++i) {
    out.push_back(IsometryFromRows(matrices.data() + 16 * i,
                                   std::string(what) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

Eigen::Vector3d ToVector3(const py::handle& object, const char* what) {
  DoubleArray array = DoubleArray::ensure(object);
  if (!array || array.size() != 3) {
    PyErr_Clear();
    throw py::value_error(std::string(what) + " must be three numbers (x, y, z).");
  }
  const Eigen::Vector3d v(array.data()[0], array.data()[1], array.data()[2]);
  if (!v.allFinite()) throw py::value_error(std::string(what) + " must be finite.");
  return v;
}

namespace {

// Whether `name` is a settable option of `self`: a public attribute that is
// not a method and, when it is a property of the class, has a setter.
bool IsOption(const py::object& self, const std::string& name) {
  if (name.empty() || name[0] == '_' || !py::hasattr(self, name.c_str())) return false;
  if (PyCallable_Check(self.attr(name.c_str()).ptr())) return false;
  const py::object cls = py::type::of(self);
  if (!py::hasattr(cls, name.c_str())) return true;
  const py::object descriptor = cls.attr(name.c_str());
  return !py::hasattr(descriptor, "fset") || !descriptor.attr("fset").is_none();
}

}  // namespace

void SetOptions(py::object self, const py::kwargs& kwargs, const char* type) {
  for (const auto& item : kwargs) {
    const std::string key = py::str(item.first);
    if (!IsOption(self, key)) {
      std::string known;
      const py::list names(py::reinterpret_steal<py::object>(PyObject_Dir(self.ptr())));
      for (const py::handle name : names) {
        const std::string text = py::str(name);
        if (IsOption(self, text)) known += (known.empty() ? "" : ", ") + text;
      }
      throw py::type_error(std::string(type) + " has no option '" + key + "'; its options are " +
                           known + ".");
    }
    try {
      self.attr(key.c_str()) = item.second;
    } catch (py::error_already_set& error) {
      // Only pybind11's own cast failure ("incompatible function arguments")
      // becomes a ValueError; a setter's own TypeError says more.
      if (!error.matches(PyExc_TypeError) ||
          std::string(error.what()).find("incompatible function arguments") == std::string::npos) {
        throw;
      }
      const std::string value = py::repr(item.second);
      const std::string kind = py::str(py::type::of(item.second).attr("__name__"));
      const std::string default_value = py::repr(self.attr(key.c_str()));
      throw py::value_error(std::string(type) + ": " + key + " is " + value + " (" + kind +
                            "), which is not a value of its kind; pass one like its default, " +
                            default_value + " (counts and seeds are non-negative integers)");
    }
  }
}

}  // namespace sqgrasp::python
