#include "sqgrasp/perception/depth_io.h"

#include <png.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sqgrasp/common/assert.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/perception/internal/io_util.h"

namespace sqgrasp {
namespace {

// Largest image accepted, in pixels (8192 x 8192): far beyond any depth
// camera, small enough that the buffers stay under 2 GB.
constexpr std::int64_t kMaxPixels = std::int64_t{1} << 26;
// Largest PNG file read into memory.
constexpr std::uintmax_t kMaxPngFileBytes = std::uintmax_t{1} << 30;

[[noreturn]] void Fail(const char* function, const std::string& path, const std::string& problem) {
  throw std::invalid_argument(std::string(function) + "(): '" + path + "' " + problem);
}

void CheckRegularFile(const char* function, const std::string& path, const std::string& what) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (error || !std::filesystem::exists(status)) {
    Fail(function, path,
         "does not exist; check the path of the " + what +
             " (relative paths start at the current directory).");
  }
  if (!std::filesystem::is_regular_file(status)) {
    Fail(function, path, "is not a regular file; pass the " + what + " file.");
  }
}

// ---------------------------------------------------------------- intrinsics

constexpr const char* kIntrinsicsKeys =
    "width, height, fx, fy, cx, cy and depth_scale (metres per depth unit, 0.001 for "
    "millimetre PNGs)";

YAML::Node IntrinsicsValue(const std::string& path, const YAML::Node& root, const char* key) {
  const YAML::Node node = root[key];
  if (!node) {
    Fail("ReadDepthIntrinsics", path,
         std::string("has no key '") + key + "'; it needs " + kIntrinsicsKeys + ".");
  }
  if (!node.IsScalar()) {
    Fail("ReadDepthIntrinsics", path,
         std::string("has a '") + key + "' that is not a single number; write e.g. '" + key +
             ": 540'.");
  }
  return node;
}

double ReadNumber(const std::string& path, const YAML::Node& root, const char* key) {
  const YAML::Node node = IntrinsicsValue(path, root, key);
  double value = 0.0;
  bool valid = true;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    valid = false;
  }
  if (!valid || !std::isfinite(value)) {
    Fail("ReadDepthIntrinsics", path,
         std::string("has ") + key + ": '" + node.Scalar() + "', which is not a finite number.");
  }
  return value;
}

int ReadSize(const std::string& path, const YAML::Node& root, const char* key) {
  const YAML::Node node = IntrinsicsValue(path, root, key);
  std::int64_t value = 0;
  bool valid = true;
  try {
    value = node.as<std::int64_t>();
  } catch (const YAML::Exception&) {
    valid = false;
  }
  if (!valid || value < 1 || value > kMaxPixels) {
    Fail("ReadDepthIntrinsics", path,
         std::string("has ") + key + ": '" + node.Scalar() +
             "'; it must be a positive whole number of pixels (the depth image's " + key + ").");
  }
  return static_cast<int>(value);
}

// ---------------------------------------------------------------- PNG

// What libpng's callbacks share with the caller.
struct PngStream {
  const unsigned char* data = nullptr;
  std::size_t size = 0;
  std::size_t offset = 0;
  char error[256] = {};
};

// libpng reports errors by longjmp to the setjmp in DecodePngHeader() or
// DecodePngRows(). The jump crosses only libpng's C frames and the trivial
// callbacks below, so it skips no destructor (C++ [csetjmp.syn]); everything
// with a destructor lives in ReadPng(), outside the jump.
void OnPngError(png_structp png, png_const_charp message) {
  auto* stream = static_cast<PngStream*>(png_get_error_ptr(png));
  std::snprintf(stream->error, sizeof(stream->error), "%s", message);
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp /*png*/, png_const_charp /*message*/) {}

void ReadPngBytes(png_structp png, png_bytep out, png_size_t length) {
  auto* stream = static_cast<PngStream*>(png_get_io_ptr(png));
  if (length > stream->size - stream->offset) {
    png_error(png, "the file ends early (truncated)");
  }
  std::memcpy(out, stream->data + stream->offset, length);
  stream->offset += length;
}

