#pragma once

// Helpers shared by the command-line tools (sqgrasp, sqgrasp-sim): the usage
// error, exit codes, option vocabularies and parsers, JSON pieces and atomic
// output (DESIGN.md §2: results to -o FILE or stdout, logs to stderr).

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqgrasp/common/shard.h"
#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/pipeline/plan_output.h"
#include "sqgrasp/pipeline/planner.h"
#include "sqgrasp/robot/robot_model.h"

namespace sqgrasp::cli {

/// Keys keep the order they are written in, so documents read like the schema.
using Json = nlohmann::ordered_json;

/// Exit codes (DESIGN.md §2).
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitInternalError = 1;
inline constexpr int kExitUsage = 2;

/// Bad input or usage: the tool prints the message on one line and exits with
/// code 2. The message reads "<what>, <value>, <what to do>".
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The message on one line (newlines become spaces, trailing spaces dropped).
std::string OneLine(std::string text);

/// Command-line names of the fitting choices ("none", "bbox", "estimated";
/// "shape", "full"; "radial", "solina").
/// @throws UsageError naming the option and the accepted values.
MirrorMode ParseMirrorMode(const std::string& value);
FitMode ParseFitMode(const std::string& value);
ResidualKind ParseResidualKind(const std::string& value);
const char* CliName(MirrorMode mode);
const char* CliName(FitMode mode);
const char* CliName(ResidualKind kind);

/// A pose from X Y Z QW QX QY QZ (metres; a unit quaternion, normalised when
/// its norm is within 1e-3 of 1), given as `option` (its name in messages).
/// @throws UsageError for a wrong count, non-finite values or a quaternion
/// that is not unit.
Eigen::Isometry3d ParsePose(const std::vector<double>& values, const std::string& option);

/// A shard from "I/N" (decimal, 0 <= I < N <= 100000), given as `option`.
/// @throws UsageError naming the option and the value otherwise.
Shard ParseShard(const std::string& text, const std::string& option);

/// A bundled robot or a robot YAML, given as `option`.
/// @throws UsageError naming the option when it cannot be loaded.
RobotModel LoadRobotArg(const std::string& name_or_path, const char* option);

/// [x, y, z].
Json ToJson(const Eigen::Vector3d& v);
/// Unit quaternion [w, x, y, z] of a rotation, with w >= 0.
Json WxyzJson(const Eigen::Matrix3d& R);

/// Checks, before any work, that `path` can be an output file: not a
/// directory, and its directory exists.
/// @throws UsageError otherwise.
void CheckOutputPath(const std::string& path);

/// Writes `contents` to `path` atomically: a temporary file in the same
/// directory, flushed, then renamed over `path`. A failure leaves no file
/// behind.
/// @throws UsageError when the file cannot be created there, and
/// std::runtime_error when writing or renaming fails.
void WriteFileAtomically(const std::string& path, const std::string& contents);

/// Writes `document` as indented JSON to `output_path`, or to stdout (and
/// nothing else) when `output_path` is empty.
void EmitDocument(const Json& document, const std::string& output_path);

/// Writes `text` (a whole document) to `output_path` atomically, or to
/// stdout (and nothing else) when `output_path` is empty.
void EmitText(const std::string& text, const std::string& output_path);

/// A plan's outputs: the sqgrasp/1 JSON (to `output`, or stdout when empty)
/// and, when `html` is given, the viewer page. Both are rendered first, then
/// written together (WriteFilesAtomically), so a failure leaves neither file
/// behind; with the JSON on stdout the page is written before anything is
/// printed.
void EmitPlan(const PlanResult& plan, const PlannerOptions& options, const OutputFrame& frame,
              int top_overall, const std::vector<Eigen::Vector3d>& points_C,
              const Eigen::Vector3d& sensor_origin_C, const std::string& title,
              const std::string& output, const std::string& html);

}  // namespace sqgrasp::cli
