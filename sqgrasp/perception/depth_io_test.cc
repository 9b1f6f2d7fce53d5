#include "sqgrasp/perception/depth_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/testing/png_writer.h"
#include "sqgrasp/testing/scratch_dir.h"

namespace sqgrasp {
namespace {

using test::WritePng;

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr const char* kIntrinsics =
    "width: 4\nheight: 3\nfx: 500.0\nfy: 400.0\ncx: 1.5\ncy: 1.0\ndepth_scale: 0.001\n";

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A 4 x 3 depth image in millimetres with two invalid (zero) pixels.
const std::vector<int>& SampleDepth() {
  static const std::vector<int> depth = {600, 610, 0,   630,  //
                                         640, 650, 660, 670,  //
                                         0,   690, 700, 40000};
  return depth;
}

class DepthIoTest : public test::ScratchDirTest {
 protected:
  // The sample image and its intrinsics; sets png_ and yaml_.
  void WriteSample() {
    png_ = PathOf("depth.png");
    yaml_ = WriteText("camera.yaml", kIntrinsics);
    WritePng(png_, 4, 3, SampleDepth());
  }

  std::string png_;
  std::string yaml_;
};

// Expects `read` to throw std::invalid_argument with a one-line message that
// contains each of `parts`.
template <typename Read>
void ExpectInvalid(Read read, const std::vector<std::string>& parts) {
  try {
    read();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    for (const std::string& part : parts) EXPECT_THAT(message, HasSubstr(part));
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST_F(DepthIoTest, BackProjectsPixelCentresWithThePinholeModel) {
  WriteSample();
  const PointCloud cloud = ReadDepthImage(png_, yaml_);
  EXPECT_EQ(cloud.width, 4);
  EXPECT_EQ(cloud.height, 3);
  EXPECT_EQ(cloud.num_source_points, 12);
  EXPECT_TRUE(cloud.sensor_origin.isZero());
  EXPECT_TRUE(cloud.labels.empty());
  EXPECT_TRUE(cloud.rgb.empty());
  // Zero pixels 2 and 8 are skipped; indices are row-major.
  EXPECT_THAT(cloud.source_indices, ::testing::ElementsAre(0, 1, 3, 4, 5, 6, 7, 9, 10, 11));
  ASSERT_EQ(cloud.points.size(), 10u);
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const int index = cloud.source_indices[i];
    const int u = index % 4;
    const int v = index / 4;
    const double z = SampleDepth()[index] * 0.001;
    SCOPED_TRACE(index);
    EXPECT_DOUBLE_EQ(cloud.points[i].z(), z);
    EXPECT_DOUBLE_EQ(cloud.points[i].x(), (u - 1.5) * z / 500.0);
    EXPECT_DOUBLE_EQ(cloud.points[i].y(), (v - 1.0) * z / 400.0);
  }
  // The pixel at the principal point's row lies on y = 0; values above
  // 2^15 keep their top bit (40000 mm).
  EXPECT_DOUBLE_EQ(cloud.points[3].y(), 0.0);
  EXPECT_DOUBLE_EQ(cloud.points.back().z(), 40.0);
}

TEST_F(DepthIoTest, ReadsInterlacedPngAlike) {
  WriteSample();
  const std::string interlaced = PathOf("interlaced.png");
  WritePng(interlaced, 4, 3, SampleDepth(), 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_ADAM7);
  const PointCloud expected = ReadDepthImage(png_, yaml_);
  const PointCloud actual = ReadDepthImage(interlaced, yaml_);
  EXPECT_EQ(actual.source_indices, expected.source_indices);
  EXPECT_EQ(actual.points, expected.points);
}

TEST_F(DepthIoTest, RejectsEightBitAndColourPngs) {
  yaml_ = WriteText("camera.yaml", kIntrinsics);
  const std::string gray8 = PathOf("gray8.png");
  WritePng(gray8, 4, 3, std::vector<int>(12, 100), 8);
  ExpectInvalid([&] { ReadDepthImage(gray8, yaml_); },
                {"ReadDepthImage()", gray8, "8-bit grayscale", "must be 16-bit grayscale"});
  const std::string rgb16 = PathOf("rgb16.png");
  WritePng(rgb16, 4, 3, std::vector<int>(36, 1000), 16, PNG_COLOR_TYPE_RGB);
  ExpectInvalid([&] { ReadDepthImage(rgb16, yaml_); }, {rgb16, "16-bit RGB"});
}

TEST_F(DepthIoTest, RejectsImageOfAnotherSizeThanTheIntrinsics) {
  WriteSample();
  const std::string yaml = WriteText("other.yaml",
                                     "width: 640\nheight: 480\nfx: 540\nfy: 540\ncx: 320\n"
                                     "cy: 240\ndepth_scale: 0.001\n");
  ExpectInvalid([&] { ReadDepthImage(png_, yaml); },
                {png_, "is 4 x 3 pixels but its intrinsics say 640 x 480"});
}

TEST_F(DepthIoTest, RejectsMissingKeysNamingTheKey) {
  WriteSample();
  for (const std::string key : {"width", "height", "fx", "fy", "cx", "cy", "depth_scale"}) {
    SCOPED_TRACE(key);
    std::string text;
    std::istringstream lines(kIntrinsics);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind(key + ":", 0) != 0) text += line + "\n";
    }
    const std::string yaml = WriteText("missing.yaml", text);
    ExpectInvalid([&] { ReadDepthImage(png_, yaml); },
                  {"ReadDepthIntrinsics()", yaml, "has no key '" + key + "'"});
  }
}

TEST_F(DepthIoTest, RejectsInvalidIntrinsicValues) {
  WriteSample();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"fx: 0", "has fx: 0; it must be positive"},
      {"fy: -400", "has fy: -400; it must be positive"},
      {"depth_scale: 0", "has depth_scale: 0; it must be positive"},
      {"cx: abc", "has cx: 'abc', which is not a finite number"},
      {"cy: .nan", "has cy: '.nan', which is not a finite number"},
      {"width: 4.5", "has width: '4.5'; it must be a positive whole number"},
      {"height: 0", "has height: '0'; it must be a positive whole number"},
      {"fx: [1, 2]", "has a 'fx' that is not a single number"},
  };
  for (const auto& [replacement, problem] : cases) {
    SCOPED_TRACE(replacement);
    const std::string key = replacement.substr(0, replacement.find(':'));
    std::string text;
    std::istringstream lines(kIntrinsics);
    for (std::string line; std::getline(lines, line);) {
      text += (line.rfind(key + ":", 0) == 0 ? replacement : line) + "\n";
    }
    const std::string yaml = WriteText("bad.yaml", text);
    ExpectInvalid([&] { ReadDepthIntrinsics(yaml); }, {yaml, problem});
  }
  ExpectInvalid([&] { ReadDepthIntrinsics(WriteText("list.yaml", "- 1\n- 2\n")); },
                {"is not a YAML map"});
  ExpectInvalid([&] { ReadDepthIntrinsics(WriteText("broken.yaml", "width: [4\n")); },
                {"is not valid YAML"});
}

