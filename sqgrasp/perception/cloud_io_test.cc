#include "sqgrasp/perception/cloud_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "sqgrasp/testing/scratch_dir.h"

namespace sqgrasp {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Each test gets its own empty directory, removed afterwards.
class CloudIoTest : public test::ScratchDirTest {};

// Appends a one-element field to a hand-built cloud.
void AddField(pcl::PCLPointCloud2* blob, const std::string& name, std::uint32_t offset,
              std::uint8_t datatype) {
  pcl::PCLPointField field;
  field.name = name;
  field.offset = offset;
  field.datatype = datatype;
  field.count = 1;
  blob->fields.push_back(field);
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

pcl::PointCloud<pcl::PointXYZ> SmallCloud() {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int i = 0; i < 20; ++i) {
    cloud.push_back(pcl::PointXYZ(0.01f * i, -0.02f * i, 0.5f + 0.003f * i));
  }
  return cloud;
}

// Expects ReadPointCloud(path) to throw std::invalid_argument whose one-line
// message names the file and contains `problem`.
void ExpectReadFails(const std::string& path, const std::string& problem) {
  try {
    ReadPointCloud(path);
    ADD_FAILURE() << "ReadPointCloud(" << path << ") did not throw";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_THAT(message, HasSubstr(path));
    EXPECT_THAT(message, HasSubstr(problem));
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST_F(CloudIoTest, ReadsAsciiBinaryAndCompressedPcdAlike) {
  const pcl::PointCloud<pcl::PointXYZ> cloud = SmallCloud();
  const std::string ascii = PathOf("ascii.pcd");
  const std::string binary = PathOf("binary.pcd");
  const std::string compressed = PathOf("compressed.pcd");
  ASSERT_EQ(pcl::io::savePCDFileASCII(ascii, cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinary(binary, cloud), 0);
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(compressed, cloud), 0);

  for (const std::string& path : {ascii, binary, compressed}) {
    SCOPED_TRACE(path);
    const PointCloud loaded = ReadPointCloud(path);
    ASSERT_EQ(loaded.points.size(), cloud.size());
    EXPECT_EQ(loaded.num_source_points, static_cast<int>(cloud.size()));
    EXPECT_EQ(loaded.width, static_cast<int>(cloud.size()));
    EXPECT_EQ(loaded.height, 1);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      EXPECT_EQ(loaded.source_indices[i], static_cast<int>(i));
      EXPECT_NEAR(loaded.points[i].x(), cloud[i].x, 1e-6);
      EXPECT_NEAR(loaded.points[i].y(), cloud[i].y, 1e-6);
      EXPECT_NEAR(loaded.points[i].z(), cloud[i].z, 1e-6);
    }
    EXPECT_TRUE(loaded.sensor_origin.isZero());
  }
}

TEST_F(CloudIoTest, SkipsNanPointsAndKeepsOrganisedIndices) {
  // An organised 4 x 3 cloud with holes, as a depth camera writes it.
  pcl::PointCloud<pcl::PointXYZ> cloud(4, 3);
  cloud.is_dense = false;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      cloud.at(col, row) = pcl::PointXYZ(0.01f * col, 0.01f * row, 0.6f);
    }
  }
  cloud.at(1, 0) = pcl::PointXYZ(kNaN, kNaN, kNaN);
  cloud.at(3, 1) = pcl::PointXYZ(0.0f, kNaN, 0.6f);
  cloud.at(0, 2).z = std::numeric_limits<float>::infinity();

  for (const bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "binary" : "ascii");
    const std::string path = PathOf(binary ? "organised_bin.pcd" : "organised_ascii.pcd");
    ASSERT_EQ(pcl::io::savePCDFile(path, cloud, binary), 0);
    const PointCloud loaded = ReadPointCloud(path);
    EXPECT_EQ(loaded.width, 4);
    EXPECT_EQ(loaded.height, 3);
    EXPECT_EQ(loaded.num_source_points, 12);
    EXPECT_THAT(loaded.source_indices, ::testing::ElementsAre(0, 2, 3, 4, 5, 6, 9, 10, 11));
    ASSERT_EQ(loaded.points.size(), 9u);
    // Index 6 is (col 2, row 1).
    EXPECT_NEAR(loaded.points[5].x(), 0.02, 1e-6);
    EXPECT_NEAR(loaded.points[5].y(), 0.01, 1e-6);
  }
}

TEST_F(CloudIoTest, ReadsDoubleFieldsInAnyOrderAndOffset) {
  // intensity (F4) | z (F8) | x (F8) | y (F8) | label (U4): 32 bytes a point.
  pcl::PCLPointCloud2 blob;
  const auto add_field = [&blob](const std::string& name, std::uint32_t offset,
                                 std::uint8_t datatype) {
    AddField(&blob, name, offset, datatype);
  };
  add_field("intensity", 0, pcl::PCLPointField::FLOAT32);
  add_field("z", 4, pcl::PCLPointField::FLOAT64);
  add_field("x", 12, pcl::PCLPointField::FLOAT64);
  add_field("y", 20, pcl::PCLPointField::FLOAT64);
  add_field("label", 28, pcl::PCLPointField::UINT32);
  blob.point_step = 32;
  blob.width = 3;
  blob.height = 1;
  blob.row_step = blob.point_step * blob.width;
  blob.is_dense = true;
  blob.data.resize(blob.row_step);
  const double xyz[3][3] = {{0.1, 0.2, 0.3}, {-0.123456789012, 0.5, 0.75}, {0.0, -0.25, 1.5}};
  for (std::uint32_t i = 0; i < blob.width; ++i) {
    std::uint8_t* point = blob.data.data() + i * blob.point_step;
    const float intensity = 7.0f;
    const std::uint32_t label = 42;
    std::memcpy(point, &intensity, 4);
    std::memcpy(point + 4, &xyz[i][2], 8);
    std::memcpy(point + 12, &xyz[i][0], 8);
    std::memcpy(point + 20, &xyz[i][1], 8);
    std::memcpy(point + 28, &label, 4);
  }

  pcl::PCDWriter writer;
  const std::string binary = PathOf("double_bin.pcd");
  const std::string compressed = PathOf("double_compressed.pcd");
  ASSERT_EQ(writer.writeBinary(binary, blob), 0);
  ASSERT_EQ(writer.writeBinaryCompressed(compressed, blob), 0);
  for (const std::string& path : {binary, compressed}) {
    SCOPED_TRACE(path);
    const PointCloud loaded = ReadPointCloud(path);
    ASSERT_EQ(loaded.points.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      // Doubles survive exactly: they are never narrowed to float.
      EXPECT_EQ(loaded.points[i], Eigen::Vector3d(xyz[i][0], xyz[i][1], xyz[i][2]));
    }
  }
}

