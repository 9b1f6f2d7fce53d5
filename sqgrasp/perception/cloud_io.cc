#include "sqgrasp/perception/cloud_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sqgrasp/common/atomic_file.h"
#include "sqgrasp/perception/depth_io.h"
#include "sqgrasp/perception/internal/io_util.h"

namespace sqgrasp {
namespace {

enum class FileFormat { kPcd, kPly };

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  throw std::invalid_argument("ReadPointCloud(): '" + path + "' " + problem);
}

// By extension; otherwise by the PLY magic word at the start of the file.
FileFormat DetectFormat(const std::string& path) {
  const std::string extension = internal::LowercaseExtension(path);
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
  // A zero side with a huge other one (a PLY camera viewport of 0 x 2^32 - 1,
  // a fuzzer finding) would loop over billions of empty rows.
  if (num_points == 0) {
    Fail(path, "holds no points (" + std::to_string(cloud.width) + " x " +
                   std::to_string(cloud.height) + "); pass a non-empty cloud.");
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
    Fail(path, "could not be parsed (its header value " + key + " '" + word +
                   "' is not a count); check its header.");
  }
  return value;
}

// The PCD header key that PCL 1.13 sees in a line's first word: it matches
// keys by prefix ("WIDTHS" is WIDTH), in this order; "" for none.
std::string PcdHeaderKey(const std::string& word) {
  static const char* const kKeys[] = {"#",     "VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE",
                                      "COUNT", "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  for (const char* key : kKeys) {
    if (word.compare(0, std::strlen(key), key) == 0) {
      return std::strcmp(key, "COLUMNS") == 0 ? "FIELDS" : key;
    }
  }
  return "";
}

// PCL 1.13 allocates whatever the header declares before it looks at the
// data, so a corrupt WIDTH or POINTS would exhaust memory; and it allocates
// at the POINTS line but writes ascii points with the final point size, so a
// field layout changed after POINTS overflows its buffer (a fuzzer finding).
// This reads the header the way PCL does (keys by prefix; the header goes on
// after DATA while lines start with a key) and rejects repeated keys, a
// point size that changes after POINTS, and sizes the file cannot hold.
void CheckDeclaredSize(const std::string& path) {
  constexpr std::size_t kMaxHeaderBytes = 1 << 20;
  const auto fail = [&path](const std::string& problem) {
    Fail(path, "could not be parsed as a PCD file (" + problem + "); check its header.");
  };
  std::error_code error;
  const std::uint64_t file_size = std::filesystem::file_size(path, error);
  if (error) fail("its size cannot be read");

  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> seen;
  std::uint64_t width = 0, height = 1, points = 0, header_bytes = 0, data_index = 0;
  std::uint64_t num_fields = 0, point_step = 0, point_step_at_points = 0;
  std::vector<std::uint64_t> sizes, counts;
  std::string line, encoding;
  for (bool ended = false; !ended && std::getline(in, line);) {
    header_bytes += line.size() + 1;
    if (line.empty()) continue;
    std::istringstream words(line);
    std::vector<std::string> tokens;
    for (std::string word; words >> word;) tokens.push_back(word);
    const std::string key = PcdHeaderKey(tokens.empty() ? "" : tokens[0]);
    if (key.empty()) {
      ended = true;
      continue;
    }
    if (header_bytes > kMaxHeaderBytes) fail("its header is longer than 1 MiB");
    if (key == "#" || key == "VERSION") continue;
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) fail(key + " appears twice");
    seen.push_back(key);
    // PCL splits header lines at spaces, tabs and CRs only.
    if (line.find_first_of("\v\f") != std::string::npos) {
      fail("its " + key + " line holds control characters");
    }
    const auto value = [&](std::size_t i) {
      if (i >= tokens.size()) fail(key + " has no value");
      return ParseHeaderCount(path, key, tokens[i]);
    };
    if (key == "FIELDS") {
      num_fields = tokens.size() - 1;
      point_step = 4 * num_fields;
    } else if (key == "SIZE" || key == "COUNT") {
      std::vector<std::uint64_t>& values = key == "SIZE" ? sizes : counts;
      for (std::size_t i = 1; i < tokens.size(); ++i) {
        values.push_back(std::min(value(i), kMaxCount));
      }
      point_step = 0;
      for (std::size_t i = 0; i < sizes.size(); ++i) {
        const std::uint64_t count = i < counts.size() ? counts[i] : 1;
        point_step = std::min(point_step + sizes[i] * count, kMaxCount * kMaxCount);
      }
    } else if (key == "WIDTH") {
      width = value(1);
    } else if (key == "HEIGHT") {
      height = value(1);
    } else if (key == "POINTS") {
      points = value(1);
      point_step_at_points = point_step;
    } else if (key == "VIEWPOINT") {
      // PCL reads seven floats and leaves the rest uninitialised when one
      // does not parse (a fuzzer finding, seen by valgrind).
      std::istringstream numbers(line.substr(line.find(tokens[0]) + tokens[0].size()));
      numbers.imbue(std::locale::classic());
      float number = 0.0f;
      for (int i = 0; i < 7; ++i) {
        if (!(numbers >> number)) fail("VIEWPOINT needs 7 numbers: tx ty tz qw qx qy qz");
      }
    } else if (key == "DATA") {
      encoding = tokens.size() > 1 ? tokens[1] : "";
      data_index = header_bytes;
    }
  }
  const auto declared = [&seen](const char* key) {
    return std::find(seen.begin(), seen.end(), key) != seen.end();
  };
  if (!declared("DATA")) fail("it has no DATA line");
  if (declared("POINTS") && point_step_at_points != point_step) {
    fail("POINTS comes before the last of FIELDS, SIZE and COUNT");
  }
  // PCL's defaults for a missing WIDTH or HEIGHT.
  if (!declared("HEIGHT") && width == 0) width = points;