bool DecodePngHeader(png_structp png, png_infop info) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_user_limits(png, 1u << 16, 1u << 16);
  png_read_info(png, info);
  return true;
}

bool DecodePngRows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

// Owns libpng's read and info structures.
class PngDecoder {
 public:
  explicit PngDecoder(PngStream* stream)
      : png_(png_create_read_struct(PNG_LIBPNG_VER_STRING, stream, OnPngError, OnPngWarning)) {
    if (png_ != nullptr) {
      info_ = png_create_info_struct(png_);
      png_set_read_fn(png_, stream, ReadPngBytes);
    }
  }
  ~PngDecoder() { png_destroy_read_struct(&png_, &info_, nullptr); }
  PngDecoder(const PngDecoder&) = delete;
  PngDecoder& operator=(const PngDecoder&) = delete;

  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

std::string ColourTypeName(int colour_type) {
  switch (colour_type) {
    case PNG_COLOR_TYPE_GRAY:
      return "grayscale";
    case PNG_COLOR_TYPE_GRAY_ALPHA:
      return "grayscale + alpha";
    case PNG_COLOR_TYPE_PALETTE:
      return "palette";
    case PNG_COLOR_TYPE_RGB:
      return "RGB";
    case PNG_COLOR_TYPE_RGB_ALPHA:
      return "RGBA";
    default:
      return "type " + std::to_string(colour_type);
  }
}

// The depth values of a 16-bit grayscale PNG of the intrinsics' size, row-major.
std::vector<std::uint16_t> ReadPng(const std::string& path, const DepthIntrinsics& intrinsics) {
  CheckRegularFile("ReadDepthImage", path, "depth PNG");
  std::error_code error;
  const std::uintmax_t file_size = std::filesystem::file_size(path, error);
  if (error || file_size > kMaxPngFileBytes) {
    Fail("ReadDepthImage", path,
         "is larger than 1 GiB or its size cannot be read; pass a depth PNG.");
  }
  std::vector<unsigned char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) Fail("ReadDepthImage", path, "cannot be opened for reading; check its permissions.");
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) {
    Fail("ReadDepthImage", path, "is not a PNG file (no PNG signature); pass a 16-bit depth PNG.");
  }

  PngStream stream;
  stream.data = bytes.data();
  stream.size = bytes.size();
  PngDecoder decoder(&stream);
  if (decoder.png() == nullptr || decoder.info() == nullptr) {
    throw std::runtime_error("ReadDepthImage(): libpng could not allocate its decoder");
  }
  if (!DecodePngHeader(decoder.png(), decoder.info())) {
    Fail(
        "ReadDepthImage", path,
        std::string("is a corrupt PNG (libpng: ") + stream.error + "); re-export the depth image.");
  }
  const png_uint_32 width = png_get_image_width(decoder.png(), decoder.info());
  const png_uint_32 height = png_get_image_height(decoder.png(), decoder.info());
  const int bit_depth = png_get_bit_depth(decoder.png(), decoder.info());
  const int colour_type = png_get_color_type(decoder.png(), decoder.info());
  if (colour_type != PNG_COLOR_TYPE_GRAY || bit_depth != 16) {
    Fail("ReadDepthImage", path,
         "is a " + std::to_string(bit_depth) + "-bit " + ColourTypeName(colour_type) +
             " PNG; a depth image must be 16-bit grayscale (depth in units of depth_scale "
             "metres): save the depth map as a 16-bit grayscale PNG.");
  }
  if (width != static_cast<png_uint_32>(intrinsics.camera.width) ||
      height != static_cast<png_uint_32>(intrinsics.camera.height)) {
    Fail("ReadDepthImage", path,
         "is " + std::to_string(width) + " x " + std::to_string(height) +
             " pixels but its intrinsics say " + std::to_string(intrinsics.camera.width) + " x " +
             std::to_string(intrinsics.camera.height) +
             "; pass the intrinsics of this camera (or of this resolution).");
  }

  const std::size_t row_bytes = std::size_t{2} * width;
  std::vector<unsigned char> pixels(row_bytes * height);
  std::vector<png_bytep> rows(height);
  for (png_uint_32 v = 0; v < height; ++v) rows[v] = pixels.data() + v * row_bytes;
  if (!DecodePngRows(decoder.png(), decoder.info(), rows.data())) {
    Fail("ReadDepthImage", path,
         std::string("is a corrupt or truncated PNG (libpng: ") + stream.error +
             "); re-export the depth image.");
  }
  const png_size_t png_row_bytes = png_get_rowbytes(decoder.png(), decoder.info());
  SQGRASP_DEMAND(png_row_bytes == row_bytes, "libpng reads rows of "
                                                 << png_row_bytes << " bytes, not " << row_bytes
                                                 << " (2 bytes a pixel, " << width << " pixels)");

  // PNG stores 16-bit samples big-endian.
  std::vector<std::uint16_t> depth(std::size_t{width} * height);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    depth[i] = static_cast<std::uint16_t>((pixels[2 * i] << 8) | pixels[2 * i + 1]);
  }
  return depth;
}

}  // namespace

