#pragma once

// Helpers of the sqgrasp command-line tool: option vocabularies, the
// `sqgrasp/1` result document (DESIGN.md §2) and atomic output.

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "sqgrasp/fitting/fit.h"
#include "sqgrasp/geometry/plane.h"
#include "sqgrasp/geometry/superquadric.h"

namespace sqgrasp::cli {

/// Keys keep the order they are written in, so documents read like the schema.
using Json = nlohmann::ordered_json;

inline constexpr char kSchema[] = "sqgrasp/1";

/// Bad input or usage: the tool prints the message on one line and exits with
/// code 2. The message reads "<what>, <value>, <what to do>".
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Command-line names of the fitting choices ("none", "bbox", "estimated";
/// "shape", "full"; "radial", "solina").
/// @throws UsageError naming the option and the accepted values.
MirrorMode ParseMirrorMode(const std::string& value);
FitMode ParseFitMode(const std::string& value);
ResidualKind ParseResidualKind(const std::string& value);
const char* CliName(MirrorMode mode);
const char* CliName(FitMode mode);
const char* CliName(ResidualKind kind);

/// Wall time of the run's stages, milliseconds (DESIGN.md §2: after the cloud
/// is loaded).
struct TimingMs {
  double perception = 0.0;
  double fitting = 0.0;
  double grasps = 0.0;
  double total = 0.0;
};

/// [x, y, z].
Json ToJson(const Eigen::Vector3d& v);
/// Unit quaternion [w, x, y, z] of a rotation, with w >= 0.
Json QuaternionWxyz(const Eigen::Matrix3d& R);
/// {"semi_axes_m", "exponents", "position_m", "orientation_wxyz"}; the pose is
/// X_WO in the document's frame.
Json SuperquadricJson(const Superquadric& superquadric);
/// {"rms_radial_m", "iterations", "time_ms", "termination", "message",
/// "final_cost"}.
Json FitSummaryJson(const FitSummary& summary);
/// {"normal", "offset_m", "hull_m"}; the hull is the segmented table's convex
/// hull (empty when the table was given, not found).
Json TableJson(const Plane& table, const std::vector<Eigen::Vector3d>& hull = {});
/// One entry of "objects": {"id", "num_points", "superquadric", "fit"}.
Json ObjectJson(int id, int num_points, const FitResult& fit);

/// The whole `sqgrasp/1` document in the camera frame: "table" only when a
/// table is given, `objects` as built by ObjectJson, no grasps yet.
Json ResultDocument(const std::optional<Plane>& table, const Json& objects, const TimingMs& timing,
                    const std::vector<Eigen::Vector3d>& hull = {});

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
/// @throws as WriteFileAtomically, and std::runtime_error when stdout fails.
void EmitText(const std::string& text, const std::string& output_path);

}  // namespace sqgrasp::cli