TEST_F(DepthIoTest, RejectsCorruptAndTruncatedPngs) {
  WriteSample();
  const std::string bytes = ReadBytes(png_);
  const std::size_t idat = bytes.find("IDAT");
  ASSERT_NE(idat, std::string::npos);

  // A flipped byte inside the compressed data breaks the chunk's CRC.
  std::string flipped = bytes;
  flipped[idat + 6] = static_cast<char>(flipped[idat + 6] ^ 0x5A);
  const std::string corrupt = WriteText("corrupt.png", flipped);
  ExpectInvalid([&] { ReadDepthImage(corrupt, yaml_); }, {corrupt, "corrupt", "libpng:"});

  for (const std::size_t length : {std::size_t{8}, std::size_t{20}, idat + 10, bytes.size() - 6}) {
    SCOPED_TRACE(length);
    const std::string truncated = WriteText("truncated.png", bytes.substr(0, length));
    ExpectInvalid([&] { ReadDepthImage(truncated, yaml_); }, {truncated, "corrupt"});
  }

  const std::string not_png = WriteText("text.png", "this is not an image");
  ExpectInvalid([&] { ReadDepthImage(not_png, yaml_); }, {not_png, "is not a PNG file"});
  const std::string empty = WriteText("empty.png", "");
  ExpectInvalid([&] { ReadDepthImage(empty, yaml_); }, {empty, "is not a PNG file"});
}