// Writes `cloud` as ascii (0), binary (1) or binary_compressed (2) PCD.
template <typename Cloud>
int SaveAs(const std::string& path, const Cloud& cloud, int encoding) {
  if (encoding == 0) return pcl::io::savePCDFileASCII(path, cloud);
  if (encoding == 1) return pcl::io::savePCDFileBinary(path, cloud);
  return pcl::io::savePCDFileBinaryCompressed(path, cloud);
}

TEST_F(CloudIoTest, CarriesColourAndLabelPerKeptPoint) {
  pcl::PointCloud<pcl::PointXYZRGBL> cloud(5, 3);
  cloud.is_dense = false;
  for (int i = 0; i < 15; ++i) {
    pcl::PointXYZRGBL& p = cloud[i];
    p.x = 0.01f * i;
    p.y = 0.02f;
    p.z = i % 4 == 1 ? kNaN : 0.7f;
    p.r = static_cast<std::uint8_t>(200 + i);
    p.g = 10;
    p.b = static_cast<std::uint8_t>(30 + i);
    p.a = 128;
    p.label = 3 + 100000u * i;
  }
  for (const int encoding : {0, 1, 2}) {
    SCOPED_TRACE(encoding);
    const std::string path = PathOf("rgbl.pcd");
    ASSERT_EQ(SaveAs(path, cloud, encoding), 0);
    const PointCloud loaded = ReadPointCloud(path);
    ASSERT_EQ(loaded.points.size(), 11u);
    ASSERT_EQ(loaded.labels.size(), loaded.points.size());
    ASSERT_EQ(loaded.rgb.size(), loaded.points.size());
    for (std::size_t k = 0; k < loaded.points.size(); ++k) {
      const int i = loaded.source_indices[k];
      EXPECT_EQ(loaded.labels[k], 3 + 100000u * i);
      // Alpha is dropped: 0x00RRGGBB.
      EXPECT_EQ(loaded.rgb[k], (std::uint32_t{200u + i} << 16) | (10u << 8) | (30u + i));
    }
    EXPECT_NEAR(loaded.points.back().x(), 0.14, 1e-6);
  }
}

