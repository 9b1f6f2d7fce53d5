#include "sqgrasp/perception/cloud_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace sqgrasp {
namespace {

// Extent (largest side of the bounding box) above which a cloud is taken to be
// in millimetres: no tabletop scene measured in metres is this large.
constexpr double kMaxExtentM = 50.0;

enum class FileFormat { kPcd, kPly };

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  throw std::invalid_argument("ReadPointCloud(): '" + path + "' " + problem);
}

std::string Lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// By extension; otherwise by the PLY magic word at the start of the file.
FileFormat DetectFormat(const std::string& path) {
  const std::string extension = Lowercase(std::filesystem::path(path).extension().string());
  if (extension == ".pcd") return FileFormat::kPcd;
  if (extension == ".ply") return FileFormat::kPly;
  std::ifstream in(path, std::ios::binary);
  char magic[3] = {0, 0, 0};
  in.read(magic, sizeof(magic));
  return (in.gcount() == 3 && std::memcmp(magic, "ply", 3) == 0) ? FileFormat::kPly
                                                                 : FileFormat::kPcd;
}

void CheckReadableFile(const std::string& path) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (error || !std::filesystem::exists(status)) {
    Fail(path, "does not exist; check the path (relative paths start at the current directory).");
  }
  if (!std::filesystem::is_regular_file(status)) {
    Fail(path, "is not a regular file; pass a .pcd or .ply file.");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Fail(path, "cannot be opened for reading; check its permissions.");
  }
}