TEST_F(DepthIoTest, RejectsAllZeroImage) {
  yaml_ = WriteText("camera.yaml", kIntrinsics);
  const std::string zeros = PathOf("zeros.png");
  WritePng(zeros, 4, 3, std::vector<int>(12, 0));
  ExpectInvalid([&] { ReadDepthImage(zeros, yaml_); }, {zeros, "depth 0 (invalid) in every pixel"});
}

TEST_F(DepthIoTest, RejectsDepthScaleThatMakesTheSceneHuge) {
  WriteSample();
  // Millimetre values read as metres: 40 km deep.
  const std::string yaml = WriteText(
      "metres.yaml", "width: 4\nheight: 3\nfx: 500\nfy: 400\ncx: 1.5\ncy: 1\ndepth_scale: 1\n");
  ExpectInvalid([&] { ReadDepthImage(png_, yaml); }, {png_, "check depth_scale"});
}

TEST_F(DepthIoTest, RejectsMissingFiles) {
  WriteSample();
  const std::string no_png = PathOf("no_such.png");
  const std::string no_yaml = PathOf("no_such.yaml");
  ExpectInvalid([&] { ReadDepthImage(no_png, yaml_); }, {no_png, "does not exist"});
  ExpectInvalid([&] { ReadDepthImage(png_, no_yaml); }, {no_yaml, "does not exist"});
  ExpectInvalid([&] { ReadDepthImage(dir_.string(), yaml_); }, {"is not a regular file"});
}

TEST_F(DepthIoTest, ReadCloudInputDispatchesOnTheExtension) {
  WriteSample();
  const PointCloud depth = ReadCloudInput(png_, yaml_);
  EXPECT_EQ(depth.points, ReadDepthImage(png_, yaml_).points);
  ExpectInvalid([&] { ReadCloudInput(png_); }, {"ReadCloudInput()", png_, "intrinsics YAML"});

  const std::string pcd =
      WriteText("cloud.pcd",
                "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 0 1\n0.1 0 1\n");
  EXPECT_EQ(ReadCloudInput(pcd).points.size(), 2u);
  ExpectInvalid([&] { ReadCloudInput(pcd, yaml_); },
                {"ReadCloudInput()", pcd, "intrinsics apply only to depth PNGs"});
  // ReadPointCloud() itself points a PNG to the depth reader.
  ExpectInvalid([&] { ReadPointCloud(png_); }, {png_, "is a depth image"});
}

TEST_F(DepthIoTest, WriteLabelledCloudRoundTripsADepthImage) {
  WriteSample();
  std::vector<std::uint32_t> labels(12);
  for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<std::uint32_t>(7 * i);
  const std::string output = PathOf("labelled.pcd");
  WriteLabelledCloud(png_, labels, output, yaml_);

  const PointCloud depth = ReadDepthImage(png_, yaml_);
  const PointCloud written = ReadPointCloud(output);
  EXPECT_EQ(written.width, 4);
  EXPECT_EQ(written.height, 3);
  EXPECT_EQ(written.num_source_points, 12);
  // Invalid pixels are NaN, so the same points survive in the same order.
  EXPECT_EQ(written.source_indices, depth.source_indices);
  ASSERT_EQ(written.points.size(), depth.points.size());
  ASSERT_EQ(written.labels.size(), depth.points.size());
  for (std::size_t i = 0; i < depth.points.size(); ++i) {
    EXPECT_EQ(written.points[i], depth.points[i].cast<float>().cast<double>());
    EXPECT_EQ(written.labels[i], labels[depth.source_indices[i]]);
  }
  EXPECT_THAT(ReadBytes(output), HasSubstr("FIELDS x y z label\n"));
  EXPECT_THAT(ReadBytes(output), HasSubstr("DATA binary\n"));
}

TEST_F(DepthIoTest, WriteLabelledCloudNeedsIntrinsicsForAPng) {
  WriteSample();
  const std::string output = PathOf("labelled.pcd");
  ExpectInvalid([&] { WriteLabelledCloud(png_, std::vector<std::uint32_t>(12), output); },
                {"WriteLabelledCloud()", png_, "intrinsics"});
  ExpectInvalid([&] { WriteLabelledCloud(png_, std::vector<std::uint32_t>(11), output, yaml_); },
                {"WriteLabelledCloud()", "got 11 labels", "which has 12 points"});
  EXPECT_FALSE(fs::exists(output));
}

}  // namespace
}  // namespace sqgrasp
