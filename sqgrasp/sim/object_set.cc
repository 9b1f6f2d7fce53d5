#include "sqgrasp/sim/object_set.h"

#include <libqhull_r/qhull_ra.h>
#include <tinyxml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/polygon.h"

namespace sqgrasp::sim {
namespace {

namespace fs = std::filesystem;

constexpr const char* kVisualFile = "textured.obj";
constexpr const char* kCollisionFile = "textured_vhacd.stl";
constexpr const char* kUrdfFile = "object.urdf";
// Parts smaller than this (0.01 mm³) carry no mass worth simulating and can
// make MuJoCo's inertia computation fail.
constexpr double kMinPartVolume = 1e-11;
// Part merging (MergeNearlyConvexParts): parts whose boxes come within
// kMergeTouch_m are candidates; a merged hull may bulge kMergeBulge_m out
// of its parts on average.
constexpr double kMergeTouch_m = 0.001;
constexpr double kMergeBulge_m = 0.0005;

[[noreturn]] void Fail(const fs::path& file, const std::string& problem) {
  throw std::invalid_argument("LoadObjectSet(): " + file.string() + ": " + problem);
}

std::string ReadWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot be opened; check that it exists and is readable.");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) Fail(path, "could not be read.");
  return text.str();
}

// Skips spaces and tabs.
const char* SkipBlanks(const char* p, const char* end) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  return p;
}

// Reads the positions and faces of a Wavefront OBJ file (other statements
// are ignored). Polygons are fanned from their first corner.
TriangleMesh ReadObj(const fs::path& path) {
  const std::string text = ReadWholeFile(path);
  TriangleMesh mesh;
  const char* p = text.data();
  const char* const end = p + text.size();
  int line_number = 0;
  std::vector<int> corners;
  while (p < end) {
    const char* line_end = static_cast<const char*>(std::memchr(p, '\n', end - p));
    if (line_end == nullptr) line_end = end;
    ++line_number;
    const std::string line(p, line_end);
    p = line_end + 1;
    const char* q = SkipBlanks(line.c_str(), line.c_str() + line.size());
    const auto bad = [&](const std::string& problem) {
      Fail(path, "line " + std::to_string(line_number) + ": " + problem +
                     "; the file is not a valid OBJ mesh, re-export it.");
    };
    if (q[0] == 'v' && (q[1] == ' ' || q[1] == '\t')) {
      Eigen::Vector3d v;
      const char* s = q + 1;
      for (int k = 0; k < 3; ++k) {
        char* after = nullptr;
        v[k] = std::strtod(s, &after);
        if (after == s || !std::isfinite(v[k])) bad("a vertex needs three finite coordinates");
        s = after;
      }
      mesh.vertices.push_back(v);
    } else if (q[0] == 'f' && (q[1] == ' ' || q[1] == '\t')) {
      corners.clear();
      const char* s = q + 1;
      const char* const s_end = line.c_str() + line.size();
      while (true) {
        s = SkipBlanks(s, s_end);
        if (s >= s_end) break;
        char* after = nullptr;
        errno = 0;
        const long index = std::strtol(s, &after, 10);
        if (after == s || errno != 0) bad("a face corner must start with a vertex index");
        const long count = static_cast<long>(mesh.vertices.size());
        // 1-based, or negative: relative to the vertices read so far.
        const long resolved = index > 0 ? index - 1 : count + index;
        if (index == 0 || resolved < 0 || resolved >= count) {
          bad("face index " + std::to_string(index) + " is out of range (" + std::to_string(count) +
              " vertices so far)");
        }
        corners.push_back(static_cast<int>(resolved));
        s = after;
        while (s < s_end && *s != ' ' && *s != '\t' && *s != '\r') ++s;  // "/b/c"
      }
      if (corners.size() < 3) bad("a face needs at least three corners");
      for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
        mesh.triangles.emplace_back(corners[0], corners[k], corners[k + 1]);
      }
    }
  }
  if (mesh.triangles.empty()) Fail(path, "holds no faces; the visual mesh must have triangles.");
  return mesh;
}

using Triangle = std::array<Eigen::Vector3d, 3>;

