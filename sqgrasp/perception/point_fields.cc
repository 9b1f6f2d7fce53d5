#include "sqgrasp/perception/internal/point_fields.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "sqgrasp/perception/internal/cloud_reader.h"

namespace sqgrasp::internal {
namespace {

template <typename T>
T Load(const std::uint8_t* bytes) {
  T value;
  std::memcpy(&value, bytes, sizeof(value));
  return value;
}

std::string FieldNames(const pcl::PCLPointCloud2& cloud) {
  std::string names;
  for (const pcl::PCLPointField& field : cloud.fields) {
    names += (names.empty() ? "" : " ") + field.name;
  }
  return names.empty() ? "none" : names;
}

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  for (const pcl::PCLPointField& field : cloud.fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

// True when the field's first value lies inside a point record.
bool FirstValueFitsInPoint(const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& field) {
  const int size = FieldTypeSize(field.datatype);
  return size > 0 && field.count >= 1 &&
         std::uint64_t{field.offset} + static_cast<std::uint64_t>(size) <= cloud.point_step;
}

}  // namespace

int FieldTypeSize(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::BOOL:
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
    case pcl::PCLPointField::INT64:
    case pcl::PCLPointField::UINT64:
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

std::string DescribeField(const pcl::PCLPointField& field) {
  return "'" + field.name + "' field (PCL type " + std::to_string(field.datatype) + ", count " +
         std::to_string(field.count) + ")";
}

bool AllValuesFitInPoint(const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& field) {
  const int size = FieldTypeSize(field.datatype);
  return size > 0 &&
         std::uint64_t{field.offset} + std::uint64_t{field.count} * size <= cloud.point_step;
}

CoordinateField FindCoordinate(const std::string& path, const pcl::PCLPointCloud2& cloud,
                               const std::string& name) {
  const pcl::PCLPointField* field = FindField(cloud, name);
  if (field == nullptr) {
    FailRead(path, "has no '" + name + "' field (fields: " + FieldNames(cloud) +
                       "); it needs x, y and z coordinates in metres.");
  }
  if (field->datatype != pcl::PCLPointField::FLOAT32 &&
      field->datatype != pcl::PCLPointField::FLOAT64) {
    FailRead(path, "has a '" + name + "' field of PCL type " + std::to_string(field->datatype) +
                       "; only float (F 4) and double (F 8) coordinates are supported, convert "
                       "the cloud to float coordinates in metres.");
  }
  if (!FirstValueFitsInPoint(cloud, *field)) {
    FailRead(path, "declares field '" + name + "' at byte " + std::to_string(field->offset) +
                       " beyond its point size of " + std::to_string(cloud.point_step) +
                       " bytes; the header is corrupt, re-export the file.");
  }
  return {field->offset, field->datatype == pcl::PCLPointField::FLOAT64};
}

double ReadCoordinate(const std::uint8_t* point, const CoordinateField& field) {
  if (field.is_double) return Load<double>(point + field.offset);
  return Load<float>(point + field.offset);
}

const pcl::PCLPointField* FindLabelField(const std::string& path,
                                         const pcl::PCLPointCloud2& cloud) {
  const pcl::PCLPointField* field = FindField(cloud, "label");
  if (field != nullptr && !FirstValueFitsInPoint(cloud, *field)) {
    FailRead(path, "has a " + DescribeField(*field) +
                       " that does not fit its point record; the header is corrupt, re-export it.");
  }
  return field;
}

DecodedLabel DecodeLabel(const std::uint8_t* point, const pcl::PCLPointField& field) {
  constexpr double kMaxLabel = std::numeric_limits<std::uint32_t>::max();
  const std::uint8_t* bytes = point + field.offset;
  const auto from_integer = [](auto value) {
    DecodedLabel label;
    label.raw = static_cast<double>(value);
    label.valid = value >= 0 && static_cast<std::uint64_t>(value) <= kMaxLabel;
    if (label.valid) label.value = static_cast<std::uint32_t>(value);
    return label;
  };
  const auto from_float = [](double value) {
    DecodedLabel label;
    label.raw = value;
    label.valid =
        std::isfinite(value) && value >= 0.0 && value <= kMaxLabel && value == std::floor(value);
    if (label.valid) label.value = static_cast<std::uint32_t>(value);
    return label;
  };
  switch (field.datatype) {
    case pcl::PCLPointField::BOOL:
    case pcl::PCLPointField::UINT8:
      return from_integer(Load<std::uint8_t>(bytes));
    case pcl::PCLPointField::INT8:
      return from_integer(Load<std::int8_t>(bytes));
    case pcl::PCLPointField::UINT16:
      return from_integer(Load<std::uint16_t>(bytes));
    case pcl::PCLPointField::INT16:
      return from_integer(Load<std::int16_t>(bytes));
    case pcl::PCLPointField::UINT32:
      return from_integer(Load<std::uint32_t>(bytes));
    case pcl::PCLPointField::INT32:
      return from_integer(Load<std::int32_t>(bytes));
    case pcl::PCLPointField::UINT64:
      return from_integer(Load<std::uint64_t>(bytes));
    case pcl::PCLPointField::INT64:
      return from_integer(Load<std::int64_t>(bytes));
    case pcl::PCLPointField::FLOAT32:
      return from_float(Load<float>(bytes));
    default:
      return from_float(Load<double>(bytes));
  }
}

const pcl::PCLPointField* FindColourField(const std::string& path,
                                          const pcl::PCLPointCloud2& cloud) {
  const pcl::PCLPointField* field = FindField(cloud, "rgba");
  if (field == nullptr) field = FindField(cloud, "rgb");
  if (field == nullptr) return nullptr;
  if (FieldTypeSize(field->datatype) != 4 || !FirstValueFitsInPoint(cloud, *field)) {
    FailRead(path, "has an " + DescribeField(*field) +
                       "; colour must be packed in 4 bytes (rgb as F 4, U 4 or I 4; rgba as U 4): "
                       "repack or drop the field.");
  }
  return field;
}

std::uint32_t ReadColour(const std::uint8_t* point, const pcl::PCLPointField& field) {
  return Load<std::uint32_t>(point + field.offset) & 0x00FFFFFFu;
}

}  // namespace sqgrasp::internal
