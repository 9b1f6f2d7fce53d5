#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// Indexed triangle mesh, vertices in metres, triangles counter-clockwise seen
/// from outside (outward normals).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// Watertight, outward-oriented triangle mesh of the superquadric surface in W:
/// n_eta latitude rings between the two poles (each pole one vertex) and
/// n_omega longitudes. Every edge is shared by exactly two triangles.
/// @throws std::invalid_argument for n_eta < 1 or n_omega < 3.
TriangleMesh MeshSuperquadric(const Superquadric& sq, int n_eta = 32, int n_omega = 64);

/// Signed volume enclosed by a closed mesh (divergence theorem), m^3; positive
/// for outward orientation.
double MeshVolume(const TriangleMesh& mesh);

/// True when every undirected edge is used by exactly two triangles, once in
/// each direction (closed, consistently oriented, manifold).
bool IsWatertight(const TriangleMesh& mesh);

/// Wavefront OBJ text of the mesh (for export and viewers).
std::string ToObj(const TriangleMesh& mesh);

}  // namespace sqgrasp