// Reads the triangles of a binary or ASCII STL file as a triangle soup.
std::vector<Triangle> ReadStl(const fs::path& path) {
  const std::string bytes = ReadWholeFile(path);
  std::vector<Triangle> triangles;
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);  // little-endian, as on every supported host
    if (bytes.size() == 84 + 50 * static_cast<std::uint64_t>(count)) {
      triangles.resize(count);
      for (std::uint32_t t = 0; t < count; ++t) {
        const char* record = bytes.data() + 84 + 50 * static_cast<std::size_t>(t);
        for (int corner = 0; corner < 3; ++corner) {
          float xyz[3];
          std::memcpy(xyz, record + 12 + 12 * corner, 12);
          for (int k = 0; k < 3; ++k) {
            if (!std::isfinite(xyz[k])) {
              Fail(path, "triangle " + std::to_string(t) + " has a non-finite coordinate.");
            }
            triangles[t][corner][k] = xyz[k];
          }
        }
      }
      if (triangles.empty()) Fail(path, "holds no triangles.");
      return triangles;
    }
  }
  const std::size_t start = bytes.find_first_not_of(" \t\r\n");
  if (start == std::string::npos || bytes.compare(start, 5, "solid") != 0) {
    Fail(path, "is neither a binary STL (84 + 50·n bytes for n triangles; this file has " +
                   std::to_string(bytes.size()) + ") nor an ASCII STL (starting with 'solid').");
  }
  std::istringstream in(bytes.substr(start));
  std::string word;
  std::vector<Eigen::Vector3d> corners;
  while (in >> word) {
    if (word != "vertex") continue;
    Eigen::Vector3d v;
    if (!(in >> v.x() >> v.y() >> v.z()) || !v.allFinite()) {
      Fail(path, "vertex " + std::to_string(corners.size()) +
                     " needs three finite coordinates; the ASCII STL is malformed.");
    }
    corners.push_back(v);
  }
  if (corners.empty() || corners.size() % 3 != 0) {
    Fail(path, "has " + std::to_string(corners.size()) +
                   " vertices; an ASCII STL needs three per facet and at least one facet.");
  }
  for (std::size_t k = 0; k < corners.size(); k += 3) {
    triangles.push_back({corners[k], corners[k + 1], corners[k + 2]});
  }
  return triangles;
}

// The sub-mesh of `triangles` (indices into `vertices`), re-indexed.
TriangleMesh SubMesh(const std::vector<Eigen::Vector3d>& vertices,
                     const std::vector<Eigen::Vector3i>& triangles) {
  TriangleMesh part;
  std::map<int, int> local;
  for (const Eigen::Vector3i& t : triangles) {
    Eigen::Vector3i mapped;
    for (int k = 0; k < 3; ++k) {
      const auto [it, inserted] = local.emplace(t[k], static_cast<int>(part.vertices.size()));
      if (inserted) part.vertices.push_back(vertices[t[k]]);
      mapped[k] = it->second;
    }
    part.triangles.push_back(mapped);
  }
  return part;
}

