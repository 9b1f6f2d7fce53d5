#include "sqgrasp/sim/depth_renderer.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/atomic_file.h"
#include "sqgrasp/common/format.h"
#include "sqgrasp/common/hash.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/geometry/pose.h"

namespace sqgrasp::sim {
namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();

[[noreturn]] void Fail(const std::string& message) { throw std::invalid_argument(message); }

struct SceneDeleter {
  void operator()(RTCScene scene) const { rtcReleaseScene(scene); }
};
using ScenePtr = std::unique_ptr<RTCSceneTy, SceneDeleter>;
struct DeviceDeleter {
  void operator()(RTCDevice device) const { rtcReleaseDevice(device); }
};
using DevicePtr = std::unique_ptr<RTCDeviceTy, DeviceDeleter>;

// A new reference to `scene` (the caller releases it).
ScenePtr Retained(RTCScene scene) {
  rtcRetainScene(scene);
  return ScenePtr(scene);
}

// Cached BVHs: at most this many triangles (about 100 bytes each) are kept
// beyond those of the current call.
constexpr std::size_t kMaxCachedTriangles = 1'000'000;

// Identifies a mesh by its content (the same pointer may hold another mesh
// on the next call, and equal meshes share one BVH).
struct MeshKey {
  std::uint64_t hash = 0;
  std::size_t num_vertices = 0;
  std::size_t num_triangles = 0;
  bool operator==(const MeshKey& other) const {
    return hash == other.hash && num_vertices == other.num_vertices &&
           num_triangles == other.num_triangles;
  }
};
struct MeshKeyHash {
  std::size_t operator()(const MeshKey& key) const { return static_cast<std::size_t>(key.hash); }
};

void ThrowIfEmbreeFailed(RTCDevice device, const char* step) {
  const RTCError error = rtcGetDeviceError(device);
  if (error == RTC_ERROR_NONE) return;
  std::ostringstream msg;
  msg << "DepthRenderer::Render(): Embree failed while " << step << " (error " << error
      << (error == RTC_ERROR_OUT_OF_MEMORY ? ", out of memory" : "")
      << "); render fewer or smaller meshes.";
  throw std::runtime_error(msg.str());
}

// Adds a triangle geometry with vertices p (float, stride 16 so that every
// vertex can be read with one SSE load) under `id`.
void AttachTriangles(RTCDevice device, RTCScene scene, unsigned id,
                     const std::vector<Eigen::Vector3f>& p,
                     const std::vector<Eigen::Vector3i>& triangles) {
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 4 * sizeof(float), p.size()));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), triangles.size()));
  if (vertices == nullptr || indices == nullptr) {
    rtcReleaseGeometry(geometry);
    ThrowIfEmbreeFailed(device, "allocating a mesh");
    throw std::runtime_error("DepthRenderer::Render(): Embree could not allocate a mesh.");
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    vertices[4 * i + 0] = p[i].x();
    vertices[4 * i + 1] = p[i].y();
    vertices[4 * i + 2] = p[i].z();
    vertices[4 * i + 3] = 0.0f;
  }
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = static_cast<unsigned>(triangles[t][k]);
  }
  rtcCommitGeometry(geometry);
  rtcAttachGeometryByID(scene, geometry, id);
  rtcReleaseGeometry(geometry);
}

// An empty scene with robust (watertight) intersection: no ray slips between
// two triangles.
ScenePtr NewScene(RTCDevice device) {
  ScenePtr scene(rtcNewScene(device));
  if (!scene) {
    ThrowIfEmbreeFailed(device, "creating a scene");
    throw std::runtime_error("DepthRenderer::Render(): Embree could not create a scene.");
  }
  rtcSetSceneFlags(scene.get(), RTC_SCENE_FLAG_ROBUST);
  return scene;
}

MeshKey KeyOf(const TriangleMesh& mesh) {
  // A multiplicative word hash of the bits, finished by SplitMix64.
  std::uint64_t h = 0;
  const auto add = [&h](std::uint64_t word) {
    h = ((h << 5) | (h >> 59)) ^ word;
    h *= 0x100000001b3ULL;
  };
  for (const Eigen::Vector3d& p : mesh.vertices) {
    for (int k = 0; k < 3; ++k) {
      std::uint64_t bits;
      std::memcpy(&bits, &p[k], sizeof(bits));
      add(bits);
    }
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    add((static_cast<std::uint64_t>(static_cast<std::uint32_t>(t[0])) << 32) |
        static_cast<std::uint32_t>(t[1]));
    add(static_cast<std::uint32_t>(t[2]));
  }
  return MeshKey{MixSeed(h), mesh.vertices.size(), mesh.triangles.size()};
}

