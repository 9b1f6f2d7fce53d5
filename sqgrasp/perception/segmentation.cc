#include "sqgrasp/perception/segmentation.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/common/disjoint_sets.h"
#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/geometry/neighbour_grid.h"
#include "sqgrasp/geometry/polygon.h"
#include "sqgrasp/geometry/principal_axes.h"

namespace sqgrasp {
namespace {

constexpr double kDegToRad = kPi / 180.0;

// The voxel grid: cell centroids, input points per cell, and the cell of
// every input point (-1 when cropped away).
struct VoxelGrid {
  std::vector<Eigen::Vector3d> centroids;
  std::vector<int> counts;
  std::vector<int> cell_of_point;
};

VoxelGrid Voxelize(Span<const Eigen::Vector3d> points, const std::optional<CropBox>& crop,
                   double voxel_size) {
  VoxelGrid grid;
  grid.cell_of_point.assign(points.size(), -1);
  CellMap map(points.size() / 8);  // a 5 mm grid holds about 8 Kinect points per cell
  const double inverse = 1.0 / voxel_size;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    if (crop &&
        ((p.array() < crop->min_m.array()).any() || (p.array() > crop->max_m.array()).any()))
      continue;
    const Eigen::Array3i c = CellOf(p, inverse);
    const int next = static_cast<int>(grid.counts.size());
    const int id = map.FindOrInsert(PackCell(c.x(), c.y(), c.z()), next);
    if (id == next) {
      grid.centroids.push_back(Eigen::Vector3d::Zero());
      grid.counts.push_back(0);
    }
    grid.centroids[id] += p;
    ++grid.counts[id];
    grid.cell_of_point[i] = id;
  }
  for (size_t c = 0; c < grid.centroids.size(); ++c) grid.centroids[c] /= grid.counts[c];
  return grid;
}

// Least-squares plane through points[indices] (smallest principal axis),
// oriented towards `sensor`.
std::optional<Plane> FitPlane(const std::vector<Eigen::Vector3d>& points,
                              const std::vector<int>& indices, const Eigen::Vector3d& sensor) {
  if (indices.size() < 3) return std::nullopt;
  std::vector<Eigen::Vector3d> subset;
  subset.reserve(indices.size());
  for (int i : indices) subset.push_back(points[i]);
  const PrincipalAxes pca = ComputePrincipalAxes(subset);
  Eigen::Vector3d normal = pca.axes.col(0);
  if (normal.dot(sensor - pca.mean) < 0) normal = -normal;
  return Plane(normal, -normal.dot(pca.mean));
}

struct PlaneHypothesis {
  Eigen::Vector3d normal;
  double offset;
};

// Seeded RANSAC over the cell centroids: the plane facing the sensor with the
// most inlier cells (cells measure area, so a near small plane does not win
// over a far large one). Hand-written rather than pcl::SACSegmentation: that
// cannot take a seed, and the facing-the-sensor test belongs inside the loop.
std::optional<PlaneHypothesis> RansacPlane(const std::vector<Eigen::Vector3d>& cells,
                                           const Eigen::Vector3d& sensor,
                                           const SegmentationOptions& options) {
  const int n = static_cast<int>(cells.size());
  if (n < 3) return std::nullopt;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> sample;
  if (n <= options.table_ransac_sample_size) {
    sample.resize(n);
    std::iota(sample.begin(), sample.end(), 0);
  } else {
    sample.reserve(options.table_ransac_sample_size);
    for (int k = 0; k < options.table_ransac_sample_size; ++k) sample.push_back(pick(rng));
  }
  const double min_cos_view = std::cos(options.table_max_view_angle_deg * kDegToRad);
  const double up_norm = options.table_up_hint.norm();
  const Eigen::Vector3d up =
      up_norm > 0.0 ? Eigen::Vector3d(options.table_up_hint / up_norm) : Eigen::Vector3d::Zero();
  const double min_cos_up = std::cos(options.table_max_up_angle_deg * kDegToRad);
  std::optional<PlaneHypothesis> best;
  int best_score = 0;
  for (int iteration = 0; iteration < options.table_ransac_iterations; ++iteration) {
    const Eigen::Vector3d& a = cells[pick(rng)];
    const Eigen::Vector3d& b = cells[pick(rng)];
    const Eigen::Vector3d& c = cells[pick(rng)];
    Eigen::Vector3d normal = (b - a).cross(c - a);
    const double norm = normal.norm();
    if (norm < 1e-9) continue;
    normal /= norm;
    const Eigen::Vector3d center = (a + b + c) / 3.0;
    const Eigen::Vector3d to_sensor = sensor - center;
    const double cos_view = normal.dot(to_sensor) / std::max(to_sensor.norm(), 1e-12);
    if (std::abs(cos_view) < min_cos_view) continue;
    if (cos_view < 0) normal = -normal;
    if (up_norm > 0.0 && normal.dot(up) < min_cos_up) continue;
    const double offset = -normal.dot(a);
    int score = 0;
    for (int i : sample)
      score += std::abs(normal.dot(cells[i]) + offset) <= options.table_distance_m;
    if (score > best_score) {
      best_score = score;
      best = PlaneHypothesis{normal, offset};
    }
  }
  return best;
}

// Connected components of points, two points closer than `gap` being
// connected; returns a component id (0, 1, ...) per point.
std::vector<int> Components(const std::vector<Eigen::Vector3d>& points, double gap,
                            int* num_components) {
  NeighbourGrid grid(points, gap);
  DisjointSets sets(static_cast<int>(points.size()));
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    grid.ForEachWithin(points[i], gap, [&](int j) {
      if (j > i) sets.Join(i, j);
    });
  }
  std::vector<int> component(points.size());
  for (int i = 0; i < static_cast<int>(points.size()); ++i) component[i] = sets.DenseId(i);
  *num_components = sets.num_dense();
  return component;
}