// Splits a triangle soup into convex parts (see LoadObjectSet).
std::vector<TriangleMesh> SplitConvexParts(const std::vector<Triangle>& soup) {
  // Weld exactly equal positions.
  std::map<std::array<double, 3>, int> index_of;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  for (const Triangle& corners : soup) {
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      const std::array<double, 3> key{corners[k].x(), corners[k].y(), corners[k].z()};
      const auto [it, inserted] = index_of.emplace(key, static_cast<int>(vertices.size()));
      if (inserted) vertices.push_back(corners[k]);
      t[k] = it->second;
    }
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) triangles.push_back(t);
  }

  // Runs of consecutive triangles that close: every edge used an even number
  // of times (an unclosed tail is a run of its own).
  std::vector<std::vector<Eigen::Vector3i>> runs;
  std::vector<Eigen::Vector3i> run;
  std::set<std::pair<int, int>> open_edges;
  for (const Eigen::Vector3i& t : triangles) {
    run.push_back(t);
    for (int k = 0; k < 3; ++k) {
      const std::pair<int, int> edge = std::minmax(t[k], t[(k + 1) % 3]);
      if (!open_edges.erase(edge)) open_edges.insert(edge);
    }
    if (open_edges.empty()) {
      runs.push_back(std::move(run));
      run.clear();
    }
  }
  if (!run.empty()) runs.push_back(std::move(run));

  // Each run split into its connected components of shared vertices (a run
  // that closes only at its end may hold several separate hulls).
  std::vector<int> parent(vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&parent](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  std::vector<std::vector<Eigen::Vector3i>> pieces;
  for (const std::vector<Eigen::Vector3i>& closed : runs) {
    for (const Eigen::Vector3i& t : closed) {
      for (int k = 0; k < 3; ++k) parent[t[k]] = t[k];
    }
    for (const Eigen::Vector3i& t : closed) {
      parent[find(t[1])] = find(t[0]);
      parent[find(t[2])] = find(t[0]);
    }
    std::map<int, std::size_t> piece_of_root;  // pieces in the order they start
    for (const Eigen::Vector3i& t : closed) {
      const auto [it, inserted] = piece_of_root.emplace(find(t[0]), pieces.size());
      if (inserted) pieces.emplace_back();
      pieces[it->second].push_back(t);
    }
  }

  std::vector<TriangleMesh> parts;
  for (const std::vector<Eigen::Vector3i>& part_triangles : pieces) {
    TriangleMesh part = SubMesh(vertices, part_triangles);
    if (part.vertices.size() >= 4 && std::abs(MeshVolume(part)) >= kMinPartVolume) {
      parts.push_back(std::move(part));
    }
  }
  return parts;
}

struct Hull {
  TriangleMesh mesh;  // outward, only the hull's vertices
  double volume = 0.0;
};

// Where qhull reports degenerate input: nowhere (stderr if /dev/null is
// missing).
class QhullErrorSink {
 public:
  QhullErrorSink() : file_(std::fopen("/dev/null", "w")) {}
  ~QhullErrorSink() {
    if (file_ != nullptr) std::fclose(file_);
  }
  QhullErrorSink(const QhullErrorSink&) = delete;
  QhullErrorSink& operator=(const QhullErrorSink&) = delete;
  std::FILE* get() const { return file_ != nullptr ? file_ : stderr; }

 private:
  std::FILE* file_;
};

// The convex hull of `points` (qhull, triangulated). False when the points
// span no volume.
bool ConvexHull(const std::vector<Eigen::Vector3d>& points, const QhullErrorSink& sink,
                Hull* hull) {
  if (points.size() < 4) return false;
  std::vector<coordT> coordinates;
  coordinates.reserve(3 * points.size());
  for (const Eigen::Vector3d& p : points) {
    coordinates.insert(coordinates.end(), {p.x(), p.y(), p.z()});
  }
  qhT context;
  qhT* qh = &context;
  qh_zero(qh, sink.get());
  char command[] = "qhull Qt";
  const int status = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coordinates.data(), False,
                                  command, nullptr, sink.get());
  bool ok = status == 0;
  if (ok) {
    hull->mesh = TriangleMesh();
    std::map<int, int> local;
    facetT* facet;
    FORALLfacets {
      std::array<int, 3> corner{};
      int count = 0;
      vertexT* vertex;
      vertexT** vertexp;
      FOREACHvertex_(facet->vertices) {
        if (count < 3) corner[count] = qh_pointid(qh, vertex->point);
        ++count;
      }
      if (count != 3) continue;
      Eigen::Vector3i t;
      for (int k = 0; k < 3; ++k) {
        const auto [it, inserted] =
            local.emplace(corner[k], static_cast<int>(hull->mesh.vertices.size()));
        if (inserted) hull->mesh.vertices.push_back(points[corner[k]]);
        t[k] = it->second;
      }
      const Eigen::Vector3d& a = hull->mesh.vertices[t[0]];
      const Eigen::Vector3d n =
          (hull->mesh.vertices[t[1]] - a).cross(hull->mesh.vertices[t[2]] - a);
      const Eigen::Vector3d outward(facet->normal[0], facet->normal[1], facet->normal[2]);
      if (n.dot(outward) < 0.0) std::swap(t[1], t[2]);
      hull->mesh.triangles.push_back(t);
    }
    hull->volume = MeshVolume(hull->mesh);
    ok = hull->volume > 0.0 && IsWatertight(hull->mesh);
  }
  qh_freeqhull(qh, !qh_ALL);
  int still_long = 0;
  int total_long = 0;
  qh_memfreeshort(qh, &still_long, &total_long);
  return ok;
}

