#include "sqgrasp/viewer/html_view.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sqgrasp/common/angles.h"
#include "sqgrasp/geometry/sampling.h"
#include "sqgrasp/testing/scratch_dir.h"

namespace sqgrasp {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kChromium[] = "/usr/bin/chromium";

// The scene's JSON, read back from the page.
nlohmann::json SceneJsonOf(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"sqgrasp-scene\">";
  const size_t begin = page.find(open);
  EXPECT_NE(begin, std::string::npos);
  if (begin == std::string::npos) return {};
  const size_t end = page.find("</script>", begin);
  return nlohmann::json::parse(page.substr(begin + open.size(), end - begin - open.size()));
}

// The page without the contents of its <script> elements: the HTML markup.
std::string MarkupOf(const std::string& page) {
  std::string markup;
  size_t pos = 0;
  while (true) {
    const size_t open = page.find("<script", pos);
    if (open == std::string::npos) break;
    const size_t open_end = page.find('>', open);
    markup += page.substr(pos, open_end + 1 - pos);
    pos = page.find("</script>", open_end);
    if (pos == std::string::npos) return markup;
  }
  return markup + page.substr(pos);
}

size_t Count(const std::string& text, const std::string& what) {
  size_t count = 0;
  for (size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) {
    ++count;
  }
  return count;
}

Eigen::Isometry3d Pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

// A top-down grasp on a point: approach -z (world), fingers closing along y
// turned by `yaw` about z.
ViewerGrasp TopGrasp(int object_id, int rank, double score, const Eigen::Vector3d& tcp_W,
                     double width_m, double yaw = 0.0) {
  Eigen::Matrix3d R_WG;
  R_WG.col(1) = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitY();
  R_WG.col(2) = -Eigen::Vector3d::UnitZ();
  R_WG.col(0) = R_WG.col(1).cross(R_WG.col(2));
  ViewerGrasp grasp;
  grasp.object_id = object_id;
  grasp.rank = rank;
  grasp.score = score;
  grasp.X_WG = Pose(R_WG, tcp_W);
  grasp.width_m = width_m;
  grasp.pregrasp_W = tcp_W - 0.1 * R_WG.col(2);
  const Eigen::Vector3d finger_half(0.01, 0.005, 0.02);
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Vector3d p_GF(0.0, side * (0.5 * width_m + finger_half.y()), 0.0);
    grasp.bodies_W.push_back({grasp.X_WG * Pose(Eigen::Matrix3d::Identity(), p_GF), finger_half});
  }
  const Eigen::Vector3d p_GP(0.0, 0.0, -0.025);
  grasp.bodies_W.push_back({grasp.X_WG * Pose(Eigen::Matrix3d::Identity(), p_GP),
                            Eigen::Vector3d(0.012, 0.5 * width_m + 0.012, 0.005)});
  return grasp;
}

// A table z = 0 with a 0.6 m square hull, two superquadrics on it, about 20k
// labelled points, three grasps; seen from above and in front.
ViewerScene SmallScene() {
  ViewerScene scene;
  scene.title = "two objects on a table";
  scene.frame = "world";
  scene.table = Plane(Eigen::Vector3d::UnitZ(), 0.0);
  scene.table_hull_W = {{-0.3, -0.3, 0.0}, {0.3, -0.3, 0.0}, {0.3, 0.3, 0.0}, {-0.3, 0.3, 0.0}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-0.3, 0.3);
  for (int i = 0; i < 12000; ++i) {
    scene.points.emplace_back(uniform(rng), uniform(rng), 0.0);
    scene.labels.push_back(1);
  }
  for (int i = 0; i < 500; ++i) {  // a wall behind the table
    scene.points.emplace_back(uniform(rng), 0.35, 0.3 + uniform(rng));
    scene.labels.push_back(0);
  }
  const Superquadric box(Eigen::Vector3d(0.04, 0.03, 0.05), 0.3, 0.3,
                         Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.09, 0.0, 0.05)));
  const Superquadric ellipsoid(
      Eigen::Vector3d(0.05, 0.035, 0.04), 1.0, 1.0,
      Pose(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
           Eigen::Vector3d(0.09, 0.04, 0.04)));
  int id = 2;
  for (const Superquadric* sq : {&box, &ellipsoid}) {
    for (const Eigen::Vector3d& p : SampleParametric(*sq, 60, 66)) {
      scene.points.push_back(p);
      scene.labels.push_back(static_cast<std::uint32_t>(id));
    }
    scene.objects.push_back({id, *sq, id == 2 ? 2 : 1, ""});
    ++id;
  }
  scene.objects.push_back({4, std::nullopt, 0, "too few points for a fit"});
  scene.grasps.push_back(TopGrasp(2, 1, 0.92, Eigen::Vector3d(-0.09, 0.0, 0.08), 0.06));
  scene.grasps.push_back(TopGrasp(3, 2, 0.55, Eigen::Vector3d(0.09, 0.04, 0.06), 0.07));
  scene.grasps.push_back(TopGrasp(2, 3, 0.15, Eigen::Vector3d(-0.09, 0.0, 0.09), 0.08, kPi / 2));
  scene.camera_W = Eigen::Vector3d(0.1, -0.75, 0.55);
  return scene;
}

