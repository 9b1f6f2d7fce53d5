#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/perception/depth_io.h"
#include "sqgrasp/perception/point_cloud.h"
#include "sqgrasp/perception/segmentation.h"
#include "sqgrasp/python/bindings.h"

namespace sqgrasp::python {
namespace {

using UInt8Array = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

// A read-only numpy view of `count` × `columns` elements of a cloud's array,
// keeping the cloud (its Python object `owner`) alive.
template <typename T>
py::array ReadOnlyView(const T* data, std::size_t count, py::ssize_t columns, py::handle owner) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count)};
  if (columns > 1) shape.push_back(columns);
  py::array_t<T> view(shape, data, owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return std::move(view);
}

// Packs colours given as (N, 3) uint8 rows, or packed 0x00RRGGBB integers.
std::vector<std::uint32_t> PackColours(const py::handle& colours, std::size_t count,
                                       const std::vector<std::size_t>& kept) {
  const py::array array = py::array::ensure(colours);
  if (!array) {
    PyErr_Clear();
    throw py::value_error("colors must be an array.");
  }
  const char kind = array.dtype().kind();
  if (kind != 'u' && kind != 'i' && kind != 'f' && kind != 'b') {
    throw py::value_error(
        "colors must be (N, 3) uint8 rows or N packed 0x00RRGGBB integers, not an array of "
        "dtype " +
        std::string(py::str(array.dtype())) + ".");
  }
  std::vector<std::uint32_t> rgb;
  if (array.ndim() >= 2 && array.shape(array.ndim() - 1) == 3) {
    if (static_cast<std::size_t>(array.size() / 3) != count) {
      throw py::value_error("colors has " + std::to_string(array.size() / 3) + " rows for " +
                            std::to_string(count) +
                            " points; pass one (r, g, b) per point, 0-255.");
    }
    const UInt8Array rows = UInt8Array::ensure(array);
    if (!rows) {
      PyErr_Clear();
      throw py::value_error("colors must be (N, 3) rows of numbers 0-255 (uint8).");
    }
    const std::uint8_t* c = rows.data();
    for (const std::size_t i : kept) {
      rgb.push_back((std::uint32_t{c[3 * i]} << 16) | (std::uint32_t{c[3 * i + 1]} << 8) |
                    std::uint32_t{c[3 * i + 2]});
    }
    return rgb;
  }
  if (static_cast<std::size_t>(array.size()) != count) {
    throw py::value_error("colors has " + std::to_string(array.size()) + " values for " +
                          std::to_string(count) +
                          " points; pass (N, 3) uint8 rows or N packed 0x00RRGGBB integers.");
  }
  const auto packed =
      py::array_t<std::uint32_t, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!packed) {
    PyErr_Clear();
    throw py::value_error("colors must be (N, 3) uint8 rows or N packed 0x00RRGGBB integers.");
  }
  for (const std::size_t i : kept) rgb.push_back(packed.data()[i] & 0x00FFFFFFu);
  return rgb;
}

// A PointCloud from an (N, 3) or organised (H, W, 3) array.
PointCloud CloudFromPoints(const py::handle& points, const py::handle& colours,
                           const py::handle& sensor_origin) {
  const DoubleArray array = DoubleArray::ensure(points);
  if (!array) {
    PyErr_Clear();
    throw py::value_error("points must be an (N, 3) or (H, W, 3) array of numbers.");
  }
  const bool organised = array.ndim() == 3;
  if (!((array.ndim() == 2 || organised) && array.shape(array.ndim() - 1) == 3)) {
    RequireColumns(array, 3, "points (or an organised (H, W, 3) array)");
  }
  const std::size_t count = static_cast<std::size_t>(array.size() / 3);
  if (count > static_cast<std::size_t>(PinholeCamera::kMaxPixels)) {
    throw py::value_error("points has " + std::to_string(count) + " rows, more than 2^26.");
  }
  PointCloud cloud;
  cloud.num_source_points = static_cast<int>(count);
  cloud.width = organised ? static_cast<int>(array.shape(1)) : static_cast<int>(count);
  cloud.height = organised ? static_cast<int>(array.shape(0)) : 1;
  std::vector<std::size_t> kept;
  const double* p = array.data();
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d point(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    if (!point.allFinite()) {
      if (!organised) {
        throw py::value_error("points row " + std::to_string(i) +
                              " is not finite; drop it, or pass an organised (H, W, 3) array "
                              "whose non-finite pixels have no return.");
      }
      continue;
    }
    cloud.points.push_back(point);
    cloud.source_indices.push_back(static_cast<int>(i));
    kept.push_back(i);
  }
  if (cloud.points.empty()) throw py::value_error("points holds no finite point.");
  if (!colours.is_none()) cloud.rgb = PackColours(colours, count, kept);
  if (!sensor_origin.is_none()) cloud.sensor_origin = ToVector3(sensor_origin, "sensor_origin");
  return cloud;
}