// Coarse connected components: points are binned in cubic cells of `cell`
// and cells touching on a face, edge or corner are connected (so points up
// to `cell` apart are always joined, points over 2√3·`cell` apart never).
// Linear in the points; used for the table patch, where exact distances
// would cost a thousand checks per point.
std::vector<int> GridComponents(const std::vector<Eigen::Vector3d>& points, double cell,
                                int* num_components) {
  const double inverse = 1.0 / cell;
  CellMap map(points.size());
  std::vector<Eigen::Array3i> occupied;
  std::vector<int> cell_of_point(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Array3i c = CellOf(points[i], inverse);
    const int next = static_cast<int>(occupied.size());
    const int id = map.FindOrInsert(PackCell(c.x(), c.y(), c.z()), next);
    if (id == next) occupied.push_back(c);
    cell_of_point[i] = id;
  }
  DisjointSets sets(static_cast<int>(occupied.size()));
  for (int id = 0; id < static_cast<int>(occupied.size()); ++id) {
    const Eigen::Array3i& c = occupied[id];
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const int other = map.Find(PackCell(c.x() + dx, c.y() + dy, c.z() + dz));
          if (other > id) sets.Join(id, other);
        }
      }
    }
  }
  std::vector<int> component(points.size());
  for (size_t i = 0; i < points.size(); ++i) component[i] = sets.DenseId(cell_of_point[i]);
  *num_components = sets.num_dense();
  return component;
}

// Local shape of every cell from a PCA of its neighbours within `radius`:
// the unit normal (towards the sensor; zero with fewer than 3 neighbours)
// and the concavity depth, how far the cell lies behind the neighbours' mean
// plane, seen from the sensor (metres; > 0 in a valley such as the seam
// where two objects touch, < 0 on a ridge, ≈ 0 on a flat or smooth patch).
struct LocalShape {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double concavity_m = 0.0;
};

// The local shape of point i (see LocalShape) from its neighbours in `grid`
// within `radius`; a zero normal with fewer than 3 neighbours.
LocalShape LocalShapeAt(const std::vector<Eigen::Vector3d>& points, const NeighbourGrid& grid,
                        int i, double radius, const Eigen::Vector3d& sensor) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int count = 0;
  grid.ForEachWithin(points[i], radius, [&](int j) {
    const Eigen::Vector3d d = points[j] - points[i];  // centred on i: better conditioned
    sum += d;
    outer += d * d.transpose();
    ++count;
  });
  LocalShape shape;
  if (count < 3) return shape;
  const Eigen::Vector3d mean = sum / count;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(outer / count - mean * mean.transpose());
  Eigen::Vector3d normal = solver.eigenvectors().col(0);
  if (normal.dot(sensor - points[i]) < 0) normal = -normal;
  shape.normal = normal;
  shape.concavity_m = mean.dot(normal);
  return shape;
}

std::vector<LocalShape> EstimateLocalShape(const std::vector<Eigen::Vector3d>& points,
                                           const NeighbourGrid& grid, double radius,
                                           const Eigen::Vector3d& sensor) {
  std::vector<LocalShape> shapes(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    shapes[i] = LocalShapeAt(points, grid, static_cast<int>(i), radius, sensor);
  }
  return shapes;
}

// LCCP's basic convexity criterion (Stein et al. 2014; thesis eq. 2.2–2.3):
// the connection i–j is convex when (n_i − n_j)·(x_i − x_j) > 0, and always
// kept when the normals differ by less than the concavity tolerance.
bool ConvexOrSmooth(const Eigen::Vector3d& x_i, const Eigen::Vector3d& n_i,
                    const Eigen::Vector3d& x_j, const Eigen::Vector3d& n_j, double min_cos_smooth) {
  if (n_i.dot(n_j) >= min_cos_smooth) return true;
  return (n_i - n_j).dot(x_i - x_j) > 0.0;
}