void CheckMesh(const TriangleMesh* mesh, const Eigen::Isometry3d& X_WM, std::size_t index) {
  const std::string what = "DepthRenderer::Render(): mesh " + std::to_string(index);
  if (mesh == nullptr) Fail(what + " is null; pass a pointer to a TriangleMesh.");
  if (!IsRigidTransform(X_WM)) {
    Fail(what + ": X_WM is not a finite rigid transform; pass a proper pose.");
  }
  const int num_vertices = static_cast<int>(mesh->vertices.size());
  for (std::size_t i = 0; i < mesh->vertices.size(); ++i) {
    if (!mesh->vertices[i].allFinite()) {
      Fail(what + " has a non-finite vertex " + std::to_string(i) + "; remove it.");
    }
  }
  for (std::size_t t = 0; t < mesh->triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh->triangles[t];
    if (tri.minCoeff() < 0 || tri.maxCoeff() >= num_vertices) {
      Fail(what + ": triangle " + std::to_string(t) + " has a vertex index " +
           std::to_string(tri.minCoeff() < 0 ? tri.minCoeff() : tri.maxCoeff()) + " outside [0, " +
           std::to_string(num_vertices) + "); fix the mesh's indices.");
    }
  }
}

// The exact ray cast of one pixel: depth z in C (infinity for no hit), what
// was hit and the cosine between the ray and the surface normal.
struct Hit {
  float depth = kInfinity;
  int label = DepthView::kNoReturn;
  float cos_incidence = 1.0f;
};

}  // namespace

void CameraModel::Validate() const {
  constexpr char kOwner[] = "CameraModel::Validate()";
  intrinsics.Validate("CameraModel::Validate(): intrinsics", PinholeCamera::kMaxRenderedSide);
  CheckOption(min_depth_m >= 0.0 && std::isfinite(min_depth_m), kOwner, "min_depth_m", min_depth_m,
              "it must be finite and >= 0");
  CheckOption(max_depth_m > min_depth_m && std::isfinite(max_depth_m), kOwner, "max_depth_m",
              max_depth_m, "it must be finite and above min_depth_m");
}

void DepthNoise::Validate() const {
  constexpr char kOwner[] = "DepthNoise::Validate()";
  CheckOption(sigma_at_1m_m >= 0.0 && std::isfinite(sigma_at_1m_m), kOwner, "sigma_at_1m_m",
              sigma_at_1m_m, "it must be finite and >= 0 (0: no noise)");
  CheckOption(edge_jump_m >= 0.0 && std::isfinite(edge_jump_m), kOwner, "edge_jump_m", edge_jump_m,
              "it must be finite and >= 0 (0: no edges)");
  CheckOption(edge_dropout >= 0.0 && edge_dropout <= 1.0, kOwner, "edge_dropout", edge_dropout,
              "it must be a probability in [0, 1]");
  CheckOption(grazing_angle_rad >= 0.0 && grazing_angle_rad <= kHalfPi, kOwner, "grazing_angle_rad",
              grazing_angle_rad, "it must be in [0, pi/2] (0: no grazing dropout)");
}

Eigen::Vector3f DepthView::PointAt(int u, int v) const {
  if (u < 0 || v < 0 || u >= camera.intrinsics.width || v >= camera.intrinsics.height ||
      depth_m.size() !=
          static_cast<std::size_t>(camera.intrinsics.width) * camera.intrinsics.height) {
    throw std::out_of_range("DepthView::PointAt(): pixel (" + std::to_string(u) + ", " +
                            std::to_string(v) + ") is outside the " +
                            std::to_string(camera.intrinsics.width) + "x" +
                            std::to_string(camera.intrinsics.height) + " image or the view holds " +
                            std::to_string(depth_m.size()) + " depths.");
  }
  const float z = depth_m[static_cast<std::size_t>(v) * camera.intrinsics.width + u];
  if (!(z > 0.0f)) return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  return Eigen::Vector3f(static_cast<float>((u - camera.intrinsics.cx) / camera.intrinsics.fx) * z,
                         static_cast<float>((v - camera.intrinsics.cy) / camera.intrinsics.fy) * z,
                         z);
}

