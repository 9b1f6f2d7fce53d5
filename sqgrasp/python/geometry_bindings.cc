#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {

void BindGeometry(py::module_& m) {
  py::class_<Plane>(m, "Plane",
                    "An oriented plane n·p + d = 0 with unit normal n (metres). For a support "
                    "surface n points up, towards the camera's side.")
      .def(py::init([](const py::handle& normal, double offset_m) {
             return Plane(ToVector3(normal, "Plane normal"), offset_m);
           }),
           py::arg("normal"), py::arg("offset_m"),
           "Normalises (normal, offset_m) by |normal|; raises ValueError for a zero or "
           "non-finite normal.")
      .def_property_readonly("normal", [](const Plane& p) { return Eigen::Vector3d(p.normal()); },
                             "Unit normal, (3,) array.")
      .def_property_readonly("offset_m", &Plane::offset, "d in n·p + d = 0, metres.")
      .def(
          "signed_distance",
          [](const Plane& plane, const py::handle& points) {
            DoubleArray keep;
            const Span<const Eigen::Vector3d> p = PointsView(points, "points", &keep);
            py::array_t<double> out(static_cast<py::ssize_t>(p.size()));
            double* data = out.mutable_data();
            for (std::size_t i = 0; i < p.size(); ++i) data[i] = plane.SignedDistance(p[i]);
            return out;
          },
          py::arg("points"), "Signed distances of (N, 3) points above the plane, metres.")
      .def("__repr__", [](const Plane& p) {
        return "Plane(normal=[" + std::to_string(p.normal().x()) + ", " +
               std::to_string(p.normal().y()) + ", " + std::to_string(p.normal().z()) +
               "], offset_m=" + std::to_string(p.offset()) + ")";
      });
}

}  // namespace sqgrasp::python
