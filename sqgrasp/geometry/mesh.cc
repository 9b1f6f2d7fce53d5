#include "sqgrasp/geometry/mesh.h"

#include <Eigen/Geometry>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "sqgrasp/common/angles.h"

namespace sqgrasp {
namespace {

std::uint64_t EdgeKey(int from, int to) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(from)) << 32) |
         static_cast<std::uint32_t>(to);
}

}  // namespace

TriangleMesh MeshSuperquadric(const Superquadric& sq, int n_eta, int n_omega) {
  if (n_eta < 1 || n_omega < 3) {
    std::ostringstream msg;
    msg << "MeshSuperquadric(): n_eta = " << n_eta << ", n_omega = " << n_omega
        << "; at least 1 latitude ring and 3 longitudes are needed.";
    throw std::invalid_argument(msg.str());
  }
  TriangleMesh mesh;
  mesh.vertices.reserve(2 + static_cast<std::size_t>(n_eta) * n_omega);
  mesh.triangles.reserve(2 * static_cast<std::size_t>(n_eta) * n_omega);

  // Vertex 0 is the south pole, then the rings from south to north, each
  // counter-clockwise about +z, and last the north pole.
  mesh.vertices.push_back(sq.X_WO() * Eigen::Vector3d(0, 0, -sq.a3()));
  for (int i = 1; i <= n_eta; ++i) {
    const double eta = -kPi / 2 + kPi * i / (n_eta + 1);
    for (int j = 0; j < n_omega; ++j) {
      mesh.vertices.push_back(sq.SurfacePoint(eta, -kPi + 2 * kPi * j / n_omega));
    }
  }
  mesh.vertices.push_back(sq.X_WO() * Eigen::Vector3d(0, 0, sq.a3()));
  const int south = 0;
  const int north = static_cast<int>(mesh.vertices.size()) - 1;
  const auto ring = [n_omega](int i, int j) { return 1 + (i - 1) * n_omega + j % n_omega; };

  // d/d omega x d/d eta points outwards, so (omega, omega + 1, eta + 1) is
  // counter-clockwise seen from outside.
  for (int j = 0; j < n_omega; ++j) {
    mesh.triangles.emplace_back(south, ring(1, j + 1), ring(1, j));
  }
  for (int i = 1; i < n_eta; ++i) {
    for (int j = 0; j < n_omega; ++j) {
      const int a = ring(i, j);
      const int b = ring(i, j + 1);
      const int c = ring(i + 1, j + 1);
      const int d = ring(i + 1, j);
      mesh.triangles.emplace_back(a, b, c);
      mesh.triangles.emplace_back(a, c, d);
    }
  }
  for (int j = 0; j < n_omega; ++j) {
    mesh.triangles.emplace_back(ring(n_eta, j), ring(n_eta, j + 1), north);
  }
  return mesh;
}

double MeshVolume(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) return 0.0;
  // Tetrahedra from a point near the mesh keep the sum free of cancellation.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : mesh.vertices) origin += v;
  origin /= static_cast<double>(mesh.vertices.size());
  double six_volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d p0 = mesh.vertices[t[0]] - origin;
    const Eigen::Vector3d p1 = mesh.vertices[t[1]] - origin;
    const Eigen::Vector3d p2 = mesh.vertices[t[2]] - origin;
    six_volume += p0.dot(p1.cross(p2));
  }
  return six_volume / 6.0;
}

bool IsWatertight(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  const int num_vertices = static_cast<int>(mesh.vertices.size());
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(3 * mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int from = t[k];
      const int to = t[(k + 1) % 3];
      if (from < 0 || from >= num_vertices || from == to) return false;
      if (++directed[EdgeKey(from, to)] > 1) return false;
    }
  }
  for (const auto& [key, count] : directed) {
    const int from = static_cast<int>(key >> 32);
    const int to = static_cast<int>(key & 0xffffffffu);
    if (directed.find(EdgeKey(to, from)) == directed.end()) return false;
  }
  return true;
}

std::string ToObj(const TriangleMesh& mesh) {
  std::ostringstream out;
  out << "# sqgrasp triangle mesh, metres: " << mesh.vertices.size() << " vertices, "
      << mesh.triangles.size() << " triangles\n";
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (const Eigen::Vector3d& v : mesh.vertices) {
    out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
  return out.str();
}

}  // namespace sqgrasp