// Touching mode. Cells in a valley (concavity over the threshold) are seams:
// they are left out while the rest is joined through locally convex or
// smooth connections, then each seam cell joins the component it is nearest
// to (breadth-first from the components), so a seam is split between the
// two objects that meet there.
//
// `boundary` (empty, or one flag per point) marks further seam cells: those
// on a depth discontinuity of the pixel grid. `chroma` (empty, or one (a*, b*)
// per point) cuts the connections across a change of colour.
std::vector<int> TouchingComponents(const std::vector<Eigen::Vector3d>& points,
                                    const Eigen::Vector3d& sensor,
                                    const SegmentationOptions& options,
                                    const std::vector<char>& boundary,
                                    const std::vector<Eigen::Vector2f>& chroma,
                                    int* num_components) {
  const int n = static_cast<int>(points.size());
  const NeighbourGrid grid(points, options.normal_radius_m);
  const std::vector<LocalShape> shapes =
      EstimateLocalShape(points, grid, options.normal_radius_m, sensor);
  const double min_cos_smooth = std::cos(options.concavity_tolerance_deg * kDegToRad);
  std::vector<char> seam(n);
  for (int i = 0; i < n; ++i) {
    seam[i] = shapes[i].normal.isZero() || shapes[i].concavity_m > options.concavity_depth_m ||
              (!boundary.empty() && boundary[i]);
  }
  // Cutting the connections across a change of colour measured better on
  // mOSD than making the cells beside it seams (docs/perception.md).
  const float max_chroma2 =
      static_cast<float>(options.colour_max_chroma_distance * options.colour_max_chroma_distance);
  DisjointSets sets(n);
  for (int i = 0; i < n; ++i) {
    if (seam[i]) continue;
    grid.ForEachWithin(points[i], options.adjacency_m, [&](int j) {
      if (j <= i || seam[j]) return;
      if (!ConvexOrSmooth(points[i], shapes[i].normal, points[j], shapes[j].normal,
                          min_cos_smooth)) {
        return;
      }
      if (!chroma.empty() && (chroma[i] - chroma[j]).squaredNorm() > max_chroma2) {
        return;  // convex or smooth, but a change of colour: two objects side by side
      }
      sets.Join(i, j);
    });
  }
  std::vector<int> component(n, -1), queue;
  queue.reserve(n);
  for (int i = 0; i < n; ++i) {
    if (seam[i]) continue;
    component[i] = sets.DenseId(i);
    queue.push_back(i);
  }
  int count = sets.num_dense();
  for (size_t head = 0; head < queue.size(); ++head) {
    const int i = queue[head];
    grid.ForEachWithin(points[i], options.adjacency_m, [&](int j) {
      if (component[j] >= 0) return;
      component[j] = component[i];
      queue.push_back(j);
    });
  }
  // Seam cells out of reach of every component form components of their own.
  for (int i = 0; i < n; ++i) {
    if (component[i] >= 0) continue;
    component[i] = count;
    queue.assign(1, i);
    for (size_t head = 0; head < queue.size(); ++head) {
      grid.ForEachWithin(points[queue[head]], options.adjacency_m, [&](int j) {
        if (component[j] >= 0) return;
        component[j] = count;
        queue.push_back(j);
      });
    }
    ++count;
  }
  *num_components = count;
  return component;
}