struct DepthRenderer::Impl {
  struct CachedMesh {
    ScenePtr scene;  // the mesh in its own frame M
    std::uint64_t last_call = 0;
  };

  DevicePtr device;
  double table_half_size_m = 0.0;
  std::mutex mutex;  // guards the members below
  std::unordered_map<MeshKey, CachedMesh, MeshKeyHash> cache;
  std::size_t cached_triangles = 0;
  std::uint64_t num_calls = 0;

  // A reference to the BVH of `mesh` (built on a miss), marked as used by
  // `call`; then the least recently used BVHs of earlier calls are dropped
  // while the cache holds more than kMaxCachedTriangles.
  ScenePtr MeshScene(const TriangleMesh& mesh, const MeshKey& key, std::uint64_t call) {
    auto found = cache.find(key);
    if (found == cache.end()) {
      ScenePtr scene = NewScene(device.get());
      std::vector<Eigen::Vector3f> p_M(mesh.vertices.size());
      for (std::size_t i = 0; i < p_M.size(); ++i) p_M[i] = mesh.vertices[i].cast<float>();
      AttachTriangles(device.get(), scene.get(), 0, p_M, mesh.triangles);
      // Embree builds with TBB tasks; isolated, this thread cannot pick up an
      // outer task (another Render() call) and lock the mutex it holds.
      tbb::this_task_arena::isolate([&] { rtcCommitScene(scene.get()); });
      ThrowIfEmbreeFailed(device.get(), "building a mesh's BVH");
      found = cache.emplace(key, CachedMesh{std::move(scene), call}).first;
      cached_triangles += key.num_triangles;
      while (cached_triangles > kMaxCachedTriangles) {
        auto oldest = cache.end();
        for (auto it = cache.begin(); it != cache.end(); ++it) {
          if (it->second.last_call < call &&
              (oldest == cache.end() || it->second.last_call < oldest->second.last_call)) {
            oldest = it;
          }
        }
        if (oldest == cache.end()) break;
        cached_triangles -= oldest->first.num_triangles;
        cache.erase(oldest);
      }
    }
    found->second.last_call = call;
    return Retained(found->second.scene.get());
  }
};

DepthRenderer::DepthRenderer(double table_half_size_m) : impl_(std::make_unique<Impl>()) {
  if (!(table_half_size_m >= 0.0) || !std::isfinite(table_half_size_m)) {
    Fail("DepthRenderer(): table_half_size_m " + FormatNumber(table_half_size_m) +
         " must be finite and >= 0 (0: no table).");
  }
  impl_->table_half_size_m = table_half_size_m;
  impl_->device.reset(rtcNewDevice(nullptr));
  if (!impl_->device) {
    std::ostringstream msg;
    msg << "DepthRenderer(): Embree could not create a device (error " << rtcGetDeviceError(nullptr)
        << "); check that the CPU supports SSE2.";
    throw std::runtime_error(msg.str());
  }
}

DepthRenderer::~DepthRenderer() = default;
DepthRenderer::DepthRenderer(DepthRenderer&&) noexcept = default;
DepthRenderer& DepthRenderer::operator=(DepthRenderer&&) noexcept = default;

double DepthRenderer::table_half_size_m() const { return impl_->table_half_size_m; }