int FieldTypeSize(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

// Where one coordinate lives inside a point record.
struct CoordinateField {
  std::uint32_t offset = 0;
  bool is_double = false;
};

std::string FieldNames(const pcl::PCLPointCloud2& cloud) {
  std::string names;
  for (const pcl::PCLPointField& field : cloud.fields) {
    names += (names.empty() ? "" : " ") + field.name;
  }
  return names.empty() ? "none" : names;
}

CoordinateField FindCoordinate(const std::string& path, const pcl::PCLPointCloud2& cloud,
                               const std::string& name) {
  for (const pcl::PCLPointField& field : cloud.fields) {
    if (field.name != name) continue;
    if (field.datatype != pcl::PCLPointField::FLOAT32 &&
        field.datatype != pcl::PCLPointField::FLOAT64) {
      Fail(path, "has a '" + name + "' field of PCL type " + std::to_string(field.datatype) +
                     "; only float (F 4) and double (F 8) coordinates are supported, convert "
                     "the cloud to float coordinates in metres.");
    }
    const std::uint64_t end =
        std::uint64_t{field.offset} + static_cast<std::uint64_t>(FieldTypeSize(field.datatype));
    if (field.count < 1 || end > cloud.point_step) {
      Fail(path, "declares field '" + name + "' at byte " + std::to_string(field.offset) +
                     " beyond its point size of " + std::to_string(cloud.point_step) +
                     " bytes; the header is corrupt, re-export the file.");
    }
    return {field.offset, field.datatype == pcl::PCLPointField::FLOAT64};
  }
  Fail(path, "has no '" + name + "' field (fields: " + FieldNames(cloud) +
                 "); it needs x, y and z coordinates in metres.");
}

// The sizes the header declares must fit the data PCL read, or reading would
// run past the blob.
void CheckLayout(const std::string& path, const pcl::PCLPointCloud2& cloud) {
  const std::uint64_t num_points = std::uint64_t{cloud.width} * cloud.height;
  if (num_points > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    Fail(path, "declares " + std::to_string(num_points) + " points, more than supported; " +
                   "split or downsample the cloud.");
  }
  const std::uint64_t min_row_step = std::uint64_t{cloud.width} * cloud.point_step;
  const std::uint64_t needed = std::uint64_t{cloud.row_step} * cloud.height;
  if (cloud.point_step == 0 || cloud.row_step < min_row_step || needed > cloud.data.size()) {
    std::ostringstream problem;
    problem << "declares " << cloud.width << " x " << cloud.height << " points of "
            << cloud.point_step << " bytes but holds " << cloud.data.size()
            << " bytes of data; the file is truncated or its header is wrong, re-export it.";
    Fail(path, problem.str());
  }
}

// readHeader()'s code for a binary_compressed body.
constexpr int kPcdBinaryCompressed = 2;
// Header counts are capped here before multiplying them (2^31 each).
constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 31;
// LZF turns at most 3 input bytes into 264 output bytes: a body that claims
// to expand more than this is corrupt, however it was written.
constexpr std::uint64_t kMaxLzfExpansion = 256;

// A count in a PCD header: a non-negative integer.
std::uint64_t ParseHeaderCount(const std::string& path, const std::string& key,
                               const std::string& word) {
  std::uint64_t value = 0;
  bool valid = !word.empty() && word.size() <= 19;
  for (const char c : word) valid = valid && std::isdigit(static_cast<unsigned char>(c));
  if (valid) value = std::stoull(word);
  if (!valid) {
    Fail(path, "could not be parsed as a PCD file (" + key + " '" + word +
                   "' is not a count); check its header.");
  }
  return value;
}

// PCL 1.13 allocates whatever the header declares before it looks at the
// data, so a corrupt WIDTH or POINTS would exhaust memory. This reads the
// header's sizes without PCL and bounds them by the size of the file's body.
void CheckDeclaredSize(const std::string& path) {
  constexpr std::size_t kMaxHeaderBytes = 1 << 20;
  std::ifstream in(path, std::ios::binary);
  std::uint64_t width = 0, height = 1, points = 0, header_bytes = 0;
  std::vector<std::uint64_t> sizes, counts;
  std::string line, encoding;
  while (encoding.empty() && header_bytes < kMaxHeaderBytes && std::getline(in, line)) {
    header_bytes += line.size() + 1;
    std::istringstream words(line);
    std::string key, word;
    words >> key;
    if (key == "WIDTH" && words >> word) width = ParseHeaderCount(path, key, word);
    if (key == "HEIGHT" && words >> word) height = ParseHeaderCount(path, key, word);
    if (key == "POINTS" && words >> word) points = ParseHeaderCount(path, key, word);
    if (key == "SIZE" || key == "COUNT") {
      std::vector<std::uint64_t>& values = key == "SIZE" ? sizes : counts;
      while (words >> word)
        values.push_back(std::min(ParseHeaderCount(path, key, word), kMaxCount));
    }
    if (key == "DATA") words >> encoding;
  }
  if (encoding.empty()) return;  // PCL rejects a header without DATA itself.

  std::uint64_t point_bytes = 0, values_per_point = 0;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const std::uint64_t count = i < counts.size() ? counts[i] : 1;
    point_bytes = std::min(point_bytes + sizes[i] * count, kMaxCount * kMaxCount);
    values_per_point = std::min(values_per_point + count, kMaxCount * kMaxCount);
  }
  // Capped factors keep the product in range; divisions below avoid overflow.
  const std::uint64_t num_points =
      std::max(points, std::min(width, kMaxCount) * std::min(height, kMaxCount));
  std::error_code error;
  const std::uint64_t file_size = std::filesystem::file_size(path, error);
  const std::uint64_t body_size =
      (!error && file_size > header_bytes) ? file_size - header_bytes : 0;
  const auto at_most = [num_points](std::uint64_t bytes, std::uint64_t bytes_per_point) {
    return num_points <= bytes / std::max<std::uint64_t>(bytes_per_point, 1);
  };
  bool fits = true;
  if (encoding == "ascii") {
    // Every value takes at least one character and one separator.
    fits = at_most(body_size, values_per_point);
  } else if (encoding == "binary") {
    fits = at_most(body_size, point_bytes);
  } else if (encoding == "binary_compressed") {
    fits = at_most(kMaxLzfExpansion * body_size, point_bytes);
  }
  if (!fits) {
    Fail(path, "declares " + std::to_string(num_points) + " points but its " + encoding +
                   " data section is too short for them; the file is truncated or its header "
                   "is wrong, re-export it.");
  }
}

// A PCD header PCL accepted may still declare no field or no point, or a
// compressed block that does not match it (PCL 1.13 then reads past its
// buffer).
void CheckHeader(const std::string& path, const pcl::PCLPointCloud2& header, int data_type,
                 std::uint64_t data_index) {
  if (header.fields.empty() || header.point_step == 0) {
    Fail(path,
         "could not be parsed as a PCD file (its header declares no fields); check that "
         "it is a valid PCD file.");
  }
  const std::uint64_t num_points = std::uint64_t{header.width} * header.height;
  if (num_points == 0) {
    Fail(path, "holds no points (WIDTH " + std::to_string(header.width) + ", HEIGHT " +
                   std::to_string(header.height) + "); pass a non-empty cloud.");
  }
  for (const pcl::PCLPointField& field : header.fields) {
    if (FieldTypeSize(field.datatype) == 0 ||
        std::uint64_t{field.offset} + std::uint64_t{field.count} * FieldTypeSize(field.datatype) >
            header.point_step) {
      Fail(path, "could not be parsed as a PCD file (field '" + field.name +
                     "' has an invalid SIZE, TYPE or COUNT); check its header.");
    }
  }

  std::error_code error;
  const std::uint64_t file_size = std::filesystem::file_size(path, error);
  const std::uint64_t body_size = (!error && file_size > data_index) ? file_size - data_index : 0;
  const std::uint64_t declared_bytes = num_points * header.point_step;
  if (data_type == kPcdBinaryCompressed) {
    // The body starts with its compressed and uncompressed sizes.
    std::uint32_t sizes[2] = {0, 0};
    std::ifstream in(path, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(data_index));
    in.read(reinterpret_cast<char*>(sizes), sizeof(sizes));
    const std::uint64_t compressed = sizes[0];
    const std::uint64_t uncompressed = sizes[1];
    if (!in || compressed + sizeof(sizes) > body_size || uncompressed != declared_bytes ||
        uncompressed > kMaxLzfExpansion * compressed) {
      Fail(path, "has a compressed data section that does not match its header (" +
                     std::to_string(declared_bytes) + " bytes declared, " +
                     std::to_string(uncompressed) + " stored); the file is corrupt, re-export it.");
    }
  }
}