// CIELAB (a*, b*) of an sRGB colour (D65 white; CIE 15:2004).
Eigen::Vector2f Chroma(double r, double g, double b) {
  auto linear = [](double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  const double rl = linear(r), gl = linear(g), bl = linear(b);
  const double x = (0.4124 * rl + 0.3576 * gl + 0.1805 * bl) / 0.95047;
  const double y = 0.2126 * rl + 0.7152 * gl + 0.0722 * bl;
  const double z = (0.0193 * rl + 0.1192 * gl + 0.9505 * bl) / 1.08883;
  auto f = [](double t) {
    constexpr double kDelta = 6.0 / 29.0;
    return t > kDelta * kDelta * kDelta ? std::cbrt(t) : t / (3.0 * kDelta * kDelta) + 4.0 / 29.0;
  };
  return Eigen::Vector2f(static_cast<float>(500.0 * (f(x) - f(y))),
                         static_cast<float>(200.0 * (f(y) - f(z))));
}

// The chroma of every voxel cell's mean colour; empty for a cloud without
// colour or with the cue off.
std::vector<Eigen::Vector2f> CellChroma(const CloudView& cloud, const VoxelGrid& voxels,
                                        const SegmentationOptions& options) {
  std::vector<Eigen::Vector2f> chroma;
  if (!options.colour_seams || cloud.rgb.empty() || options.mode != SegmentationMode::kTouching) {
    return chroma;  // the cue cuts touching mode's connections only
  }
  std::vector<Eigen::Vector3d> sum(voxels.centroids.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < voxels.cell_of_point.size(); ++i) {
    const int c = voxels.cell_of_point[i];
    if (c < 0) continue;
    const std::uint32_t rgb = cloud.rgb[i];
    sum[c] += Eigen::Vector3d((rgb >> 16) & 0xff, (rgb >> 8) & 0xff, rgb & 0xff);
  }
  chroma.reserve(sum.size());
  for (size_t c = 0; c < sum.size(); ++c) {
    const Eigen::Vector3d mean = sum[c] / (255.0 * voxels.counts[c]);
    chroma.push_back(Chroma(mean.x(), mean.y(), mean.z()));
  }
  return chroma;
}

// Depth discontinuities of an organised cloud. Along each image row and
// column, the step between neighbouring pixels p and q is tested against
// the surface on either side: the range at q predicted from p and the pixel
// two before it (a straight continuation of p's side), and the range at p
// predicted from q's side. A real step misses both predictions by the step,
// in opposite directions; a slanted or curved surface, or the staircase of a
// quantised sensor, misses at most one. The step counts when both misses
// exceed depth_jump_sigmas standard deviations of a miss, √3.5 · σ(r), with
// σ(r) = depth_noise_at_1m_m · r² (the quadratic axial noise of
// structured-light sensors, Khoshelham & Elberink 2012; Nguyen et al. 2012).
// The voxel cells of both pixels are flagged, so the band of seams is two
// cells wide. Empty for an unorganised cloud or with the cue off.
std::vector<char> DepthDiscontinuityCells(const CloudView& cloud, const VoxelGrid& voxels,
                                          const SegmentationOptions& options) {
  std::vector<char> flagged;
  if (!options.depth_discontinuities || !cloud.organised()) return flagged;
  const int width = cloud.width, height = cloud.height;
  // Range per pixel, NaN without a point.
  std::vector<float> range(static_cast<size_t>(width) * height,
                           std::numeric_limits<float>::quiet_NaN());
  std::vector<int> point_at(range.size(), -1);
  for (size_t i = 0; i < cloud.source_indices.size(); ++i) {
    const int pixel = cloud.source_indices[i];
    point_at[pixel] = static_cast<int>(i);
    range[pixel] = static_cast<float>((cloud.points[i] - cloud.sensor_origin).norm());
  }
  flagged.assign(voxels.centroids.size(), 0);
  const double k = options.depth_jump_sigmas * std::sqrt(3.5) * options.depth_noise_at_1m_m;
  // Whether the pixels a, p, q, b in a line (a two before p, b two after q)
  // show a step between p and q; +1 / -1 by the step's sign, 0 none.
  auto step = [&](size_t a, size_t p, size_t q, size_t b) -> signed char {
    const float ra = range[a], rp = range[p], rq = range[q], rb = range[b];
    if (!(std::isfinite(ra) && std::isfinite(rp) && std::isfinite(rq) && std::isfinite(rb))) {
      return 0;
    }
    const double miss_q = rq - (rp + 0.5 * (rp - ra));  // q against p's side
    const double miss_p = rp - (rq + 0.5 * (rq - rb));  // p against q's side
    const double r = 0.5 * (rp + rq);
    const double threshold = k * r * r;
    if (miss_q * miss_p < 0.0 && std::abs(miss_q) > threshold && std::abs(miss_p) > threshold) {
      return miss_q > 0.0 ? 1 : -1;
    }
    return 0;
  };
  // Steps between pixel (u, v) and its right neighbour (across) and the one
  // below (down).
  const size_t w = static_cast<size_t>(width);
  std::vector<signed char> across(range.size(), 0), down(range.size(), 0);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t p = static_cast<size_t>(v) * w + u;
      if (u >= 2 && u + 3 < width) across[p] = step(p - 2, p, p + 1, p + 3);
      if (v >= 2 && v + 3 < height) down[p] = step(p - 2 * w, p, p + w, p + 3 * w);
    }
  }
  // A step counts only when it continues: a boundary is a contour, so the
  // step of the same sign recurs in the next row (for a step across) or
  // column (for a step down), up to one pixel aside. A noise spike passes
  // the test alone (the two misses share the pair's noise, correlation
  // −0.86), about 0.3 % of pairs at 3 σ; two in a row by chance, about 1e-5.
  auto flag = [&](size_t p, size_t q) {
    const int cp = point_at[p] < 0 ? -1 : voxels.cell_of_point[point_at[p]];
    const int cq = point_at[q] < 0 ? -1 : voxels.cell_of_point[point_at[q]];
    if (cp < 0 || cq < 0 || cp == cq) return;
    flagged[cp] = flagged[cq] = 1;
  };
  // Whether the step steps[p] at pixel (u, v) recurs in the next line of
  // pixels on either side: rows (dv = ±1) for steps across, columns (du =
  // ±1) for steps down, up to one pixel aside along the line.
  auto continues = [&](const std::vector<signed char>& steps, int u, int v, bool rows) {
    const signed char sign = steps[static_cast<size_t>(v) * w + u];
    for (const int side : {-1, 1}) {
      for (int along = -1; along <= 1; ++along) {
        const int uu = rows ? u + along : u + side, vv = rows ? v + side : v + along;
        if (vv < 0 || vv >= height || uu < 0 || uu >= width) continue;
        if (steps[static_cast<size_t>(vv) * w + uu] == sign) return true;
      }
    }
    return false;
  };
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t p = static_cast<size_t>(v) * w + u;
      if (across[p] != 0 && continues(across, u, v, true)) flag(p, p + 1);
      if (down[p] != 0 && continues(down, u, v, false)) flag(p, p + w);
    }
  }
  return flagged;
}