DepthIntrinsics ReadDepthIntrinsics(const std::string& yaml_path) {
  CheckRegularFile("ReadDepthIntrinsics", yaml_path, "intrinsics YAML");
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::Exception& e) {
    Fail("ReadDepthIntrinsics", yaml_path,
         std::string("is not valid YAML (") + e.what() + "); write a map with the keys " +
             kIntrinsicsKeys + ".");
  }
  if (!root.IsMap()) {
    Fail("ReadDepthIntrinsics", yaml_path,
         std::string("is not a YAML map; write one with the keys ") + kIntrinsicsKeys + ".");
  }

  DepthIntrinsics intrinsics;
  intrinsics.camera.width = ReadSize(yaml_path, root, "width");
  intrinsics.camera.height = ReadSize(yaml_path, root, "height");
  if (std::int64_t{intrinsics.camera.width} * intrinsics.camera.height > kMaxPixels) {
    Fail("ReadDepthIntrinsics", yaml_path,
         "declares " + std::to_string(intrinsics.camera.width) + " x " +
             std::to_string(intrinsics.camera.height) + " pixels, more than the 2^26 supported.");
  }
  intrinsics.camera.fx = ReadNumber(yaml_path, root, "fx");
  intrinsics.camera.fy = ReadNumber(yaml_path, root, "fy");
  intrinsics.camera.cx = ReadNumber(yaml_path, root, "cx");
  intrinsics.camera.cy = ReadNumber(yaml_path, root, "cy");
  intrinsics.depth_scale = ReadNumber(yaml_path, root, "depth_scale");
  const auto check_positive = [&yaml_path](const char* key, double value, const char* fix) {
    if (!(value > 0.0)) {
      std::ostringstream problem;
      problem << "has " << key << ": " << value << "; it must be positive (" << fix << ").";
      Fail("ReadDepthIntrinsics", yaml_path, problem.str());
    }
  };
  check_positive("fx", intrinsics.camera.fx, "the focal length in pixels");
  check_positive("fy", intrinsics.camera.fy, "the focal length in pixels");
  check_positive("depth_scale", intrinsics.depth_scale,
                 "metres per depth unit, 0.001 for millimetre PNGs");
  return intrinsics;
}

