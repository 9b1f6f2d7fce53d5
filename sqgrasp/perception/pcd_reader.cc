// Reading PCD files: the header is vetted before PCL 1.13 sees it (the
// header text, then the header PCL parsed), then PCL reads the points.

#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <locale>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "sqgrasp/perception/internal/cloud_reader.h"
#include "sqgrasp/perception/internal/header_text.h"
#include "sqgrasp/perception/internal/point_fields.h"

namespace sqgrasp::internal {
namespace {

// readHeader()'s code for a binary_compressed body.
constexpr int kPcdBinaryCompressed = 2;
// LZF turns at most 3 input bytes into 264 output bytes: a body that claims
// to expand more than this is corrupt, however it was written.
constexpr std::uint64_t kMaxLzfExpansion = 256;

[[noreturn]] void FailPcdHeader(const std::string& path, const std::string& problem) {
  FailRead(path, "could not be parsed as a PCD file (" + problem + "); check its header.");
}

// ------------------------------------------------ the header text, as PCL reads it

// What a PCD header declares, read the way PCL 1.13 reads it.
struct PcdHeader {
  // The keys met, in order, each once (comments and VERSION left out).
  std::vector<std::string> keys;
  std::uint64_t width = 0;
  std::uint64_t height = 1;
  std::uint64_t points = 0;
  std::uint64_t num_fields = 0;
  // SIZE and COUNT per field, each capped at kMaxHeaderCount.
  std::vector<std::uint64_t> sizes;
  std::vector<std::uint64_t> counts;
  // Bytes of a point record as PCL computes it: 4 per field after FIELDS,
  // then the sum of SIZE x COUNT.
  std::uint64_t point_step = 0;
  // point_step when POINTS was read (PCL allocates then).
  std::uint64_t point_step_at_points = 0;
  // The DATA line's encoding word, and the bytes of the header up to it.
  std::string encoding;
  std::uint64_t data_index = 0;

  bool Declares(const std::string& key) const {
    return std::find(keys.begin(), keys.end(), key) != keys.end();
  }
};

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

// PCL's point size: the sum of SIZE x COUNT (COUNT 1 where it is missing),
// capped at kMaxHeaderCount^2.
std::uint64_t PointStepOf(const std::vector<std::uint64_t>& sizes,
                          const std::vector<std::uint64_t>& counts) {
  std::uint64_t point_step = 0;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const std::uint64_t count = i < counts.size() ? counts[i] : 1;
    point_step = std::min(point_step + sizes[i] * count, kMaxHeaderCount * kMaxHeaderCount);
  }
  return point_step;
}

// PCL reads seven floats and leaves the rest uninitialised when one does not
// parse (a fuzzer finding, seen by valgrind).
void CheckViewpoint(const std::string& path, const std::string& line, const std::string& word) {
  std::istringstream numbers(line.substr(line.find(word) + word.size()));
  numbers.imbue(std::locale::classic());
  float number = 0.0f;
  for (int i = 0; i < 7; ++i) {
    if (!(numbers >> number))
      FailPcdHeader(path, "VIEWPOINT needs 7 numbers: tx ty tz qw qx qy qz");
  }
}

// Takes the value of one header line (its key `key` met for the first time)
// into `header`; `header_bytes` counts the header up to this line.
void ReadPcdHeaderValue(const std::string& path, const std::string& key, const std::string& line,
                        const std::vector<std::string>& tokens, std::uint64_t header_bytes,
                        PcdHeader* header) {
  const auto value = [&](std::size_t i) {
    if (i >= tokens.size()) FailPcdHeader(path, key + " has no value");
    return ParseHeaderCount(path, key, tokens[i]);
  };
  if (key == "FIELDS") {
    header->num_fields = tokens.size() - 1;
    header->point_step = 4 * header->num_fields;
  } else if (key == "SIZE" || key == "COUNT") {
    std::vector<std::uint64_t>& values = key == "SIZE" ? header->sizes : header->counts;
    for (std::size_t i = 1; i < tokens.size(); ++i) {
      values.push_back(std::min(value(i), kMaxHeaderCount));
    }
    header->point_step = PointStepOf(header->sizes, header->counts);
  } else if (key == "WIDTH") {
    header->width = value(1);
  } else if (key == "HEIGHT") {
    header->height = value(1);
  } else if (key == "POINTS") {
    header->points = value(1);
    header->point_step_at_points = header->point_step;
  } else if (key == "VIEWPOINT") {
    CheckViewpoint(path, line, tokens[0]);
  } else if (key == "DATA") {
    header->encoding = tokens.size() > 1 ? tokens[1] : "";
    header->data_index = header_bytes;
  }
}

// Reads the header the way PCL does: keys by prefix, and the header goes on
// after DATA while lines start with a key. Rejects repeated keys, control
// characters PCL would not split at, and values that are not counts.
PcdHeader ScanPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  PcdHeader header;
  std::uint64_t header_bytes = 0;
  for (std::string line; std::getline(in, line);) {
    header_bytes += line.size() + 1;
    if (line.empty()) continue;
    const std::vector<std::string> tokens = SplitWords(line);
    const std::string key = PcdHeaderKey(tokens.empty() ? "" : tokens[0]);
    if (key.empty()) break;
    if (header_bytes > kMaxHeaderBytes) FailPcdHeader(path, "its header is longer than 1 MiB");
    if (key == "#" || key == "VERSION") continue;
    if (header.Declares(key)) FailPcdHeader(path, key + " appears twice");
    header.keys.push_back(key);
    // PCL splits header lines at spaces, tabs and CRs only.
    if (line.find_first_of("\v\f") != std::string::npos) {
      FailPcdHeader(path, "its " + key + " line holds control characters");
    }
    ReadPcdHeaderValue(path, key, line, tokens, header_bytes, &header);
  }
  return header;
}