TEST_F(CloudIoTest, LeavesLabelsAndColourEmptyWithoutThoseFields) {
  const std::string path = PathOf("xyz.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, SmallCloud()), 0);
  const PointCloud loaded = ReadPointCloud(path);
  EXPECT_EQ(loaded.points.size(), 20u);
  EXPECT_TRUE(loaded.labels.empty());
  EXPECT_TRUE(loaded.rgb.empty());
}

// An ascii PCD with x y z and one more field of the given SIZE, TYPE and value.
std::string PcdWithField(const std::string& name, const std::string& size, const std::string& type,
                         const std::string& value) {
  return "VERSION .7\nFIELDS x y z " + name + "\nSIZE 4 4 4 " + size + "\nTYPE F F F " + type +
         "\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
         "0.1 0.2 0.5 " +
         value + "\nnan nan nan " + value + "\n0.2 0.2 0.5 " + value + "\n";
}

TEST_F(CloudIoTest, ReadsLabelsOfAnyIntegerTypeAndIntegralFloats) {
  const std::vector<std::tuple<std::string, std::string, std::string, std::uint32_t>> cases = {
      {"1", "U", "250", 250},
      {"1", "I", "100", 100},
      {"2", "U", "65535", 65535},
      {"2", "I", "32767", 32767},
      {"4", "U", "4294967295", 4294967295u},
      {"4", "I", "2147483647", 2147483647u},
      {"8", "U", "4000000000", 4000000000u},
      {"8", "I", "12", 12},
      {"4", "F", "7", 7},
      {"8", "F", "123456789", 123456789},
  };
  for (const auto& [size, type, value, expected] : cases) {
    SCOPED_TRACE(type + size + " " + value);
    const PointCloud loaded =
        ReadPointCloud(WriteText("label.pcd", PcdWithField("label", size, type, value)));
    EXPECT_THAT(loaded.labels, ::testing::ElementsAre(expected, expected));
  }
}

TEST_F(CloudIoTest, ThrowsForNegativeFractionalOrTooLargeLabels) {
  ExpectReadFails(WriteText("negative.pcd", PcdWithField("label", "4", "I", "-3")),
                  "has label -3 at point 0; labels must be whole numbers");
  ExpectReadFails(WriteText("fraction.pcd", PcdWithField("label", "4", "F", "2.5")),
                  "has label 2.5 at point 0");
  ExpectReadFails(WriteText("large.pcd", PcdWithField("label", "8", "U", "4294967296")),
                  "has label 4.29497e+09 at point 0");
  ExpectReadFails(WriteText("nan.pcd", PcdWithField("label", "4", "F", "nan")), "has label nan");
}

TEST_F(CloudIoTest, ReadsPackedColourAsFloatOrIntegerAndDropsAlpha) {
  // 0x12345678 as a float's bits, as PCL packs rgb.
  float packed_float;
  const std::uint32_t bits = 0x12345678u;
  std::memcpy(&packed_float, &bits, 4);
  pcl::PointCloud<pcl::PointXYZRGB> float_rgb;
  pcl::PointXYZRGB p;
  p.x = p.y = 0.0f;
  p.z = 1.0f;
  p.rgb = packed_float;
  float_rgb.push_back(p);
  const std::string float_path = PathOf("float_rgb.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(float_path, float_rgb), 0);
  EXPECT_THAT(ReadPointCloud(float_path).rgb, ::testing::ElementsAre(0x345678u));

  for (const auto& [name, type] : std::vector<std::pair<std::string, std::string>>{
           {"rgb", "U"}, {"rgb", "I"}, {"rgba", "U"}}) {
    SCOPED_TRACE(name + " " + type);
    const PointCloud loaded =
        ReadPointCloud(WriteText("colour.pcd", PcdWithField(name, "4", type, "305419896")));
    EXPECT_THAT(loaded.rgb, ::testing::ElementsAre(0x345678u, 0x345678u));
  }
}

TEST_F(CloudIoTest, ThrowsForColourThatIsNotPacked) {
  ExpectReadFails(WriteText("rgb8.pcd", PcdWithField("rgb", "1", "U", "200")),
                  "colour must be packed in 4 bytes");
  ExpectReadFails(WriteText("rgb_double.pcd", PcdWithField("rgb", "8", "F", "1")),
                  "colour must be packed in 4 bytes");
}

TEST_F(CloudIoTest, ReadsPlyColourAlphaAndLabel) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n";
  const std::string rgb =
      WriteText("rgb.ply", header +
                               "property int label\nend_header\n0 0 1 255 128 1 4\n"
                               "nan 0 1 1 2 3 5\n0.1 0 1 10 20 30 6\n");
  const PointCloud loaded = ReadPointCloud(rgb);
  EXPECT_THAT(loaded.rgb, ::testing::ElementsAre(0xFF8001u, 0x0A141Eu));
  EXPECT_THAT(loaded.labels, ::testing::ElementsAre(4u, 6u));
  EXPECT_THAT(loaded.source_indices, ::testing::ElementsAre(0, 2));

  const std::string rgba =
      WriteText("rgba.ply", header +
                                "property uchar alpha\nend_header\n0 0 1 255 128 1 77\n"
                                "0 0 1 1 2 3 255\n0.1 0 1 10 20 30 0\n");
  EXPECT_THAT(ReadPointCloud(rgba).rgb, ::testing::ElementsAre(0xFF8001u, 0x010203u, 0x0A141Eu));
}

TEST_F(CloudIoTest, SkipsInfinitePointsLikeNan) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  pcl::PointCloud<pcl::PointXYZL> cloud(3, 2);
  cloud.is_dense = false;
  for (int i = 0; i < 6; ++i) {
    cloud[i].x = 0.1f * i;
    cloud[i].y = 0.0f;
    cloud[i].z = 1.0f;
    cloud[i].label = 10 + i;
  }
  cloud[1].x = kInf;
  cloud[3].y = -kInf;
  cloud[4].z = kNaN;
  for (const int encoding : {0, 1, 2}) {
    SCOPED_TRACE(encoding);
    const std::string path = PathOf("inf.pcd");
    ASSERT_EQ(SaveAs(path, cloud, encoding), 0);
    const PointCloud loaded = ReadPointCloud(path);
    EXPECT_THAT(loaded.source_indices, ::testing::ElementsAre(0, 2, 5));
    EXPECT_THAT(loaded.labels, ::testing::ElementsAre(10u, 12u, 15u));
  }
  // Double coordinates, and PLY (ascii and binary).
  const std::string doubles =
      WriteText("inf_double.pcd",
                "VERSION .7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                "POINTS 3\nDATA ascii\n0 0 1\ninf 0 1\n0 -inf 1\n");
  EXPECT_THAT(ReadPointCloud(doubles).source_indices, ::testing::ElementsAre(0));
  pcl::PointCloud<pcl::PointXYZ> ply_cloud;
  ply_cloud.push_back(pcl::PointXYZ(0.0f, 0.0f, 1.0f));
  ply_cloud.push_back(pcl::PointXYZ(kInf, 0.0f, 1.0f));
  ply_cloud.push_back(pcl::PointXYZ(0.0f, 0.0f, -kInf));
  ply_cloud.push_back(pcl::PointXYZ(0.1f, 0.0f, 1.0f));
  ply_cloud.is_dense = false;
  const std::string ply = PathOf("inf.ply");
  ASSERT_EQ(pcl::io::savePLYFileBinary(ply, ply_cloud), 0);
  EXPECT_THAT(ReadPointCloud(ply).source_indices, ::testing::ElementsAre(0, 3));
}

TEST_F(CloudIoTest, TakesViewpointTranslationAndIgnoresItsRotation) {
  pcl::PointCloud<pcl::PointXYZ> cloud = SmallCloud();
  cloud.sensor_origin_ = Eigen::Vector4f(0.1f, -0.2f, 0.3f, 0.0f);
  // The meaningless 180° rotation many real files carry (DESIGN.md §2).
  cloud.sensor_orientation_ = Eigen::Quaternionf(0.0f, 1.0f, 0.0f, 0.0f);
  const std::string path = PathOf("viewpoint.pcd");
  ASSERT_EQ(pcl::io::savePCDFileASCII(path, cloud), 0);

  const PointCloud loaded = ReadPointCloud(path);
  EXPECT_TRUE(loaded.sensor_origin.isApprox(Eigen::Vector3d(0.1, -0.2, 0.3), 1e-6));
  ASSERT_EQ(loaded.points.size(), cloud.size());
  EXPECT_NEAR(loaded.points[5].x(), cloud[5].x, 1e-6);
  EXPECT_NEAR(loaded.points[5].y(), cloud[5].y, 1e-6);
  EXPECT_NEAR(loaded.points[5].z(), cloud[5].z, 1e-6);
}

TEST_F(CloudIoTest, ReadsAsciiAndBinaryPly) {
  const pcl::PointCloud<pcl::PointXYZ> cloud = SmallCloud();
  const std::string ascii = PathOf("ascii.ply");
  const std::string binary = PathOf("binary.ply");
  ASSERT_EQ(pcl::io::savePLYFileASCII(ascii, cloud), 0);
  ASSERT_EQ(pcl::io::savePLYFileBinary(binary, cloud), 0);
  for (const std::string& path : {ascii, binary}) {
    SCOPED_TRACE(path);
    const PointCloud loaded = ReadPointCloud(path);
    ASSERT_EQ(loaded.points.size(), cloud.size());
    EXPECT_NEAR(loaded.points[19].z(), cloud[19].z, 1e-5);
    EXPECT_TRUE(loaded.sensor_origin.isZero());
  }
}

TEST_F(CloudIoTest, ReadsOrganisedPlyWithCameraOrRangeGrid) {
  pcl::PointCloud<pcl::PointXYZ> cloud(3, 2);
  for (int i = 0; i < 6; ++i) cloud[i] = pcl::PointXYZ(0.1f * i, 0.0f, 1.0f);
  cloud[1] = pcl::PointXYZ(kNaN, kNaN, kNaN);
  cloud.is_dense = false;
  pcl::PLYWriter writer;
  const std::string camera = PathOf("camera.ply");
  const std::string range_grid = PathOf("range_grid.ply");
  // With a camera element PCL keeps NaN vertices; without one it drops them
  // and writes obj_info num_cols/num_rows and a range_grid.
  ASSERT_EQ(writer.write(camera, cloud, /*binary=*/true, /*use_camera=*/true), 0);
  ASSERT_EQ(writer.write(range_grid, cloud, /*binary=*/false, /*use_camera=*/false), 0);
  ASSERT_THAT(ReadBytes(range_grid), HasSubstr("element range_grid 6"));
  for (const std::string& path : {camera, range_grid}) {
    SCOPED_TRACE(path);
    const PointCloud loaded = ReadPointCloud(path);
    EXPECT_EQ(loaded.width, 3);
    EXPECT_EQ(loaded.height, 2);
    EXPECT_THAT(loaded.source_indices, ::testing::ElementsAre(0, 2, 3, 4, 5));
    EXPECT_NEAR(loaded.points[1].x(), 0.2, 1e-6);
  }
}

TEST(CloudIoSeedTest, FuzzSeedsAreValidClouds) {
  // fuzz/seeds/cloud_reader/ starts the fuzzer from every reader path only while each
  // seed is accepted.
  int num_seeds = 0;
  for (const auto& entry : fs::directory_iterator(std::string(SQGRASP_SOURCE_DIR) +
                                                  "/sqgrasp/fuzz/seeds/cloud_reader")) {
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(ReadPointCloud(entry.path().string()));
    ++num_seeds;
  }
  EXPECT_GE(num_seeds, 8);
}

TEST_F(CloudIoTest, ThrowsForMissingFile) {
  ExpectReadFails(PathOf("no_such_file.pcd"), "does not exist");
}

TEST_F(CloudIoTest, ThrowsForDirectory) { ExpectReadFails(dir_.string(), "not a regular file"); }

TEST_F(CloudIoTest, ThrowsForGarbageFiles) {
  const std::string garbage = "this is not a point cloud\n\x01\x02\x03 at all\n";
  ExpectReadFails(WriteText("garbage.pcd", garbage), "could not be parsed");
  ExpectReadFails(WriteText("garbage.ply", garbage), "could not be parsed");
  ExpectReadFails(WriteText("empty.pcd", ""), "could not be parsed");
}

TEST_F(CloudIoTest, ThrowsForTruncatedBinaryData) {
  const std::string header =
      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
      "WIDTH 1000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1000\nDATA binary\n";
  const std::string path = WriteText("truncated.pcd", header + std::string(20, '\0'));
  EXPECT_THROW(ReadPointCloud(path), std::invalid_argument);
}

TEST_F(CloudIoTest, ThrowsForAsciiDataShorterThanHeader) {
  const std::string text =
      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
      "WIDTH 50\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 50\nDATA ascii\n0.1 0.2\n";
  ExpectReadFails(WriteText("short.pcd", text), "declares 50 points");
}

TEST_F(CloudIoTest, ThrowsForHugeDeclaredSizeWithoutAllocatingIt) {
  // Four billion 12-byte points: reading must fail before allocating 48 GB.
  for (const std::string encoding : {"ascii", "binary", "binary_compressed"}) {
    SCOPED_TRACE(encoding);
    const std::string header =
        "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        "WIDTH 4000000000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4000000000\nDATA " +
        encoding + "\n";
    EXPECT_THROW(ReadPointCloud(WriteText("huge.pcd", header + std::string(64, '\1'))),
                 std::invalid_argument);
  }
}

TEST_F(CloudIoTest, ThrowsWhenCompressedDataDoesNotMatchHeader) {
  // A valid binary_compressed file whose header is edited afterwards to claim
  // more values per point than the compressed block holds.
  const std::string path = PathOf("edited.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path, SmallCloud()), 0);
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t count = text.find("COUNT 1 1 1");
  ASSERT_NE(count, std::string::npos);
  text.replace(count, 11, "COUNT 1 1 3");
  ExpectReadFails(WriteText("edited.pcd", text), "does not match its header");
}

TEST_F(CloudIoTest, ThrowsForHeaderWithoutPoints) {
  const std::string text =
      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
      "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n";
  EXPECT_THROW(ReadPointCloud(WriteText("no_points.pcd", text)), std::invalid_argument);
}

TEST_F(CloudIoTest, ThrowsWithoutXyzFields) {
  const std::string text =
      "VERSION .7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  ExpectReadFails(WriteText("abc.pcd", text), "has no 'x' field (fields: a b c)");
}

TEST_F(CloudIoTest, ThrowsForIntegerCoordinates) {
  const std::string text =
      "VERSION .7\nFIELDS x y z\nSIZE 2 2 2\nTYPE I I I\nCOUNT 1 1 1\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  ExpectReadFails(WriteText("int.pcd", text), "only float");
}

TEST_F(CloudIoTest, ThrowsWhenNoPointIsFinite) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int i = 0; i < 12; ++i) cloud.push_back(pcl::PointXYZ(kNaN, kNaN, kNaN));
  cloud.is_dense = false;
  const std::string path = PathOf("nan.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, cloud), 0);
  ExpectReadFails(path, "has no finite point (12 points");
}

TEST_F(CloudIoTest, ThrowsForMillimetreCloud) {
  // A 6 cm object 0.7 m away, written in millimetres.
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int i = 0; i < 30; ++i) {
    cloud.push_back(pcl::PointXYZ(2.0f * i, -1.0f * i, 700.0f + 0.5f * i));
  }
  const std::string path = PathOf("millimetres.pcd");
  ASSERT_EQ(pcl::io::savePCDFileASCII(path, cloud), 0);
  ExpectReadFails(path, "looks like millimetres; convert it to metres");
}

