// Uses the installed headers and libraries the way a user would.

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/perception/cloud_io.h"
#include "sqgrasp/pipeline/scene.h"

int main() {
  // A full ellipsoid with semi-axes 3, 4 and 5 cm, half a metre away.
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 20; ++i) {
    const double eta = -1.5 + 3.0 * i / 19.0;
    for (int j = 0; j < 40; ++j) {
      const double omega = 6.283185307179586 * j / 40.0;
      points.emplace_back(0.03 * std::cos(eta) * std::cos(omega),
                          0.04 * std::cos(eta) * std::sin(omega), 0.5 + 0.05 * std::sin(eta));
    }
  }
  sqgrasp::FitOptions options;
  options.mirror = sqgrasp::MirrorMode::kNone;
  const sqgrasp::FitResult fit = sqgrasp::FitSuperquadric(points, options);
  std::printf("fitted semi-axes %.4f %.4f %.4f m (%s)\n", fit.superquadric.a1(),
              fit.superquadric.a2(), fit.superquadric.a3(),
              sqgrasp::ToString(fit.summary.termination));

  // The scene pipeline (segmentation + parallel fits, TBB) links and runs.
  const sqgrasp::SceneResult scene = sqgrasp::FitScene(points, Eigen::Vector3d::Zero());
  std::printf("scene: %zu objects\n", scene.objects.size());

  // Exercises the PCL-backed reader through the exported link interface.
  try {
    sqgrasp::ReadPointCloud("no_such_file.pcd");
  } catch (const std::invalid_argument&) {
    return 0;
  }
  std::fprintf(stderr, "ReadPointCloud did not reject a missing file\n");
  return 1;
}