namespace {

// The back-projection of ReadDepthImage() and DepthToCloud(), for either
// sample type: zero, negative and non-finite depths are pixels without a
// return.
template <typename Sample>
PointCloud BackProject(const PinholeCamera& camera, double depth_scale, Span<const Sample> depth,
                       const char* caller, const std::string& source,
                       const std::string& scale_source) {
  PointCloud cloud;
  cloud.width = camera.width;
  cloud.height = camera.height;
  cloud.num_source_points = camera.width * camera.height;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const int index = v * camera.width + u;
      const double z = static_cast<double>(depth[index]) * depth_scale;
      if (!(z > 0.0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p_C((u - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy,
                                z);
      cloud.points.push_back(p_C);
      cloud.source_indices.push_back(index);
    }
  }
  if (cloud.points.empty()) {
    Fail(caller, source,
         "has depth 0 (invalid) in every pixel; pass a depth image with valid measurements.");
  }
  const double extent_m = internal::Extent(cloud.points);
  if (!std::isfinite(extent_m) || extent_m > internal::kMaxCloudExtentM) {
    std::ostringstream problem;
    problem << "spans " << extent_m << " m with depth_scale " << depth_scale << scale_source
            << ", more than " << internal::kMaxCloudExtentM
            << " m: check depth_scale (metres per depth unit, 0.001 for millimetre PNGs).";
    Fail(caller, source, problem.str());
  }
  return cloud;
}

template <typename Sample>
PointCloud CheckedBackProject(const PinholeCamera& camera, double depth_scale,
                              Span<const Sample> depth, const std::string& source) {
  camera.Validate("DepthToCloud");
  if (!(depth_scale > 0.0) || !std::isfinite(depth_scale)) {
    Fail("DepthToCloud", source,
         "has depth_scale " + FormatNumber(depth_scale) +
             "; pass metres per depth unit, finite and positive (0.001 for millimetres).");
  }
  if (static_cast<long long>(depth.size()) != camera.num_pixels()) {
    Fail("DepthToCloud", source,
         "has " + std::to_string(depth.size()) + " depth samples for a " +
             std::to_string(camera.width) + " x " + std::to_string(camera.height) +
             " camera; pass one per pixel, row-major.");
  }
  return BackProject(camera, depth_scale, depth, "DepthToCloud", source, "");
}

}  // namespace

PointCloud DepthToCloud(const PinholeCamera& camera, double depth_scale,
                        Span<const std::uint16_t> depth, const std::string& source) {
  return CheckedBackProject(camera, depth_scale, depth, source);
}

PointCloud DepthToCloud(const PinholeCamera& camera, double depth_scale, Span<const float> depth,
                        const std::string& source) {
  return CheckedBackProject(camera, depth_scale, depth, source);
}

PointCloud DepthToCloud(const PinholeCamera& camera, double depth_scale, Span<const double> depth,
                        const std::string& source) {
  return CheckedBackProject(camera, depth_scale, depth, source);
}

PointCloud ReadDepthImage(const std::string& png_path, const std::string& intrinsics_path) {
  const DepthIntrinsics intrinsics = ReadDepthIntrinsics(intrinsics_path);
  const std::vector<std::uint16_t> depth = ReadPng(png_path, intrinsics);
  return BackProject(intrinsics.camera, intrinsics.depth_scale, Span<const std::uint16_t>(depth),
                     "ReadDepthImage", png_path, " from '" + intrinsics_path + "'");
}

PointCloud ReadCloudInput(const std::string& path, const std::string& intrinsics_path) {
  const bool is_png = internal::LowercaseExtension(path) == ".png";
  if (is_png && intrinsics_path.empty()) {
    Fail("ReadCloudInput", path,
         std::string("is a depth image; pass its intrinsics YAML (keys ") + kIntrinsicsKeys + ").");
  }
  if (!is_png && !intrinsics_path.empty()) {
    Fail("ReadCloudInput", path,
         "is not a .png depth image, yet intrinsics '" + intrinsics_path +
             "' were given; intrinsics apply only to depth PNGs, drop them.");
  }
  return is_png ? ReadDepthImage(path, intrinsics_path) : ReadPointCloud(path);
}

}  // namespace sqgrasp