  std::uint64_t values_per_point = 0;
  for (std::size_t i = 0; i < num_fields; ++i) {
    values_per_point += i < counts.size() ? counts[i] : 1;
  }
  // Capped factors keep the product in range; divisions below avoid overflow.
  const std::uint64_t num_points =
      std::max(points, std::min(width, kMaxCount) * std::min(height, kMaxCount));
  if (num_points > 0 && point_step > (std::uint64_t{1} << 32) / num_points) {
    // PCL computes the data size in 32 bits.
    fail("its points would take more than 4 GiB");
  }
  const std::uint64_t body_size = file_size > data_index ? file_size - data_index : 0;
  const auto at_most = [num_points](std::uint64_t bytes, std::uint64_t bytes_per_point) {
    return num_points <= bytes / std::max<std::uint64_t>(bytes_per_point, 1);
  };
  bool fits = true;
  std::string encoding_name = "ascii";
  if (encoding.compare(0, 17, "binary_compressed") == 0) {
    encoding_name = "binary_compressed";
    fits = at_most(kMaxLzfExpansion * body_size, point_step);
  } else if (encoding.compare(0, 6, "binary") == 0) {
    encoding_name = "binary";
    fits = at_most(body_size, point_step);
  } else {
    // Every value takes at least one character and one separator.
    fits = at_most(body_size, values_per_point);
  }
  if (!fits) {
    Fail(path, "declares " + std::to_string(num_points) + " points but its " + encoding_name +
                   " data section is too short for them; the file is truncated or its header "
                   "is wrong, re-export it.");
  }
}

// Bytes of a PLY scalar type, or 0 for an unknown type name.
int PlyTypeSize(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "int32" || type == "uint32" || type == "float" ||
      type == "float32") {
    return 4;
  }
  if (type == "double" || type == "float64") return 8;
  return 0;
}

bool IsUnsignedChar(const std::string& type) { return type == "uchar" || type == "uint8"; }

