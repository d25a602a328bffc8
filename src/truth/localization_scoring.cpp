#include "fieldline/truth/localization_scoring.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fieldline {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = rank - static_cast<double>(below);
  return values[below] + fraction * (values[above] - values[below]);
}

LocalizationScore score_localization(const std::vector<RobotPose>& truth,
                                     const std::vector<std::optional<RobotPose>>& estimates,
                                     const std::vector<int>& kidnap_frames, const LocalizationScoreParams& params) {
  if (!(params.off_threshold > 0) || !std::isfinite(params.off_threshold)) {
    throw std::invalid_argument("off_threshold must be positive and finite");
  }
  if (params.recovery_hold < 1) throw std::invalid_argument("recovery_hold must be >= 1");
  if (truth.size() != estimates.size()) {
    throw std::invalid_argument("estimates for " + std::to_string(estimates.size()) + " frames, truth for " +
                                std::to_string(truth.size()));
  }
  const int frames = static_cast<int>(truth.size());
  LocalizationScore score;
  score.frames = frames;
  std::vector<double> position_errors, heading_errors;
  std::vector<bool> within(truth.size(), false);
  for (int i = 0; i < frames; ++i) {
    FrameLocalizationError e;
    e.frame = i;
    const std::optional<RobotPose>& estimate = estimates[static_cast<std::size_t>(i)];
    if (estimate) {
      const RobotPose& t = truth[static_cast<std::size_t>(i)];
      e.estimated = true;
      e.position_error = std::hypot(estimate->x - t.x, estimate->y - t.y);
      const double difference = std::remainder(estimate->theta - t.theta, 2 * kPi);
      e.heading_error = std::abs(difference) * 180 / kPi;
      position_errors.push_back(e.position_error);
      heading_errors.push_back(e.heading_error);
      ++score.estimated;
      if (!score.worst || e.position_error > score.worst->position_error) score.worst = e;
      within[static_cast<std::size_t>(i)] = e.position_error <= params.off_threshold;
    } else {
      ++score.without_estimate;
    }
    if (!within[static_cast<std::size_t>(i)]) ++score.off_frames;
    score.per_frame.push_back(e);
  }
  score.median_position_error = percentile(position_errors, 0.5);
  score.p95_position_error = percentile(position_errors, 0.95);
  score.median_heading_error = percentile(heading_errors, 0.5);
  score.p95_heading_error = percentile(heading_errors, 0.95);
  score.off_share = frames > 0 ? static_cast<double>(score.off_frames) / frames : 0.0;

  for (int kidnap : kidnap_frames) {
    if (kidnap < 0 || kidnap >= frames) {
      throw std::invalid_argument("kidnap frame " + std::to_string(kidnap) + " is outside the " +
                                  std::to_string(frames) + " frames");
    }
    KidnapRecovery recovery{kidnap, std::nullopt};
    int run = 0;  // consecutive frames within the threshold, ending at frame i
    for (int i = kidnap; i < frames; ++i) {
      run = within[static_cast<std::size_t>(i)] ? run + 1 : 0;
      if (run == params.recovery_hold) {
        recovery.frames_to_recover = i - params.recovery_hold + 1 - kidnap;
        break;
      }
    }
    score.kidnaps.push_back(recovery);
  }

  // Tracking accuracy: the same statistics without the frames between each kidnap and its
  // recovery (to the end of the sequence when it never recovers).
  std::vector<char> recovering(static_cast<std::size_t>(frames), 0);
  for (const KidnapRecovery& k : score.kidnaps) {
    const int end = k.frames_to_recover ? k.frame + *k.frames_to_recover : frames;
    for (int i = k.frame; i < end; ++i) recovering[static_cast<std::size_t>(i)] = 1;
  }
  std::vector<double> tracked_position, tracked_heading;
  for (const FrameLocalizationError& e : score.per_frame) {
    if (!e.estimated || recovering[static_cast<std::size_t>(e.frame)]) continue;
    tracked_position.push_back(e.position_error);
    tracked_heading.push_back(e.heading_error);
  }
  score.tracked_frames = static_cast<int>(tracked_position.size());
  score.tracked_median_position_error = percentile(tracked_position, 0.5);
  score.tracked_p95_position_error = percentile(tracked_position, 0.95);
  score.tracked_median_heading_error = percentile(tracked_heading, 0.5);
  score.tracked_p95_heading_error = percentile(tracked_heading, 0.95);
  return score;
}

}  // namespace fieldline
