#pragma once

// What the PCD and PLY readers (pcd_reader.cc, ply_reader.cc), the entry
// point ReadPointCloud() (cloud_io.cc) and WriteLabelledCloud()
// (labelled_cloud_writer.cc) share; not installed.

#include <pcl/PCLPointCloud2.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <string>

namespace sqgrasp::internal {

/// A point cloud as PCL read it: the raw point records and the VIEWPOINT
/// (zero origin and identity rotation for PLY, which has none).
struct RawCloud {
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
};

/// Throws ReadPointCloud()'s error: "ReadPointCloud(): '<path>' <problem>".
/// @throws std::invalid_argument always.
[[noreturn]] void FailRead(const std::string& path, const std::string& problem);

/// Reads the PCD or PLY file at `path` (by extension, else by the PLY magic
/// word), its header vetted before PCL sees it and the sizes it declares
/// checked against the data PCL read.
/// @throws std::invalid_argument (FailRead()) when the file is missing, not a
/// regular file, unreadable, a depth PNG, malformed or truncated.
RawCloud ReadRawCloud(const std::string& path);

/// Reads a PCD file (ascii, binary or binary_compressed) after vetting its
/// header (pcd_reader.cc). Call it through ReadRawCloud(), which checks the
/// layout of the result.
/// @throws std::invalid_argument (FailRead()) for a header PCL would choke
/// on, or when PCL fails.
RawCloud ReadPcd(const std::string& path);

/// Reads a PLY file (ascii or binary, either byte order) after vetting its
/// header (ply_reader.cc); the origin is zero. Call it through ReadRawCloud().
/// @throws std::invalid_argument (FailRead()) for a header PCL would choke
/// on, or when PCL fails.
RawCloud ReadPly(const std::string& path);

/// Runs `read` (calls of PCL's readers and of our vetting, returning PCL's
/// status) and turns its failures into ReadPointCloud()'s: a
/// std::invalid_argument passes through; any other exception, or a negative
/// status, becomes "could not be parsed as a <format_name> file (...)".
/// @throws std::invalid_argument as described.
void RunPclReader(const std::string& path, const char* format_name,
                  const std::function<int()>& read);

}  // namespace sqgrasp::internal
