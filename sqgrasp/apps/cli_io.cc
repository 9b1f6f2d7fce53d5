#include "sqgrasp/apps/cli_io.h"

#include <array>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "sqgrasp/common/atomic_file.h"

namespace sqgrasp::cli {
namespace {

namespace fs = std::filesystem;

template <typename Enum, std::size_t N>
using NameTable = std::array<std::pair<const char*, Enum>, N>;

constexpr NameTable<MirrorMode, 3> kMirrorNames = {{{"none", MirrorMode::kNone},
                                                    {"bbox", MirrorMode::kBoundingBox},
                                                    {"estimated", MirrorMode::kEstimated}}};
constexpr NameTable<FitMode, 2> kFitModeNames = {
    {{"shape", FitMode::kShape}, {"full", FitMode::kFull}}};
constexpr NameTable<ResidualKind, 2> kResidualNames = {
    {{"radial", ResidualKind::kRadial}, {"solina", ResidualKind::kSolina}}};

template <typename Enum, std::size_t N>
Enum ParseName(const NameTable<Enum, N>& table, const std::string& option,
               const std::string& accepted, const std::string& value) {
  for (const auto& [name, item] : table) {
    if (value == name) return item;
  }
  throw UsageError(option + " must be " + accepted + ", got '" + value + "', pass one of those");
}

template <typename Enum, std::size_t N>
const char* NameOf(const NameTable<Enum, N>& table, Enum item) {
  for (const auto& [name, candidate] : table) {
    if (candidate == item) return name;
  }
  return "unknown";
}

}  // namespace

MirrorMode ParseMirrorMode(const std::string& value) {
  return ParseName(kMirrorNames, "--mirror", "none, bbox or estimated", value);
}
FitMode ParseFitMode(const std::string& value) {
  return ParseName(kFitModeNames, "--mode", "shape or full", value);
}
ResidualKind ParseResidualKind(const std::string& value) {
  return ParseName(kResidualNames, "--residual", "radial or solina", value);
}
const char* CliName(MirrorMode mode) { return NameOf(kMirrorNames, mode); }
const char* CliName(FitMode mode) { return NameOf(kFitModeNames, mode); }
const char* CliName(ResidualKind kind) { return NameOf(kResidualNames, kind); }

Json ToJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json QuaternionWxyz(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  // q and −q are the same rotation; pick the one with w >= 0 so output is stable.
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return Json::array({q.w(), q.x(), q.y(), q.z()});
}

Json SuperquadricJson(const Superquadric& superquadric) {
  Json json;
  json["semi_axes_m"] = ToJson(superquadric.semi_axes());
  json["exponents"] = Json::array({superquadric.e1(), superquadric.e2()});
  json["position_m"] = ToJson(superquadric.center_W());
  json["orientation_wxyz"] = QuaternionWxyz(superquadric.X_WO().rotation());
  return json;
}

Json FitSummaryJson(const FitSummary& summary) {
  Json json;
  json["rms_radial_m"] = summary.rms_radial_m;
  json["iterations"] = summary.iterations;
  json["time_ms"] = summary.time_ms;
  json["termination"] = ToString(summary.termination);
  json["message"] = summary.message;
  json["final_cost"] = summary.final_cost;
  return json;
}

Json TableJson(const Plane& table, const std::vector<Eigen::Vector3d>& hull) {
  Json json;
  json["normal"] = ToJson(table.normal());
  json["offset_m"] = table.offset();
  json["hull_m"] = Json::array();
  for (const Eigen::Vector3d& p : hull) json["hull_m"].push_back(ToJson(p));
  return json;
}

Json ObjectJson(int id, int num_points, const FitResult& fit) {
  Json json;
  json["id"] = id;
  json["num_points"] = num_points;
  json["superquadric"] = SuperquadricJson(fit.superquadric);
  json["fit"] = FitSummaryJson(fit.summary);
  return json;
}

Json ResultDocument(const std::optional<Plane>& table, const Json& objects, const TimingMs& timing,
                    const std::vector<Eigen::Vector3d>& hull) {
  Json document;
  document["schema"] = kSchema;
  document["frame"] = "camera";
  if (table) document["table"] = TableJson(*table, hull);
  document["objects"] = objects;
  document["grasps"] = Json::array();
  Json timing_json;
  timing_json["perception"] = timing.perception;
  timing_json["fitting"] = timing.fitting;
  timing_json["grasps"] = timing.grasps;
  timing_json["total"] = timing.total;
  document["timing_ms"] = timing_json;
  return document;
}

void CheckOutputPath(const std::string& path) {
  const fs::path target(path);
  std::error_code error;
  if (path.empty() || target.filename().empty() || fs::is_directory(target, error)) {
    throw UsageError("-o '" + path + "' is not a file name, pass a path such as out.json");
  }
  const fs::path directory = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(directory, error)) {
    throw UsageError("-o '" + path + "': directory '" + directory.string() +
                     "' does not exist, create it first or choose another path");
  }
  const fs::file_status status = fs::status(target, error);
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    throw UsageError("'" + path +
                     "' exists and is not a regular file, pass a file path (leave out -o for "
                     "stdout)");
  }
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  CheckOutputPath(path);
  try {
    ::sqgrasp::WriteFileAtomically("-o '" + path + "'", path, contents);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

void EmitDocument(const Json& document, const std::string& output_path) {
  EmitText(document.dump(2) + "\n", output_path);
}

void EmitText(const std::string& text, const std::string& output_path) {
  if (output_path.empty()) {
    std::cout << text << std::flush;
    if (!std::cout) throw std::runtime_error("writing the result to stdout failed");
    return;
  }
  WriteFileAtomically(output_path, text);
}

}  // namespace sqgrasp::cli