DepthView DepthRenderer::Render(
    const std::vector<std::pair<const TriangleMesh*, Eigen::Isometry3d>>& meshes_W,
    const Eigen::Isometry3d& X_WC, const CameraModel& camera, const DepthNoise& noise,
    std::uint64_t seed) const {
  camera.Validate();
  noise.Validate();
  if (!IsRigidTransform(X_WC)) {
    Fail("DepthRenderer::Render(): X_WC is not a finite rigid transform; pass a proper pose.");
  }
  for (std::size_t k = 0; k < meshes_W.size(); ++k) {
    CheckMesh(meshes_W[k].first, meshes_W[k].second, k);
  }
  RTCDevice device = impl_->device.get();
  rtcGetDeviceError(device);  // clears an error left on this thread

  // Everything is cast in C: the rays start at the origin with z = 1, so the
  // hit distance is the depth. Each mesh is an instance (pose X_CM) of its
  // BVH in M, built once per renderer; the table is two triangles in C.
  std::vector<MeshKey> keys(meshes_W.size());
  for (std::size_t k = 0; k < meshes_W.size(); ++k) keys[k] = KeyOf(*meshes_W[k].first);
  std::vector<ScenePtr> mesh_scenes(meshes_W.size());
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    const std::uint64_t call = ++impl_->num_calls;
    for (std::size_t k = 0; k < meshes_W.size(); ++k) {
      if (meshes_W[k].first->triangles.empty()) continue;
      mesh_scenes[k] = impl_->MeshScene(*meshes_W[k].first, keys[k], call);
    }
  }
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  std::vector<Eigen::Matrix3f> R_CM(meshes_W.size());
  const ScenePtr scene = NewScene(device);
  for (std::size_t k = 0; k < meshes_W.size(); ++k) {
    if (!mesh_scenes[k]) continue;
    const Eigen::Isometry3d X_CM = X_CW * meshes_W[k].second;
    R_CM[k] = X_CM.linear().cast<float>();
    const Eigen::Matrix<float, 3, 4> transform = X_CM.matrix().topRows<3>().cast<float>();
    RTCGeometry instance = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(instance, mesh_scenes[k].get());
    // Eigen stores column-major: the 3 × 4 matrix as 12 floats.
    rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, transform.data());
    rtcCommitGeometry(instance);
    rtcAttachGeometryByID(scene.get(), instance, static_cast<unsigned>(k));
    rtcReleaseGeometry(instance);
  }
  const unsigned table_id = static_cast<unsigned>(meshes_W.size());
  if (impl_->table_half_size_m > 0.0) {
    const double h = impl_->table_half_size_m;
    const std::vector<Eigen::Vector3f> p_C = {(X_CW * Eigen::Vector3d(-h, -h, 0.0)).cast<float>(),
                                              (X_CW * Eigen::Vector3d(h, -h, 0.0)).cast<float>(),
                                              (X_CW * Eigen::Vector3d(h, h, 0.0)).cast<float>(),
                                              (X_CW * Eigen::Vector3d(-h, h, 0.0)).cast<float>()};
    AttachTriangles(device, scene.get(), table_id, p_C,
                    {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(0, 2, 3)});
  }
  rtcCommitScene(scene.get());
  ThrowIfEmbreeFailed(device, "building the scene");

  const int width = camera.intrinsics.width;
  const int height = camera.intrinsics.height;
  const std::size_t num_pixels = static_cast<std::size_t>(width) * height;
  // Pixel (u, v) looks along (dir_x[u], dir_y[v], 1) in C.
  std::vector<float> dir_x(width);
  std::vector<float> dir_y(height);
  for (int u = 0; u < width; ++u)
    dir_x[u] = static_cast<float>((u - camera.intrinsics.cx) / camera.intrinsics.fx);
  for (int v = 0; v < height; ++v)
    dir_y[v] = static_cast<float>((v - camera.intrinsics.cy) / camera.intrinsics.fy);
  std::vector<Hit> hits(num_pixels);
  // Records a hit; a mesh's normal comes in M (Embree's instance space).
  const auto store = [&](int u, int v, float depth, unsigned geom_id, unsigned inst_id,
                         const Eigen::Vector3f& normal) {
    if (geom_id == RTC_INVALID_GEOMETRY_ID) return;
    Hit& hit = hits[static_cast<std::size_t>(v) * width + u];
    hit.depth = depth;
    Eigen::Vector3f normal_C = normal;
    if (inst_id != RTC_INVALID_GEOMETRY_ID) {
      hit.label = static_cast<int>(inst_id);
      normal_C = R_CM[inst_id] * normal;
    } else {
      hit.label = DepthView::kTable;
    }
    const Eigen::Vector3f dir(dir_x[u], dir_y[v], 1.0f);
    const float scale = dir.norm() * normal_C.norm();
    hit.cos_incidence = scale > 0.0f ? std::abs(dir.dot(normal_C)) / scale : 0.0f;
  };
  // Packets of 4 × 4 pixels (coherent primary rays), bands of 4 rows.
  constexpr int kTile = 4;
  const int num_bands = (height + kTile - 1) / kTile;
  tbb::parallel_for(
      tbb::blocked_range<int>(0, num_bands), [&](const tbb::blocked_range<int>& bands) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        RTCRayHit16 packet;
        alignas(64) int valid[16];
        for (int band = bands.begin(); band < bands.end(); ++band) {
          for (int u0 = 0; u0 < width; u0 += kTile) {
            for (int k = 0; k < 16; ++k) {
              const int u = u0 + k % kTile;
              const int v = band * kTile + k / kTile;
              const bool inside = u < width && v < height;
              valid[k] = inside ? -1 : 0;
              packet.ray.org_x[k] = packet.ray.org_y[k] = packet.ray.org_z[k] = 0.0f;
              packet.ray.dir_x[k] = inside ? dir_x[u] : 0.0f;
              packet.ray.dir_y[k] = inside ? dir_y[v] : 0.0f;
              packet.ray.dir_z[k] = 1.0f;
              packet.ray.tnear[k] = 0.0f;
              packet.ray.tfar[k] = kInfinity;
              packet.ray.time[k] = 0.0f;
              packet.ray.mask[k] = ~0u;
              packet.ray.id[k] = static_cast<unsigned>(k);
              packet.ray.flags[k] = 0;
              packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
              packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect16(valid, scene.get(), &context, &packet);
            for (int k = 0; k < 16; ++k) {
              if (valid[k] == 0) continue;
              store(u0 + k % kTile, band * kTile + k / kTile, packet.ray.tfar[k],
                    packet.hit.geomID[k], packet.hit.instID[0][k],
                    Eigen::Vector3f(packet.hit.Ng_x[k], packet.hit.Ng_y[k], packet.hit.Ng_z[k]));
            }
          }
        }
      });

  // Noise and dropout, one generator per row (the same on any thread count).
  DepthView view;
  view.camera = camera;
  view.X_WC = X_WC;
  view.depth_m.assign(num_pixels, 0.0f);
  view.labels.assign(num_pixels, DepthView::kNoReturn);
  const bool grazing = noise.grazing_angle_rad > 0.0;
  const float cos_grazing = static_cast<float>(std::cos(noise.grazing_angle_rad));
  const bool edges = noise.edge_jump_m > 0.0 && noise.edge_dropout > 0.0;
  const float jump = static_cast<float>(noise.edge_jump_m);
  const auto is_edge = [&](int u, int v, float depth) {
    const auto differs = [&](int un, int vn) {
      // A neighbour without hit is infinitely far: always a jump.
      return !(std::abs(hits[static_cast<std::size_t>(vn) * width + un].depth - depth) <= jump);
    };
    return (u > 0 && differs(u - 1, v)) || (u + 1 < width && differs(u + 1, v)) ||
           (v > 0 && differs(u, v - 1)) || (v + 1 < height && differs(u, v + 1));
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      std::mt19937_64 rng(MixSeed(seed ^ MixSeed(static_cast<std::uint64_t>(v))));
      std::normal_distribution<double> unit_normal(0.0, 1.0);
      std::uniform_real_distribution<double> unit_uniform(0.0, 1.0);
      for (int u = 0; u < width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * width + u;
        const Hit& hit = hits[i];
        if (hit.label == DepthView::kNoReturn) continue;
        if (grazing && hit.cos_incidence < cos_grazing) continue;
        if (edges && is_edge(u, v, hit.depth) && unit_uniform(rng) < noise.edge_dropout) continue;
        double depth = hit.depth;
        if (noise.sigma_at_1m_m > 0.0) {
          depth += noise.sigma_at_1m_m * depth * depth * unit_normal(rng);
        }
        if (depth < camera.min_depth_m || depth > camera.max_depth_m) continue;
        view.depth_m[i] = static_cast<float>(depth);
        view.labels[i] = hit.label;
      }
    }
  });
  return view;
}

