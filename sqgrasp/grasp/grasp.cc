#include "sqgrasp/grasp/grasp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "sqgrasp/common/stopwatch.h"
#include "sqgrasp/grasp/internal/synthesis.h"

// The driver of grasp synthesis: every closing line, every tilted approach
// about it, through the stages of internal/synthesis.h, with the rejections
// counted per stage.

namespace sqgrasp {
namespace {

using internal::Approach;
using internal::Collision;
using internal::ContactPair;
using internal::LineFrame;
using internal::Placement;
using internal::SynthesisContext;

// Adds the admissible grasp at `placement` to `result`.
void AddGrasp(const SynthesisContext& context, const ClosingLine& line, const LineFrame& frame,
              const Approach& approach, const Placement& placement, const ContactPair& contacts,
              const Eigen::Isometry3d& X_WG, const Eigen::Vector3d& pregrasp_W,
              ObjectGrasps* result) {
  const GraspOptions& options = context.options;
  Grasp grasp;
  grasp.object_index = context.object_index;
  grasp.X_WG = X_WG;
  grasp.width_m = frame.width_m;
  grasp.pregrasp_W = pregrasp_W;
  grasp.contact_W[0] = contacts.contact1_W;
  grasp.contact_W[1] = contacts.contact2_W;
  grasp.kind = line.kind;
  grasp.tilt_rad = approach.tilt_rad;
  grasp.shift_m = placement.shift_m;
  grasp.closing_offset_m = placement.shift_m - contacts.line_depth_m;
  grasp.quality = GraspQualityOf(context, frame, approach, X_WG, contacts, pregrasp_W);
  grasp.score = GraspScore(grasp.quality, options.formula, options.weights, options.thesis_c);
  result->grasps.push_back(grasp);
}

// One hypothesis: the line's frame tilted by `tilt_rad`, through stages 2–6;
// an admissible grasp is added to `result`, a rejection counted there.
void TryHypothesis(const SynthesisContext& context, const ClosingLine& line, const LineFrame& frame,
                   double tilt_rad, ObjectGrasps* result) {
  const GraspOptions& options = context.options;
  GraspRejections& rejected = result->rejected;
  const std::optional<Approach> approach = TiltedApproach(context, frame, tilt_rad);
  if (!approach) {
    ++rejected.from_below;
    return;
  }
  const Placement placement = PlaceAlongApproach(context, frame, *approach);
  if (placement.status == Placement::Status::kTable) {
    ++rejected.table;
    return;
  }
  if (placement.status == Placement::Status::kShallow) {
    ++rejected.shallow;
    return;
  }
  // The lowest height first, then higher ones up to the pads' limit; a
  // rejection is counted at the stage where the lowest height failed.
  int* first_failure = nullptr;
  const int num_heights = context.raised && placement.max_shift_m > placement.shift_m + 1e-4
                              ? 1 + options.extra_heights
                              : 1;
  for (int h = 0; h < num_heights; ++h) {
    Placement at_height = placement;
    if (h > 0) {
      at_height.shift_m += h * (placement.max_shift_m - placement.shift_m) / options.extra_heights;
    }
    int* failure = nullptr;
    Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
    X_WG.linear() = approach->R_WG;
    X_WG.translation() = context.p_WO - at_height.shift_m * approach->a_W;
    const ContactPair contacts = ContactsOnClosingLine(context, frame, *approach, at_height);
    switch (contacts.failure) {
      case ContactPair::Failure::kShallow:
        failure = &rejected.shallow;
        break;
      case ContactPair::Failure::kContacts:
        failure = &rejected.contacts;
        break;
      case ContactPair::Failure::kFriction:
        failure = &rejected.friction;
        break;
      case ContactPair::Failure::kNone:
        break;
    }
    if (!failure) {
      const Collision collision = GripperCollision(context, frame, X_WG);
      if (collision == Collision::kModel) failure = &rejected.models;
      if (collision == Collision::kPoints) failure = &rejected.points;
    }
    const Eigen::Vector3d pregrasp_W =
        X_WG.translation() - options.pregrasp_distance_m * approach->a_W;
    if (!failure && options.kinematic_filter) {
      Eigen::Isometry3d X_WP = X_WG;  // the pre-grasp pose
      X_WP.translation() = pregrasp_W;
      if (!options.kinematic_filter(X_WG, X_WP, context.world.table())) {
        failure = &rejected.unreachable;
      }
    }
    if (failure) {
      if (!first_failure) first_failure = failure;
      continue;
    }
    AddGrasp(context, line, frame, *approach, at_height, contacts, X_WG, pregrasp_W, result);
    return;
  }
  ++*first_failure;
}

// One line saying why an object got no grasp: too wide in every direction,
// or the rejections of every stage.
std::string NoGraspReason(const ObjectGrasps& result, const GripperSpec& gripper,
                          const GraspOptions& options, double narrowest_extent) {
  const GraspRejections& r = result.rejected;
  std::ostringstream reason;
  if (r.too_wide == result.num_hypotheses) {
    reason << "wider than the gripper's maximum opening of " << gripper.max_opening_m
           << " m in every closing direction (narrowest extent " << narrowest_extent
           << " m, plus a " << options.min_opening_margin_m << " m margin)";
  } else {
    reason << "no admissible grasp among " << result.num_hypotheses << " hypotheses:";
    if (result.num_skipped > 0) {
      reason << " " << result.num_skipped
             << " not tried (the planner's time budget ran out; raise grasp_budget_ms),";
    }
    const std::pair<int, const char*> parts[] = {
        {r.too_wide, "too wide for the opening"},
        {r.too_narrow, "narrower than the minimum opening"},
        {r.from_below, "approach from below"},
        {r.table, "gripper too close to the table"},
        {r.shallow, "fingers cannot reach the object without touching the table"},
        {r.contacts, "closing line misses the model"},
        {r.friction, "contacts outside the friction cone"},
        {r.models, "gripper hits a superquadric or holds a neighbour"},
        {r.points, "gripper hits observed points"},
        {r.unreachable, "out of the arm's reach (no IK for the grasp or pre-grasp)"}};
    bool first = true;
    for (const auto& [count, what] : parts) {
      if (count == 0) continue;
      reason << (first ? " " : ", ") << count << " " << what;
      first = false;
    }
  }
  return reason.str();
}

}  // namespace

ObjectGrasps PlanObjectGrasps(const CollisionWorld& world, int object_index,
                              const GripperSpec& gripper, const GraspOptions& options) {
  const Stopwatch stopwatch;
  options.Validate();
  gripper.Validate();
  if (object_index < 0 || object_index >= static_cast<int>(world.objects().size())) {
    throw std::invalid_argument("PlanObjectGrasps(): object index " + std::to_string(object_index) +
                                " is out of range; the world has " +
                                std::to_string(world.objects().size()) + " objects.");
  }
  CheckGripperReach(gripper, options);
  const SynthesisContext context =
      internal::MakeSynthesisContext(world, object_index, gripper, options);
  const Superquadric& sq = context.sq;
  const int half_tilts =
      static_cast<int>(std::floor(options.tilt_range_rad / options.tilt_step_rad + 1e-9));
  const int num_tilts = 2 * half_tilts + 1;
  ObjectGrasps result;
  double narrowest_extent = std::numeric_limits<double>::infinity();
  // The lines that fit the opening, with their frames.
  auto frames_of = [&](const std::vector<ClosingLine>& lines) {
    std::vector<std::pair<const ClosingLine*, LineFrame>> frames;
    for (const ClosingLine& line : lines) {
      result.num_hypotheses += num_tilts;
      const Eigen::Vector3d u_W = context.R_WO * line.direction_O;
      const double extent = sq.Support(u_W) + sq.Support(-u_W);
      narrowest_extent = std::min(narrowest_extent, extent);
      if (extent + options.min_opening_margin_m > gripper.max_opening_m) {
        result.rejected.too_wide += num_tilts;
        continue;
      }
      const double width = std::min(gripper.max_opening_m, extent + options.opening_margin_m);
      if (extent < gripper.min_opening_m) {
        result.rejected.too_narrow += num_tilts;
        continue;
      }
      frames.emplace_back(&line, internal::MakeLineFrame(context, line, u_W, extent, width));
    }
    return frames;
  };
  // Best first: every line's base approach (the one nearest the preferred
  // direction), then every line tilted by ±1 step, ±2 steps, ... Past the
  // deadline the rest are skipped, except the base approaches of the table's
  // lines (`base_always`), so every object keeps its most likely grasps.
  auto run = [&](const std::vector<std::pair<const ClosingLine*, LineFrame>>& frames,
                 bool base_always) {
    for (int ring = 0; ring <= half_tilts; ++ring) {
      const bool late = options.deadline && Stopwatch::Clock::now() > *options.deadline;
      if (late && !(ring == 0 && base_always)) {
        result.num_skipped +=
            static_cast<int>(frames.size()) * (2 * (half_tilts - ring) + (ring == 0 ? 1 : 2));
        return;
      }
      for (const auto& [line, frame] : frames) {
        TryHypothesis(context, *line, frame, ring * options.tilt_step_rad, &result);
        if (ring > 0) TryHypothesis(context, *line, frame, -ring * options.tilt_step_rad, &result);
      }
    }
  };
  const std::vector<ClosingLine> lines = internal::CandidateClosingLines(context);
  run(frames_of(lines), true);
  if (result.grasps.empty()) {
    const std::vector<ClosingLine> sampled = internal::SampledClosingLines(context, lines);
    run(frames_of(sampled), false);
  }
  std::stable_sort(result.grasps.begin(), result.grasps.end(),
                   [](const Grasp& l, const Grasp& r) { return l.score > r.score; });
  if (result.grasps.empty()) {
    result.no_grasp_reason = NoGraspReason(result, gripper, options, narrowest_extent);
  }
  result.time_ms = stopwatch.ElapsedMs();
  return result;
}

}  // namespace sqgrasp
