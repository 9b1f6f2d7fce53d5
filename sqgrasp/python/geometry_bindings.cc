#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <iomanip>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/geometry/mesh.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/sampling.h"
#include "sqgrasp/geometry/superquadric.h"
#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {
namespace {

/// One value per row of an (N, 3) array: out[i] = f(points[i]), computed
/// without the GIL (the input is read in place when C-contiguous float64).
template <typename F>
py::array_t<double> MapRows(const py::handle& points, const char* what, F f) {
  DoubleArray keep;
  const Span<const Eigen::Vector3d> p = PointsView(points, what, &keep);
  py::array_t<double> out(static_cast<py::ssize_t>(p.size()));
  double* data = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < p.size(); ++i) data[i] = f(p[i]);
  }
  return out;
}

/// One 3-vector per row of an (N, 3) array, as MapRows().
template <typename F>
py::array_t<double> MapRowsToVectors(const py::handle& points, const char* what, F f) {
  DoubleArray keep;
  const Span<const Eigen::Vector3d> p = PointsView(points, what, &keep);
  py::array_t<double> out({static_cast<py::ssize_t>(p.size()), py::ssize_t{3}});
  double* data = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector3d v = f(p[i]);
      data[3 * i] = v.x();
      data[3 * i + 1] = v.y();
      data[3 * i + 2] = v.z();
    }
  }
  return out;
}

Eigen::Isometry3d PoseOrIdentity(const py::handle& pose, const char* what) {
  return pose.is_none() ? Eigen::Isometry3d::Identity() : ToIsometry(pose, what);
}

PrincipalPlane ParsePrincipalPlane(const std::string& name) {
  if (name == "xy") return PrincipalPlane::kXY;
  if (name == "xz") return PrincipalPlane::kXZ;
  if (name == "yz") return PrincipalPlane::kYZ;
  throw py::value_error("plane must be 'xy', 'xz' or 'yz'; got '" + name + "'.");
}

std::string SuperquadricRepr(const Superquadric& sq) {
  std::ostringstream out;
  out << std::setprecision(6) << "Superquadric(semi_axes_m=[" << sq.a1() << ", " << sq.a2() << ", "
      << sq.a3() << "], e1=" << sq.e1() << ", e2=" << sq.e2() << ", center=[" << sq.center_W().x()
      << ", " << sq.center_W().y() << ", " << sq.center_W().z() << "])";
  return out.str();
}