TEST_F(CloudIoTest, DetectsPlyWithoutExtension) {
  const std::string path = PathOf("cloud.ply");
  ASSERT_EQ(pcl::io::savePLYFileBinary(path, SmallCloud()), 0);
  const std::string renamed = PathOf("cloud.data");
  fs::rename(path, renamed);
  EXPECT_EQ(ReadPointCloud(renamed).points.size(), 20u);
}

// ---------------------------------------------------------------- hostile files

constexpr const char* kXyzHeader =
    "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

TEST_F(CloudIoTest, ThrowsForTruncatedCompressedData) {
  const std::string path = PathOf("compressed.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path, SmallCloud()), 0);
  const std::string bytes = ReadBytes(path);
  const std::size_t body = bytes.find("DATA binary_compressed\n") + 23;
  for (const std::size_t length : {body, body + 4, body + 12, (body + bytes.size()) / 2}) {
    SCOPED_TRACE(length);
    EXPECT_THROW(ReadPointCloud(WriteText("cut.pcd", bytes.substr(0, length))),
                 std::invalid_argument);
  }
}

TEST_F(CloudIoTest, ThrowsForTruncatedPly) {
  const std::string ascii = PathOf("ascii.ply");
  const std::string binary = PathOf("binary.ply");
  ASSERT_EQ(pcl::io::savePLYFileASCII(ascii, SmallCloud()), 0);
  ASSERT_EQ(pcl::io::savePLYFileBinary(binary, SmallCloud()), 0);
  for (const std::string& path : {ascii, binary}) {
    SCOPED_TRACE(path);
    const std::string bytes = ReadBytes(path);
    const std::size_t body = bytes.find("end_header\n") + 11;
    for (const std::size_t length : {body, body + 17, (body + bytes.size()) / 2}) {
      SCOPED_TRACE(length);
      ExpectReadFails(WriteText("cut.ply", bytes.substr(0, length)), "");
    }
  }
}

TEST_F(CloudIoTest, ThrowsWhenPointsDifferFromWidthTimesHeight) {
  const std::string text = std::string(kXyzHeader) +
                           "WIDTH 2\nHEIGHT 2\nPOINTS 5\nDATA ascii\n"
                           "0 0 1\n0 0 1\n0 0 1\n0 0 1\n0 0 1\n";
  ExpectReadFails(WriteText("mismatch.pcd", text), "could not be parsed");
}

TEST_F(CloudIoTest, ThrowsForHugeDeclaredSizesInEveryHeaderField) {
  const std::string body = std::string(64, '\1');
  const std::vector<std::string> headers = {
      "WIDTH 4000000000\nHEIGHT 1\nPOINTS 4000000000\nDATA binary\n",
      "WIDTH 100000000\nPOINTS 100000000\nDATA binary\n",
      "WIDTH 2\nHEIGHT 2000000000\nPOINTS 4000000000\nDATA ascii\n",
      "WIDTH 65536\nHEIGHT 65536\nPOINTS 0\nDATA binary\n",
      "POINTS 3000000000\nDATA binary_compressed\n",
  };
  for (const std::string& header : headers) {
    SCOPED_TRACE(header);
    ExpectReadFails(WriteText("huge.pcd", kXyzHeader + header + body), "");
  }
  const std::string ply_xyz = "property float x\nproperty float y\nproperty float z\nend_header\n";
  const std::vector<std::string> plys = {
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n" + ply_xyz,
      "ply\nformat ascii 1.0\nelement vertex 300000000\n" + ply_xyz,
      "ply\nformat ascii 1.0\nobj_info num_cols 100000\nobj_info num_rows 100000\n"
      "element vertex 3\n" +
          ply_xyz,
      // More vertices than grid cells: PCL asserts while storing them.
      "ply\nformat ascii 1.0\nobj_info num_cols 1\nobj_info num_rows 2\nelement vertex 3\n" +
          ply_xyz,
      "ply\nformat ascii 1.0\nobj_info num_cols 3000000000\nobj_info num_rows 1\n"
      "element vertex 3\n" +
          ply_xyz,
      // An obj_info size after the vertex element resizes PCL's cloud to 2 x 1
      // (a fuzzer finding: PCL asserts while storing the third vertex).
      "ply\nformat ascii 1.0\nelement vertex 3\nobj_info num_cols 2\n" + ply_xyz,
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nobj_info num_cols 1\nobj_info num_rows 1\nend_header\n",
      // An obj_info size without a value: PCL takes it as 0 and asserts while
      // storing the vertices (a fuzzer finding).
      "ply\nformat ascii 1.0\nobj_info num_cols 3\nobj_info num_rows 1\nelement vertex 3\n"
      "obj_info num_cols \n" +
          ply_xyz,
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 4000000000\nproperty list uchar int vertex_indices\n"
      "end_header\n",
  };
  for (const std::string& header : plys) {
    SCOPED_TRACE(header);
    ExpectReadFails(WriteText("huge.ply", header + "0 0 1\n0 0 1\n0 0 1\n"),
                    "could not be parsed as a PLY file");
  }
}

TEST_F(CloudIoTest, ThrowsForUnknownFieldTypesAndSizes) {
  for (const std::string encoding : {"ascii", "binary"}) {
    SCOPED_TRACE(encoding);
    const std::string tail =
        "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA " + encoding + "\n" + std::string(64, '1');
    for (const char* types : {"SIZE 4 4 4\nTYPE F F X\n", "SIZE 4 4 3\nTYPE F F F\n",
                              "SIZE 4 4 16\nTYPE F F F\n", "SIZE 4 4 0\nTYPE F F F\n"}) {
      SCOPED_TRACE(types);
      ExpectReadFails(WriteText("types.pcd", "VERSION .7\nFIELDS x y z\n" + (types + tail)), "");
    }
  }
}

TEST_F(CloudIoTest, ThrowsWhenACoordinateIsMissing) {
  const std::string pcd =
      "VERSION .7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"
      "DATA ascii\n1 2\n3 4\n";
  ExpectReadFails(WriteText("xy.pcd", pcd), "has no 'z' field (fields: x y)");
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float z\n"
      "end_header\n1 2\n3 4\n";
  ExpectReadFails(WriteText("xz.ply", ply), "has no 'y' field (fields: x z)");
}

TEST_F(CloudIoTest, ThrowsForEmptyFilesOfEveryKind) {
  ExpectReadFails(WriteText("empty.pcd", ""), "could not be parsed");
  ExpectReadFails(WriteText("empty.ply", ""), "could not be parsed");
  ExpectReadFails(WriteText("empty", ""), "could not be parsed");
  ExpectReadFails(WriteText("blank.pcd", "\n\n\n"), "could not be parsed");
}

// Fuzzer finding: PCL's PLY reader asserts (and aborts) on uchar colour
// channels that are incomplete or out of order, or alpha without colour.
TEST_F(CloudIoTest, ThrowsForPlyColourChannelsPclCannotPack) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\n";
  const std::vector<std::string> colours = {
      "property uchar green\nproperty uchar blue\n",
      "property uchar red\nproperty uchar green\n",
      "property uchar blue\nproperty uchar green\nproperty uchar red\n",
      "property uchar red\nproperty float w\nproperty uchar green\nproperty uchar blue\n",
      "property uchar alpha\n",
      "property uchar alpha\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n",
  };
  for (const std::string& colour : colours) {
    SCOPED_TRACE(colour);
    ExpectReadFails(WriteText("colour.ply", head + colour +
                                                "end_header\n0 0 1 1 1 1 1\n"
                                                "0 0 1 1 1 1 1\n"),
                    "could not be parsed as a PLY file");
  }
  // Non-uchar channels are plain fields, not colour.
  const std::string floats = WriteText(
      "float_colour.ply", head + "property float green\nend_header\n0 0 1 0.5\n0.1 0 1 0.5\n");
  const PointCloud loaded = ReadPointCloud(floats);
  EXPECT_EQ(loaded.points.size(), 2u);
  EXPECT_TRUE(loaded.rgb.empty());
}

