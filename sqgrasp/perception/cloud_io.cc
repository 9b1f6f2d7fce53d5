// ReadPointCloud(): the file checks, the dispatch to the PCD or PLY reader
// and the decoding of PCL's point records into a PointCloud.

#include "sqgrasp/perception/cloud_io.h"

#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "sqgrasp/perception/internal/cloud_reader.h"
#include "sqgrasp/perception/internal/io_util.h"
#include "sqgrasp/perception/internal/point_fields.h"

namespace sqgrasp {
namespace internal {
namespace {

void CheckReadableFile(const std::string& path) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (error || !std::filesystem::exists(status)) {
    FailRead(path,
             "does not exist; check the path (relative paths start at the current directory).");
  }
  if (!std::filesystem::is_regular_file(status)) {
    FailRead(path, "is not a regular file; pass a .pcd or .ply file.");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    FailRead(path, "cannot be opened for reading; check its permissions.");
  }
}

// By extension; otherwise by the PLY magic word at the start of the file.
bool IsPly(const std::string& path) {
  const std::string extension = LowercaseExtension(path);
  if (extension == ".pcd") return false;
  if (extension == ".ply") return true;
  std::ifstream in(path, std::ios::binary);
  char magic[3] = {0, 0, 0};
  in.read(magic, sizeof(magic));
  return in.gcount() == 3 && std::memcmp(magic, "ply", 3) == 0;
}

// The sizes the header declares must fit the data PCL read, or reading would
// run past the blob.
void CheckLayout(const std::string& path, const pcl::PCLPointCloud2& cloud) {
  const std::uint64_t num_points = std::uint64_t{cloud.width} * cloud.height;
  if (num_points > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    FailRead(path, "declares " + std::to_string(num_points) + " points, more than supported; " +
                       "split or downsample the cloud.");
  }
  // A zero side with a huge other one (a PLY camera viewport of 0 x 2^32 - 1,
  // a fuzzer finding) would loop over billions of empty rows.
  if (num_points == 0) {
    FailRead(path, "holds no points (" + std::to_string(cloud.width) + " x " +
                       std::to_string(cloud.height) + "); pass a non-empty cloud.");
  }
  const std::uint64_t min_row_step = std::uint64_t{cloud.width} * cloud.point_step;
  const std::uint64_t needed = std::uint64_t{cloud.row_step} * cloud.height;
  if (cloud.point_step == 0 || cloud.row_step < min_row_step || needed > cloud.data.size()) {
    std::ostringstream problem;
    problem << "declares " << cloud.width << " x " << cloud.height << " points of "
            << cloud.point_step << " bytes but holds " << cloud.data.size()
            << " bytes of data; the file is truncated or its header is wrong, re-export it.";
    FailRead(path, problem.str());
  }
}

// The fields ReadPointCloud() decodes.
struct CloudFields {
  CoordinateField x, y, z;
  // nullptr when the cloud has none.
  const pcl::PCLPointField* label = nullptr;
  const pcl::PCLPointField* colour = nullptr;
};

CloudFields FindCloudFields(const std::string& path, const pcl::PCLPointCloud2& cloud) {
  CloudFields fields;
  fields.x = FindCoordinate(path, cloud, "x");
  fields.y = FindCoordinate(path, cloud, "y");
  fields.z = FindCoordinate(path, cloud, "z");
  fields.label = FindLabelField(path, cloud);
  fields.colour = FindColourField(path, cloud);
  return fields;
}

// Appends the point record at `point` (file index `index`) to `loaded`
// unless one of its coordinates is NaN or infinite.
void AppendPoint(const std::string& path, const std::uint8_t* point, int index,
                 const CloudFields& fields, PointCloud* loaded) {
  const Eigen::Vector3d p(ReadCoordinate(point, fields.x), ReadCoordinate(point, fields.y),
                          ReadCoordinate(point, fields.z));
  // Rejects NaN and +-Inf alike.
  if (!p.allFinite()) return;
  if (fields.label != nullptr) {
    const DecodedLabel label = DecodeLabel(point, *fields.label);
    if (!label.valid) {
      std::ostringstream problem;
      problem << "has label " << label.raw << " at point " << index
              << "; labels must be whole numbers from 0 to 2^32 - 1, fix the label field.";
      FailRead(path, problem.str());
    }
    loaded->labels.push_back(label.value);
  }
  if (fields.colour != nullptr) loaded->rgb.push_back(ReadColour(point, *fields.colour));
  loaded->points.push_back(p);
  loaded->source_indices.push_back(index);
}

// The finite points of `raw`, row-major, with their labels and colours.
PointCloud DecodePoints(const std::string& path, const RawCloud& raw, const CloudFields& fields) {
  const pcl::PCLPointCloud2& cloud = raw.blob;
  PointCloud loaded;
  loaded.width = static_cast<int>(cloud.width);
  loaded.height = static_cast<int>(cloud.height);
  loaded.num_source_points = loaded.width * loaded.height;
  loaded.sensor_origin = raw.origin.head<3>().cast<double>();
  if (!loaded.sensor_origin.allFinite()) {
    FailRead(path,
             "has a non-finite VIEWPOINT translation; fix the header or pass the sensor "
             "origin explicitly.");
  }
  loaded.points.reserve(loaded.num_source_points);
  loaded.source_indices.reserve(loaded.num_source_points);
  if (fields.label != nullptr) loaded.labels.reserve(loaded.num_source_points);
  if (fields.colour != nullptr) loaded.rgb.reserve(loaded.num_source_points);
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* row_data = cloud.data.data() + std::size_t{row} * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col) {
      AppendPoint(path, row_data + std::size_t{col} * cloud.point_step,
                  static_cast<int>(row * cloud.width + col), fields, &loaded);
    }
  }
  return loaded;
}

}  // namespace