TEST(RenderViewerHtml, InlinesThreeJsAndReferencesNothingOutside) {
  const std::string page = RenderViewerHtml(SmallScene());
  EXPECT_THAT(page, HasSubstr("REVISION=\"111\""));
  EXPECT_THAT(page, HasSubstr("OrbitControls"));
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  // Five scripts, none loaded from a file or the network; no links, images or frames.
  EXPECT_EQ(Count(page, "<script"), 5u);
  const std::string markup = MarkupOf(page);
  EXPECT_LT(markup.size(), 20000u);
  for (const char* banned : {"src=", "href=", "http://", "https://", "<link", "<img", "<iframe",
                             "<object", "<embed", "@import", "url("}) {
    EXPECT_THAT(markup, Not(HasSubstr(banned))) << banned;
  }
  // Our own scripts load nothing either.
  const size_t ours = page.find("id=\"sqgrasp-scene\"");
  ASSERT_NE(ours, std::string::npos);
  for (const char* banned : {"http://", "https://", "fetch(", "XMLHttpRequest", "import("}) {
    EXPECT_THAT(page.substr(ours), Not(HasSubstr(banned))) << banned;
  }
  EXPECT_THAT(page, HasSubstr("<div id=\"sqgrasp-status\">loading</div>"));
  EXPECT_THAT(page, HasSubstr("<body data-status=\"loading\">"));
}