// The number of points PCL will allocate for: POINTS, or WIDTH x HEIGHT with
// PCL's default for a missing WIDTH, whichever is larger (factors capped).
std::uint64_t DeclaredNumPoints(const PcdHeader& header) {
  const std::uint64_t width =
      (!header.Declares("HEIGHT") && header.width == 0) ? header.points : header.width;
  return std::max(header.points,
                  std::min(width, kMaxHeaderCount) * std::min(header.height, kMaxHeaderCount));
}

// Values in one point record: the sum of COUNT (1 where it is missing) over
// the fields.
std::uint64_t ValuesPerPoint(const PcdHeader& header) {
  std::uint64_t values_per_point = 0;
  for (std::size_t i = 0; i < header.num_fields; ++i) {
    values_per_point += i < header.counts.size() ? header.counts[i] : 1;
  }
  return values_per_point;
}

// The declared points must fit PCL's 32-bit data size and the data section.
void CheckDataSectionHoldsPoints(const std::string& path, const PcdHeader& header,
                                 std::uint64_t file_size) {
  const std::uint64_t num_points = DeclaredNumPoints(header);
  // Divisions, not products, avoid overflow.
  if (num_points > 0 && header.point_step > (std::uint64_t{1} << 32) / num_points) {
    // PCL computes the data size in 32 bits.
    FailPcdHeader(path, "its points would take more than 4 GiB");
  }
  const std::uint64_t body_size = BytesAfter(file_size, header.data_index);
  // What the body can hold, and the fewest bytes of it one point takes.
  std::string encoding_name = "ascii";
  std::uint64_t capacity = body_size;
  // Every ascii value takes at least one character and one separator.
  std::uint64_t bytes_per_point = ValuesPerPoint(header);
  if (header.encoding.compare(0, 17, "binary_compressed") == 0) {
    encoding_name = "binary_compressed";
    capacity = kMaxLzfExpansion * body_size;
    bytes_per_point = header.point_step;
  } else if (header.encoding.compare(0, 6, "binary") == 0) {
    encoding_name = "binary";
    bytes_per_point = header.point_step;
  }
  if (num_points > capacity / std::max<std::uint64_t>(bytes_per_point, 1)) {
    FailRead(path, "declares " + std::to_string(num_points) + " points but its " + encoding_name +
                       " data section is too short for them; the file is truncated or its "
                       "header is wrong, re-export it.");
  }
}