// Fuzzer finding: PCL asserts on an obj_info line that starts with white
// space (its tokenizer yields an empty first word).
TEST_F(CloudIoTest, ThrowsForIndentedPlyHeaderLines) {
  for (const std::string line : {" obj_info num_cols 3", "\tobj_info x", " comment indented"}) {
    SCOPED_TRACE(line);
    ExpectReadFails(WriteText("indented.ply", "ply\nformat ascii 1.0\n" + line +
                                                  "\nelement vertex 1\nproperty float x\n"
                                                  "property float y\nproperty float z\n"
                                                  "end_header\n0 0 1\n"),
                    "of its header starts with white space");
  }
}

// Fuzzer finding: a PLY camera element may set the organised size to 0 x
// 2^32 - 1; reading then looped over four billion empty rows (2 minutes in the
// fuzzing build).
TEST_F(CloudIoTest, ThrowsForPlyCameraViewportWithNoPoints) {
  for (const std::string viewport : {"0 -1", "-1 0", "0 0"}) {
    SCOPED_TRACE(viewport);
    ExpectReadFails(WriteText("viewport.ply",
                              "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                              "property float y\nproperty float z\nelement camera 1\n"
                              "property int viewportx\nproperty int viewporty\nend_header\n"
                              "0 0 1\n0.1 0 1\n" +
                                  viewport + "\n"),
                    "holds no points");
  }
}