// One element of a PLY header.
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  // Property names and whether each is a uchar scalar.
  std::vector<std::string> properties;
  std::vector<bool> uchar;
  bool has_list = false;
  // Fewest bytes one instance takes in the body.
  std::uint64_t min_binary_bytes = 0;
};

// PCL 1.13's PLY reader asserts (aborting the process) or allocates whatever
// the header declares when the header is inconsistent: colour channels
// missing or out of order, alpha without colour, list properties in the
// vertex element, indented obj_info lines, obj_info sizes that do not match
// the vertex count, element counts beyond the body. This parses the header without PCL and rejects
// those files; it accepts every well-formed point-cloud PLY.
void CheckPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const auto fail = [&path](const std::string& problem) {
    Fail(path, "could not be parsed as a PLY file (" + problem + "); check that it is a valid " +
                   "PLY point cloud.");
  };
  std::string line;
  std::uint64_t header_bytes = 0;
  std::vector<PlyElement> elements;
  std::string format;
  std::optional<std::uint64_t> num_cols, num_rows;
  bool ended = false;
  for (int line_number = 1; !ended && std::getline(in, line); ++line_number) {
    header_bytes += line.size() + 1;
    if (header_bytes > (1u << 20)) fail("its header is longer than 1 MiB");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // PCL asserts (and aborts) on an indented obj_info line (a fuzzer finding).
    if (!line.empty() && std::isspace(static_cast<unsigned char>(line[0]))) {
      fail("line " + std::to_string(line_number) + " of its header starts with white space");
    }
    std::istringstream words(line);
    std::vector<std::string> tokens;
    for (std::string word; words >> word;) tokens.push_back(word);
    const std::string where = "line " + std::to_string(line_number);
    if (line_number == 1) {
      if (tokens.size() != 1 || tokens[0] != "ply") fail("it does not start with 'ply'");
      continue;
    }
    if (tokens.empty()) continue;
    const std::string& key = tokens[0];
    if (key == "comment") continue;
    if (key == "obj_info") {
      if (tokens.size() >= 3 && (tokens[1] == "num_cols" || tokens[1] == "num_rows")) {
        const std::uint64_t value = ParseHeaderCount(path, "obj_info " + tokens[1], tokens[2]);
        // PCL reads it with atoi().
        if (value > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
          fail("obj_info " + tokens[1] + " " + tokens[2] + " is too large");
        }
        (tokens[1] == "num_cols" ? num_cols : num_rows) = value;
      }
      continue;
    }
    if (key == "format") {
      if (tokens.size() != 3 || !format.empty()) fail(where + " is not one format line");
      format = tokens[1];
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
        fail("unknown format '" + format + "'");
      }
    } else if (key == "element") {
      if (tokens.size() != 3) fail(where + " is not 'element NAME COUNT'");
      PlyElement element;
      element.name = tokens[1];
      element.count = ParseHeaderCount(path, "element " + tokens[1], tokens[2]);
      for (const PlyElement& other : elements) {
        if (other.name == element.name) fail("element '" + element.name + "' appears twice");
      }
      elements.push_back(element);
    } else if (key == "property") {
      if (elements.empty()) fail(where + " declares a property before any element");
      PlyElement& element = elements.back();
      const bool is_list = tokens.size() == 5 && tokens[1] == "list";
      if (!is_list && tokens.size() != 3) fail(where + " is not 'property TYPE NAME'");
      const int size = PlyTypeSize(is_list ? tokens[2] : tokens[1]);
      if (size == 0 || (is_list && PlyTypeSize(tokens[3]) == 0)) {
        fail(where + " has an unknown property type");
      }
      element.properties.push_back(tokens.back());
      element.uchar.push_back(!is_list && IsUnsignedChar(tokens[1]));
      element.has_list = element.has_list || is_list;
      element.min_binary_bytes += static_cast<std::uint64_t>(size);
    } else if (key == "end_header") {
      ended = true;
    } else {
      fail(where + " starts with the unknown keyword '" + key + "'");
    }
  }
  if (!ended) fail("it has no end_header line");
  if (format.empty()) fail("it has no format line");

  std::error_code error;
  const std::uint64_t file_size = std::filesystem::file_size(path, error);
  const std::uint64_t body_size =
      (!error && file_size > header_bytes) ? file_size - header_bytes : 0;
  for (const PlyElement& element : elements) {
    // An ascii value takes at least a character and a separator.
    const std::uint64_t min_bytes =
        format == "ascii" ? 2 * element.properties.size() : element.min_binary_bytes;
    if (element.count > body_size / std::max<std::uint64_t>(min_bytes, 1)) {
      fail("element '" + element.name + "' declares " + std::to_string(element.count) +
           " entries but the data section has " + std::to_string(body_size) + " bytes");
    }
    if (element.name != "vertex") continue;
    if (element.has_list) fail("the vertex element has a list property");
    // PCL sizes the cloud by obj_info num_cols x num_rows when both are set,
    // then stores the vertices in it (and a range_grid maps grid cells to
    // vertices), so the grid must hold every vertex and be no larger than
    // the data.
    if (num_cols.value_or(0) > 0 && num_rows.value_or(0) > 0) {
      std::uint64_t grid_cells = 0;
      for (const PlyElement& other : elements) {
        if (other.name == "range_grid") grid_cells = other.count;
      }
      const std::uint64_t cells = std::min(*num_cols, kMaxCount) * std::min(*num_rows, kMaxCount);
      if (cells < element.count || cells > std::max(element.count, grid_cells)) {
        fail("obj_info num_cols x num_rows is " + std::to_string(*num_cols) + " x " +
             std::to_string(*num_rows) + " for " + std::to_string(element.count) +
             " vertices and " + std::to_string(grid_cells) + " range_grid cells");
      }
    }
    // PCL packs uchar red, green, blue into one rgb value and needs them
    // together and in this order; a uchar alpha must follow them.
    const std::vector<std::string>& names = element.properties;
    const auto is_colour = [&element, &names](std::size_t i, const char* channel) {
      return element.uchar[i] &&
             (names[i] == channel || names[i] == std::string("diffuse_") + channel);
    };
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (is_colour(i, "red")) {
        if (i + 2 >= names.size() || !is_colour(i + 1, "green") || !is_colour(i + 2, "blue")) {
          fail("uchar red is not followed by uchar green and blue");
        }
        i += 2;
        if (i + 1 < names.size() && element.uchar[i + 1] && names[i + 1] == "alpha") ++i;
      } else if (is_colour(i, "green") || is_colour(i, "blue") ||
                 (element.uchar[i] && names[i] == "alpha")) {
        fail("uchar " + names[i] + " is not part of a red, green, blue(, alpha) sequence");
      }
    }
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

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  for (const pcl::PCLPointField& field : cloud.fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

// True when the field's first value lies inside a point record.
bool FitsInPoint(const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& field) {
  const int size = FieldTypeSize(field.datatype);
  return size > 0 && field.count >= 1 &&
         std::uint64_t{field.offset} + static_cast<std::uint64_t>(size) <= cloud.point_step;
}

std::string DescribeField(const pcl::PCLPointField& field) {
  return "'" + field.name + "' field (PCL type " + std::to_string(field.datatype) + ", count " +
         std::to_string(field.count) + ")";
}

// The optional label field: any integer type, or a float holding an integer.
const pcl::PCLPointField* FindLabelField(const std::string& path,
                                         const pcl::PCLPointCloud2& cloud) {
  const pcl::PCLPointField* field = FindField(cloud, "label");
  if (field != nullptr && !FitsInPoint(cloud, *field)) {
    Fail(path, "has a " + DescribeField(*field) +
                   " that does not fit its point record; the header is corrupt, re-export it.");
  }
  return field;
}

template <typename T>
T Load(const std::uint8_t* bytes) {
  T value;
  std::memcpy(&value, bytes, sizeof(value));
  return value;
}

// A label read from a point record; `valid` is false when it is negative,
// fractional, not finite or 2^32 or more.
struct DecodedLabel {
  bool valid = false;
  std::uint32_t value = 0;
  double raw = 0.0;
};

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

// The optional colour field: packed 4-byte `rgba`, else `rgb`.
const pcl::PCLPointField* FindColourField(const std::string& path,
                                          const pcl::PCLPointCloud2& cloud) {
  const pcl::PCLPointField* field = FindField(cloud, "rgba");
  if (field == nullptr) field = FindField(cloud, "rgb");
  if (field == nullptr) return nullptr;
  if (FieldTypeSize(field->datatype) != 4 || !FitsInPoint(cloud, *field)) {
    Fail(path, "has an " + DescribeField(*field) +
                   "; colour must be packed in 4 bytes (rgb as F 4, U 4 or I 4; rgba as U 4): "
                   "repack or drop the field.");
  }
  return field;
}

// A point cloud as PCL read it, with the header sizes checked against the data.
struct RawCloud {
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  FileFormat format = FileFormat::kPcd;
};

RawCloud ReadRawCloud(const std::string& path) {
  CheckReadableFile(path);
  if (internal::LowercaseExtension(path) == ".png") {
    Fail(path,
         "is a depth image, not a point cloud; read it with ReadDepthImage() or "
         "ReadCloudInput() and its intrinsics YAML.");
  }
  RawCloud raw;
  raw.format = DetectFormat(path);
  const char* format_name = raw.format == FileFormat::kPcd ? "PCD" : "PLY";

  pcl::PCLPointCloud2& cloud = raw.blob;
  int version = 0;
  int status = -1;
  try {
    if (raw.format == FileFormat::kPcd) {
      pcl::PCDReader reader;
      // PCL 1.13 allocates whatever a header declares, and its read()
      // trusts the field list: vet the header first so a corrupt file fails
      // cleanly instead of exhausting memory or crashing.
      CheckDeclaredSize(path);
      int data_type = 0;
      unsigned int data_index = 0;
      status = reader.readHeader(path, cloud, raw.origin, raw.orientation, version, data_type,
                                 data_index);
      if (status >= 0) {
        CheckHeader(path, cloud, data_type, data_index);
        status = reader.read(path, cloud, raw.origin, raw.orientation, version);
      }
    } else {
      CheckPlyHeader(path);
      pcl::PLYReader reader;
      status = reader.read(path, cloud, raw.origin, raw.orientation, version);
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
  // PLY files carry no VIEWPOINT; the header promises a zero origin for them.
  if (raw.format == FileFormat::kPly) {
    raw.origin.setZero();
    raw.orientation.setIdentity();
  }
  return raw;
}

// ---------------------------------------------------------------- writing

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

// The output of a PCD/PLY cloud: its fields without `label` and padding, then
// the new label.
std::string EncodeCloud(const std::string& input_path, const RawCloud& raw,
                        const std::vector<std::uint32_t>& labels) {
  const pcl::PCLPointCloud2& cloud = raw.blob;
  std::vector<OutputField> fields;
  std::size_t record_bytes = 0;
  for (const pcl::PCLPointField& field : cloud.fields) {
    if (field.name == "label" || field.name == "_" || field.count == 0) continue;
    const int size = FieldTypeSize(field.datatype);
    const bool valid_name = !field.name.empty() &&
                            std::none_of(field.name.begin(), field.name.end(), [](unsigned char c) {
                              return std::isspace(c) || !std::isprint(c);
                            });
    if (!valid_name || size == 0 ||
        std::uint64_t{field.offset} + std::uint64_t{field.count} * size > cloud.point_step) {
      FailWrite("input '" + input_path + "' has a " + DescribeField(field) +
                " that cannot be written back; re-export the input.");
    }
    fields.push_back({field.name, PcdTypeOf(field.datatype), size, field.count, field.offset});
    record_bytes += std::size_t{field.count} * size;
  }
  fields.push_back({"label", 'U', 4, 1, 0});
  record_bytes += 4;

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

PointCloud ReadPointCloud(const std::string& path) {
  const RawCloud raw = ReadRawCloud(path);
  const pcl::PCLPointCloud2& cloud = raw.blob;
  const CoordinateField x_field = FindCoordinate(path, cloud, "x");
  const CoordinateField y_field = FindCoordinate(path, cloud, "y");
  const CoordinateField z_field = FindCoordinate(path, cloud, "z");
  const pcl::PCLPointField* label_field = FindLabelField(path, cloud);
  const pcl::PCLPointField* colour_field = FindColourField(path, cloud);

  PointCloud loaded;
  loaded.width = static_cast<int>(cloud.width);
  loaded.height = static_cast<int>(cloud.height);
  loaded.num_source_points = loaded.width * loaded.height;
  loaded.sensor_origin = raw.origin.head<3>().cast<double>();
  if (!loaded.sensor_origin.allFinite()) {
    Fail(path,
         "has a non-finite VIEWPOINT translation; fix the header or pass the sensor "
         "origin explicitly.");
  }

  loaded.points.reserve(loaded.num_source_points);
  loaded.source_indices.reserve(loaded.num_source_points);
  if (label_field != nullptr) loaded.labels.reserve(loaded.num_source_points);
  if (colour_field != nullptr) loaded.rgb.reserve(loaded.num_source_points);
  Eigen::Vector3d min_corner = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max_corner = -min_corner;
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* row_data = cloud.data.data() + std::size_t{row} * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col) {
      const std::uint8_t* point = row_data + std::size_t{col} * cloud.point_step;
      const Eigen::Vector3d p(ReadCoordinate(point, x_field), ReadCoordinate(point, y_field),
                              ReadCoordinate(point, z_field));
      // Rejects NaN and +-Inf alike.
      if (!p.allFinite()) continue;
      const int index = static_cast<int>(row * cloud.width + col);
      if (label_field != nullptr) {
        const DecodedLabel label = DecodeLabel(point, *label_field);
        if (!label.valid) {
          std::ostringstream problem;
          problem << "has label " << label.raw << " at point " << index
                  << "; labels must be whole numbers from 0 to 2^32 - 1, fix the label field.";
          Fail(path, problem.str());
        }
        loaded.labels.push_back(label.value);
      }
      if (colour_field != nullptr) {
        loaded.rgb.push_back(Load<std::uint32_t>(point + colour_field->offset) & 0x00FFFFFFu);
      }
      loaded.points.push_back(p);
      loaded.source_indices.push_back(index);
      min_corner = min_corner.cwiseMin(p);
      max_corner = max_corner.cwiseMax(p);
    }
  }

  if (loaded.points.empty()) {
    Fail(path, "has no finite point (" + std::to_string(loaded.num_source_points) +
                   " points, all NaN or infinite); pass a cloud with valid x, y, z values.");
  }
  const double extent_m = (max_corner - min_corner).maxCoeff();
  if (extent_m > internal::kMaxCloudExtentM) {
    std::ostringstream problem;
    problem << "spans " << extent_m << " units, more than " << internal::kMaxCloudExtentM
            << " m: it looks like millimetres; convert it to metres (divide by 1000).";
    Fail(path, problem.str());
  }
  return loaded;
}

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
    RawCloud raw;
    try {
      raw = ReadRawCloud(input_path);
      FindCoordinate(input_path, raw.blob, "x");
      FindCoordinate(input_path, raw.blob, "y");
      FindCoordinate(input_path, raw.blob, "z");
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