TEST(RenderViewerHtml, SceneJsonRoundTrips) {
  const ViewerScene scene = SmallScene();
  const nlohmann::json data = SceneJsonOf(RenderViewerHtml(scene));
  EXPECT_EQ(data.at("frame"), "world");
  EXPECT_EQ(data.at("title"), scene.title);
  EXPECT_EQ(data.at("num_points_total"), scene.points.size());
  EXPECT_EQ(data.at("points_mm").size(), 3 * scene.points.size());
  EXPECT_EQ(data.at("labels").size(), scene.points.size());
  // Points in integer millimetres.
  EXPECT_EQ(data.at("points_mm")[0], std::llround(1e3 * scene.points[0].x()));
  EXPECT_EQ(data.at("labels")[0], scene.labels[0]);
  ASSERT_EQ(data.at("objects").size(), 3u);
  EXPECT_EQ(data.at("objects")[0].at("id"), 2);
  EXPECT_EQ(data.at("objects")[0].at("num_grasps"), 2);
  // 24 x 48 mesh: 2 poles + 24 rings of 48.
  EXPECT_EQ(data.at("objects")[0].at("mesh").at("vertices_mm").size(), 3u * (2 + 24 * 48));
  EXPECT_TRUE(data.at("objects")[2].at("mesh").is_null());
  EXPECT_EQ(data.at("objects")[2].at("no_grasp_reason"), "too few points for a fit");
  ASSERT_EQ(data.at("grasps").size(), 3u);
  EXPECT_EQ(data.at("num_grasps_total"), 3);
  const nlohmann::json& best = data.at("grasps")[0];
  EXPECT_TRUE(best.at("best").get<bool>());
  EXPECT_FALSE(data.at("grasps")[1].at("best").get<bool>());
  EXPECT_EQ(best.at("bodies").size(), 3u);
  EXPECT_DOUBLE_EQ(best.at("score").get<double>(), 0.92);
  EXPECT_DOUBLE_EQ(best.at("width_mm").get<double>(), 60.0);
  EXPECT_NEAR(best.at("position_mm")[2].get<double>(), 80.0, 1e-9);
  EXPECT_NEAR(best.at("pregrasp_mm")[2].get<double>(), 180.0, 1e-9);
  // Approach -z: R_WG is a half turn about y, [w, x, y, z] = [0, 0, 1, 0].
  EXPECT_NEAR(std::abs(best.at("orientation_wxyz")[2].get<double>()), 1.0, 1e-6);
  // The view starts at the sensor, looks at the superquadrics' centre, table normal up.
  const nlohmann::json& view = data.at("view");
  EXPECT_NEAR(view.at("camera_mm")[1].get<double>(), -750.0, 1e-9);
  EXPECT_NEAR(view.at("target_mm")[0].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(view.at("target_mm")[1].get<double>(), 20.0, 1e-9);
  EXPECT_EQ(view.at("up"), nlohmann::json::array({0.0, 0.0, 1.0}));
  EXPECT_EQ(data.at("objects")[1].at("color"), data.at("colors").at("palette")[1]);
}

TEST(RenderViewerHtml, UpIsMinusYWithoutTableAndNotAlongTheView) {
  ViewerScene scene;
  scene.frame = "camera";
  scene.points = {{0.0, 0.0, 1.0}, {0.1, 0.0, 1.0}};
  EXPECT_EQ(SceneJsonOf(RenderViewerHtml(scene)).at("view").at("up"),
            nlohmann::json::array({0.0, -1.0, 0.0}));
  // Looking straight down at the table: its normal cannot be up.
  scene.table = Plane(Eigen::Vector3d::UnitZ(), -0.5);
  scene.camera_W = Eigen::Vector3d(0.05, 0.0, 2.0);
  const nlohmann::json up = SceneJsonOf(RenderViewerHtml(scene)).at("view").at("up");
  EXPECT_EQ(up, nlohmann::json::array({0.0, -1.0, 0.0}));
}

TEST(RenderViewerHtml, EscapesUserText) {
  ViewerScene scene = SmallScene();
  const std::string hostile = "</script><script>alert(1)</script> <b>bold</b> & 'q' \"dq\"";
  scene.title = hostile;
  scene.objects[2].no_grasp_reason = "<b>flat</b> </SCRIPT>";
  const std::string page = RenderViewerHtml(scene);
  EXPECT_THAT(page, Not(HasSubstr("alert(1)</script>")));
  EXPECT_THAT(page, Not(HasSubstr("<b>")));
  EXPECT_THAT(page, Not(HasSubstr("</SCRIPT>")));
  EXPECT_EQ(Count(page, "<script"), 5u);
  EXPECT_THAT(page, HasSubstr("<h1>&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt; "
                              "&lt;b&gt;bold&lt;/b&gt; &amp; &#39;q&#39; &quot;dq&quot;</h1>"));
  EXPECT_THAT(page, HasSubstr("&lt;b&gt;flat&lt;/b&gt; &lt;/SCRIPT&gt;"));
  // The JSON keeps the text exactly.
  const nlohmann::json data = SceneJsonOf(page);
  EXPECT_EQ(data.at("title"), hostile);
  EXPECT_EQ(data.at("objects")[2].at("no_grasp_reason"), "<b>flat</b> </SCRIPT>");
}

TEST(RenderViewerHtml, ReplacesInvalidUtf8) {
  ViewerScene scene = SmallScene();
  scene.title = "bad \xff\xfe byte";
  const std::string page = RenderViewerHtml(scene);
  EXPECT_THAT(page, HasSubstr("bad \xef\xbf\xbd\xef\xbf\xbd byte"));
  EXPECT_THAT(page, Not(HasSubstr("\xff")));
}

TEST(RenderViewerHtml, SubsamplesEvenlyToMaxPoints) {
  ViewerScene scene;
  scene.frame = "camera";
  for (int i = 0; i < 1000; ++i) {
    scene.points.emplace_back(0.001 * i, 0.0, 1.0);
    scene.labels.push_back(static_cast<std::uint32_t>(i % 5));
  }
  ViewerOptions options;
  options.max_points = 300;
  const nlohmann::json data = SceneJsonOf(RenderViewerHtml(scene, options));
  ASSERT_EQ(data.at("points_mm").size(), 3u * 300);
  ASSERT_EQ(data.at("labels").size(), 300u);
  EXPECT_EQ(data.at("num_points_total"), 1000);
  for (int k = 0; k < 300; ++k) {
    const int i = k * 1000 / 300;
    EXPECT_EQ(data.at("points_mm")[3 * k], i) << k;
    EXPECT_EQ(data.at("labels")[k], i % 5) << k;
  }
  EXPECT_THAT(RenderViewerHtml(scene, options), HasSubstr("300 of 1000 points"));
  options.max_points = 0;
  EXPECT_TRUE(SceneJsonOf(RenderViewerHtml(scene, options)).at("points_mm").empty());
  options.max_points = 5000;
  EXPECT_EQ(SceneJsonOf(RenderViewerHtml(scene, options)).at("points_mm").size(), 3000u);
}

TEST(RenderViewerHtml, DrawsAtMostMaxGraspsBestFirst) {
  ViewerScene scene = SmallScene();
  ViewerOptions options;
  options.max_grasps = 2;
  const nlohmann::json data = SceneJsonOf(RenderViewerHtml(scene, options));
  ASSERT_EQ(data.at("grasps").size(), 2u);
  EXPECT_EQ(data.at("grasps")[0].at("rank"), 1);
  EXPECT_EQ(data.at("grasps")[1].at("rank"), 2);
  EXPECT_EQ(data.at("num_grasps_total"), 3);
}

TEST(RenderViewerHtml, RejectsLabelSizeMismatch) {
  ViewerScene scene = SmallScene();
  scene.labels.pop_back();
  try {
    RenderViewerHtml(scene);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("RenderViewerHtml(): " + std::to_string(scene.labels.size()) +
                                    " labels for " + std::to_string(scene.points.size()) +
                                    " points; pass one label per point, or none."));
  }
}

