#include "sqgrasp/apps/cli_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sqgrasp/common/atomic_file.h"
#include "sqgrasp/geometry/pose.h"
#include "sqgrasp/viewer/html_view.h"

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

Json WxyzJson(const Eigen::Matrix3d& R) {
  const Eigen::Vector4d q = sqgrasp::QuaternionWxyz(R);
  return Json::array({q[0], q[1], q[2], q[3]});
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

std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

Shard ParseShard(const std::string& text, const std::string& option) {
  const std::size_t slash = text.find('/');
  auto is_number = [](const std::string& digits) {
    return !digits.empty() && digits.size() <= 6 &&
           digits.find_first_not_of("0123456789") == std::string::npos;
  };
  Shard shard{-1, 0};
  if (slash != std::string::npos && is_number(text.substr(0, slash)) &&
      is_number(text.substr(slash + 1))) {
    shard.index = std::stoi(text.substr(0, slash));
    shard.count = std::stoi(text.substr(slash + 1));
  }
  if (shard.count < 1 || shard.count > 100000 || shard.index < 0 || shard.index >= shard.count) {
    throw UsageError(option + " '" + text +
                     "' is not a shard I/N with 0 <= I < N <= 100000; pass e.g. 0/4 for the "
                     "first of 4 shards (0/1: the whole job)");
  }
  return shard;
}

Eigen::Isometry3d ParsePose(const std::vector<double>& v, const std::string& option) {
  if (v.size() != 7) {
    throw UsageError(option + " takes 7 numbers, got " + std::to_string(v.size()) +
                     ", pass X Y Z QW QX QY QZ");
  }
  for (double x : v) {
    if (!std::isfinite(x)) {
      throw UsageError(option + " has a non-finite value, pass 7 finite numbers");
    }
  }
  Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    std::ostringstream norm;
    norm << q.norm();
    throw UsageError(option + " quaternion QW QX QY QZ has norm " + norm.str() +
                     ", pass a unit quaternion (w first)");
  }
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return X;
}

RobotModel LoadRobotArg(const std::string& name_or_path, const char* option) {
  try {
    return RobotModel::Load(name_or_path);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(option) + ": " + e.what());
  }
}

void EmitPlan(const PlanResult& plan, const PlannerOptions& options, const OutputFrame& frame,
              int top_overall, const std::vector<Eigen::Vector3d>& points_C,
              const Eigen::Vector3d& sensor_origin_C, const std::string& title,
              const std::string& output, const std::string& html) {
  const std::string json = PlanJson(plan, options, frame, top_overall);
  std::vector<std::pair<std::string, std::string>> files;
  if (!html.empty()) {
    files.emplace_back(html, RenderViewerHtml(PlanViewerScene(plan, options, points_C,
                                                              sensor_origin_C, frame, title)));
  }
  if (!output.empty()) files.emplace_back(output, json);
  try {
    WriteFilesAtomically("sqgrasp", files);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (output.empty()) std::cout << json << std::flush;
}

}  // namespace sqgrasp::cli