// Greedily merges touching parts whose union is nearly convex: the two
// parts whose hull bulges least out of them (the hull's volume beyond the
// original parts it holds, spread over its surface) become their hull, while
// that bulge stays within kMergeBulge_m. Measuring against the original
// parts keeps errors from adding up over repeated merges. V-HACD cuts even a
// dice into 64 hulls; fewer geoms make contacts fewer and MuJoCo's
// collision detection several times faster.
std::vector<TriangleMesh> MergeNearlyConvexParts(std::vector<TriangleMesh> parts) {
  struct Part {
    TriangleMesh mesh;
    double volume = 0.0;  // of the original parts it holds
    Eigen::AlignedBox3d box;
    bool alive = true;
  };
  std::vector<Part> pool;
  for (TriangleMesh& mesh : parts) {
    Part part;
    part.volume = std::abs(MeshVolume(mesh));
    for (const Eigen::Vector3d& v : mesh.vertices) part.box.extend(v);
    part.mesh = std::move(mesh);
    pool.push_back(std::move(part));
  }
  struct Candidate {
    int a;
    int b;
    double bulge_m;
    Hull hull;
  };
  std::vector<Candidate> candidates;
  const QhullErrorSink sink;
  const auto consider = [&](int a, int b) {
    Eigen::AlignedBox3d grown = pool[a].box;
    grown.min().array() -= kMergeTouch_m;
    grown.max().array() += kMergeTouch_m;
    if (!grown.intersects(pool[b].box)) return;
    std::vector<Eigen::Vector3d> points = pool[a].mesh.vertices;
    points.insert(points.end(), pool[b].mesh.vertices.begin(), pool[b].mesh.vertices.end());
    Candidate candidate{a, b, 0.0, Hull()};
    if (!ConvexHull(points, sink, &candidate.hull)) return;
    double area = 0.0;
    const std::vector<Eigen::Vector3d>& v = candidate.hull.mesh.vertices;
    for (const Eigen::Vector3i& t : candidate.hull.mesh.triangles) {
      area += 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm();
    }
    candidate.bulge_m = (candidate.hull.volume - pool[a].volume - pool[b].volume) / area;
    if (candidate.bulge_m <= kMergeBulge_m) candidates.push_back(std::move(candidate));
  };
  for (int a = 0; a < static_cast<int>(pool.size()); ++a) {
    for (int b = a + 1; b < static_cast<int>(pool.size()); ++b) consider(a, b);
  }
  while (!candidates.empty()) {
    const auto best = std::min_element(
        candidates.begin(), candidates.end(),
        [](const Candidate& x, const Candidate& y) { return x.bulge_m < y.bulge_m; });
    const int a = best->a;
    const int b = best->b;
    Part merged;
    merged.mesh = std::move(best->hull.mesh);
    merged.volume = pool[a].volume + pool[b].volume;
    for (const Eigen::Vector3d& p : merged.mesh.vertices) merged.box.extend(p);
    pool[a].alive = false;
    pool[b].alive = false;
    candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                    [a, b](const Candidate& c) {
                                      return c.a == a || c.a == b || c.b == a || c.b == b;
                                    }),
                     candidates.end());
    pool.push_back(std::move(merged));
    const int index = static_cast<int>(pool.size()) - 1;
    for (int other = 0; other < index; ++other) {
      if (pool[other].alive) consider(other, index);
    }
  }
  std::vector<TriangleMesh> merged_parts;
  for (Part& part : pool) {
    if (part.alive) merged_parts.push_back(std::move(part.mesh));
  }
  return merged_parts;
}

// Parses "x y z" of an XML attribute.
Eigen::Vector3d ParseTriple(const fs::path& path, const TiXmlElement& element, const char* name) {
  const char* text = element.Attribute(name);
  if (text == nullptr) return Eigen::Vector3d::Zero();
  std::istringstream in(text);
  Eigen::Vector3d value;
  if (!(in >> value.x() >> value.y() >> value.z()) || !value.allFinite()) {
    Fail(path, std::string("<") + element.Value() + " " + name + "=\"" + text +
                   "\"> needs three finite numbers.");
  }
  return value;
}