TEST(RenderViewerHtml, RejectsNonFiniteAndNonRigidData) {
  {
    ViewerScene scene = SmallScene();
    scene.points[17].y() = std::nan("");
    EXPECT_THROW(
        {
          try {
            RenderViewerHtml(scene);
          } catch (const std::invalid_argument& e) {
            EXPECT_THAT(e.what(), HasSubstr("point 17 is not finite"));
            throw;
          }
        },
        std::invalid_argument);
  }
  {
    ViewerScene scene = SmallScene();
    scene.grasps[1].score = INFINITY;
    EXPECT_THROW(RenderViewerHtml(scene), std::invalid_argument);
  }
  {
    ViewerScene scene = SmallScene();
    scene.grasps[0].bodies_W[1].X_WB.linear() *= 2.0;
    EXPECT_THROW(RenderViewerHtml(scene), std::invalid_argument);
  }
  {
    ViewerScene scene = SmallScene();
    scene.camera_W.x() = INFINITY;
    EXPECT_THROW(RenderViewerHtml(scene), std::invalid_argument);
  }
  {
    ViewerScene scene = SmallScene();
    scene.frame = "robot";
    EXPECT_THROW(RenderViewerHtml(scene), std::invalid_argument);
  }
  ViewerOptions options;
  options.mesh_omega = 2;
  EXPECT_THROW(RenderViewerHtml(SmallScene(), options), std::invalid_argument);
}

TEST(RenderViewerHtml, ClampsScoresForColour) {
  EXPECT_EQ(ViewerScoreColor(-3.0).r, ViewerScoreColor(0.0).r);
  EXPECT_EQ(ViewerScoreColor(7.0).g, ViewerScoreColor(1.0).g);
  const ViewerColor low = ViewerScoreColor(0.0);
  const ViewerColor high = ViewerScoreColor(1.0);
  EXPECT_GT(low.r, 200);
  EXPECT_LT(low.g, 50);
  EXPECT_GT(high.g, 200);
  EXPECT_LT(high.r, 50);
  EXPECT_EQ(ViewerObjectColor(2).b, ViewerObjectColor(12).b);
  EXPECT_NE(ViewerObjectColor(2).r, ViewerObjectColor(3).r);
}

class ViewerFilesTest : public test::ScratchDirTest {};

TEST_F(ViewerFilesTest, MissingThreeJsNamesTheFileAndThePackage) {
  ViewerOptions options;
  options.three_js_dir = dir_.string();
  try {
    RenderViewerHtml(SmallScene(), options);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(PathOf("three.min.js")));
    EXPECT_THAT(e.what(), HasSubstr("libjs-three"));
  }
  // three.min.js alone is not enough.
  WriteText("three.min.js", "var THREE = {};");
  try {
    RenderViewerHtml(SmallScene(), options);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("examples/js/controls/OrbitControls.js"));
    EXPECT_THAT(e.what(), HasSubstr("libjs-three"));
  }
}