// PCL 1.13 allocates whatever the header declares before it looks at the
// data, so a corrupt WIDTH or POINTS would exhaust memory; and it allocates
// at the POINTS line but writes ascii points with the final point size, so a
// field layout changed after POINTS overflows its buffer (a fuzzer finding).
// This rejects such headers, and sizes the file cannot hold, before PCL
// reads the file.
void CheckDeclaredSize(const std::string& path) {
  std::error_code error;
  const std::uint64_t file_size = std::filesystem::file_size(path, error);
  if (error) FailPcdHeader(path, "its size cannot be read");
  const PcdHeader header = ScanPcdHeader(path);
  if (!header.Declares("DATA")) FailPcdHeader(path, "it has no DATA line");
  if (header.Declares("POINTS") && header.point_step_at_points != header.point_step) {
    FailPcdHeader(path, "POINTS comes before the last of FIELDS, SIZE and COUNT");
  }
  // PCL 1.13 drops a field whose COUNT is 0 but keeps the SIZE list as it
  // is, so every later field takes its neighbour's SIZE: a SIZE of 2^32 - 1
  // on the dropped field made it allocate 2 GiB for six points (a fuzzer
  // finding). Such a file is corrupt.
  for (std::size_t i = 0; i < header.counts.size() && i < header.num_fields; ++i) {
    if (header.counts[i] == 0) {
      FailPcdHeader(
          path, "field " + std::to_string(i + 1) + " has COUNT 0, and a COUNT must be at least 1");
    }
  }
  CheckDataSectionHoldsPoints(path, header, file_size);
}

// ------------------------------------------------ the header PCL parsed

// The body of a binary_compressed file starts with its compressed and
// uncompressed sizes; they must match the header and the file (PCL 1.13
// reads past its buffer otherwise).
void CheckCompressedSizes(const std::string& path, std::uint64_t data_index,
                          std::uint64_t declared_bytes) {
  const std::uint64_t body_size = BytesAfter(FileSizeOrZero(path), data_index);
  std::uint32_t sizes[2] = {0, 0};
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(data_index));
  in.read(reinterpret_cast<char*>(sizes), sizeof(sizes));
  const std::uint64_t compressed = sizes[0];
  const std::uint64_t uncompressed = sizes[1];
  if (!in || compressed + sizeof(sizes) > body_size || uncompressed != declared_bytes ||
      uncompressed > kMaxLzfExpansion * compressed) {
    FailRead(path, "has a compressed data section that does not match its header (" +
                       std::to_string(declared_bytes) + " bytes declared, " +
                       std::to_string(uncompressed) +
                       " stored); the file is corrupt, re-export it.");
  }
}

// A PCD header PCL accepted may still declare no field or no point, or a
// compressed block that does not match it.
void CheckHeader(const std::string& path, const pcl::PCLPointCloud2& header, int data_type,
                 std::uint64_t data_index) {
  if (header.fields.empty() || header.point_step == 0) {
    FailRead(path,
             "could not be parsed as a PCD file (its header declares no fields); check that "
             "it is a valid PCD file.");
  }
  const std::uint64_t num_points = std::uint64_t{header.width} * header.height;
  if (num_points == 0) {
    FailRead(path, "holds no points (WIDTH " + std::to_string(header.width) + ", HEIGHT " +
                       std::to_string(header.height) + "); pass a non-empty cloud.");
  }
  for (const pcl::PCLPointField& field : header.fields) {
    if (!AllValuesFitInPoint(header, field)) {
      FailRead(path, "could not be parsed as a PCD file (field '" + field.name +
                         "' has an invalid SIZE, TYPE or COUNT); check its header.");
    }
  }
  if (data_type == kPcdBinaryCompressed) {
    CheckCompressedSizes(path, data_index, num_points * header.point_step);
  }
}

}  // namespace

RawCloud ReadPcd(const std::string& path) {
  RawCloud raw;
  RunPclReader(path, "PCD", [&path, &raw] {
    // PCL 1.13 allocates whatever a header declares, and its read() trusts
    // the field list: vet the header first so a corrupt file fails cleanly
    // instead of exhausting memory or crashing.
    CheckDeclaredSize(path);
    pcl::PCDReader reader;
    int version = 0;
    int data_type = 0;
    unsigned int data_index = 0;
    const int status = reader.readHeader(path, raw.blob, raw.origin, raw.orientation, version,
                                         data_type, data_index);
    if (status < 0) return status;
    CheckHeader(path, raw.blob, data_type, data_index);
    return reader.read(path, raw.blob, raw.origin, raw.orientation, version);
  });
  return raw;
}

}  // namespace sqgrasp::internal
