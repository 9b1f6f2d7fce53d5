// WriteLabelledCloud(): an input cloud (PCD, PLY or depth PNG) written again
// as a binary PCD with a label per point.

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <limits>
#include <locale>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/common/atomic_file.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/perception/depth_io.h"
#include "sqgrasp/perception/internal/cloud_reader.h"
#include "sqgrasp/perception/internal/io_util.h"
#include "sqgrasp/perception/internal/point_fields.h"

namespace sqgrasp {
namespace {

[[noreturn]] void FailWrite(const std::string& problem) {
  throw std::invalid_argument("WriteLabelledCloud(): " + problem);
}

// Rethrows a reader's error as WriteLabelledCloud()'s: "ReadX(): 'in' ..."
// becomes "WriteLabelledCloud(): input 'in' ...".
[[noreturn]] void RethrowAsWriteError(const std::invalid_argument& error) {
  std::string message = error.what();
  const std::size_t prefix_end = message.find("(): ");
  if (prefix_end != std::string::npos) message = "input " + message.substr(prefix_end + 4);
  FailWrite(message);
}

// One field of the output: its bytes in the input record, and its header entry.
struct OutputField {
  std::string name;
  char type = 'F';
  int size = 4;
  std::uint32_t count = 1;
  std::uint32_t input_offset = 0;
};

char PcdTypeOf(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::INT64:
      return 'I';
    case pcl::PCLPointField::FLOAT32:
    case pcl::PCLPointField::FLOAT64:
      return 'F';
    default:
      return 'U';
  }
}

// A binary PCD in memory: header and point records.
std::string EncodePcd(const std::vector<OutputField>& fields, std::uint32_t width,
                      std::uint32_t height, const Eigen::Vector4f& origin,
                      const Eigen::Quaternionf& orientation, const std::vector<char>& data) {
  std::ostringstream header;
  header.imbue(std::locale::classic());
  header.precision(std::numeric_limits<float>::max_digits10);
  header << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const OutputField& field : fields) header << ' ' << field.name;
  header << "\nSIZE";
  for (const OutputField& field : fields) header << ' ' << field.size;
  header << "\nTYPE";
  for (const OutputField& field : fields) header << ' ' << field.type;
  header << "\nCOUNT";
  for (const OutputField& field : fields) header << ' ' << field.count;
  header << "\nWIDTH " << width << "\nHEIGHT " << height << "\nVIEWPOINT " << origin.x() << ' '
         << origin.y() << ' ' << origin.z() << ' ' << orientation.w() << ' ' << orientation.x()
         << ' ' << orientation.y() << ' ' << orientation.z() << "\nPOINTS "
         << std::uint64_t{width} * height << "\nDATA binary\n";
  std::string bytes = header.str();
  bytes.append(data.data(), data.size());
  return bytes;
}

void CheckLabelCount(const std::string& input_path, std::size_t num_labels,
                     std::uint64_t num_source_points) {
  if (num_labels != num_source_points) {
    FailWrite("got " + std::to_string(num_labels) + " labels for '" + input_path + "', which has " +
              std::to_string(num_source_points) +
              " points (NaN ones included); pass one label per file point, row-major.");
  }
}

// The output of a depth image: x y z (NaN for invalid pixels) and the label.
std::string EncodeDepthImage(const PointCloud& cloud, const std::vector<std::uint32_t>& labels) {
  const std::vector<OutputField> fields = {
      {"x", 'F', 4, 1, 0}, {"y", 'F', 4, 1, 0}, {"z", 'F', 4, 1, 0}, {"label", 'U', 4, 1, 0}};
  constexpr std::size_t kRecordBytes = 16;
  std::vector<float> xyz(3 * static_cast<std::size_t>(cloud.num_source_points),
                         std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      xyz[3 * static_cast<std::size_t>(cloud.source_indices[i]) + axis] =
          static_cast<float>(cloud.points[i][axis]);
    }
  }
  std::vector<char> data(kRecordBytes * static_cast<std::size_t>(cloud.num_source_points));
  for (std::size_t i = 0; i < labels.size(); ++i) {
    std::memcpy(&data[kRecordBytes * i], &xyz[3 * i], 12);
    std::memcpy(&data[kRecordBytes * i + 12], &labels[i], 4);
  }
  return EncodePcd(fields, static_cast<std::uint32_t>(cloud.width),
                   static_cast<std::uint32_t>(cloud.height), Eigen::Vector4f::Zero(),
                   Eigen::Quaternionf::Identity(), data);
}