TEST_F(ViewerFilesTest, EscapesScriptEndInLibraryCode) {
  std::filesystem::create_directories(dir_ / "examples/js/controls");
  WriteText("three.min.js", "var THREE = {s: '</script><b>'};");
  WriteText("examples/js/controls/OrbitControls.js", "THREE.OrbitControls = function () {};");
  ViewerOptions options;
  options.three_js_dir = dir_.string();
  const std::string page = RenderViewerHtml(SmallScene(), options);
  EXPECT_THAT(page, HasSubstr("var THREE = {s: '<\\/script><b>'};"));
  EXPECT_EQ(Count(page, "</script>"), 5u);
}

// Chromium runs headless with SwiftShader's software WebGL; each run has its own profile.
// The parts of a dumped DOM that tell the page's health (the whole dump holds
// the inlined scripts, ~1 MB, too much for a failure message).
struct PageHealth {
  std::string body;     // the <body ...> start tag
  std::string status;   // text of #sqgrasp-status
  std::string errors;   // text of #sqgrasp-errors
  std::string message;  // text of #sqgrasp-message
};

std::string ElementText(const std::string& dom, const std::string& id) {
  const size_t at = dom.find("id=\"" + id + "\"");
  if (at == std::string::npos) return "<" + id + " missing>";
  const size_t begin = dom.find('>', at) + 1;
  return dom.substr(begin, dom.find('<', begin) - begin);
}

PageHealth HealthOf(const std::string& dom) {
  PageHealth health;
  const size_t body = dom.find("<body");
  health.body =
      body == std::string::npos ? "<no body>" : dom.substr(body, dom.find('>', body) + 1 - body);
  health.status = ElementText(dom, "sqgrasp-status");
  health.errors = ElementText(dom, "sqgrasp-errors");
  health.message = ElementText(dom, "sqgrasp-message");
  return health;
}

std::ostream& operator<<(std::ostream& out, const PageHealth& health) {
  return out << health.body << " status: '" << health.status << "' errors: '" << health.errors
             << "' message: '" << health.message << "'";
}

struct Rgb {
  int r, g, b;
};

// The pixels of an RGB(A) PNG, row by row; empty when it cannot be read.
std::vector<Rgb> ReadPng(const std::string& path, int* width, int* height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return {};
  image.format = PNG_FORMAT_RGB;
  std::vector<png_byte> bytes(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, bytes.data(), 0, nullptr)) return {};
  *width = static_cast<int>(image.width);
  *height = static_cast<int>(image.height);
  std::vector<Rgb> pixels(bytes.size() / 3);
  for (size_t i = 0; i < pixels.size(); ++i) {
    pixels[i] = {bytes[3 * i], bytes[3 * i + 1], bytes[3 * i + 2]};
  }
  return pixels;
}

int Distance(const Rgb& a, const ViewerColor& b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

// Headless Chromium with SwiftShader's software WebGL, its own profile per run,
// killed after 60 s.
class ChromiumTest : public test::ScratchDirTest {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kChromium)) {
      GTEST_SKIP() << kChromium << " not found: install chromium (scripts/install-deps.sh) to "
                   << "run the browser test of the HTML viewer";
    }
    ScratchDirTest::SetUp();
  }

  // Opens `page` with the extra `flags` and dumps its DOM to dom.html; the
  // log goes to log.txt. Returns the shell's exit status.
  int RunChromium(const std::string& page, const std::string& flags) {
    const std::string html = WriteText("scene.html", page);
    std::ostringstream command;
    command << "timeout -k 5 60 " << kChromium
            << " --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader"
            << " --user-data-dir='" << PathOf("profile") << "'"
            << " --no-first-run --no-default-browser-check --disable-extensions"
            << " --disable-dev-shm-usage --mute-audio --enable-logging=stderr --v=0"
            << " --window-size=800,600 --virtual-time-budget=3000 --dump-dom " << flags
            << " 'file://" << html << "' >'" << PathOf("dom.html") << "' 2>'" << PathOf("log.txt")
            << "' </dev/null";
    return std::system(command.str().c_str());
  }

  std::string ReadText(const std::string& name) const {
    std::ifstream file(PathOf(name), std::ios::binary);
    std::ostringstream text;
    text << file.rdbuf();
    return text.str();
  }

  // The page's console messages as chromium logs them
  // ('[...:INFO:CONSOLE:12] "message", source: file:///...'), without the GPU
  // driver's notes, which name the page as their source too.
  std::vector<std::string> PageConsoleLines() const {
    std::vector<std::string> lines;
    std::istringstream log(ReadText("log.txt"));
    for (std::string line; std::getline(log, line);) {
      if (line.find(":CONSOLE") == std::string::npos) continue;
      if (line.find("] \"[.WebGL-") != std::string::npos) continue;
      lines.push_back(line);
    }
    return lines;
  }
};

