#pragma once

// Finding and decoding the fields of PCL point records, for ReadPointCloud(),
// the PCD vetting and WriteLabelledCloud(); defined in point_fields.cc; not
// installed.

#include <pcl/PCLPointCloud2.h>

#include <cstdint>
#include <string>

namespace sqgrasp::internal {

/// Bytes of one value of a PCL field type (pcl::PCLPointField::INT8, ...),
/// or 0 for an unknown type.
int FieldTypeSize(std::uint8_t datatype);

/// "'<name>' field (PCL type <datatype>, count <count>)", for messages.
std::string DescribeField(const pcl::PCLPointField& field);

/// Whether the field has a known type and all its `count` values lie inside
/// a point record of `cloud`.
bool AllValuesFitInPoint(const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& field);

/// Where one coordinate lives inside a point record.
struct CoordinateField {
  std::uint32_t offset = 0;
  bool is_double = false;
};

/// The coordinate field `name` ("x", "y" or "z") of `cloud`.
/// @throws std::invalid_argument (FailRead()) when it is missing, not float
/// or double, or lies outside the point record.
CoordinateField FindCoordinate(const std::string& path, const pcl::PCLPointCloud2& cloud,
                               const std::string& name);

/// The coordinate stored in the point record at `point`, metres.
double ReadCoordinate(const std::uint8_t* point, const CoordinateField& field);

/// The optional label field (any integer type, or a float holding an
/// integer), or nullptr.
/// @throws std::invalid_argument (FailRead()) when it lies outside the point
/// record.
const pcl::PCLPointField* FindLabelField(const std::string& path, const pcl::PCLPointCloud2& cloud);

/// A label read from a point record; `valid` is false when it is negative,
/// fractional, not finite or 2^32 or more (`raw` is then the value read).
struct DecodedLabel {
  bool valid = false;
  std::uint32_t value = 0;
  double raw = 0.0;
};

/// The label stored in the point record at `point`.
DecodedLabel DecodeLabel(const std::uint8_t* point, const pcl::PCLPointField& field);

/// The optional colour field (packed 4-byte `rgba`, else `rgb`), or nullptr.
/// @throws std::invalid_argument (FailRead()) when it is not 4 bytes or lies
/// outside the point record.
const pcl::PCLPointField* FindColourField(const std::string& path,
                                          const pcl::PCLPointCloud2& cloud);

/// The colour stored in the point record at `point`, as 0x00RRGGBB (alpha
/// dropped).
std::uint32_t ReadColour(const std::uint8_t* point, const pcl::PCLPointField& field);

}  // namespace sqgrasp::internal