PointCloud ViewCloud(const DepthView& view) {
  const int width = view.camera.intrinsics.width, height = view.camera.intrinsics.height;
  PointCloud cloud;
  cloud.width = width;
  cloud.height = height;
  cloud.num_source_points = width * height;
  cloud.points.reserve(view.depth_m.size());
  cloud.source_indices.reserve(view.depth_m.size());
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3f p = view.PointAt(u, v);
      if (!p.allFinite()) continue;
      cloud.points.push_back(p.cast<double>());
      cloud.source_indices.push_back(v * width + u);
    }
  }
  return cloud;
}

namespace {

// WriteViewPcd() and, with `labels`, WriteViewLabelsPcd().
void WriteView(const DepthView& view, const std::string& path, const char* caller_name,
               bool labels) {
  const std::string caller = std::string(caller_name) + "('" + path + "')";
  view.camera.Validate();
  const int width = view.camera.intrinsics.width;
  const int height = view.camera.intrinsics.height;
  const std::size_t num_pixels = static_cast<std::size_t>(width) * height;
  if (view.depth_m.size() != num_pixels || (labels && view.labels.size() != num_pixels)) {
    Fail(caller + ": the view holds " + std::to_string(view.depth_m.size()) + " depths and " +
         std::to_string(view.labels.size()) + " labels for a " + std::to_string(width) + "x" +
         std::to_string(height) + " camera; pass a view made by DepthRenderer::Render().");
  }
  std::ostringstream header;
  header << "# .PCD v0.7 - Point Cloud Data file format\n"
         << (labels ? "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
                    : "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
         << "WIDTH " << width << "\nHEIGHT " << height << "\nVIEWPOINT 0 0 0 1 0 0 0\n"
         << "POINTS " << num_pixels << "\nDATA binary\n";
  std::string bytes = header.str();
  const std::size_t offset = bytes.size();
  const std::size_t stride = (labels ? 4 : 3) * sizeof(float);
  bytes.resize(offset + num_pixels * stride);
  // PCD binary data is the host's float layout (little-endian here, as PCL's).
  char* out = bytes.data() + offset;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3f p_C = view.PointAt(u, v);
      std::memcpy(out, p_C.data(), 3 * sizeof(float));
      if (labels) {
        const int label = view.labels[static_cast<std::size_t>(v) * width + u];
        const std::uint32_t written = label == DepthView::kNoReturn ? 0u
                                      : label == DepthView::kTable
                                          ? 1u
                                          : static_cast<std::uint32_t>(label) + 2u;
        std::memcpy(out + 3 * sizeof(float), &written, sizeof(written));
      }
      out += stride;
    }
  }
  WriteFileAtomically(std::string(caller_name) + "()", path, bytes);
}

}  // namespace