double ReadCoordinate(const std::uint8_t* point, const CoordinateField& field) {
  if (field.is_double) {
    double value;
    std::memcpy(&value, point + field.offset, sizeof(value));
    return value;
  }
  float value;
  std::memcpy(&value, point + field.offset, sizeof(value));
  return value;
}

}  // namespace

LoadedCloud ReadPointCloud(const std::string& path) {
  CheckReadableFile(path);
  const FileFormat format = DetectFormat(path);
  const char* format_name = format == FileFormat::kPcd ? "PCD" : "PLY";

  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int version = 0;
  int status = -1;
  try {
    if (format == FileFormat::kPcd) {
      pcl::PCDReader reader;
      // PCL 1.13 allocates whatever a header declares, and its read()
      // trusts the field list: vet the header first so a corrupt file fails
      // cleanly instead of exhausting memory or crashing.
      CheckDeclaredSize(path);
      int data_type = 0;
      unsigned int data_index = 0;
      status = reader.readHeader(path, cloud, origin, orientation, version, data_type, data_index);
      if (status >= 0) {
        CheckHeader(path, cloud, data_type, data_index);
        status = reader.read(path, cloud, origin, orientation, version);
      }
    } else {
      pcl::PLYReader reader;
      status = reader.read(path, cloud, origin, orientation, version);
    }
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    Fail(path, std::string("could not be parsed as a ") + format_name + " file (" + e.what() +
                   "); check that it is a valid " + format_name + " file.");
  }
  if (status < 0) {
    Fail(path, std::string("could not be parsed as a ") + format_name + " file (PCL error " +
                   std::to_string(status) + "); check that it is a valid " + format_name +
                   " file.");
  }

  CheckLayout(path, cloud);
  const CoordinateField x_field = FindCoordinate(path, cloud, "x");
  const CoordinateField y_field = FindCoordinate(path, cloud, "y");
  const CoordinateField z_field = FindCoordinate(path, cloud, "z");

  LoadedCloud loaded;
  loaded.width = static_cast<int>(cloud.width);
  loaded.height = static_cast<int>(cloud.height);
  loaded.num_file_points = loaded.width * loaded.height;
  // PLY files carry no VIEWPOINT; the header promises a zero origin for them.
  if (format == FileFormat::kPcd) {
    loaded.sensor_origin = origin.head<3>().cast<double>();
    if (!loaded.sensor_origin.allFinite()) {
      Fail(path,
           "has a non-finite VIEWPOINT translation; fix the header or pass the sensor "
           "origin explicitly.");
    }
  }

  loaded.points.reserve(loaded.num_file_points);
  loaded.source_indices.reserve(loaded.num_file_points);
  Eigen::Vector3d min_corner = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max_corner = -min_corner;
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* row_data = cloud.data.data() + std::size_t{row} * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col) {
      const std::uint8_t* point = row_data + std::size_t{col} * cloud.point_step;
      const Eigen::Vector3d p(ReadCoordinate(point, x_field), ReadCoordinate(point, y_field),
                              ReadCoordinate(point, z_field));
      if (!p.allFinite()) continue;
      loaded.points.push_back(p);
      loaded.source_indices.push_back(static_cast<int>(row * cloud.width + col));
      min_corner = min_corner.cwiseMin(p);
      max_corner = max_corner.cwiseMax(p);
    }
  }

  if (loaded.points.empty()) {
    Fail(path, "has no finite point (" + std::to_string(loaded.num_file_points) +
                   " points, all NaN or infinite); pass a cloud with valid x, y, z values.");
  }
  const double extent_m = (max_corner - min_corner).maxCoeff();
  if (extent_m > kMaxExtentM) {
    std::ostringstream problem;
    problem << "spans " << extent_m << " units, more than " << kMaxExtentM
            << " m: it looks like millimetres; convert it to metres (divide by 1000).";
    Fail(path, problem.str());
  }
  return loaded;
}

}  // namespace sqgrasp