template <typename Sample>
PointCloud DepthCloud(const py::array& depth, const PinholeCamera& camera, double scale) {
  const auto samples =
      py::array_t<Sample, py::array::c_style | py::array::forcecast>::ensure(depth);
  if (!samples) {
    PyErr_Clear();
    throw py::value_error("depth must be an (H, W) array of numbers (uint16, float32 or float64).");
  }
  return DepthToCloud(camera, scale,
                      Span<const Sample>(samples.data(), static_cast<std::size_t>(samples.size())),
                      "depth");
}

PinholeCamera CameraFromK(const py::handle& K, int width, int height) {
  const DoubleArray k = DoubleArray::ensure(K);
  if (!k || k.ndim() != 2 || k.shape(0) != 3 || k.shape(1) != 3) {
    PyErr_Clear();
    throw py::value_error(
        "K must be the 3 x 3 intrinsic matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]].");
  }
  const double* e = k.data();
  if (e[1] != 0.0 || e[3] != 0.0 || e[6] != 0.0 || e[7] != 0.0 || e[8] != 1.0) {
    throw py::value_error(
        "K must be the 3 x 3 intrinsic matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew); "
        "got [[" +
        std::to_string(e[0]) + ", " + std::to_string(e[1]) + ", " + std::to_string(e[2]) + "], [" +
        std::to_string(e[3]) + ", " + std::to_string(e[4]) + ", " + std::to_string(e[5]) + "], [" +
        std::to_string(e[6]) + ", " + std::to_string(e[7]) + ", " + std::to_string(e[8]) + "]].");
  }
  PinholeCamera camera{width, height, e[0], e[4], e[2], e[5]};
  camera.Validate("K");
  return camera;
}

PointCloud CloudFromDepth(const py::handle& depth_object, const py::handle& K, double scale) {
  const py::array depth = py::array::ensure(depth_object);
  if (!depth || depth.ndim() != 2) {
    PyErr_Clear();
    throw py::value_error("depth must be an (H, W) array.");
  }
  const char kind = depth.dtype().kind();
  if (kind != 'u' && kind != 'i' && kind != 'f') {
    throw py::value_error(
        "depth must be an (H, W) array of numbers (uint16, float32 or float64), "
        "not of dtype " +
        std::string(py::str(depth.dtype())) + ".");
  }
  const PinholeCamera camera =
      CameraFromK(K, static_cast<int>(depth.shape(1)), static_cast<int>(depth.shape(0)));
  if (depth.dtype().is(py::dtype::of<std::uint16_t>())) {
    return DepthCloud<std::uint16_t>(depth, camera, scale);
  }
  if (depth.dtype().is(py::dtype::of<float>())) return DepthCloud<float>(depth, camera, scale);
  return DepthCloud<double>(depth, camera, scale);
}