const char kSuperquadricDoc[] =
    "A superellipsoid: semi-axes (a1, a2, a3) in metres along the x, y, z axes of its own\n"
    "frame O, exponents e1 (the z profile) and e2 (the xy cross-section), and its pose\n"
    "X_WO (4 x 4) in the world frame W. Inside-outside function in O:\n"
    "  F = (|x/a1|^(2/e2) + |y/a2|^(2/e2))^(e2/e1) + |z/a3|^(2/e1),\n"
    "F < 1 inside, F = 1 on the surface. Immutable; with_pose() gives a moved copy.\n\n"
    "The point methods take (N, 3) arrays in W (read in place when C-contiguous float64)\n"
    "and return one value or row per point.";

}  // namespace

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
      .def_property_readonly(
          "normal", [](const Plane& p) { return Eigen::Vector3d(p.normal()); },
          "Unit normal, (3,) array.")
      .def_property_readonly("offset_m", &Plane::offset, "d in n·p + d = 0, metres.")
      .def(
          "signed_distance",
          [](const Plane& plane, const py::handle& points) {
            return MapRows(points, "points",
                           [&plane](const Eigen::Vector3d& p) { return plane.SignedDistance(p); });
          },
          py::arg("points"), "Signed distances of (N, 3) points above the plane, metres.")
      .def("__repr__", [](const Plane& p) {
        return "Plane(normal=[" + std::to_string(p.normal().x()) + ", " +
               std::to_string(p.normal().y()) + ", " + std::to_string(p.normal().z()) +
               "], offset_m=" + std::to_string(p.offset()) + ")";
      });

  py::class_<Superquadric>(m, "Superquadric", kSuperquadricDoc)
      .def(
          py::init([](const py::handle& semi_axes_m, double e1, double e2, const py::handle& pose) {
            return Superquadric(ToVector3(semi_axes_m, "semi_axes_m"), e1, e2,
                                PoseOrIdentity(pose, "pose"));
          }),
          py::arg("semi_axes_m"), py::arg("e1"), py::arg("e2"), py::arg("pose") = py::none(),
          "semi_axes_m: (a1, a2, a3) in [1e-4, 10] m; e1, e2 in [0.1, 2]; pose: the 4 x 4 "
          "X_WO (default identity). Raises ValueError naming the bad value.")
      .def_property_readonly(
          "semi_axes_m", [](const Superquadric& sq) { return Eigen::Vector3d(sq.semi_axes()); },
          "(a1, a2, a3), metres, (3,) array.")
      .def_property_readonly("e1", &Superquadric::e1, "Exponent of the z profile (latitude).")
      .def_property_readonly("e2", &Superquadric::e2, "Exponent of the xy cross-section.")
      .def_property_readonly(
          "pose", [](const Superquadric& sq) { return IsometryToArray(sq.X_WO()); },
          "X_WO: the pose of its frame O in the world, a new 4 x 4 array.")
      .def_property_readonly(
          "center", [](const Superquadric& sq) { return Eigen::Vector3d(sq.center_W()); },
          "Its centre in the world, metres, (3,) array.")
      .def_property_readonly("volume_m3", &Superquadric::Volume,
                             "Closed-form volume, cubic metres.")
      .def(
          "with_pose",
          [](const Superquadric& sq, const py::handle& pose) {
            return sq.WithPose(ToIsometry(pose, "pose"));
          },
          py::arg("pose"), "The same shape at another 4 x 4 pose X_WO.")
      .def(
          "inside_outside",
          [](const Superquadric& sq, const py::handle& points) {
            return MapRows(points, "points",
                           [&sq](const Eigen::Vector3d& p) { return sq.InsideOutside(p); });
          },
          py::arg("points"),
          "F at (N, 3) world points: < 1 inside, 1 on the surface, > 1 outside (N,).")
      .def(
          "signed_radial_distance",
          [](const Superquadric& sq, const py::handle& points) {
            return MapRows(points, "points",
                           [&sq](const Eigen::Vector3d& p) { return sq.SignedRadialDistance(p); });
          },
          py::arg("points"),
          "Signed radial distances |p|(1 - F^(-e1/2)) of (N, 3) world points, metres: "
          "positive outside, negative inside (N,). At the centre: -min(a1, a2, a3).")
      .def(
          "radial_distance",
          [](const Superquadric& sq, const py::handle& points) {
            return MapRows(points, "points",
                           [&sq](const Eigen::Vector3d& p) { return sq.RadialDistance(p); });
          },
          py::arg("points"), "|signed_radial_distance|, metres (N,).")
      .def(
          "normals",
          [](const Superquadric& sq, const py::handle& points) {
            return MapRowsToVectors(points, "points",
                                    [&sq](const Eigen::Vector3d& p) { return sq.Normal(p); });
          },
          py::arg("points"),
          "Unit outward normals (the normalised gradient of F) at (N, 3) world points, in "
          "the world frame (N, 3); +z of O at the centre.")
      .def(
          "support",
          [](const Superquadric& sq, const py::handle& directions) {
            return MapRows(directions, "directions",
                           [&sq](const Eigen::Vector3d& u) { return sq.Support(u); });
          },
          py::arg("directions"),
          "Support function max over the solid of u·p for (N, 3) world directions u (not "
          "necessarily unit; the value scales with |u|), metres (N,).")
      .def(
          "sample_surface",
          [](const Superquadric& sq, std::optional<double> spacing_m, int n_eta, int n_omega) {
            std::vector<Eigen::Vector3d> points;
            {
              py::gil_scoped_release release;
              points = spacing_m ? SampleEqualDistance(sq, *spacing_m)
                                 : SampleParametric(sq, n_eta, n_omega);
            }
            return PointsToArray(points);
          },
          py::arg("spacing_m") = py::none(), py::kw_only(), py::arg("n_eta") = 32,
          py::arg("n_omega") = 64,
          "Points on the surface in the world, (N, 3). With spacing_m: spaced about "
          "spacing_m apart (Pilu-Fisher equal-distance sampling; ValueError past 2e6 "
          "points). Without: the parametric (eta, omega) grid of n_eta >= 2 latitudes "
          "(poles included, one point each) by n_omega >= 3 longitudes, "
          "2 + (n_eta - 2) * n_omega points, dense at the edges.")
      .def(
          "mesh",
          [](const Superquadric& sq, int n_eta, int n_omega) {
            TriangleMesh mesh;
            {
              py::gil_scoped_release release;
              mesh = MeshSuperquadric(sq, n_eta, n_omega);
            }
            py::array_t<std::int32_t> triangles(
                {static_cast<py::ssize_t>(mesh.triangles.size()), py::ssize_t{3}});
            std::int32_t* t = triangles.mutable_data();
            for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
              for (int k = 0; k < 3; ++k) t[3 * i + k] = mesh.triangles[i][k];
            }
            return py::make_tuple(PointsToArray(mesh.vertices), triangles);
          },
          py::arg("n_eta") = 32, py::arg("n_omega") = 64,
          "A watertight triangle mesh of the surface in the world: (vertices (V, 3) "
          "float64, triangles (T, 3) int32), counter-clockwise seen from outside; n_eta "
          ">= 1 latitude rings between the poles, n_omega >= 3 longitudes.")
      .def(
          "principal_curvature",
          [](const Superquadric& sq, const std::string& plane, double t) {
            return PrincipalCurvature(sq, ParsePrincipalPlane(plane), t);
          },
          py::arg("plane"), py::arg("t"),
          "Curvature (1/m) of the superellipse cut by the principal plane 'xy', 'xz' or "
          "'yz' at angular parameter t in [0, pi/2]; inf at a corner.")
      .def(py::pickle(
          [](const Superquadric& sq) {
            return py::make_tuple(Eigen::Vector3d(sq.semi_axes()), sq.e1(), sq.e2(),
                                  IsometryToArray(sq.X_WO()));
          },
          [](const py::tuple& state) {
            if (state.size() != 4) throw py::value_error("Superquadric: bad pickle state.");
            return Superquadric(ToVector3(state[0], "semi_axes_m"), state[1].cast<double>(),
                                state[2].cast<double>(), ToIsometry(state[3], "pose"));
          }))
      .def("__repr__", &SuperquadricRepr);
}

}  // namespace sqgrasp::python