// The pose of a URDF <origin> (identity without one): R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Isometry3d ParseOrigin(const fs::path& path, const TiXmlElement* parent) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (parent == nullptr) return X;
  const TiXmlElement* origin = parent->FirstChildElement("origin");
  if (origin == nullptr) return X;
  const Eigen::Vector3d rpy = ParseTriple(path, *origin, "rpy");
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = ParseTriple(path, *origin, "xyz");
  return X;
}

struct UrdfInfo {
  double mass_kg = 0.0;
  Eigen::Isometry3d X_OV = Eigen::Isometry3d::Identity();  // visual mesh in O
  Eigen::Isometry3d X_OC = Eigen::Isometry3d::Identity();  // collision mesh in O
};

UrdfInfo ReadUrdf(const fs::path& path) {
  const std::string text = ReadWholeFile(path);
  TiXmlDocument document;
  document.Parse(text.c_str());
  if (document.Error()) {
    Fail(path, std::string("is not well-formed XML (") + document.ErrorDesc() + " at line " +
                   std::to_string(document.ErrorRow()) + ").");
  }
  const TiXmlElement* robot = document.RootElement();
  if (robot == nullptr || std::strcmp(robot->Value(), "robot") != 0) {
    Fail(path, "has no <robot> root element; it is not a URDF.");
  }
  const TiXmlElement* link = robot->FirstChildElement("link");
  if (link == nullptr) Fail(path, "has no <link>; an object URDF needs one.");
  const TiXmlElement* inertial = link->FirstChildElement("inertial");
  const TiXmlElement* mass = inertial != nullptr ? inertial->FirstChildElement("mass") : nullptr;
  UrdfInfo info;
  if (mass == nullptr || mass->QueryDoubleAttribute("value", &info.mass_kg) != TIXML_SUCCESS) {
    Fail(path, "has no <inertial><mass value=\"...\"/> in its first link.");
  }
  if (!std::isfinite(info.mass_kg) || info.mass_kg <= 0.0) {
    Fail(path, "mass is " + std::to_string(info.mass_kg) + " kg; it must be positive.");
  }
  const TiXmlElement* visual = link->FirstChildElement("visual");
  const TiXmlElement* collision = link->FirstChildElement("collision");
  info.X_OV = ParseOrigin(path, visual);
  info.X_OC = collision != nullptr && collision->FirstChildElement("origin") != nullptr
                  ? ParseOrigin(path, collision)
                  : info.X_OV;
  return info;
}

void Transform(const Eigen::Isometry3d& X, TriangleMesh* mesh) {
  for (Eigen::Vector3d& v : mesh->vertices) v = X * v;
}

void CheckPositive(const char* function, const char* what, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    std::ostringstream msg;
    msg << function << "(): " << what << " is " << value << "; it must be finite and positive.";
    throw std::invalid_argument(msg.str());
  }
}

ObjectType FromSingleMesh(std::string name, TriangleMesh mesh, double mass_kg) {
  ObjectType type;
  type.name = std::move(name);
  type.collision_parts.push_back(mesh);
  type.visual = std::move(mesh);
  type.mass_kg = mass_kg;
  return type;
}

std::string Millimetres(double metres) {
  return std::to_string(static_cast<long>(std::lround(metres * 1000.0)));
}

}  // namespace

namespace {

// Axis-aligned bounds of the visual mesh (of the collision parts when it is
// empty); zero when both are empty.
Eigen::AlignedBox3d ObjectBounds(const ObjectType& object) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : object.visual.vertices) box.extend(v);
  if (object.visual.vertices.empty()) {
    for (const TriangleMesh& part : object.collision_parts) {
      for (const Eigen::Vector3d& v : part.vertices) box.extend(v);
    }
  }
  if (box.isEmpty()) box = Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  return box;
}

}  // namespace

Eigen::Vector3d ObjectType::min_corner() const { return ObjectBounds(*this).min(); }

Eigen::Vector3d ObjectType::max_corner() const { return ObjectBounds(*this).max(); }

ObjectType ObjectType::Scaled(double factor) const {
  CheckPositive("ObjectType::Scaled", "factor", factor);
  ObjectType scaled = *this;
  for (Eigen::Vector3d& v : scaled.visual.vertices) v *= factor;
  for (TriangleMesh& part : scaled.collision_parts) {
    for (Eigen::Vector3d& v : part.vertices) v *= factor;
  }
  scaled.mass_kg = mass_kg * factor * factor * factor;
  scaled.scale = scale * factor;
  return scaled;
}