void FailRead(const std::string& path, const std::string& problem) {
  throw std::invalid_argument("ReadPointCloud(): '" + path + "' " + problem);
}

void RunPclReader(const std::string& path, const char* format_name,
                  const std::function<int()>& read) {
  int status = -1;
  try {
    status = read();
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    FailRead(path, std::string("could not be parsed as a ") + format_name + " file (" + e.what() +
                       "); check that it is a valid " + format_name + " file.");
  }
  if (status < 0) {
    FailRead(path, std::string("could not be parsed as a ") + format_name + " file (PCL error " +
                       std::to_string(status) + "); check that it is a valid " + format_name +
                       " file.");
  }
}

RawCloud ReadRawCloud(const std::string& path) {
  CheckReadableFile(path);
  if (LowercaseExtension(path) == ".png") {
    FailRead(path,
             "is a depth image, not a point cloud; read it with ReadDepthImage() or "
             "ReadCloudInput() and its intrinsics YAML.");
  }
  RawCloud raw = IsPly(path) ? ReadPly(path) : ReadPcd(path);
  CheckLayout(path, raw.blob);
  return raw;
}

}  // namespace internal

PointCloud ReadPointCloud(const std::string& path) {
  const internal::RawCloud raw = internal::ReadRawCloud(path);
  const internal::CloudFields fields = internal::FindCloudFields(path, raw.blob);
  PointCloud loaded = internal::DecodePoints(path, raw, fields);
  if (loaded.points.empty()) {
    internal::FailRead(path, "has no finite point (" + std::to_string(loaded.num_source_points) +
                                 " points, all NaN or infinite); pass a cloud with valid x, y, "
                                 "z values.");
  }
  const double extent_m = internal::Extent(loaded.points);
  if (extent_m > internal::kMaxCloudExtentM) {
    std::ostringstream problem;
    problem << "spans " << extent_m << " units, more than " << internal::kMaxCloudExtentM
            << " m: it looks like millimetres; convert it to metres (divide by 1000).";
    internal::FailRead(path, problem.str());
  }
  return loaded;
}

}  // namespace sqgrasp