// Bad input: non-finite points, or points the finest cell grid cannot
// index (its coordinates must fit PackCell's 21 bits per axis).
void CheckSegmentationInput(Span<const Eigen::Vector3d> points,
                            const SegmentationOptions& options) {
  const double finest_cell = std::min({options.voxel_size_m, options.table_patch_gap_m,
                                       options.cluster_tolerance_m, options.normal_radius_m});
  const double max_coordinate = 0.9 * static_cast<double>(1 << 20) * finest_cell;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument("SegmentScene(): point " + std::to_string(i) +
                                  " is not finite; drop NaN/Inf points first (ReadPointCloud "
                                  "does).");
    }
    if (points[i].cwiseAbs().maxCoeff() > max_coordinate) {
      throw std::invalid_argument(
          "SegmentScene(): point " + std::to_string(i) + " lies " +
          std::to_string(points[i].cwiseAbs().maxCoeff()) + " m from the origin, beyond the " +
          std::to_string(max_coordinate) + " m the " + std::to_string(finest_cell) +
          " m grid can index; pass metres, or larger cells.");
    }
  }
}

// Planarity of a table patch: the median angle, degrees, between the local
// surface normals of (up to 512 seeded-random) patch cells, estimated over
// the patch's own cells within normal_radius_m, and the plane's normal. A
// table's local normals scatter only by the sensor's noise (a few degrees);
// a curved surface that a plane slab cuts, such as a strip of a can's side,
// tilts its normals by tens of degrees.
double MedianNormalTilt(const std::vector<Eigen::Vector3d>& cells, const std::vector<int>& patch,
                        const Eigen::Vector3d& normal, const SegmentationOptions& options) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(patch.size());
  for (int c : patch) points.push_back(cells[c]);
  std::vector<int> sample(points.size());
  std::iota(sample.begin(), sample.end(), 0);
  constexpr size_t kSample = 512;
  if (sample.size() > kSample) {
    std::mt19937_64 rng(options.seed);
    std::shuffle(sample.begin(), sample.end(), rng);
    sample.resize(kSample);
  }
  const NeighbourGrid grid(points, options.normal_radius_m);
  std::vector<double> tilts;
  tilts.reserve(sample.size());
  for (const int i : sample) {
    // The orientation does not matter: the tilt is taken on |cos|.
    const LocalShape shape =
        LocalShapeAt(points, grid, i, options.normal_radius_m, points[i] + normal);
    if (shape.normal.isZero()) continue;
    tilts.push_back(std::acos(std::min(1.0, std::abs(shape.normal.dot(normal)))) / kDegToRad);
  }
  if (tilts.empty()) return 0.0;
  std::nth_element(tilts.begin(), tilts.begin() + tilts.size() / 2, tilts.end());
  return tilts[tilts.size() / 2];
}

// The table: its plane and the voxel cells of its patch.
struct TablePatch {
  Plane plane;
  std::vector<int> cells;
};

// RANSAC, least-squares refit on the inliers, the largest connected patch
// of inliers (by cells, i.e. area), refit on the patch. Empty, with the
// reason in *why, when there is no table.
std::optional<TablePatch> FindTablePatch(const std::vector<Eigen::Vector3d>& cells,
                                         const Eigen::Vector3d& sensor_origin,
                                         const SegmentationOptions& options, std::string* why) {
  if (cells.size() < 3) {
    *why = std::to_string(cells.size()) + " voxel cell(s) of " +
           std::to_string(options.voxel_size_m) + " m hold the " +
           (options.crop_box ? "points inside the crop box (widen it)" : "cloud") +
           ": a table needs at least 3";
    return std::nullopt;
  }
  const std::optional<PlaneHypothesis> hypothesis = RansacPlane(cells, sensor_origin, options);
  if (!hypothesis) {
    *why = "no plane facing the sensor was found";
    return std::nullopt;
  }
  auto inliers_of = [&](const Eigen::Vector3d& normal, double offset) {
    std::vector<int> inliers;
    for (int c = 0; c < static_cast<int>(cells.size()); ++c) {
      if (std::abs(normal.dot(cells[c]) + offset) <= options.table_distance_m) inliers.push_back(c);
    }
    return inliers;
  };
  std::vector<int> inliers = inliers_of(hypothesis->normal, hypothesis->offset);
  std::optional<Plane> plane = FitPlane(cells, inliers, sensor_origin);
  if (plane) inliers = inliers_of(plane->normal(), plane->offset());
  std::vector<Eigen::Vector3d> inlier_points;
  inlier_points.reserve(inliers.size());
  for (int c : inliers) inlier_points.push_back(cells[c]);
  int num_patches = 0;
  const std::vector<int> patch_of =
      GridComponents(inlier_points, options.table_patch_gap_m, &num_patches);
  std::vector<int> patch_size(num_patches, 0);
  for (size_t k = 0; k < inliers.size(); ++k) ++patch_size[patch_of[k]];  // cells: area
  const int largest =
      static_cast<int>(std::max_element(patch_size.begin(), patch_size.end()) - patch_size.begin());
  std::vector<int> patch;
  for (size_t k = 0; k < inliers.size(); ++k) {
    if (patch_of[k] == largest) patch.push_back(inliers[k]);
  }
  plane = FitPlane(cells, patch, sensor_origin);
  if (!plane || patch.size() < 3) {
    *why = "the plane found has fewer than 3 cells";
    return std::nullopt;
  }
  const double tilt_deg = MedianNormalTilt(cells, patch, plane->normal(), options);
  if (tilt_deg > options.table_max_median_tilt_deg) {
    char text[256];
    std::snprintf(text, sizeof(text),
                  "the largest plane found (%zu cells) is not flat: its surface normals lie a "
                  "median %.0f deg from the plane's (at most %.0f for a table), so it is a "
                  "curved surface, e.g. the side of an object scanned all round",
                  patch.size(), tilt_deg, options.table_max_median_tilt_deg);
    *why = text;
    return std::nullopt;
  }
  return TablePatch{*plane, std::move(patch)};
}