std::vector<ObjectType> LoadObjectSet(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw std::invalid_argument("LoadObjectSet(): '" + dir +
                                "' is not a directory; pass the folder that holds one sub-folder "
                                "per object (e.g. ../shared/data/ycb).");
  }
  std::vector<fs::path> folders;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (entry.is_directory()) folders.push_back(entry.path());
  }
  std::sort(folders.begin(), folders.end());

  std::vector<ObjectType> set;
  for (const fs::path& folder : folders) {
    const std::array<fs::path, 3> files = {folder / kVisualFile, folder / kCollisionFile,
                                           folder / kUrdfFile};
    int present = 0;
    for (const fs::path& file : files) present += fs::exists(file) ? 1 : 0;
    if (present == 0) continue;
    for (const fs::path& file : files) {
      if (!fs::exists(file)) {
        Fail(file, "is missing; an object folder needs " + std::string(kVisualFile) + ", " +
                       kCollisionFile + " and " + kUrdfFile + ".");
      }
    }
    const UrdfInfo urdf = ReadUrdf(files[2]);
    ObjectType type;
    type.name = folder.filename().string();
    type.mass_kg = urdf.mass_kg;
    type.visual = ReadObj(files[0]);
    Transform(urdf.X_OV, &type.visual);
    type.collision_parts = MergeNearlyConvexParts(SplitConvexParts(ReadStl(files[1])));
    if (type.collision_parts.empty()) {
      Fail(files[1], "has no convex part with 4 or more vertices and a volume over 0.01 mm³.");
    }
    for (TriangleMesh& part : type.collision_parts) Transform(urdf.X_OC, &part);
    set.push_back(std::move(type));
  }
  if (set.empty()) {
    throw std::invalid_argument("LoadObjectSet(): '" + dir + "' holds no object folder (one with " +
                                kVisualFile + ", " + kCollisionFile + " and " + kUrdfFile + ").");
  }
  return set;
}

double NarrowestFootprintWidth(const ObjectType& object) {
  std::vector<Eigen::Vector2d> points;
  for (const TriangleMesh& part : object.collision_parts) {
    for (const Eigen::Vector3d& v : part.vertices) points.emplace_back(v.x(), v.y());
  }
  if (points.empty()) {
    for (const Eigen::Vector3d& v : object.visual.vertices) points.emplace_back(v.x(), v.y());
  }
  const std::vector<Eigen::Vector2d> hull = ConvexHull2d(std::move(points));
  if (hull.size() < 3) return 0.0;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  // The narrowest width is attained with one plane on a hull edge.
  double narrowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d edge = hull[(i + 1) % hull.size()] - a;
    const double length = edge.norm();
    if (length <= 0.0) continue;
    double widest = 0.0;
    for (const Eigen::Vector2d& p : hull) widest = std::max(widest, cross(a, a + edge, p) / length);
    narrowest = std::min(narrowest, widest);
  }
  return std::isfinite(narrowest) ? narrowest : 0.0;
}

ObjectType MakeBox(const Eigen::Vector3d& size_m, double mass_kg) {
  for (int k = 0; k < 3; ++k) CheckPositive("MakeBox", "a size", size_m[k]);
  CheckPositive("MakeBox", "mass_kg", mass_kg);
  const Eigen::Vector3d half = 0.5 * size_m;
  TriangleMesh mesh;
  // Corner i has x from bit 0, y from bit 1, z from bit 2.
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                               (i & 4) ? half.z() : -half.z());
  }
  // Faces as counter-clockwise quads seen from outside: -z, +z, -y, +y, -x, +x.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.emplace_back(q[0], q[1], q[2]);
    mesh.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return FromSingleMesh("box_" + Millimetres(size_m.x()) + "x" + Millimetres(size_m.y()) + "x" +
                            Millimetres(size_m.z()) + "mm",
                        std::move(mesh), mass_kg);
}

