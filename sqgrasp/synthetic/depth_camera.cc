#include "sqgrasp/synthetic/depth_camera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/raycast.h"
#include "sqgrasp/synthetic/internal/camera_check.h"
#include "sqgrasp/synthetic/view.h"

namespace sqgrasp {
namespace {

void CheckOptions(const DepthImageOptions& o, const Eigen::Isometry3d& X_WC) {
  std::ostringstream msg;
  msg << "RenderDepthImage(): ";
  o.camera.Validate("RenderDepthImage(): camera", PinholeCamera::kMaxRenderedSide);
  if (!(o.max_range_m > 0.0) || !std::isfinite(o.max_range_m)) {
    msg << "max_range_m " << o.max_range_m << " must be finite and positive.";
  } else if (!(o.table_half_size_m.minCoeff() > 0.0) || !o.table_half_size_m.allFinite()) {
    msg << "table_half_size_m must be finite and positive.";
  } else if (!(o.depth_noise_at_1m_m >= 0.0) || !std::isfinite(o.depth_noise_at_1m_m)) {
    msg << "depth_noise_at_1m_m " << o.depth_noise_at_1m_m << " must be finite and >= 0.";
  } else if (const std::string problem = internal::CameraPoseProblem(X_WC); !problem.empty()) {
    msg << problem;
  } else {
    return;
  }
  throw std::invalid_argument(msg.str());
}

}  // namespace

DepthImage RenderDepthImage(const std::vector<Superquadric>& objects_W,
                            const Eigen::Isometry3d& X_WC, const DepthImageOptions& options,
                            std::mt19937_64& rng) {
  CheckOptions(options, X_WC);
  const PinholeCamera& cam = options.camera;
  DepthImage image;
  image.width = cam.width;
  image.height = cam.height;
  image.X_WC = X_WC;
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  std::vector<double> radius;
  for (const Superquadric& sq : objects_W) {
    image.objects_C.push_back(sq.WithPose(X_CW * sq.X_WO()));
    radius.push_back(sq.semi_axes().norm());
  }
  const Eigen::Vector3d n_C = X_CW.linear() * Eigen::Vector3d::UnitZ();
  image.table_C = Plane(n_C, -n_C.dot(X_CW.translation()));
  const Plane table_W(Eigen::Vector3d::UnitZ(), 0.0);
  std::normal_distribution<double> unit_noise(0.0, 1.0);
  const Eigen::Vector3d eye_W = X_WC.translation();
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      // Ray with z = 1 in C: its parameter is the depth.
      const Eigen::Vector3d ray_C((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Eigen::Vector3d ray_W = X_WC.linear() * ray_C;
      double best = std::numeric_limits<double>::infinity();
      int label = -2;
      if (const std::optional<double> t = IntersectRay(table_W, eye_W, ray_W)) {
        const Eigen::Vector3d p = eye_W + *t * ray_W;
        if (std::abs(p.x()) <= options.table_half_size_m.x() &&
            std::abs(p.y()) <= options.table_half_size_m.y()) {
          best = *t;
          label = -1;
        }
      }
      const double ray_norm = ray_W.norm();
      for (std::size_t k = 0; k < objects_W.size(); ++k) {
        const Eigen::Vector3d to_centre = objects_W[k].center_W() - eye_W;
        const double along = to_centre.dot(ray_W) / ray_norm;
        if ((to_centre.squaredNorm() - along * along) > radius[k] * radius[k] ||
            (along - radius[k]) / ray_norm > best) {
          continue;
        }
        const std::optional<double> t = IntersectRay(objects_W[k], eye_W, ray_W);
        if (t && *t < best) {
          best = *t;
          label = static_cast<int>(k);
        }
      }
      if (label == -2 || best > options.max_range_m) continue;
      const double noisy = best + options.depth_noise_at_1m_m * best * best * unit_noise(rng);
      image.points_C.push_back(noisy * ray_C);
      image.pixels.push_back(v * cam.width + u);
      image.labels.push_back(label);
    }
  }
  return image;
}

DemoScene MakeDemoScene() {
  DemoScene scene;
  // A box, a can, a ball, a rounded box lying on its side and a pinched
  // shape, spread over 0.3 m x 0.3 m with gaps of 3 to 6 cm.
  scene.objects_W.push_back(
      StandingSuperquadric(-0.10, -0.10, {0.025, 0.045, 0.06}, 0.1, 0.1, 0.4));
  scene.names.push_back("box");
  scene.objects_W.push_back(StandingSuperquadric(0.06, -0.12, {0.033, 0.033, 0.055}, 0.1, 1.0));
  scene.names.push_back("cylinder");
  scene.objects_W.push_back(StandingSuperquadric(-0.08, 0.07, {0.03, 0.03, 0.03}, 1.0, 1.0));
  scene.names.push_back("ball");
  {
    // Lying on a side: the long axis a3 horizontal, a2 vertical.
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.linear() = (Eigen::AngleAxisd(-0.6, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(0.5 * kPi, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    X_WO.translation() = Eigen::Vector3d(0.10, 0.05, 0.025);
    scene.objects_W.emplace_back(Eigen::Vector3d(0.035, 0.025, 0.07), 0.4, 0.4, X_WO);
    scene.names.push_back("lying rounded box");
  }
  scene.objects_W.push_back(StandingSuperquadric(0.0, 0.16, {0.028, 0.022, 0.045}, 0.6, 1.5, -0.3));
  scene.names.push_back("pinched");
  scene.X_WC = LookAtCamera(Eigen::Vector3d(-0.55, -0.1, 0.5), Eigen::Vector3d(0.0, 0.0, 0.03));
  return scene;
}

}  // namespace sqgrasp