TEST_F(ChromiumTest, PageRendersTheSceneWithoutErrors) {
  const ViewerScene scene = SmallScene();
  ASSERT_EQ(RunChromium(RenderViewerHtml(scene), "--screenshot='" + PathOf("shot.png") + "'"), 0)
      << ReadText("log.txt");
  const PageHealth health = HealthOf(ReadText("dom.html"));
  EXPECT_EQ(health.status, "ready") << health;
  EXPECT_EQ(health.errors, "") << health;
  EXPECT_THAT(health.body, HasSubstr("data-status=\"ready\"")) << health;
  EXPECT_THAT(health.body,
              HasSubstr("data-drawn-points=\"" + std::to_string(scene.points.size()) + "\""));
  EXPECT_THAT(health.body, HasSubstr("data-drawn-superquadrics=\"2\""));
  EXPECT_THAT(health.body, HasSubstr("data-drawn-grasps=\"3\""));
  EXPECT_THAT(PageConsoleLines(), ::testing::IsEmpty());

  int width = 0, height = 0;
  const std::vector<Rgb> pixels = ReadPng(PathOf("shot.png"), &width, &height);
  ASSERT_EQ(width, 800) << ReadText("log.txt");
  ASSERT_EQ(height, 600);
  // Right of the legend (under 300 px wide) only the WebGL canvas shows.
  const ViewerColor background = ViewerBackgroundColor();
  int canvas = 0, drawn = 0, object_like = 0, green = 0, red = 0;
  std::set<int> colours;
  for (int y = 0; y < height; ++y) {
    for (int x = 310; x < width; ++x) {
      const Rgb& p = pixels[static_cast<size_t>(y) * width + x];
      ++canvas;
      if (Distance(p, background) > 24) ++drawn;
      colours.insert((p.r / 16) * 256 + (p.g / 16) * 16 + p.b / 16);
      if (Distance(p, ViewerObjectColor(2)) < 60 || Distance(p, ViewerObjectColor(3)) < 60) {
        ++object_like;
      }
      if (p.g > p.r + 60 && p.g > p.b + 60) ++green;  // the best grasp, score 0.92
      if (p.r > p.g + 80 && p.r > p.b + 80 && std::abs(p.g - p.b) < 60) ++red;  // score 0.15
    }
  }
  EXPECT_GT(drawn, canvas / 50) << "nearly blank: " << drawn << " of " << canvas << " pixels";
  EXPECT_GE(colours.size(), 12u);
  EXPECT_GT(object_like, 100) << "no pixel in an object's colour";
  EXPECT_GT(green, 30) << "no green (best) grasp";
  EXPECT_GT(red, 10) << "no red (worst) grasp";
}

TEST_F(ChromiumTest, PageSaysWhenWebglIsMissing) {
  ASSERT_EQ(RunChromium(RenderViewerHtml(SmallScene()), "--disable-webgl"), 0)
      << ReadText("log.txt");
  const PageHealth health = HealthOf(ReadText("dom.html"));
  EXPECT_EQ(health.status, "error: no WebGL") << health;
  EXPECT_THAT(health.body, HasSubstr("data-status=\"error: no WebGL\"")) << health;
  EXPECT_THAT(health.message, HasSubstr("needs WebGL")) << health;
}

TEST_F(ChromiumTest, PageReportsScriptErrors) {
  std::filesystem::create_directories(dir_ / "three/examples/js/controls");
  WriteText("three/three.min.js", "throw new Error('broken library');");
  WriteText("three/examples/js/controls/OrbitControls.js", "var unused = 1;");
  ViewerOptions options;
  options.three_js_dir = PathOf("three");
  ASSERT_EQ(RunChromium(RenderViewerHtml(SmallScene(), options), ""), 0) << ReadText("log.txt");
  const PageHealth health = HealthOf(ReadText("dom.html"));
  EXPECT_THAT(health.status, ::testing::StartsWith("error: Uncaught Error: broken library"))
      << health;
  EXPECT_THAT(health.body, HasSubstr("data-status=\"error: Uncaught Error: broken library"));
  EXPECT_THAT(health.errors, HasSubstr("three.js did not load")) << health;
  // Chromium logs the uncaught error as a console line of the page.
  EXPECT_THAT(PageConsoleLines(), ::testing::Contains(HasSubstr("Uncaught Error: broken library")));
}

}  // namespace
}  // namespace sqgrasp
