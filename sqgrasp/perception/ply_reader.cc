// Reading PLY files: the header is vetted without PCL (PCL 1.13's PLY reader
// aborts the process on some inconsistent headers), then PCL reads the points.

#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/perception/internal/cloud_reader.h"
#include "sqgrasp/perception/internal/header_text.h"

namespace sqgrasp::internal {
namespace {

[[noreturn]] void FailPlyHeader(const std::string& path, const std::string& problem) {
  FailRead(path, "could not be parsed as a PLY file (" + problem + "); check that it is a valid " +
                     "PLY point cloud.");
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

// What a PLY header declares.
struct PlyHeader {
  std::string format;
  std::vector<PlyElement> elements;
  // obj_info num_cols and num_rows, where given.
  std::optional<std::uint64_t> num_cols;
  std::optional<std::uint64_t> num_rows;
  // The cloud size PCL ends up with, following its callbacks in header
  // order: obj_info num_cols/num_rows set the width/height, and the vertex
  // element, when either is still 0, makes them (vertex count) x 1. An
  // obj_info line after the vertex element thus resizes the cloud again.
  std::uint64_t pcl_width = 0;
  std::uint64_t pcl_height = 0;
  // Bytes up to and including the end_header line.
  std::uint64_t header_bytes = 0;
};

// ------------------------------------------------ the header lines

// obj_info num_cols N and obj_info num_rows N (PCL sizes the cloud by them);
// other obj_info lines are free text.
void ReadObjInfo(const std::string& path, const std::vector<std::string>& tokens,
                 PlyHeader* header) {
  if (tokens.size() < 2 || (tokens[1] != "num_cols" && tokens[1] != "num_rows")) return;
  // PCL reads a missing value as 0 and resizes the cloud to nothing, then
  // asserts when it stores the vertices (a fuzzer finding).
  if (tokens.size() < 3) FailPlyHeader(path, "obj_info " + tokens[1] + " has no value");
  const std::uint64_t value = ParseHeaderCount(path, "obj_info " + tokens[1], tokens[2]);
  // PCL reads it with atoi().
  if (value > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    FailPlyHeader(path, "obj_info " + tokens[1] + " " + tokens[2] + " is too large");
  }
  (tokens[1] == "num_cols" ? header->num_cols : header->num_rows) = value;
  (tokens[1] == "num_cols" ? header->pcl_width : header->pcl_height) = value;
}

void ReadFormat(const std::string& path, const std::string& where,
                const std::vector<std::string>& tokens, PlyHeader* header) {
  if (tokens.size() != 3 || !header->format.empty()) {
    FailPlyHeader(path, where + " is not one format line");
  }
  header->format = tokens[1];
  if (header->format != "ascii" && header->format != "binary_little_endian" &&
      header->format != "binary_big_endian") {
    FailPlyHeader(path, "unknown format '" + header->format + "'");
  }
}

void ReadElement(const std::string& path, const std::string& where,
                 const std::vector<std::string>& tokens, PlyHeader* header) {
  if (tokens.size() != 3) FailPlyHeader(path, where + " is not 'element NAME COUNT'");
  PlyElement element;
  element.name = tokens[1];
  element.count = ParseHeaderCount(path, "element " + tokens[1], tokens[2]);
  for (const PlyElement& other : header->elements) {
    if (other.name == element.name) {
      FailPlyHeader(path, "element '" + element.name + "' appears twice");
    }
  }
  if (element.name == "vertex" && (header->pcl_width == 0 || header->pcl_height == 0)) {
    header->pcl_width = element.count;
    header->pcl_height = 1;
  }
  header->elements.push_back(element);
}

void ReadProperty(const std::string& path, const std::string& where,
                  const std::vector<std::string>& tokens, PlyHeader* header) {
  if (header->elements.empty()) {
    FailPlyHeader(path, where + " declares a property before any element");
  }
  PlyElement& element = header->elements.back();
  const bool is_list = tokens.size() == 5 && tokens[1] == "list";
  if (!is_list && tokens.size() != 3) FailPlyHeader(path, where + " is not 'property TYPE NAME'");
  const int size = PlyTypeSize(is_list ? tokens[2] : tokens[1]);
  if (size == 0 || (is_list && PlyTypeSize(tokens[3]) == 0)) {
    FailPlyHeader(path, where + " has an unknown property type");
  }
  element.properties.push_back(tokens.back());
  element.uchar.push_back(!is_list && IsUnsignedChar(tokens[1]));
  element.has_list = element.has_list || is_list;
  element.min_binary_bytes += static_cast<std::uint64_t>(size);
}

// Takes one header line after the first into `header`; returns whether it
// is end_header.
bool ReadPlyHeaderLine(const std::string& path, const std::string& where,
                       const std::vector<std::string>& tokens, PlyHeader* header) {
  if (tokens.empty()) return false;
  const std::string& key = tokens[0];
  if (key == "comment") return false;
  if (key == "obj_info") {
    ReadObjInfo(path, tokens, header);
  } else if (key == "format") {
    ReadFormat(path, where, tokens, header);
  } else if (key == "element") {
    ReadElement(path, where, tokens, header);
  } else if (key == "property") {
    ReadProperty(path, where, tokens, header);
  } else if (key == "end_header") {
    return true;
  } else {
    FailPlyHeader(path, where + " starts with the unknown keyword '" + key + "'");
  }
  return false;
}

// Parses the header up to end_header without PCL.
PlyHeader ScanPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  PlyHeader header;
  bool ended = false;
  std::string line;
  for (int line_number = 1; !ended && std::getline(in, line); ++line_number) {
    header.header_bytes += line.size() + 1;
    if (header.header_bytes > kMaxHeaderBytes) {
      FailPlyHeader(path, "its header is longer than 1 MiB");
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // PCL asserts (and aborts) on an indented obj_info line (a fuzzer finding).
    if (!line.empty() && std::isspace(static_cast<unsigned char>(line[0]))) {
      FailPlyHeader(
          path, "line " + std::to_string(line_number) + " of its header starts with white space");
    }
    const std::vector<std::string> tokens = SplitWords(line);
    if (line_number == 1) {
      if (tokens.size() != 1 || tokens[0] != "ply") {
        FailPlyHeader(path, "it does not start with 'ply'");
      }
      continue;
    }
    ended = ReadPlyHeaderLine(path, "line " + std::to_string(line_number), tokens, &header);
  }
  if (!ended) FailPlyHeader(path, "it has no end_header line");
  if (header.format.empty()) FailPlyHeader(path, "it has no format line");
  return header;
}

// ------------------------------------------------ the elements

// PCL allocates the count an element declares: the body must be able to
// hold it.
void CheckElementFitsBody(const std::string& path, const PlyHeader& header,
                          const PlyElement& element, std::uint64_t body_size) {
  // An ascii value takes at least a character and a separator.
  const std::uint64_t min_bytes =
      header.format == "ascii" ? 2 * element.properties.size() : element.min_binary_bytes;
  if (element.count > body_size / std::max<std::uint64_t>(min_bytes, 1)) {
    FailPlyHeader(path, "element '" + element.name + "' declares " + std::to_string(element.count) +
                            " entries but the data section has " + std::to_string(body_size) +
                            " bytes");
  }
}

// PCL sizes the cloud by obj_info num_cols x num_rows when both are set, then
// stores the vertices in it (and a range_grid maps grid cells to vertices),
// so the grid must hold every vertex and be no larger than the data.
void CheckVertexGrid(const std::string& path, const PlyHeader& header, const PlyElement& vertex) {
  if (header.num_cols.value_or(0) == 0 || header.num_rows.value_or(0) == 0) return;
  std::uint64_t grid_cells = 0;
  for (const PlyElement& other : header.elements) {
    if (other.name == "range_grid") grid_cells = other.count;
  }
  const std::uint64_t cells =
      std::min(*header.num_cols, kMaxHeaderCount) * std::min(*header.num_rows, kMaxHeaderCount);
  if (cells < vertex.count || cells > std::max(vertex.count, grid_cells)) {
    FailPlyHeader(path, "obj_info num_cols x num_rows is " + std::to_string(*header.num_cols) +
                            " x " + std::to_string(*header.num_rows) + " for " +
                            std::to_string(vertex.count) + " vertices and " +
                            std::to_string(grid_cells) + " range_grid cells");
  }
}

// PCL packs uchar red, green, blue into one rgb value and needs them
// together and in this order; a uchar alpha must follow them.
void CheckColourChannels(const std::string& path, const PlyElement& vertex) {
  const std::vector<std::string>& names = vertex.properties;
  const auto is_colour = [&vertex, &names](std::size_t i, const char* channel) {
    return vertex.uchar[i] &&
           (names[i] == channel || names[i] == std::string("diffuse_") + channel);
  };
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (is_colour(i, "red")) {
      if (i + 2 >= names.size() || !is_colour(i + 1, "green") || !is_colour(i + 2, "blue")) {
        FailPlyHeader(path, "uchar red is not followed by uchar green and blue");
      }
      i += 2;
      if (i + 1 < names.size() && vertex.uchar[i + 1] && names[i + 1] == "alpha") ++i;
    } else if (is_colour(i, "green") || is_colour(i, "blue") ||
               (vertex.uchar[i] && names[i] == "alpha")) {
      FailPlyHeader(path,
                    "uchar " + names[i] + " is not part of a red, green, blue(, alpha) sequence");
    }
  }
}

// PCL stores vertex k at row k of a cloud of pcl_width x pcl_height points
// and asserts (aborting the process) past its end: an obj_info size given
// after the vertex element, or only one of the two, can leave it too small.
void CheckPclCloudHoldsVertices(const std::string& path, const PlyHeader& header,
                                const PlyElement& vertex) {
  if (header.pcl_width * header.pcl_height >= vertex.count) return;
  FailPlyHeader(path, "obj_info num_cols and num_rows make a " + std::to_string(header.pcl_width) +
                          " x " + std::to_string(header.pcl_height) + " cloud for " +
                          std::to_string(vertex.count) + " vertices");
}

// PCL 1.13's PLY reader asserts (aborting the process) or allocates whatever
// the header declares when the header is inconsistent: colour channels
// missing or out of order, alpha without colour, list properties in the
// vertex element, indented obj_info lines, obj_info sizes that do not match
// the vertex count, element counts beyond the body. This parses the header
// without PCL and rejects those files; it accepts every well-formed
// point-cloud PLY.
void CheckPlyHeader(const std::string& path) {
  const PlyHeader header = ScanPlyHeader(path);
  const std::uint64_t body_size = BytesAfter(FileSizeOrZero(path), header.header_bytes);
  for (const PlyElement& element : header.elements) {
    CheckElementFitsBody(path, header, element, body_size);
    if (element.name != "vertex") continue;
    if (element.has_list) FailPlyHeader(path, "the vertex element has a list property");
    CheckVertexGrid(path, header, element);
    CheckPclCloudHoldsVertices(path, header, element);
    CheckColourChannels(path, element);
  }
}

}  // namespace

RawCloud ReadPly(const std::string& path) {
  RawCloud raw;
  RunPclReader(path, "PLY", [&path, &raw] {
    CheckPlyHeader(path);
    pcl::PLYReader reader;
    int version = 0;
    return reader.read(path, raw.blob, raw.origin, raw.orientation, version);
  });
  // PLY files carry no VIEWPOINT; the header promises a zero origin for them.
  raw.origin.setZero();
  raw.orientation.setIdentity();
  return raw;
}

}  // namespace sqgrasp::internal