// Coordinates (u, v) on a plane: u and v orthonormal in it, with n = u × v.
class PlaneCoordinates {
 public:
  explicit PlaneCoordinates(const Plane& plane)
      : n_(plane.normal()),
        u_(n_.cross(std::abs(n_.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY())
               .normalized()),
        v_(n_.cross(u_)),
        on_plane_(-plane.offset() * n_) {}
  Eigen::Vector2d operator()(const Eigen::Vector3d& p) const {
    return Eigen::Vector2d(u_.dot(p), v_.dot(p));
  }
  // The point of the plane at (u, v).
  Eigen::Vector3d PointAt(const Eigen::Vector2d& q) const {
    return on_plane_ + q.x() * u_ + q.y() * v_;
  }

 private:
  Eigen::Vector3d n_, u_, v_, on_plane_;
};

// The cells inside the table's hull prism (table and object cells), and
// among them the object cells: above object_min_height_m and at most
// object_max_height_m above the plane.
struct CellsOverTable {
  std::vector<char> inside;
  std::vector<int> object_cells;
};
CellsOverTable CellsInHullPrism(const std::vector<Eigen::Vector3d>& cells,
                                const std::vector<Eigen::Vector2d>& hull,
                                const PlaneCoordinates& table_2d, const Plane& plane,
                                const SegmentationOptions& options) {
  CellsOverTable out;
  out.inside.assign(cells.size(), 0);
  for (int c = 0; c < static_cast<int>(cells.size()); ++c) {
    if (!ConvexPolygonContains(hull, table_2d(cells[c]))) continue;
    out.inside[c] = 1;
    const double height = plane.SignedDistance(cells[c]);
    if (height > options.object_min_height_m && height <= options.object_max_height_m) {
      out.object_cells.push_back(c);
    }
  }
  return out;
}

// Objects: the components of the object cells (by the mode) with at least
// min_object_points input points and a top at least object_min_top_m high,
// in decreasing order of points; fills each object's cell centroids and
// returns the object of every cell (−1: none).
//
// `discontinuity` (empty, or one flag per voxel cell): cells on a depth
// discontinuity, seams in touching mode. `cell_chroma` (empty, or one per
// voxel cell): colours for the colour cue.
std::vector<int> SplitObjects(const VoxelGrid& voxels, const std::vector<int>& object_cells,
                              const Plane& plane, const Eigen::Vector3d& sensor_origin,
                              const SegmentationOptions& options,
                              const std::vector<char>& discontinuity,
                              const std::vector<Eigen::Vector2f>& cell_chroma,
                              std::vector<SceneObject>* objects) {
  const std::vector<Eigen::Vector3d>& cells = voxels.centroids;
  std::vector<Eigen::Vector3d> object_points;
  object_points.reserve(object_cells.size());
  for (int c : object_cells) object_points.push_back(cells[c]);
  std::vector<char> boundary;
  if (!discontinuity.empty()) {
    boundary.reserve(object_cells.size());
    for (int c : object_cells) boundary.push_back(discontinuity[c]);
  }
  std::vector<Eigen::Vector2f> chroma;
  if (!cell_chroma.empty()) {
    chroma.reserve(object_cells.size());
    for (int c : object_cells) chroma.push_back(cell_chroma[c]);
  }
  int num_components = 0;
  std::vector<int> component_of;
  if (options.mode == SegmentationMode::kEuclidean) {
    component_of = Components(object_points, options.cluster_tolerance_m, &num_components);
  } else {
    component_of = TouchingComponents(object_points, sensor_origin, options, boundary, chroma,
                                      &num_components);
  }

  // Input-point counts decide which components are objects, and their order.
  std::vector<int> component_points(num_components, 0);
  std::vector<double> component_top(num_components, 0.0);
  for (size_t k = 0; k < object_cells.size(); ++k) {
    component_points[component_of[k]] += voxels.counts[object_cells[k]];
    component_top[component_of[k]] =
        std::max(component_top[component_of[k]], plane.SignedDistance(object_points[k]));
  }
  std::vector<int> order;
  for (int k = 0; k < num_components; ++k) {
    if (component_points[k] >= options.min_object_points &&
        component_top[k] >= options.object_min_top_m) {
      order.push_back(k);
    }
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return component_points[a] > component_points[b]; });
  std::vector<int> object_of_component(num_components, -1);
  for (size_t rank = 0; rank < order.size(); ++rank) {
    object_of_component[order[rank]] = static_cast<int>(rank);
  }
  std::vector<int> object_of_cell(cells.size(), -1);
  objects->resize(order.size());
  for (size_t k = 0; k < object_cells.size(); ++k) {
    const int object = object_of_component[component_of[k]];
    if (object < 0) continue;
    object_of_cell[object_cells[k]] = object;
    (*objects)[object].cell_points.push_back(object_points[k]);
  }
  return object_of_cell;
}

