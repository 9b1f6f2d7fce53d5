#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp {

/// One gripper body (a finger or the palm) as a box: pose of its centre B in
/// W and half extents along B's axes, metres.
struct ViewerBox {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
};

/// One planned grasp, everything in W and metres.
struct ViewerGrasp {
  int object_id = 0;
  /// 1 for the best grasp.
  int rank = 0;
  /// Quality in [0, 1]; only colours the model (values outside are clamped).
  double score = 0.0;
  /// Gripper pose at the tool centre point, +z the approach direction.
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  double width_m = 0.0;
  /// Start of the approach arrow, which ends at the TCP.
  Eigen::Vector3d pregrasp_W = Eigen::Vector3d::Zero();
  /// Fingers and palm, already posed in W.
  std::vector<ViewerBox> bodies_W;
};

/// One segmented object: its id is its point label (>= 2).
struct ViewerObject {
  int id = 0;
  std::optional<Superquadric> superquadric;
  int num_grasps = 0;
  /// Shown in the legend when num_grasps is 0.
  std::string no_grasp_reason;
};

/// A planned scene in the output frame W, metres.
struct ViewerScene {
  std::string title;
  /// "camera" or "world".
  std::string frame;
  std::vector<Eigen::Vector3d> points;
  /// Per point, empty or points.size(): 0 background, 1 table, >= 2 object id.
  std::vector<std::uint32_t> labels;
  std::optional<Plane> table;
  /// Polygon on the table (the hull of its patch); may be empty.
  std::vector<Eigen::Vector3d> table_hull_W;
  std::vector<ViewerObject> objects;
  /// Best first.
  std::vector<ViewerGrasp> grasps;
  /// Sensor position: the page's initial view point.
  Eigen::Vector3d camera_W = Eigen::Vector3d::Zero();
};

struct ViewerOptions {
  /// Folder with three.min.js and examples/js/controls/OrbitControls.js;
  /// empty: the libjs-three folder found at build time.
  std::string three_js_dir;
  /// Larger clouds are subsampled evenly to this many points (0: no cloud).
  int max_points = 150000;
  /// At most this many grasps are drawn, the first (best) ones.
  int max_grasps = 30;
  /// Superquadric mesh resolution, as for MeshSuperquadric.
  int mesh_eta = 24;
  int mesh_omega = 48;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// An sRGB colour.
struct ViewerColor {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
};

/// Colour of an object id (its points, superquadric and legend swatch), from
/// a fixed palette without reds and greens (those mean grasp scores).
ViewerColor ViewerObjectColor(int id);
/// Colour of a grasp score on the ramp red (0) → yellow (0.5) → green (1);
/// the score is clamped to [0, 1].
ViewerColor ViewerScoreColor(double score);
/// Page background, table points and background points.
ViewerColor ViewerBackgroundColor();
ViewerColor ViewerTablePointColor();
ViewerColor ViewerBackgroundPointColor();

/// The complete, self-contained HTML page of the scene: three.js r111 and
/// OrbitControls inlined, the scene as JSON (millimetres), and the viewer
/// script; no external references. The cloud coloured by segment, the table
/// hull, each superquadric as a semi-transparent mesh, each grasp as its box
/// bodies coloured by score with an approach arrow (the best one
/// highlighted), and a legend. The page reports its health for tests:
/// `<body data-status>` and `<div id="sqgrasp-status">` read "loading", then
/// "ready" after the first frame, or "error: ..." (a script error, or
/// "error: no WebGL").
/// @throws std::runtime_error naming the file when the three.js files cannot
/// be read (install libjs-three); std::invalid_argument for invalid options,
/// labels.size() neither 0 nor points.size(), a frame other than "camera" or
/// "world", non-finite data, or a pose that is not a rigid transform.
std::string RenderViewerHtml(const ViewerScene& scene, const ViewerOptions& options = {});

}  // namespace sqgrasp