ObjectType MakeCylinder(double radius_m, double height_m, double mass_kg) {
  CheckPositive("MakeCylinder", "radius_m", radius_m);
  CheckPositive("MakeCylinder", "height_m", height_m);
  CheckPositive("MakeCylinder", "mass_kg", mass_kg);
  constexpr int kSegments = 48;
  TriangleMesh mesh;
  const double half = 0.5 * height_m;
  // Ring vertex i: bottom 2i, top 2i + 1; then the two cap centres.
  for (int i = 0; i < kSegments; ++i) {
    const double angle = 2.0 * kPi * i / kSegments;
    const double x = radius_m * std::cos(angle);
    const double y = radius_m * std::sin(angle);
    mesh.vertices.emplace_back(x, y, -half);
    mesh.vertices.emplace_back(x, y, half);
  }
  const int bottom = 2 * kSegments;
  const int top = bottom + 1;
  mesh.vertices.emplace_back(0.0, 0.0, -half);
  mesh.vertices.emplace_back(0.0, 0.0, half);
  for (int i = 0; i < kSegments; ++i) {
    const int j = (i + 1) % kSegments;
    mesh.triangles.emplace_back(bottom, 2 * j, 2 * i);
    mesh.triangles.emplace_back(top, 2 * i + 1, 2 * j + 1);
    mesh.triangles.emplace_back(2 * i, 2 * j, 2 * j + 1);
    mesh.triangles.emplace_back(2 * i, 2 * j + 1, 2 * i + 1);
  }
  return FromSingleMesh("cylinder_r" + Millimetres(radius_m) + "_h" + Millimetres(height_m) + "mm",
                        std::move(mesh), mass_kg);
}

ObjectType MakeSphere(double radius_m, double mass_kg) {
  CheckPositive("MakeSphere", "radius_m", radius_m);
  CheckPositive("MakeSphere", "mass_kg", mass_kg);
  // An icosahedron subdivided twice (162 vertices, 320 faces, within 1 % of
  // the radius), turned so that a face lies flat at the bottom: a sphere
  // mesh balanced on a vertex (a UV sphere's pole) rolls off it.
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh mesh;
  mesh.vertices = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                   {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  mesh.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (Eigen::Vector3d& v : mesh.vertices) v.normalize();
  for (int level = 0; level < 2; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    const auto middle = [&mesh, &midpoint](int a, int b) {
      const auto [it, inserted] =
          midpoint.emplace(std::minmax(a, b), static_cast<int>(mesh.vertices.size()));
      if (inserted) mesh.vertices.push_back((mesh.vertices[a] + mesh.vertices[b]).normalized());
      return it->second;
    };
    std::vector<Eigen::Vector3i> finer;
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const int ab = middle(t[0], t[1]);
      const int bc = middle(t[1], t[2]);
      const int ca = middle(t[2], t[0]);
      finer.emplace_back(t[0], ab, ca);
      finer.emplace_back(t[1], bc, ab);
      finer.emplace_back(t[2], ca, bc);
      finer.emplace_back(ab, bc, ca);
    }
    mesh.triangles = std::move(finer);
  }
  const Eigen::Vector3i& bottom = *std::min_element(
      mesh.triangles.begin(), mesh.triangles.end(),
      [&mesh](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
        const auto z = [&mesh](const Eigen::Vector3i& t) {
          return mesh.vertices[t[0]].z() + mesh.vertices[t[1]].z() + mesh.vertices[t[2]].z();
        };
        return z(a) < z(b);
      });
  const Eigen::Vector3d normal = (mesh.vertices[bottom[1]] - mesh.vertices[bottom[0]])
                                     .cross(mesh.vertices[bottom[2]] - mesh.vertices[bottom[0]]);
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(normal, -Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (Eigen::Vector3d& v : mesh.vertices) v = radius_m * (R * v);
  return FromSingleMesh("sphere_r" + Millimetres(radius_m) + "mm", std::move(mesh), mass_kg);
}

std::vector<ObjectType> PrimitiveObjectSet() {
  return {MakeBox({0.05, 0.05, 0.08}, 0.15), MakeBox({0.04, 0.06, 0.10}, 0.2),
          MakeCylinder(0.03, 0.10, 0.3), MakeCylinder(0.025, 0.08, 0.15), MakeSphere(0.035, 0.1)};
}

}  // namespace sqgrasp::sim