// Fuzzer finding: PCL matches header keys by prefix ("DATA binary_compData"
// is binary), so sizes checked under exact names let a huge COUNT through.
TEST_F(CloudIoTest, ChecksHeaderKeysTheWayPclMatchesThem) {
  const std::string huge_count =
      "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 42949672951 1 1 1\n"
      "WIDTH 3\nHEIGHT 2\nPOINTS 6\nDATA binary_compData file format\n" +
      std::string(96, '\0');
  ExpectReadFails(WriteText("prefix.pcd", huge_count), "");
  // Keys are prefixes too: WIDTHS is WIDTH, POINTSX is POINTS.
  ExpectReadFails(WriteText("widths.pcd", std::string(kXyzHeader) +
                                              "WIDTHS 90000000\nHEIGHT 1\nPOINTSX 90000000\n"
                                              "DATA binary\n" +
                                              std::string(24, '\0')),
                  "declares 90000000 points");
  // The header goes on after DATA while lines start with a key.
  ExpectReadFails(WriteText("after_data.pcd", std::string(kXyzHeader) +
                                                  "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
                                                  "POINTS 900000000\n0 0 1\n0 0 1\n"),
                  "");
  ExpectReadFails(
      WriteText("no_data.pcd", std::string(kXyzHeader) + "WIDTH 2\nHEIGHT 1\nPOINTS 900000000\n"),
      "has no DATA line");
}

// Fuzzer finding: PCL allocates the data at the POINTS line but writes ascii
// points with the final point size, so a layout declared again or changed
// after POINTS overflowed its buffer (heap corruption seen under ASan).
TEST_F(CloudIoTest, ThrowsWhenTheFieldLayoutChangesAfterPoints) {
  const std::string data = "DATA ascii\n0 0 1 0 0\n0 0 1 0 0\n";
  ExpectReadFails(WriteText("fields_twice.pcd",
                            "FIELDS x y\nPOINTS 2\nFIELDS x y z\nWIDTH 2\nHEIGHT 1\n" + data),
                  "FIELDS appears twice");
  ExpectReadFails(WriteText("count_after.pcd",
                            "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nCOUNT 1 1 3\n"
                            "WIDTH 2\nHEIGHT 1\n" +
                                data),
                  "POINTS comes before the last of FIELDS, SIZE and COUNT");
  // Without SIZE, TYPE and COUNT (old files) fields default to float.
  const PointCloud loaded = ReadPointCloud(WriteText(
      "old.pcd", "FIELDS x y z\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 0 1\n0.1 0 1\n"));
  EXPECT_EQ(loaded.points.size(), 2u);
}

// Fuzzer finding: PCL drops a field of COUNT 0 but shifts the SIZE list, so
// the next field took a SIZE of 2^32 - 1 and PCL allocated 2 GiB for six
// points.
TEST_F(CloudIoTest, ThrowsForAFieldOfCountZero) {
  const std::string rest =
      "TYPE F F F U\nCOUNT 0 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  ExpectReadFails(
      WriteText("count0_huge.pcd", "FIELDS x y z label\nSIZE 4294967295 4 4 4\n" + rest),
      "field 1 has COUNT 0");
  ExpectReadFails(WriteText("count0.pcd", "FIELDS x y z label\nSIZE 4 4 4 4\n" + rest),
                  "field 1 has COUNT 0");
}