// The fields of a PCD/PLY cloud that are written back: all but `label` and
// padding, then the new label.
std::vector<OutputField> OutputFieldsOf(const std::string& input_path,
                                        const pcl::PCLPointCloud2& cloud) {
  std::vector<OutputField> fields;
  for (const pcl::PCLPointField& field : cloud.fields) {
    if (field.name == "label" || field.name == "_" || field.count == 0) continue;
    const bool valid_name = !field.name.empty() &&
                            std::none_of(field.name.begin(), field.name.end(), [](unsigned char c) {
                              return std::isspace(c) || !std::isprint(c);
                            });
    if (!valid_name || !internal::AllValuesFitInPoint(cloud, field)) {
      FailWrite("input '" + input_path + "' has a " + internal::DescribeField(field) +
                " that cannot be written back; re-export the input.");
    }
    fields.push_back({field.name, PcdTypeOf(field.datatype),
                      internal::FieldTypeSize(field.datatype), field.count, field.offset});
  }
  fields.push_back({"label", 'U', 4, 1, 0});
  return fields;
}

// The output of a PCD/PLY cloud: its fields without `label` and padding, then
// the new label.
std::string EncodeCloud(const std::string& input_path, const internal::RawCloud& raw,
                        const std::vector<std::uint32_t>& labels) {
  const pcl::PCLPointCloud2& cloud = raw.blob;
  const std::vector<OutputField> fields = OutputFieldsOf(input_path, cloud);
  std::size_t record_bytes = 0;
  for (const OutputField& field : fields) record_bytes += std::size_t{field.count} * field.size;

  std::vector<char> data(record_bytes * labels.size());
  char* out = data.data();
  std::size_t index = 0;
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* row_data = cloud.data.data() + std::size_t{row} * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col, ++index) {
      const std::uint8_t* point = row_data + std::size_t{col} * cloud.point_step;
      for (std::size_t f = 0; f + 1 < fields.size(); ++f) {
        const std::size_t bytes = std::size_t{fields[f].count} * fields[f].size;
        std::memcpy(out, point + fields[f].input_offset, bytes);
        out += bytes;
      }
      std::memcpy(out, &labels[index], 4);
      out += 4;
    }
  }
  return EncodePcd(fields, cloud.width, cloud.height, raw.origin, raw.orientation, data);
}

}  // namespace

void WriteLabelledCloud(const std::string& input_path,
                        const std::vector<std::uint32_t>& labels_per_file_point,
                        const std::string& output_path, const std::string& intrinsics_path) {
  const bool is_png = internal::LowercaseExtension(input_path) == ".png";
  if (is_png && intrinsics_path.empty()) {
    FailWrite("input '" + input_path +
              "' is a depth image; pass its intrinsics YAML to write its labels.");
  }
  if (!is_png && !intrinsics_path.empty()) {
    FailWrite("input '" + input_path + "' is not a .png depth image, yet intrinsics '" +
              intrinsics_path + "' were given; drop them.");
  }
  std::string bytes;
  if (is_png) {
    PointCloud cloud;
    try {
      cloud = ReadDepthImage(input_path, intrinsics_path);
    } catch (const std::invalid_argument& error) {
      RethrowAsWriteError(error);
    }
    CheckLabelCount(input_path, labels_per_file_point.size(),
                    static_cast<std::uint64_t>(cloud.num_source_points));
    bytes = EncodeDepthImage(cloud, labels_per_file_point);
  } else {
    internal::RawCloud raw;
    try {
      raw = internal::ReadRawCloud(input_path);
      internal::FindCoordinate(input_path, raw.blob, "x");
      internal::FindCoordinate(input_path, raw.blob, "y");
      internal::FindCoordinate(input_path, raw.blob, "z");
    } catch (const std::invalid_argument& error) {
      RethrowAsWriteError(error);
    }
    CheckLabelCount(input_path, labels_per_file_point.size(),
                    std::uint64_t{raw.blob.width} * raw.blob.height);
    bytes = EncodeCloud(input_path, raw, labels_per_file_point);
  }
  WriteFileAtomically("WriteLabelledCloud()", output_path, bytes);
}

}  // namespace sqgrasp