// Per-point labels: an object's points above the plane, the table's within
// table_distance_m of it (inside the hull prism); the objects' input points
// and bounds.
void LabelPoints(Span<const Eigen::Vector3d> points, const VoxelGrid& voxels,
                 const std::vector<char>& inside, const std::vector<int>& object_of_cell,
                 const Plane& plane, const SegmentationOptions& options, Segmentation* result,
                 int* num_table_points) {
  for (size_t i = 0; i < points.size(); ++i) {
    const int c = voxels.cell_of_point[i];
    if (c < 0 || !inside[c]) continue;
    const double height = plane.SignedDistance(points[i]);
    const int object = object_of_cell[c];
    if (object >= 0 && height > 0.0) {
      result->labels[i] = kFirstObjectLabel + static_cast<std::uint32_t>(object);
      result->objects[object].point_indices.push_back(static_cast<int>(i));
      result->objects[object].bounds.extend(points[i]);
    } else if (std::abs(height) <= options.table_distance_m) {
      result->labels[i] = kTableLabel;
      ++*num_table_points;
    }
  }
}

}  // namespace

std::string ToString(SegmentationMode mode) {
  switch (mode) {
    case SegmentationMode::kEuclidean:
      return "euclidean";
    case SegmentationMode::kTouching:
      return "touching";
  }
  return "unknown";
}

SegmentationMode ParseSegmentationMode(const std::string& name) {
  if (name == "euclidean") return SegmentationMode::kEuclidean;
  if (name == "touching") return SegmentationMode::kTouching;
  throw std::invalid_argument("ParseSegmentationMode(): unknown mode '" + name +
                              "'; use 'euclidean' or 'touching'.");
}

std::string ToString(SegmentationStatus status) {
  switch (status) {
    case SegmentationStatus::kOk:
      return "ok";
    case SegmentationStatus::kNoTable:
      return "no_table";
  }
  return "unknown";
}

void SegmentationOptions::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    CheckOption(false, "SegmentationOptions", field, value, "it must be " + rule);
  };
  auto positive = [&](const char* field, double value) {
    if (!(value > 0.0) || !std::isfinite(value)) fail(field, value, "positive and finite");
  };
  positive("voxel_size_m", voxel_size_m);
  positive("table_distance_m", table_distance_m);
  positive("table_patch_gap_m", table_patch_gap_m);
  positive("cluster_tolerance_m", cluster_tolerance_m);
  positive("normal_radius_m", normal_radius_m);
  positive("adjacency_m", adjacency_m);
  if (!(table_max_median_tilt_deg > 0.0 && table_max_median_tilt_deg <= 90.0))
    fail("table_max_median_tilt_deg", table_max_median_tilt_deg, "in (0, 90]");
  positive("depth_noise_at_1m_m", depth_noise_at_1m_m);
  positive("depth_jump_sigmas", depth_jump_sigmas);
  positive("colour_max_chroma_distance", colour_max_chroma_distance);
  if (!(concavity_depth_m >= 0.0) || !std::isfinite(concavity_depth_m))
    fail("concavity_depth_m", concavity_depth_m, ">= 0 and finite");
  if (table_ransac_iterations < 1) fail("table_ransac_iterations", table_ransac_iterations, ">= 1");
  if (table_ransac_sample_size < 3)
    fail("table_ransac_sample_size", table_ransac_sample_size, ">= 3");
  if (!(table_max_view_angle_deg > 0.0 && table_max_view_angle_deg <= 90.0))
    fail("table_max_view_angle_deg", table_max_view_angle_deg, "in (0, 90]");
  if (!table_up_hint.allFinite()) {
    throw std::invalid_argument(
        "SegmentationOptions: table_up_hint is not finite; pass a direction or zero to disable.");
  }
  if (!(table_max_up_angle_deg > 0.0 && table_max_up_angle_deg <= 180.0))
    fail("table_max_up_angle_deg", table_max_up_angle_deg, "in (0, 180]");
  if (!(object_min_height_m >= 0.0) || !std::isfinite(object_min_height_m))
    fail("object_min_height_m", object_min_height_m, ">= 0 and finite");
  if (!(object_max_height_m > object_min_height_m))
    fail("object_max_height_m", object_max_height_m, "greater than object_min_height_m");
  if (!(object_min_top_m >= object_min_height_m) || !std::isfinite(object_min_top_m))
    fail("object_min_top_m", object_min_top_m, "at least object_min_height_m and finite");
  if (min_object_points < 1) fail("min_object_points", min_object_points, ">= 1");
  if (!(concavity_tolerance_deg >= 0.0 && concavity_tolerance_deg < 90.0))
    fail("concavity_tolerance_deg", concavity_tolerance_deg, "in [0, 90)");
  if (adjacency_m > normal_radius_m) fail("adjacency_m", adjacency_m, "at most normal_radius_m");
  if (object_min_top_m > object_max_height_m)
    fail("object_min_top_m", object_min_top_m, "at most object_max_height_m");
  if (crop_box && (!crop_box->min_m.allFinite() || !crop_box->max_m.allFinite() ||
                   !(crop_box->min_m.array() < crop_box->max_m.array()).all())) {
    std::ostringstream text;
    text << "SegmentationOptions: crop_box min (" << crop_box->min_m.transpose() << ") and max ("
         << crop_box->max_m.transpose()
         << ") must be finite with min below max on every axis; pass the lower corner first.";
    throw std::invalid_argument(text.str());
  }
}

