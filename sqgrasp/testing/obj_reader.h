#pragma once

// Test and benchmark support, not installed: a minimal Wavefront OBJ reader
// for the YCB meshes (`v` and `f` lines only; faces fanned into triangles).
// The simulator's own loader is LoadObjectSet() in object_set.h.

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/geometry/mesh.h"

namespace sqgrasp::test {

/// The mesh in `path` (vertices in the file's unit, here metres).
/// @throws std::runtime_error naming the file and line when it cannot be read.
inline TriangleMesh ReadObjForTest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("ReadObjForTest(): cannot open '" + path + "'.");
  TriangleMesh mesh;
  std::string line;
  int line_number = 0;
  const auto fail = [&](const std::string& problem) {
    throw std::runtime_error("ReadObjForTest(): '" + path + "' line " +
                             std::to_string(line_number) + ": " + problem);
  };
  std::vector<int> face;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream words(line);
    std::string kind;
    words >> kind;
    if (kind == "v") {
      Eigen::Vector3d p;
      if (!(words >> p.x() >> p.y() >> p.z()) || !p.allFinite()) fail("bad vertex.");
      mesh.vertices.push_back(p);
    } else if (kind == "f") {
      face.clear();
      std::string corner;
      while (words >> corner) {
        // "i", "i/t", "i//n" or "i/t/n": the vertex index comes first, 1-based
        // or negative (relative to the last vertex).
        int index = 0;
        try {
          index = std::stoi(corner.substr(0, corner.find('/')));
        } catch (const std::exception&) {
          fail("bad face corner '" + corner + "'.");
        }
        index = index > 0 ? index - 1 : static_cast<int>(mesh.vertices.size()) + index;
        if (index < 0 || index >= static_cast<int>(mesh.vertices.size())) {
          fail("face index out of range.");
        }
        face.push_back(index);
      }
      if (face.size() < 3) fail("a face needs 3 corners.");
      for (std::size_t k = 1; k + 1 < face.size(); ++k) {
        mesh.triangles.emplace_back(face[0], face[k], face[k + 1]);
      }
    }
  }
  if (mesh.triangles.empty()) fail("no face.");
  return mesh;
}

/// Pose X_WM that stands `mesh` on the table z = 0 of W, its bounding-box
/// centre above (x, y), turned by `yaw_rad` about the vertical.
inline Eigen::Isometry3d StandOnTable(const TriangleMesh& mesh, double x, double y,
                                      double yaw_rad) {
  Eigen::Vector3d lo = mesh.vertices.front();
  Eigen::Vector3d hi = lo;
  for (const Eigen::Vector3d& p : mesh.vertices) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d bottom_centre_M(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  X_WM.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WM.translation() = Eigen::Vector3d(x, y, 0.0) - X_WM.linear() * bottom_centre_M;
  return X_WM;
}

}  // namespace sqgrasp::test