const char kPointCloudDoc[] =
    "A cloud in the sensor's frame (the camera frame C: x right, y down, z forward), metres.\n\n"
    "Read one with read_point_cloud() or read_depth_image(), or make one with\n"
    "PointCloud.from_points() or PointCloud.from_depth(). Its arrays are read-only views:\n"
    "  points          (N, 3) float64, finite points in source order\n"
    "  rgb             (N,) uint32 packed 0x00RRGGBB, or None;  colors: (N, 3) uint8 or None\n"
    "  source_indices  (N,) int32, each point's index in the source (pixel v*width + u)\n"
    "  width, height   the source grid (N x 1 when unorganised); organised: height > 1\n"
    "  sensor_origin   (3,) the sensor's origin in the cloud's frame\n"
    "  labels          (N,) uint32 from the file's label field, or None";

}  // namespace

CloudInput ToCloudInput(const py::handle& cloud, const py::handle& sensor_origin,
                        const char* what) {
  CloudInput input;
  if (py::isinstance<PointCloud>(cloud)) {
    const PointCloud& c = cloud.cast<const PointCloud&>();
    input.view = CloudView(c);
    input.keep_cloud = py::reinterpret_borrow<py::object>(cloud);
    if (!sensor_origin.is_none())
      input.view.sensor_origin = ToVector3(sensor_origin, "sensor_origin");
    return input;
  }
  const py::array array = py::array::ensure(cloud);
  if (array && array.ndim() == 3) {
    input.owned =
        std::make_shared<const PointCloud>(CloudFromPoints(array, py::none(), sensor_origin));
    input.view = CloudView(*input.owned);
    return input;
  }
  if (!array) PyErr_Clear();
  const Span<const Eigen::Vector3d> points = PointsView(
      cloud, (std::string(what) + " (a PointCloud or an (N, 3) array)").c_str(), &input.keep_alive);
  input.view =
      CloudView(points, sensor_origin.is_none() ? Eigen::Vector3d::Zero()
                                                : ToVector3(sensor_origin, "sensor_origin"));
  return input;
}

