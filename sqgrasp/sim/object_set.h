#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sqgrasp/geometry/mesh.h"

namespace sqgrasp::sim {

/// One kind of object in the simulator, in its own frame O (the URDF link
/// frame of a YCB object: the mesh shifted by object.urdf's origin offset;
/// the centre for a primitive), metres and kilograms. +z of O is the
/// object's upright direction (YCB meshes stand on their z = min face).
struct ObjectType {
  std::string name;  ///< folder name ("003_cracker_box") or "box_…", "cylinder_…", "sphere_…"
  TriangleMesh visual;                        ///< rendered
  std::vector<TriangleMesh> collision_parts;  ///< convex parts, one MuJoCo geom each
  double mass_kg = 0.1;
  /// The scale applied to the object as loaded or made (Scaled multiplies it).
  double scale = 1.0;

  /// Axis-aligned bounds of the visual mesh in O (of the collision parts when
  /// the visual mesh is empty; zero when both are).
  Eigen::Vector3d min_corner() const;
  Eigen::Vector3d max_corner() const;
  /// The same object scaled by `factor` about O (mass by factor³, `scale` by
  /// factor).
  /// @throws std::invalid_argument unless factor is finite and positive.
  ObjectType Scaled(double factor) const;
};

/// The narrowest width of the object's footprint when it stands upright: the
/// smallest distance between two parallel vertical planes that enclose its
/// collision parts (the visual mesh when it has none), metres; 0 for an
/// empty object. A parallel-jaw hand can close across an upright object
/// only if this fits its opening.
double NarrowestFootprintWidth(const ObjectType& object);

/// Every object folder under `dir` (sorted by name). A folder counts when it
/// holds textured.obj (visual: `v` and `f` lines, faces in any of the forms
/// a, a/b, a//c, a/b/c, polygons fanned into triangles), textured_vhacd.stl
/// (binary or ASCII: the convex decomposition) and object.urdf (the first
/// link's <inertial><mass value>, and the <origin xyz rpy> of its visual and
/// collision, applied to the two meshes; the mesh file names inside the URDF
/// are ignored). Folders holding none of the three files are skipped.
///
/// Convex parts: vertices with exactly equal coordinates are welded; the
/// triangles are cut into runs, in file order, that each close a surface
/// (every edge used an even number of times: V-HACD writes its hulls one
/// after the other), and each run into its connected components of shared
/// vertices. Connected components alone would not do: neighbouring V-HACD
/// hulls share vertices and even edges (the YCB files have 1–3 components
/// for their 64 hulls). Parts with fewer than 4 vertices or under 0.01 mm³
/// are dropped.
/// @throws std::invalid_argument naming the folder and file for a missing
/// directory, no object folder, a folder with only some of the three files,
/// or an unreadable or malformed file.
std::vector<ObjectType> LoadObjectSet(const std::string& dir);

/// Parametric primitives for tests, centred on O: a box (full sizes), an
/// upright cylinder (axis z, 48 sides) and a sphere (an icosphere of 320
/// faces, one of them flat at the bottom so that it rests upright), each a
/// watertight, outward oriented mesh that is also the single convex
/// collision part.
/// @throws std::invalid_argument unless every size and the mass are finite
/// and positive.
ObjectType MakeBox(const Eigen::Vector3d& size_m, double mass_kg);
ObjectType MakeCylinder(double radius_m, double height_m, double mass_kg);
ObjectType MakeSphere(double radius_m, double mass_kg);

/// A few boxes, cylinders and spheres sized for a 0.08 m gripper (the CI
/// smoke run's set): boxes 5×5×8 cm and 4×6×10 cm, cylinders r 3 cm h 10 cm
/// and r 2.5 cm h 8 cm, a sphere r 3.5 cm; 0.1–0.3 kg.
std::vector<ObjectType> PrimitiveObjectSet();

}  // namespace sqgrasp::sim
