#include "sqgrasp/viewer/html_view.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "sqgrasp/common/option_checks.h"
#include "sqgrasp/geometry/mesh.h"
#include "sqgrasp/geometry/pose.h"
#include "sqgrasp/viewer/internal/page_assets.h"

#ifndef SQGRASP_THREE_JS_DIR
#define SQGRASP_THREE_JS_DIR "/usr/share/javascript/three"
#endif

namespace sqgrasp {
namespace {

using nlohmann::json;

constexpr char kCaller[] = "RenderViewerHtml(): ";
// Object ids are their point labels; the first object label is 2.
constexpr int kFirstObjectId = 2;
// Beyond this a coordinate is surely not in metres (and would overflow the mm integers).
constexpr double kMaxCoordinateM = 1e5;
constexpr int kMaxMeshEta = 512;
constexpr int kMaxMeshOmega = 1024;

constexpr std::array<ViewerColor, 10> kPalette = {{
    {31, 119, 180},   // blue
    {255, 127, 14},   // orange
    {148, 103, 189},  // purple
    {23, 190, 207},   // cyan
    {227, 119, 194},  // pink
    {140, 86, 75},    // brown
    {174, 199, 232},  // light blue
    {255, 187, 120},  // light orange
    {197, 176, 213},  // lavender
    {99, 110, 250},   // indigo
}};

std::string Hex(const ViewerColor& c) {
  char text[8];
  std::snprintf(text, sizeof(text), "#%02x%02x%02x", c.r, c.g, c.b);
  return text;
}

std::string Fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

// Replaces invalid UTF-8 by U+FFFD (through the JSON writer's own check).
std::string ValidUtf8(const std::string& text) {
  return json::parse(json(text).dump(-1, ' ', false, json::error_handler_t::replace))
      .get<std::string>();
}

std::string EscapeHtml(const std::string& raw) {
  const std::string text = ValidUtf8(raw);
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// JSON that is safe inside <script>: no '<', '>' or '&' outside escapes (they
// can only occur inside JSON strings, where \u003c is the same character).
std::string JsonForScript(const json& value) {
  const std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size() + 64);
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "\\u003c";
        break;
      case '>':
        out += "\\u003e";
        break;
      case '&':
        out += "\\u0026";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A library file inside <script>: "</script" would end the element early.
std::string ScriptSafe(const std::string& code) {
  std::string out;
  out.reserve(code.size());
  for (size_t i = 0; i < code.size(); ++i) {
    if (code[i] == '<' && i + 7 < code.size() && code[i + 1] == '/') {
      std::string tag = code.substr(i + 2, 6);
      std::transform(tag.begin(), tag.end(), tag.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (tag == "script") {
        out += "<\\/";
        ++i;
        continue;
      }
    }
    out += code[i];
  }
  return out;
}

std::string ReadThreeJsFile(const std::string& dir, const std::string& relative) {
  const std::string path = dir + "/" + relative;
  std::ifstream file(path, std::ios::binary);
  std::ostringstream bytes;
  if (file) bytes << file.rdbuf();
  if (!file || bytes.str().empty()) {
    throw std::runtime_error(std::string(kCaller) + "cannot read the three.js file '" + path +
                             "'; install libjs-three (scripts/install-deps.sh, or apt-get install "
                             "libjs-three) or set ViewerOptions::three_js_dir to a folder with "
                             "three.min.js and examples/js/controls/OrbitControls.js.");
  }
  return bytes.str();
}

void CheckPoint(const Eigen::Vector3d& p, const std::string& what) {
  if (!p.allFinite()) {
    throw std::invalid_argument(kCaller + what + " is not finite; drop NaN/Inf values first.");
  }
  if (p.cwiseAbs().maxCoeff() > kMaxCoordinateM) {
    throw std::invalid_argument(
        kCaller + what + " lies " + std::to_string(p.cwiseAbs().maxCoeff()) +
        " m from the origin, beyond " + std::to_string(kMaxCoordinateM) + " m; pass metres.");
  }
}

void CheckPose(const Eigen::Isometry3d& X, const std::string& what) {
  CheckPoint(X.translation(), what + " position");
  if (!IsRigidTransform(X)) {
    throw std::invalid_argument(kCaller + what +
                                " is not a rigid transform (its rotation is not orthonormal "
                                "with determinant 1); pass a proper rotation.");
  }
}

void CheckScene(const ViewerScene& scene) {
  if (scene.frame != "camera" && scene.frame != "world") {
    throw std::invalid_argument(kCaller + std::string("frame is '") + scene.frame +
                                "'; it must be \"camera\" or \"world\".");
  }
  if (!scene.labels.empty() && scene.labels.size() != scene.points.size()) {
    throw std::invalid_argument(kCaller + std::to_string(scene.labels.size()) + " labels for " +
                                std::to_string(scene.points.size()) +
                                " points; pass one label per point, or none.");
  }
  for (size_t i = 0; i < scene.points.size(); ++i) {
    CheckPoint(scene.points[i], "point " + std::to_string(i));
  }
  for (size_t i = 0; i < scene.table_hull_W.size(); ++i) {
    CheckPoint(scene.table_hull_W[i], "table hull vertex " + std::to_string(i));
  }
  CheckPoint(scene.camera_W, "camera_W");
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    if (scene.objects[k].num_grasps < 0) {
      throw std::invalid_argument(
          kCaller + std::string("object ") + std::to_string(k) + " has num_grasps = " +
          std::to_string(scene.objects[k].num_grasps) + "; it must be >= 0.");
    }
  }
  for (size_t k = 0; k < scene.grasps.size(); ++k) {
    const ViewerGrasp& grasp = scene.grasps[k];
    const std::string name = "grasp " + std::to_string(k);
    if (!std::isfinite(grasp.score)) {
      throw std::invalid_argument(kCaller + name + " score is not finite; pass a score in [0, 1].");
    }
    if (!std::isfinite(grasp.width_m) || grasp.width_m < 0.0) {
      throw std::invalid_argument(kCaller + name + " width_m = " + std::to_string(grasp.width_m) +
                                  "; it must be >= 0 and finite.");
    }
    CheckPose(grasp.X_WG, name + " X_WG");
    CheckPoint(grasp.pregrasp_W, name + " pregrasp_W");
    for (size_t b = 0; b < grasp.bodies_W.size(); ++b) {
      const ViewerBox& body = grasp.bodies_W[b];
      const std::string body_name = name + " body " + std::to_string(b);
      CheckPose(body.X_WB, body_name + " X_WB");
      if (!body.half_extents_m.allFinite() || body.half_extents_m.minCoeff() < 0.0 ||
          body.half_extents_m.maxCoeff() > kMaxCoordinateM) {
        throw std::invalid_argument(kCaller + body_name +
                                    " half_extents_m must be finite, >= 0 and in metres.");
      }
    }
  }
}

double RoundTo(double value, double steps_per_unit) {
  return std::round(value * steps_per_unit) / steps_per_unit;
}

// Millimetres with 0.01 mm resolution.
json Mm(const Eigen::Vector3d& p_m) {
  return json::array({RoundTo(1e3 * p_m.x(), 100.0), RoundTo(1e3 * p_m.y(), 100.0),
                      RoundTo(1e3 * p_m.z(), 100.0)});
}

// [w, x, y, z] (DESIGN.md §2), w >= 0, 1e-6 resolution.
json Wxyz(const Eigen::Isometry3d& X) {
  const Eigen::Vector4d q = QuaternionWxyz(X.linear());
  return json::array(
      {RoundTo(q[0], 1e6), RoundTo(q[1], 1e6), RoundTo(q[2], 1e6), RoundTo(q[3], 1e6)});
}

json Unit(const Eigen::Vector3d& v) {
  return json::array({RoundTo(v.x(), 1e6), RoundTo(v.y(), 1e6), RoundTo(v.z(), 1e6)});
}

// Where the page looks: the objects' centre, else the objects' points, else the cloud.
Eigen::Vector3d ViewTarget(const ViewerScene& scene) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const ViewerObject& object : scene.objects) {
    if (object.superquadric) {
      sum += object.superquadric->center_W();
      ++count;
    }
  }
  if (count > 0) return sum / count;
  for (size_t i = 0; i < scene.labels.size(); ++i) {
    if (scene.labels[i] >= static_cast<std::uint32_t>(kFirstObjectId)) {
      sum += scene.points[i];
      ++count;
    }
  }
  if (count > 0) return sum / count;
  for (const Eigen::Vector3d& p : scene.points) sum += p;
  if (!scene.points.empty()) return sum / static_cast<double>(scene.points.size());
  for (const ViewerGrasp& grasp : scene.grasps) sum += grasp.X_WG.translation();
  if (!scene.grasps.empty()) return sum / static_cast<double>(scene.grasps.size());
  return scene.camera_W + Eigen::Vector3d::UnitZ();  // the camera looks along +z
}

json ViewJson(const ViewerScene& scene) {
  const Eigen::Vector3d target_W = ViewTarget(scene);
  // The table normal is up; else the camera frame's up, -y.
  std::vector<Eigen::Vector3d> ups;
  if (scene.table) ups.push_back(scene.table->normal());
  ups.push_back(-Eigen::Vector3d::UnitY());
  ups.push_back(Eigen::Vector3d::UnitZ());
  Eigen::Vector3d camera_W = scene.camera_W;
  if ((target_W - camera_W).norm() < 1e-3) {  // no direction to look along: step back and up
    camera_W = target_W + 0.5 * ups.front() + 0.5 * ups.front().unitOrthogonal();
  }
  const Eigen::Vector3d view_W = (target_W - camera_W).normalized();
  Eigen::Vector3d up_W = view_W.unitOrthogonal();
  for (const Eigen::Vector3d& candidate : ups) {
    if (candidate.cross(view_W).norm() > 0.05) {  // not within ~3 degrees of the view direction
      up_W = candidate;
      break;
    }
  }
  return {{"camera_mm", Mm(camera_W)}, {"target_mm", Mm(target_W)}, {"up", Unit(up_W)}};
}

json CloudJson(const ViewerScene& scene, int max_points, json* labels) {
  const size_t n = scene.points.size();
  const size_t m = std::min(n, static_cast<size_t>(max_points));
  json points = json::array();
  *labels = json::array();
  for (size_t k = 0; k < m; ++k) {
    // Evenly spaced indices floor(k n / m): exactly m of them.
    const size_t i = static_cast<size_t>(static_cast<unsigned long long>(k) * n / m);
    for (int axis = 0; axis < 3; ++axis) {
      points.push_back(static_cast<long long>(std::llround(1e3 * scene.points[i][axis])));
    }
    if (!scene.labels.empty()) labels->push_back(scene.labels[i]);
  }
  return points;
}

json ObjectJson(const ViewerObject& object, const ViewerOptions& options) {
  json out = {{"id", object.id},
              {"color", Hex(ViewerObjectColor(object.id))},
              {"num_grasps", object.num_grasps},
              {"no_grasp_reason", object.no_grasp_reason},
              {"mesh", nullptr}};
  if (object.superquadric) {
    const TriangleMesh mesh =
        MeshSuperquadric(*object.superquadric, options.mesh_eta, options.mesh_omega);
    json vertices = json::array();
    for (const Eigen::Vector3d& v : mesh.vertices) {
      for (const auto& c : Mm(v)) vertices.push_back(c);
    }
    json triangles = json::array();
    for (const Eigen::Vector3i& t : mesh.triangles) {
      triangles.push_back(t.x());
      triangles.push_back(t.y());
      triangles.push_back(t.z());
    }
    out["mesh"] = {{"vertices_mm", std::move(vertices)}, {"triangles", std::move(triangles)}};
  }
  return out;
}

json GraspJson(const ViewerGrasp& grasp, bool best) {
  json bodies = json::array();
  for (const ViewerBox& body : grasp.bodies_W) {
    bodies.push_back({{"center_mm", Mm(body.X_WB.translation())},
                      {"orientation_wxyz", Wxyz(body.X_WB)},
                      {"half_extents_mm", Mm(body.half_extents_m)}});
  }
  return {{"object_id", grasp.object_id},
          {"rank", grasp.rank},
          {"score", RoundTo(grasp.score, 1e4)},
          {"color", Hex(ViewerScoreColor(grasp.score))},
          {"best", best},
          {"position_mm", Mm(grasp.X_WG.translation())},
          {"orientation_wxyz", Wxyz(grasp.X_WG)},
          {"width_mm", RoundTo(1e3 * grasp.width_m, 100.0)},
          {"pregrasp_mm", Mm(grasp.pregrasp_W)},
          {"bodies", std::move(bodies)}};
}

json SceneJson(const ViewerScene& scene, const ViewerOptions& options) {
  json colors = {{"background", Hex(ViewerBackgroundColor())},
                 {"background_points", Hex(ViewerBackgroundPointColor())},
                 {"table_points", Hex(ViewerTablePointColor())},
                 {"unlabelled_points", Hex({176, 180, 188})},
                 {"hull", Hex({205, 208, 214})},
                 {"palette", json::array()}};
  for (const ViewerColor& c : kPalette) colors["palette"].push_back(Hex(c));

  json labels;
  json points = CloudJson(scene, options.max_points, &labels);
  json hull = json::array();
  for (const Eigen::Vector3d& p : scene.table_hull_W) {
    for (const auto& c : Mm(p)) hull.push_back(c);
  }
  json table = nullptr;
  if (scene.table) {
    table = {{"normal", Unit(scene.table->normal())},
             {"offset_m", RoundTo(scene.table->offset(), 1e6)}};
  }
  json objects = json::array();
  for (const ViewerObject& object : scene.objects) objects.push_back(ObjectJson(object, options));
  json grasps = json::array();
  const size_t num_drawn = std::min(scene.grasps.size(), static_cast<size_t>(options.max_grasps));
  for (size_t k = 0; k < num_drawn; ++k) grasps.push_back(GraspJson(scene.grasps[k], k == 0));

  return {{"schema", "sqgrasp-viewer/1"},   {"title", scene.title},
          {"frame", scene.frame},           {"first_object_label", kFirstObjectId},
          {"colors", std::move(colors)},    {"num_points_total", scene.points.size()},
          {"points_mm", std::move(points)}, {"labels", std::move(labels)},
          {"table", std::move(table)},      {"table_hull_mm", std::move(hull)},
          {"objects", std::move(objects)},  {"num_grasps_total", scene.grasps.size()},
          {"grasps", std::move(grasps)},    {"view", ViewJson(scene)}};
}

std::string Swatch(const ViewerColor& color) {
  return "<span class=\"sq-swatch\" style=\"background:" + Hex(color) + "\"></span>";
}

std::string Plural(size_t count, const std::string& noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

std::string LegendHtml(const ViewerScene& scene, const ViewerOptions& options,
                       const std::string& title) {
  std::ostringstream html;
  const size_t points_drawn =
      std::min(scene.points.size(), static_cast<size_t>(options.max_points));
  const size_t grasps_drawn =
      std::min(scene.grasps.size(), static_cast<size_t>(options.max_grasps));
  // A <details> element: a click on the title folds the legend away.
  html << "<div id=\"sqgrasp-legend\">\n<details open>\n<summary><h1>" << EscapeHtml(title)
       << "</h1></summary>\n"
       << "<div class=\"sq-meta\">frame: " << EscapeHtml(scene.frame) << " &middot; "
       << points_drawn << " of " << Plural(scene.points.size(), "point") << "</div>\n";

  html << "<table>\n";
  if (scene.table || !scene.table_hull_W.empty()) {
    html << "<tr><td>" << Swatch(ViewerTablePointColor()) << "</td><td>table</td><td></td></tr>\n";
  }
  if (!scene.labels.empty()) {
    html << "<tr><td>" << Swatch(ViewerBackgroundPointColor())
         << "</td><td>background</td><td></td></tr>\n";
  }
  for (const ViewerObject& object : scene.objects) {
    html << "<tr><td>" << Swatch(ViewerObjectColor(object.id)) << "</td><td>object " << object.id
         << "</td><td>";
    if (object.num_grasps > 0) {
      html << Plural(object.num_grasps, "grasp");
    } else {
      html << "<span class=\"sq-reason\">"
           << EscapeHtml(object.no_grasp_reason.empty() ? "no grasp" : object.no_grasp_reason)
           << "</span>";
    }
    if (!object.superquadric) html << " <span class=\"sq-meta\">(no superquadric)</span>";
    html << "</td></tr>\n";
  }
  html << "</table>\n";

  html << "<div>grasps: " << grasps_drawn << " of " << scene.grasps.size()
       << " drawn, coloured by score</div>\n<div class=\"sq-ramp\" "
          "style=\"background:linear-gradient(to right";
  for (int k = 0; k <= 4; ++k) html << ", " << Hex(ViewerScoreColor(0.25 * k));
  html << ")\"></div>\n<div class=\"sq-ramp-labels\"><span>0</span><span>0.5</span><span>1</span>"
          "</div>\n";
  if (scene.grasps.empty()) {
    html << "<div>no grasps</div>\n";
  } else {
    const ViewerGrasp& best = scene.grasps.front();
    html << "<div>best grasp (white outline): score " << Fixed(best.score, 3) << ", object "
         << best.object_id << ", rank " << best.rank << ", width " << Fixed(1e3 * best.width_m, 1)
         << " mm</div>\n";
  }

  html << "<div class=\"sq-layers\">show:";
  for (const char* layer : {"cloud", "table", "superquadrics", "grasps"}) {
    html << " <label><input type=\"checkbox\" id=\"sqgrasp-layer-" << layer << "\" checked> "
         << layer << "</label>";
  }
  html
      << "</div>\n<div class=\"sq-hint\">drag: orbit &middot; right-drag: pan &middot; wheel: zoom "
         "&middot; +/&minus;: point size &middot; r: reset view</div>\n</details>\n"
         "<div id=\"sqgrasp-status\">loading</div>\n<pre id=\"sqgrasp-errors\"></pre>\n</div>\n";
  return html.str();
}

}  // namespace

void ViewerOptions::Validate() const {
  auto fail = [](const std::string& field, int value, const std::string& rule) {
    CheckOption(false, "ViewerOptions", field, value, "it must be " + rule);
  };
  if (max_points < 0) fail("max_points", max_points, ">= 0 (0 draws no cloud)");
  if (max_grasps < 0) fail("max_grasps", max_grasps, ">= 0");
  if (mesh_eta < 1 || mesh_eta > kMaxMeshEta) {
    fail("mesh_eta", mesh_eta, "in [1, " + std::to_string(kMaxMeshEta) + "]");
  }
  if (mesh_omega < 3 || mesh_omega > kMaxMeshOmega) {
    fail("mesh_omega", mesh_omega, "in [3, " + std::to_string(kMaxMeshOmega) + "]");
  }
}

ViewerColor ViewerObjectColor(int id) {
  const long long n = static_cast<long long>(kPalette.size());
  const long long k = ((static_cast<long long>(id) - kFirstObjectId) % n + n) % n;
  return kPalette[static_cast<size_t>(k)];
}

ViewerColor ViewerScoreColor(double score) {
  // HSV with hue 0 (red) to 120 degrees (green).
  const double s = std::isfinite(score) ? std::clamp(score, 0.0, 1.0) : 0.0;
  const double hue = 2.0 * s;  // in sextants of 60 degrees, [0, 2]
  const double value = 0.92;
  const double chroma = value * 0.88;
  const double x = chroma * (1.0 - std::abs(std::fmod(hue, 2.0) - 1.0));
  const double low = value - chroma;
  const double r = hue < 1.0 ? chroma : x;
  const double g = hue < 1.0 ? x : chroma;
  auto byte = [](double v) { return static_cast<std::uint8_t>(std::lround(255.0 * v)); };
  return {byte(r + low), byte(g + low), byte(low)};
}

ViewerColor ViewerBackgroundColor() { return {30, 34, 39}; }
ViewerColor ViewerTablePointColor() { return {150, 152, 156}; }
ViewerColor ViewerBackgroundPointColor() { return {88, 90, 95}; }

std::string RenderViewerHtml(const ViewerScene& scene, const ViewerOptions& options) {
  options.Validate();
  CheckScene(scene);
  const std::string dir =
      options.three_js_dir.empty() ? SQGRASP_THREE_JS_DIR : options.three_js_dir;
  const std::string three = ReadThreeJsFile(dir, "three.min.js");
  const std::string orbit = ReadThreeJsFile(dir, "examples/js/controls/OrbitControls.js");
  const std::string title = scene.title.empty() ? "sqgrasp scene" : scene.title;

  std::string page;
  page.reserve(three.size() + orbit.size() + 16 * scene.points.size() + 65536);
  page +=
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<meta name=\"generator\" content=\"sqgrasp viewer (three.js r111)\">\n<title>";
  page += EscapeHtml(title);
  page += " - sqgrasp</title>\n<style>";
  page += internal::kPageStyle;
  page += "body { background: " + Hex(ViewerBackgroundColor()) + "; }\n";
  page +=
      "</style>\n</head>\n<body data-status=\"loading\">\n<div id=\"sqgrasp-canvas\"></div>\n"
      "<div id=\"sqgrasp-message\" hidden></div>\n";
  page += LegendHtml(scene, options, title);
  page += "<script>";
  page += internal::kStatusScript;
  page += "</script>\n<script>\n";
  page += ScriptSafe(three);
  page += "\n</script>\n<script>\n";
  page += ScriptSafe(orbit);
  page += "\n</script>\n<script type=\"application/json\" id=\"sqgrasp-scene\">";
  page += JsonForScript(SceneJson(scene, options));
  page += "</script>\n<script>";
  page += internal::kViewerScript;
  page += "</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace sqgrasp