void BindPerception(py::module_& m) {
  py::class_<PinholeCamera>(m, "PinholeCamera",
                            "Pinhole intrinsics: image size (pixels), focal lengths fx, fy and "
                            "principal point cx, cy (pixels); pixel centres at integer (u, v).")
      .def(py::init<int, int, double, double, double, double>(), py::arg("width") = 640,
           py::arg("height") = 480, py::arg("fx") = 540.0, py::arg("fy") = 540.0,
           py::arg("cx") = 319.5, py::arg("cy") = 239.5)
      .def_readwrite("width", &PinholeCamera::width)
      .def_readwrite("height", &PinholeCamera::height)
      .def_readwrite("fx", &PinholeCamera::fx)
      .def_readwrite("fy", &PinholeCamera::fy)
      .def_readwrite("cx", &PinholeCamera::cx)
      .def_readwrite("cy", &PinholeCamera::cy)
      .def_property_readonly(
          "K",
          [](const PinholeCamera& c) {
            Eigen::Matrix3d K;
            K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
            return K;
          },
          "The 3 x 3 intrinsic matrix.")
      .def(
          "validate", [](const PinholeCamera& c) { c.Validate(); },
          "Raises ValueError naming the first bad field.")
      .def("__repr__", [](const PinholeCamera& c) {
        return "PinholeCamera(width=" + std::to_string(c.width) +
               ", height=" + std::to_string(c.height) + ", fx=" + std::to_string(c.fx) +
               ", fy=" + std::to_string(c.fy) + ", cx=" + std::to_string(c.cx) +
               ", cy=" + std::to_string(c.cy) + ")";
      });

  py::class_<DepthIntrinsics>(m, "DepthIntrinsics",
                              "A depth image's intrinsics: camera (PinholeCamera) and "
                              "depth_scale (metres per depth unit).")
      .def_readonly("camera", &DepthIntrinsics::camera)
      .def_readonly("depth_scale", &DepthIntrinsics::depth_scale);

  py::class_<PointCloud, std::shared_ptr<PointCloud>>(m, "PointCloud", kPointCloudDoc)
      .def_static("from_points", &CloudFromPoints, py::arg("points"),
                  py::arg("colors") = py::none(), py::arg("sensor_origin") = py::none(),
                  "A cloud from an (N, 3) array (every row finite) or an organised (H, W, 3) "
                  "array (non-finite rows are pixels without a return), metres, in the "
                  "sensor's frame; colors (N, 3) / (H, W, 3) uint8 or N packed 0x00RRGGBB; "
                  "sensor_origin (3,) (default zero). The points are copied.")
      .def_static("from_depth", &CloudFromDepth, py::arg("depth"), py::arg("K"),
                  py::arg("depth_scale") = 1.0,
                  "An organised cloud from an (H, W) depth array (uint16, float32 or float64; "
                  "metres = value * depth_scale; zero, negative and non-finite values have no "
                  "return) and the 3 x 3 intrinsic matrix K, back-projected as "
                  "read_depth_image() does.")
      .def_property_readonly(
          "points",
          [](py::object self) {
            const PointCloud& c = self.cast<const PointCloud&>();
            return ReadOnlyView(c.points.empty() ? nullptr : c.points.front().data(),
                                c.points.size(), 3, self);
          },
          "(N, 3) float64 read-only view, metres.")
      .def_property_readonly(
          "rgb",
          [](py::object self) -> py::object {
            const PointCloud& c = self.cast<const PointCloud&>();
            if (c.rgb.empty()) return py::none();
            return ReadOnlyView(c.rgb.data(), c.rgb.size(), 1, self);
          },
          "(N,) uint32 packed 0x00RRGGBB, or None without colour.")
      .def_property_readonly(
          "colors",
          [](const PointCloud& c) -> py::object {
            if (c.rgb.empty()) return py::none();
            py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(c.rgb.size()), py::ssize_t{3}});
            std::uint8_t* data = out.mutable_data();
            for (std::size_t i = 0; i < c.rgb.size(); ++i) {
              data[3 * i] = static_cast<std::uint8_t>(c.rgb[i] >> 16);
              data[3 * i + 1] = static_cast<std::uint8_t>(c.rgb[i] >> 8);
              data[3 * i + 2] = static_cast<std::uint8_t>(c.rgb[i]);
            }
            return std::move(out);
          },
          "(N, 3) uint8 colours (a copy), or None without colour.")
      .def_property_readonly(
          "source_indices",
          [](py::object self) {
            const PointCloud& c = self.cast<const PointCloud&>();
            return ReadOnlyView(c.source_indices.data(), c.source_indices.size(), 1, self);
          },
          "(N,) int32: each point's index in the source (pixel v * width + u when organised).")
      .def_property_readonly(
          "labels",
          [](py::object self) -> py::object {
            const PointCloud& c = self.cast<const PointCloud&>();
            if (c.labels.empty()) return py::none();
            return ReadOnlyView(c.labels.data(), c.labels.size(), 1, self);
          },
          "(N,) uint32 from the file's label field (evaluation only), or None.")
      .def_readonly("width", &PointCloud::width)
      .def_readonly("height", &PointCloud::height)
      .def_readonly("num_source_points", &PointCloud::num_source_points,
                    "Points in the source, pixels without a return included.")
      .def_property_readonly("organised", &PointCloud::organised)
      .def_property_readonly("sensor_origin",
                             [](const PointCloud& c) { return Eigen::Vector3d(c.sensor_origin); })
      .def("__len__", [](const PointCloud& c) { return c.points.size(); })
      .def("__repr__", [](const PointCloud& c) {
        return "PointCloud(" + std::to_string(c.points.size()) + " points, " +
               std::to_string(c.width) + " x " + std::to_string(c.height) +
               (c.organised() ? " organised" : "") + (c.rgb.empty() ? "" : ", rgb") + ")";
      });

  m.def(
      "read_point_cloud",
      [](const std::string& path, const std::string& intrinsics) {
        py::gil_scoped_release release;
        return ReadCloudInput(path, intrinsics);
      },
      py::arg("path"), py::arg("intrinsics") = "",
      "Reads a PCD or PLY file (or a 16-bit depth PNG with its intrinsics YAML) as the CLI "
      "does; raises ValueError with the CLI's message for a bad file.");
  m.def(
      "read_depth_image",
      [](const std::string& png, const std::string& intrinsics) {
        py::gil_scoped_release release;
        return ReadDepthImage(png, intrinsics);
      },
      py::arg("png"), py::arg("intrinsics"),
      "Reads a 16-bit depth PNG and its intrinsics YAML (width, height, fx, fy, cx, cy, "
      "depth_scale) as an organised cloud in the camera frame.");
  m.def("read_depth_intrinsics", &ReadDepthIntrinsics, py::arg("yaml"),
        "Reads an intrinsics YAML (width, height, fx, fy, cx, cy, depth_scale).");

  // Segmentation.
  py::class_<CropBox>(m, "CropBox", "An axis-aligned box in the cloud's frame, metres.")
      .def(py::init([](const py::handle& min_m, const py::handle& max_m) {
             return CropBox{ToVector3(min_m, "min_m"), ToVector3(max_m, "max_m")};
           }),
           py::arg("min_m"), py::arg("max_m"))
      .def_readwrite("min_m", &CropBox::min_m)
      .def_readwrite("max_m", &CropBox::max_m);

  py::class_<SegmentationOptions> seg_options(
      m, "SegmentationOptions",
      "Every parameter of segment() (docs/perception.md), with the CLI's defaults. "
      "mode is 'touching' or 'euclidean'.");
  DefOptionsInit<SegmentationOptions>(seg_options, "SegmentationOptions");
  seg_options
      .def_property(
          "mode", [](const SegmentationOptions& o) { return ToString(o.mode); },
          [](SegmentationOptions& o, const std::string& name) {
            o.mode = ParseSegmentationMode(name);
          })
      .def_readwrite("crop_box", &SegmentationOptions::crop_box)
      .def_readwrite("voxel_size_m", &SegmentationOptions::voxel_size_m)
      .def_readwrite("table_distance_m", &SegmentationOptions::table_distance_m)
      .def_readwrite("table_ransac_iterations", &SegmentationOptions::table_ransac_iterations)
      .def_readwrite("table_ransac_sample_size", &SegmentationOptions::table_ransac_sample_size)
      .def_readwrite("table_max_view_angle_deg", &SegmentationOptions::table_max_view_angle_deg)
      .def_readwrite("table_up_hint", &SegmentationOptions::table_up_hint)
      .def_readwrite("table_max_up_angle_deg", &SegmentationOptions::table_max_up_angle_deg)
      .def_readwrite("table_patch_gap_m", &SegmentationOptions::table_patch_gap_m)
      .def_readwrite("table_max_median_tilt_deg", &SegmentationOptions::table_max_median_tilt_deg)
      .def_readwrite("object_min_height_m", &SegmentationOptions::object_min_height_m)
      .def_readwrite("object_min_top_m", &SegmentationOptions::object_min_top_m)
      .def_readwrite("object_max_height_m", &SegmentationOptions::object_max_height_m)
      .def_readwrite("min_object_points", &SegmentationOptions::min_object_points)
      .def_readwrite("cluster_tolerance_m", &SegmentationOptions::cluster_tolerance_m)
      .def_readwrite("normal_radius_m", &SegmentationOptions::normal_radius_m)
      .def_readwrite("adjacency_m", &SegmentationOptions::adjacency_m)
      .def_readwrite("concavity_tolerance_deg", &SegmentationOptions::concavity_tolerance_deg)
      .def_readwrite("concavity_depth_m", &SegmentationOptions::concavity_depth_m)
      .def_readwrite("depth_discontinuities", &SegmentationOptions::depth_discontinuities)
      .def_readwrite("depth_noise_at_1m_m", &SegmentationOptions::depth_noise_at_1m_m)
      .def_readwrite("depth_jump_sigmas", &SegmentationOptions::depth_jump_sigmas)
      .def_readwrite("colour_seams", &SegmentationOptions::colour_seams)
      .def_readwrite("colour_max_chroma_distance", &SegmentationOptions::colour_max_chroma_distance)
      .def_readwrite("seed", &SegmentationOptions::seed)
      .def("validate", &SegmentationOptions::Validate,
           "Raises ValueError naming the first bad field.");

  py::class_<TableEstimate>(m, "TableEstimate", "The support surface found in a scene.")
      .def_readonly("plane", &TableEstimate::plane)
      .def_property_readonly(
          "hull_m", [](const TableEstimate& t) { return PointsToArray(t.hull_m); },
          "(K, 3) convex hull of the table patch, counter-clockwise from above.")
      .def_readonly("num_points", &TableEstimate::num_points);

  py::class_<SceneObject>(m, "SceneObject", "One object above the table.")
      .def_property_readonly(
          "point_indices",
          [](const SceneObject& o) {
            return py::array_t<int>(static_cast<py::ssize_t>(o.point_indices.size()),
                                    o.point_indices.data());
          },
          "(K,) indices into the input's points.")
      .def_property_readonly(
          "cell_points", [](const SceneObject& o) { return PointsToArray(o.cell_points); },
          "(M, 3) centroids of its voxel-grid cells.")
      .def_property_readonly("bounds_min",
                             [](const SceneObject& o) { return Eigen::Vector3d(o.bounds.min()); })
      .def_property_readonly("bounds_max",
                             [](const SceneObject& o) { return Eigen::Vector3d(o.bounds.max()); });

  py::class_<Segmentation>(m, "Segmentation",
                           "segment()'s result: labels per input point (0 background, 1 "
                           "table, 2, 3, ... objects in the order of `objects`), the table and "
                           "the objects.")
      .def_property_readonly(
          "ok", [](const Segmentation& s) { return s.status == SegmentationStatus::kOk; })
      .def_property_readonly("status", [](const Segmentation& s) { return ToString(s.status); })
      .def_readonly("message", &Segmentation::message)
      .def_readonly("table", &Segmentation::table)
      .def_readonly("objects", &Segmentation::objects)
      .def_property_readonly(
          "labels",
          [](const Segmentation& s) {
            return py::array_t<std::uint32_t>(static_cast<py::ssize_t>(s.labels.size()),
                                              s.labels.data());
          },
          "(N,) uint32, one per input point.")
      .def_readonly("time_ms", &Segmentation::time_ms);

  m.attr("BACKGROUND_LABEL") = kBackgroundLabel;
  m.attr("TABLE_LABEL") = kTableLabel;
  m.attr("FIRST_OBJECT_LABEL") = kFirstObjectLabel;

  m.def(
      "_segment",
      [](const py::handle& cloud, const SegmentationOptions& options,
         const py::handle& sensor_origin) {
        const CloudInput input = ToCloudInput(cloud, sensor_origin, "cloud");
        py::gil_scoped_release release;
        return SegmentScene(input.view, options);
      },
      py::arg("cloud"), py::arg("options"), py::arg("sensor_origin") = py::none());
  m.def(
      "_labels_per_source_point",
      [](const py::array_t<std::uint32_t, py::array::c_style | py::array::forcecast>& labels,
         const PointCloud& cloud) {
        const std::vector<std::uint32_t> per_point(labels.data(), labels.data() + labels.size());
        const std::vector<std::uint32_t> out =
            LabelsPerFilePoint(per_point, cloud.source_indices, cloud.num_source_points);
        py::array_t<std::uint32_t> result(static_cast<py::ssize_t>(out.size()), out.data());
        if (cloud.organised()) result.resize({cloud.height, cloud.width});
        return result;
      },
      py::arg("labels"), py::arg("cloud"),
      "Spreads per-point labels over the cloud's source (0 where the source has no point): "
      "(H, W) for an organised cloud, (num_source_points,) otherwise.");
}

}  // namespace sqgrasp::python