// Fuzzer finding (valgrind on the corpus): PCL leaves VIEWPOINT values
// uninitialised when one does not parse, and the sensor origin was garbage.
TEST_F(CloudIoTest, ThrowsForViewpointThatIsNotSevenNumbers) {
  for (const std::string viewpoint : {"0 \xD5 0 1 0 0 0", "0 0 0 1 0 0", "0 0 0 1 0 0 x"}) {
    SCOPED_TRACE(viewpoint);
    ExpectReadFails(
        WriteText("viewpoint.pcd", std::string(kXyzHeader) + "WIDTH 1\nHEIGHT 1\nVIEWPOINT " +
                                       viewpoint + "\nPOINTS 1\nDATA ascii\n0 0 1\n"),
        "VIEWPOINT needs 7 numbers");
  }
}

// ---------------------------------------------------------------- WriteLabelledCloud

// Reads a PCD's fields and raw records with PCL.
pcl::PCLPointCloud2 ReadBlob(const std::string& path) {
  pcl::PCLPointCloud2 blob;
  EXPECT_EQ(pcl::io::loadPCDFile(path, blob), 0) << path;
  return blob;
}

std::string FieldNamesOf(const pcl::PCLPointCloud2& blob) {
  std::string names;
  for (const pcl::PCLPointField& field : blob.fields) names += field.name + " ";
  return names;
}

// Expects that `path` reads back with the points, order and size of `input`,
// the colour of `input` and `labels` per file point.
void ExpectLabelledCopy(const PointCloud& input, const std::string& path,
                        const std::vector<std::uint32_t>& labels) {
  const PointCloud output = ReadPointCloud(path);
  EXPECT_EQ(output.width, input.width);
  EXPECT_EQ(output.height, input.height);
  EXPECT_EQ(output.num_source_points, input.num_source_points);
  EXPECT_EQ(output.source_indices, input.source_indices);
  EXPECT_EQ(output.points, input.points);
  EXPECT_EQ(output.rgb, input.rgb);
  EXPECT_EQ(output.sensor_origin, input.sensor_origin);
  ASSERT_EQ(output.labels.size(), input.points.size());
  for (std::size_t i = 0; i < output.labels.size(); ++i) {
    ASSERT_EQ(output.labels[i], labels[input.source_indices[i]]) << i;
  }
}

std::vector<std::uint32_t> SomeLabels(int count) {
  std::vector<std::uint32_t> labels(count);
  for (int i = 0; i < count; ++i) labels[i] = static_cast<std::uint32_t>((i * 37) % 11 + 1000 * i);
  return labels;
}

TEST_F(CloudIoTest, WriteLabelledCloudRoundTripsAnOrganisedCloudWithNans) {
  // label (U2) | x y z (F4) | rgba (U4) | intensity (F8), 4 x 3 with holes.
  pcl::PCLPointCloud2 blob;
  const auto add_field = [&blob](const std::string& name, std::uint32_t offset,
                                 std::uint8_t datatype) {
    AddField(&blob, name, offset, datatype);
  };
  add_field("label", 0, pcl::PCLPointField::UINT16);
  add_field("x", 2, pcl::PCLPointField::FLOAT32);
  add_field("y", 6, pcl::PCLPointField::FLOAT32);
  add_field("z", 10, pcl::PCLPointField::FLOAT32);
  add_field("rgba", 14, pcl::PCLPointField::UINT32);
  add_field("intensity", 18, pcl::PCLPointField::FLOAT64);
  blob.point_step = 26;
  blob.width = 4;
  blob.height = 3;
  blob.row_step = blob.point_step * blob.width;
  blob.is_dense = false;
  blob.data.resize(blob.row_step * blob.height);
  for (std::uint32_t i = 0; i < 12; ++i) {
    std::uint8_t* point = blob.data.data() + i * blob.point_step;
    const std::uint16_t old_label = 9;
    const float xyz[3] = {0.01f * i, -0.02f * i, i % 5 == 2 ? kNaN : 0.5f + 0.001f * i};
    const std::uint32_t rgba = 0xFF000000u | (i << 16) | 0x0203u;
    const double intensity = 0.25 * i;
    std::memcpy(point, &old_label, 2);
    std::memcpy(point + 2, xyz, 12);
    std::memcpy(point + 14, &rgba, 4);
    std::memcpy(point + 18, &intensity, 8);
  }
  const Eigen::Vector4f origin(0.1f, -0.2f, 0.3f, 0.0f);
  const Eigen::Quaternionf orientation(0.0f, 1.0f, 0.0f, 0.0f);
  const std::string input = PathOf("input.pcd");
  ASSERT_EQ(pcl::PCDWriter().writeBinaryCompressed(input, blob, origin, orientation), 0);

  const std::vector<std::uint32_t> labels = SomeLabels(12);
  const std::string output = PathOf("labelled.pcd");
  WriteLabelledCloud(input, labels, output);
  const PointCloud read_input = ReadPointCloud(input);
  ASSERT_EQ(read_input.points.size(), 10u);
  ExpectLabelledCopy(read_input, output, labels);

  // The old label is gone, every other field kept (NaN points included).
  const pcl::PCLPointCloud2 written = ReadBlob(output);
  EXPECT_EQ(FieldNamesOf(written), "x y z rgba intensity label ");
  for (std::uint32_t i = 0; i < 12; ++i) {
    double intensity;
    std::memcpy(&intensity, written.data.data() + i * written.point_step + 16, 8);
    EXPECT_EQ(intensity, 0.25 * i);
  }
  EXPECT_THAT(ReadBytes(output), HasSubstr("\nDATA binary\n"));
  EXPECT_THAT(ReadBytes(output),
              HasSubstr("\nVIEWPOINT 0.100000001 -0.200000003 0.300000012 0 1 0 0\n"));
}