Segmentation SegmentScene(const std::vector<Eigen::Vector3d>& points,
                          const Eigen::Vector3d& sensor_origin,
                          const SegmentationOptions& options) {
  return SegmentScene(CloudView(points, sensor_origin), options);
}

Segmentation SegmentScene(const CloudView& cloud, const SegmentationOptions& options) {
  const Stopwatch stopwatch;
  options.Validate();
  cloud.Validate("SegmentScene()");
  const Span<const Eigen::Vector3d> points = cloud.points;
  const Eigen::Vector3d& sensor_origin = cloud.sensor_origin;
  CheckSegmentationInput(points, options);
  Segmentation result;
  result.labels.assign(points.size(), kBackgroundLabel);
  auto no_table = [&](const std::string& why) {
    result.status = SegmentationStatus::kNoTable;
    result.message = why;
    result.time_ms = stopwatch.ElapsedMs();
    return result;
  };

  const VoxelGrid voxels = Voxelize(points, options.crop_box, options.voxel_size_m);
  const std::vector<Eigen::Vector3d>& cells = voxels.centroids;
  std::string why;
  const std::optional<TablePatch> patch = FindTablePatch(cells, sensor_origin, options, &why);
  if (!patch) return no_table(why);
  const Plane& plane = patch->plane;

  // Hull of the patch in plane coordinates (u, v).
  const PlaneCoordinates table_2d(plane);
  std::vector<Eigen::Vector2d> patch_2d;
  patch_2d.reserve(patch->cells.size());
  for (int c : patch->cells) patch_2d.push_back(table_2d(cells[c]));
  const std::vector<Eigen::Vector2d> hull = ConvexHull2d(std::move(patch_2d));
  if (hull.size() < 3) {
    return no_table("the table patch of " + std::to_string(patch->cells.size()) +
                    " cells is degenerate (collinear on the plane)");
  }
  TableEstimate table{plane, {}, 0};
  for (const Eigen::Vector2d& q : hull) table.hull_m.push_back(table_2d.PointAt(q));

  const CellsOverTable over_table = CellsInHullPrism(cells, hull, table_2d, plane, options);
  const std::vector<int> object_of_cell =
      SplitObjects(voxels, over_table.object_cells, plane, sensor_origin, options,
                   DepthDiscontinuityCells(cloud, voxels, options),
                   CellChroma(cloud, voxels, options), &result.objects);
  LabelPoints(points, voxels, over_table.inside, object_of_cell, plane, options, &result,
              &table.num_points);
  result.table = std::move(table);
  result.time_ms = stopwatch.ElapsedMs();
  return result;
}

std::vector<std::uint32_t> LabelsPerFilePoint(const std::vector<std::uint32_t>& labels,
                                              const std::vector<int>& source_indices,
                                              int num_source_points) {
  if (labels.size() != source_indices.size()) {
    throw std::invalid_argument("LabelsPerFilePoint(): " + std::to_string(labels.size()) +
                                " labels for " + std::to_string(source_indices.size()) +
                                " points; pass one label per point.");
  }
  std::vector<std::uint32_t> file_labels(std::max(num_source_points, 0), kBackgroundLabel);
  for (size_t i = 0; i < labels.size(); ++i) {
    const int index = source_indices[i];
    if (index < 0 || index >= num_source_points) {
      throw std::invalid_argument("LabelsPerFilePoint(): source index " + std::to_string(index) +
                                  " is outside the file's " + std::to_string(num_source_points) +
                                  " points.");
    }
    file_labels[index] = labels[i];
  }
  return file_labels;
}

}  // namespace sqgrasp