void WriteViewPcd(const DepthView& view, const std::string& path) {
  WriteView(view, path, "WriteViewPcd", false);
}

void WriteViewLabelsPcd(const DepthView& view, const std::string& path) {
  WriteView(view, path, "WriteViewLabelsPcd", true);
}

Eigen::Isometry3d LookAtCamera(const Eigen::Vector3d& target_W, double distance_m,
                               double elevation_rad, double azimuth_rad) {
  if (!target_W.allFinite()) Fail("LookAtCamera(): target_W must be finite.");
  if (!(distance_m > 0.0) || !std::isfinite(distance_m)) {
    Fail("LookAtCamera(): distance_m " + FormatNumber(distance_m) +
         " must be finite and positive.");
  }
  if (!(std::abs(elevation_rad) <= kHalfPi)) {
    Fail("LookAtCamera(): elevation_rad " + FormatNumber(elevation_rad) +
         " must be in [-pi/2, pi/2]; turn the azimuth instead.");
  }
  if (!std::isfinite(azimuth_rad)) {
    Fail("LookAtCamera(): azimuth_rad " + FormatNumber(azimuth_rad) + " must be finite.");
  }
  const double ce = std::cos(elevation_rad);
  const double se = std::sin(elevation_rad);
  const Eigen::Vector3d back_W(ce * std::cos(azimuth_rad), ce * std::sin(azimuth_rad), se);
  // z looks at the target, x is horizontal to the right, y = z × x points down.
  const Eigen::Vector3d z_W = -back_W;
  const Eigen::Vector3d x_W(-std::sin(azimuth_rad), std::cos(azimuth_rad), 0.0);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << x_W, z_W.cross(x_W), z_W;
  X_WC.translation() = target_W + distance_m * back_W;
  return X_WC;
}

}  // namespace sqgrasp::sim