TEST_F(CloudIoTest, WriteLabelledCloudRoundTripsPlyAndDoubleCoordinates) {
  const std::string ply = WriteText(
      "input.ply",
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "end_header\n0.123456789012 0 1 1 2 3\nnan 0 1 4 5 6\n0 0.5 1.25 7 8 9\n0 0 inf 1 1 1\n");
  const std::vector<std::uint32_t> labels = {5, 6, 7, 8};
  const std::string output = PathOf("ply_labelled.pcd");
  WriteLabelledCloud(ply, labels, output);
  const PointCloud input = ReadPointCloud(ply);
  ASSERT_EQ(input.points.size(), 2u);
  EXPECT_EQ(input.points[0].x(), 0.123456789012);
  ExpectLabelledCopy(input, output, labels);
  EXPECT_EQ(FieldNamesOf(ReadBlob(output)), "x y z rgb label ");
}

TEST_F(CloudIoTest, WriteLabelledCloudRejectsAWrongLabelCountAndKeepsTheOldFile) {
  const std::string input = PathOf("input.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(input, SmallCloud()), 0);
  const std::string output = WriteText("out.pcd", "old contents");
  try {
    WriteLabelledCloud(input, std::vector<std::uint32_t>(19), output);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("WriteLabelledCloud(): got 19 labels for '" + input +
                                    "', which has 20 points"));
  }
  EXPECT_EQ(ReadBytes(output), "old contents");
  WriteLabelledCloud(input, SomeLabels(20), output);
  EXPECT_EQ(ReadPointCloud(output).labels.size(), 20u);
}

TEST_F(CloudIoTest, WriteLabelledCloudLeavesNoPartialFileWhenTheRenameFails) {
  const std::string input = PathOf("input.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(input, SmallCloud()), 0);
  // The output is an existing, non-empty directory: the temporary file is
  // written, the rename fails, and the temporary file must be gone.
  const fs::path target = dir_ / "taken";
  fs::create_directories(target / "inside");
  try {
    WriteLabelledCloud(input, SomeLabels(20), target.string());
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot replace '" + target.string() + "'"));
  }
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    names.push_back(entry.path().filename().string());
  }
  EXPECT_THAT(names, ::testing::UnorderedElementsAre("input.pcd", "taken"));
}

TEST_F(CloudIoTest, WriteLabelledCloudRejectsBadPaths) {
  const std::string input = PathOf("input.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(input, SmallCloud()), 0);
  const std::string missing_dir = PathOf("no_dir/out.pcd");
  try {
    WriteLabelledCloud(input, SomeLabels(20), missing_dir);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("output directory"));
    EXPECT_THAT(e.what(), HasSubstr("does not exist"));
  }
  const std::string missing_input = PathOf("nothing.pcd");
  try {
    WriteLabelledCloud(missing_input, SomeLabels(20), PathOf("out.pcd"));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("WriteLabelledCloud(): input '" + missing_input + "' does not exist"));
  }
  EXPECT_THROW(WriteLabelledCloud(input, SomeLabels(20), PathOf("out.pcd"), PathOf("cam.yaml")),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(PathOf("out.pcd")));
}

TEST(CloudIoSharedDataTest, ReadsKrylonScan) {
  const std::string path = std::string(SQGRASP_SHARED_DATA_DIR) + "/scans/krylon.pcd";
  if (!fs::exists(path)) {
    GTEST_SKIP() << "shared data not found at " << path
                 << " (expected ../shared/data beside the project root)";
  }
  const PointCloud loaded = ReadPointCloud(path);
  EXPECT_GT(loaded.points.size(), 1000u);
  EXPECT_EQ(loaded.points.size(), loaded.source_indices.size());
  EXPECT_LE(static_cast<int>(loaded.points.size()), loaded.num_source_points);
  for (const Eigen::Vector3d& p : loaded.points) {
    ASSERT_TRUE(p.allFinite());
    // A spray can around the origin: well within half a metre.
    ASSERT_LT(p.norm(), 0.5);
  }
}

std::string SharedPath(const std::string& relative) {
  return std::string(SQGRASP_SHARED_DATA_DIR) + "/" + relative;
}

#define SKIP_WITHOUT_SHARED_DATA(path)                                    \
  if (!fs::exists(path)) {                                                \
    GTEST_SKIP() << "shared data not found at " << (path)                 \
                 << " (expected ../shared/data beside the project root)"; \
  }

TEST(CloudIoSharedDataTest, ReadsColourOfARealScan) {
  const std::string path = SharedPath("scans/table_scene_mug_stereo_textured.pcd");
  SKIP_WITHOUT_SHARED_DATA(path);
  const PointCloud loaded = ReadPointCloud(path);
  EXPECT_EQ(loaded.width, 640);
  EXPECT_EQ(loaded.height, 480);
  ASSERT_EQ(loaded.rgb.size(), loaded.points.size());
  EXPECT_TRUE(loaded.labels.empty());
  std::set<std::uint32_t> colours(loaded.rgb.begin(), loaded.rgb.end());
  EXPECT_GT(colours.size(), 100u);
  for (const std::uint32_t rgb : loaded.rgb) ASSERT_EQ(rgb & 0xFF000000u, 0u);
}

TEST(CloudIoSharedDataTest, ReadsGroundTruthLabelsOfAnOsdScene) {
  const std::string path = SharedPath("mosd/learn/learn0.pcd");
  SKIP_WITHOUT_SHARED_DATA(path);
  const PointCloud loaded = ReadPointCloud(path);
  ASSERT_EQ(loaded.labels.size(), loaded.points.size());
  ASSERT_EQ(loaded.rgb.size(), loaded.points.size());
  const std::set<std::uint32_t> labels(loaded.labels.begin(), loaded.labels.end());
  // A table (1-9) and at least one object (20 and up).
  EXPECT_TRUE(std::any_of(labels.begin(), labels.end(), [](auto l) { return l >= 1 && l <= 9; }));
  EXPECT_GE(*labels.rbegin(), 20u);
}

TEST(CloudIoSharedDataTest, WriteLabelledCloudRoundTripsARealScan) {
  const std::string path = SharedPath("scans/table_scene_mug_stereo_textured.pcd");
  SKIP_WITHOUT_SHARED_DATA(path);
  const fs::path dir =
      fs::temp_directory_path() / ("sqgrasp_cloud_io_real_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string output = (dir / "labelled.pcd").string();
  const PointCloud input = ReadPointCloud(path);
  const std::vector<std::uint32_t> labels = SomeLabels(input.num_source_points);
  WriteLabelledCloud(path, labels, output);
  ExpectLabelledCopy(input, output, labels);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sqgrasp
