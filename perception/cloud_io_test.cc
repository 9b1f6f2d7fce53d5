#include "sqgrasp/perception/cloud_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

namespace sqgrasp {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Each test gets its own empty directory, removed afterwards.
class CloudIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("sqgrasp_cloud_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string PathOf(const std::string& name) const { return (dir_ / name).string(); }

  std::string WriteText(const std::string& name, const std::string& text) const {
    const std::string path = PathOf(name);
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  fs::path dir_;
};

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
    const LoadedCloud loaded = ReadPointCloud(path);
    ASSERT_EQ(loaded.points.size(), cloud.size());
    EXPECT_EQ(loaded.num_file_points, static_cast<int>(cloud.size()));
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
    const LoadedCloud loaded = ReadPointCloud(path);
    EXPECT_EQ(loaded.width, 4);
    EXPECT_EQ(loaded.height, 3);
    EXPECT_EQ(loaded.num_file_points, 12);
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
    pcl::PCLPointField field;
    field.name = name;
    field.offset = offset;
    field.datatype = datatype;
    field.count = 1;
    blob.fields.push_back(field);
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
    const LoadedCloud loaded = ReadPointCloud(path);
    ASSERT_EQ(loaded.points.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      // Doubles survive exactly: they are never narrowed to float.
      EXPECT_EQ(loaded.points[i], Eigen::Vector3d(xyz[i][0], xyz[i][1], xyz[i][2]));
    }
  }
}

TEST_F(CloudIoTest, IgnoresColourAndLabelFields) {
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  for (int i = 0; i < 15; ++i) {
    pcl::PointXYZRGBL p;
    p.x = 0.01f * i;
    p.y = 0.02f;
    p.z = 0.7f;
    p.r = 200;
    p.g = 10;
    p.b = 30;
    p.label = 3;
    cloud.push_back(p);
  }
  const std::string path = PathOf("rgbl.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(path, cloud), 0);
  const LoadedCloud loaded = ReadPointCloud(path);
  ASSERT_EQ(loaded.points.size(), cloud.size());
  EXPECT_NEAR(loaded.points[14].x(), 0.14, 1e-6);
  EXPECT_NEAR(loaded.points[14].y(), 0.02, 1e-6);
  EXPECT_NEAR(loaded.points[14].z(), 0.7, 1e-6);
}

TEST_F(CloudIoTest, TakesViewpointTranslationAndIgnoresItsRotation) {
  pcl::PointCloud<pcl::PointXYZ> cloud = SmallCloud();
  cloud.sensor_origin_ = Eigen::Vector4f(0.1f, -0.2f, 0.3f, 0.0f);
  // The meaningless 180° rotation many real files carry (DESIGN.md §2).
  cloud.sensor_orientation_ = Eigen::Quaternionf(0.0f, 1.0f, 0.0f, 0.0f);
  const std::string path = PathOf("viewpoint.pcd");
  ASSERT_EQ(pcl::io::savePCDFileASCII(path, cloud), 0);

  const LoadedCloud loaded = ReadPointCloud(path);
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
    const LoadedCloud loaded = ReadPointCloud(path);
    ASSERT_EQ(loaded.points.size(), cloud.size());
    EXPECT_NEAR(loaded.points[19].z(), cloud[19].z, 1e-5);
    EXPECT_TRUE(loaded.sensor_origin.isZero());
  }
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

TEST(CloudIoSharedDataTest, ReadsKrylonScan) {
  const std::string path = std::string(SQGRASP_SHARED_DATA_DIR) + "/scans/krylon.pcd";
  if (!fs::exists(path)) {
    GTEST_SKIP() << "shared data not found at " << path
                 << " (expected ../shared/data beside the project root)";
  }
  const LoadedCloud loaded = ReadPointCloud(path);
  EXPECT_GT(loaded.points.size(), 1000u);
  EXPECT_EQ(loaded.points.size(), loaded.source_indices.size());
  EXPECT_LE(static_cast<int>(loaded.points.size()), loaded.num_file_points);
  for (const Eigen::Vector3d& p : loaded.points) {
    ASSERT_TRUE(p.allFinite());
    // A spray can around the origin: well within half a metre.
    ASSERT_LT(p.norm(), 0.5);
  }
}

}  // namespace
}  // namespace sqgrasp
