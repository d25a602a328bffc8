#include "fieldline/localization/global_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "validation.hpp"

namespace fieldline {

using detail::require;

namespace {

constexpr double kPi = 3.14159265358979323846;

double microseconds_since(std::chrono::steady_clock::time_point from) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - from).count();
}

bool same_candidate(const RobotPose& a, const RobotPose& b, double distance, double angle) {
  return std::hypot(a.x - b.x, a.y - b.y) < distance && std::abs(wrap_angle(a.theta - b.theta)) < angle;
}

bool on_side(const RobotPose& pose, FieldSide side) {
  switch (side) {
    case FieldSide::any: return true;
    case FieldSide::own_half: return pose.x <= 0;
    case FieldSide::opponent_half: return pose.x >= 0;
  }
  return true;
}

}  // namespace

void validate(const GlobalSearchParams& p) {
  require(p.position_step >= 0.05 && p.position_step <= 2, "global.position_step", "in 0.05..2 m", p.position_step);
  require(p.heading_step_deg >= 1 && p.heading_step_deg <= 90, "global.heading_step_deg", "in 1..90",
          p.heading_step_deg);
  require(p.outside_margin >= 0 && p.outside_margin <= 5, "global.outside_margin", "in 0..5 m", p.outside_margin);
  require(p.coarse_resolution >= 0.02 && p.coarse_resolution <= 0.5, "global.coarse_resolution", "in 0.02..0.5 m",
          p.coarse_resolution);
  require(p.score_scale >= 0.05 && p.score_scale <= 5, "global.score_scale", "in 0.05..5 m", p.score_scale);
  require(p.max_search_observations >= 8 && p.max_search_observations <= 400, "global.max_search_observations",
          "in 8..400", p.max_search_observations);
  require(p.refined_candidates >= 1 && p.refined_candidates <= 64, "global.refined_candidates", "in 1..64",
          p.refined_candidates);
  require(p.max_hypotheses >= 1 && p.max_hypotheses <= 64, "global.max_hypotheses", "in 1..64", p.max_hypotheses);
  require(p.distinct_distance > 0 && p.distinct_distance <= 20, "global.distinct_distance", "in (0, 20] m",
          p.distinct_distance);
  require(p.distinct_angle_deg > 0 && p.distinct_angle_deg <= 180, "global.distinct_angle_deg", "in (0, 180]",
          p.distinct_angle_deg);
}

GlobalLocalizer::GlobalLocalizer(const PoseRefiner& refiner, const GlobalSearchParams& params)
    : refiner_(refiner), params_(params) {
  validate(params);
  const FieldDistanceMap& map = refiner.map();
  const FieldModel& field = map.field();
  // The coarse map holds each cell's robust score d^2 / (c^2 + d^2) directly: the search's inner
  // loop is then one load and one add per observation.
  const double res = params.coarse_resolution;
  const double half_x = field.carpet_half_length + map.params().margin;
  const double half_y = field.carpet_half_width + map.params().margin;
  coarse_columns_ = static_cast<int>(std::ceil(2 * half_x / res)) + 1;
  coarse_rows_ = static_cast<int>(std::ceil(2 * half_y / res)) + 1;
  coarse_min_x_ = -0.5 * (coarse_columns_ - 1) * res;
  coarse_min_y_ = -0.5 * (coarse_rows_ - 1) * res;
  coarse_.resize(static_cast<std::size_t>(coarse_columns_) * coarse_rows_);
  const double c2 = params.score_scale * params.score_scale;
  for (int row = 0; row < coarse_rows_; ++row) {
    for (int column = 0; column < coarse_columns_; ++column) {
      const double d = map.distance(coarse_min_x_ + column * res, coarse_min_y_ + row * res);
      coarse_[static_cast<std::size_t>(row) * coarse_columns_ + column] = static_cast<float>(d * d / (c2 + d * d));
    }
  }
  // Half the field (x >= 0): the other half is the mirror image.
  const double max_x = field.length / 2 + params.outside_margin;
  const double max_y = field.width / 2 + params.outside_margin;
  for (double x = 0; x <= max_x + 1e-9; x += params.position_step) {
    for (double y = -max_y; y <= max_y + 1e-9; y += params.position_step) positions_.push_back({x, y});
  }
  const int heading_count = std::max(1, static_cast<int>(std::lround(360.0 / params.heading_step_deg)));
  for (int k = 0; k < heading_count; ++k) headings_.push_back(wrap_angle(2 * kPi * k / heading_count));
  rotated_.resize(headings_.size() * static_cast<std::size_t>(params.max_search_observations));
  subsample_.reserve(static_cast<std::size_t>(params.max_search_observations));
  best_.reserve(static_cast<std::size_t>(params.refined_candidates));
  refined_.reserve(static_cast<std::size_t>(2 * params.refined_candidates));
}

void GlobalLocalizer::search(const std::vector<GroundObservation>& observations,
                             std::vector<PoseHypothesis>& hypotheses, GlobalSearchTimings* timings) {
  const auto start = std::chrono::steady_clock::now();
  hypotheses.clear();
  if (static_cast<int>(observations.size()) < refiner_.params().min_observations) {
    if (timings) *timings = {};
    return;
  }
  // An even subsample, so that every segment is represented.
  subsample_.clear();
  const std::size_t cap = static_cast<std::size_t>(params_.max_search_observations);
  const double stride = observations.size() > cap ? double(observations.size()) / double(cap) : 1.0;
  for (double k = 0; k < double(observations.size()) && subsample_.size() < cap; k += stride) {
    subsample_.push_back(observations[static_cast<std::size_t>(k)]);
  }
  const std::size_t m = subsample_.size();
  // Everything in coarse-grid units, offset by half a cell so that truncation rounds.
  const float inverse = static_cast<float>(1.0 / params_.coarse_resolution);
  for (std::size_t h = 0; h < headings_.size(); ++h) {
    const double c = std::cos(headings_[h]), s = std::sin(headings_[h]);
    for (std::size_t k = 0; k < m; ++k) {
      const FieldPoint& q = subsample_[k].point;
      rotated_[h * cap + k] = {(c * q.x - s * q.y) * inverse, (s * q.x + c * q.y) * inverse};
    }
  }

  // Coarse search: the lowest total scores, kept distinct (a better pose next to a kept one
  // replaces it instead of crowding the list).
  best_.clear();
  const double distinct_angle = params_.distinct_angle_deg * kPi / 180;
  const std::size_t keep = static_cast<std::size_t>(params_.refined_candidates);
  const float columns = static_cast<float>(coarse_columns_), rows = static_cast<float>(coarse_rows_);
  const float* cells = coarse_.data();
  for (const FieldPoint& position : positions_) {
    const float origin_x = static_cast<float>((position.x - coarse_min_x_) * inverse) + 0.5f;
    const float origin_y = static_cast<float>((position.y - coarse_min_y_) * inverse) + 0.5f;
    for (std::size_t h = 0; h < headings_.size(); ++h) {
      const FieldPoint* r = &rotated_[h * cap];
      float score = 0;
      for (std::size_t k = 0; k < m; ++k) {
        const float gx = origin_x + static_cast<float>(r[k].x), gy = origin_y + static_cast<float>(r[k].y);
        if (gx >= 0 && gy >= 0 && gx < columns && gy < rows) {
          score += cells[static_cast<std::size_t>(static_cast<int>(gy)) * static_cast<std::size_t>(coarse_columns_) +
                         static_cast<std::size_t>(static_cast<int>(gx))];
        } else {
          score += 1.0f;
        }
      }
      if (best_.size() == keep && score >= best_.back().score) continue;
      const RobotPose pose{position.x, position.y, headings_[h]};
      auto near = std::find_if(best_.begin(), best_.end(), [&](const Candidate& c) {
        return same_candidate(c.pose, pose, params_.distinct_distance, distinct_angle);
      });
      if (near != best_.end()) {
        if (score < near->score) *near = {score, pose};
      } else if (best_.size() < keep) {
        best_.push_back({score, pose});
      } else {
        best_.back() = {score, pose};
      }
      std::sort(best_.begin(), best_.end(), [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
    }
  }
  const auto coarse_done = std::chrono::steady_clock::now();

  // Refine each on the fine map; add the mirror images; drop duplicates and the wrong side.
  refined_.clear();
  for (const Candidate& candidate : best_) {
    const PoseEstimate estimate = refiner_.refine(observations, candidate.pose);
    for (int mirror = 0; mirror < 2; ++mirror) {
      PoseEstimate e = estimate;
      if (mirror) e = mirrored(e);
      if (!on_side(e.pose, params_.side)) continue;
      auto same = std::find_if(refined_.begin(), refined_.end(), [&](const PoseHypothesis& h) {
        return same_candidate(h.estimate.pose, e.pose, 0.2, 5 * kPi / 180);
      });
      if (same == refined_.end()) {
        refined_.push_back({e, 0});
      } else if (e.quality > same->estimate.quality) {
        same->estimate = e;
      }
    }
  }
  // Stable (mirror pairs keep their order); an insertion sort, as std::stable_sort allocates.
  for (std::size_t i = 1; i < refined_.size(); ++i) {
    for (std::size_t j = i; j > 0 && refined_[j].estimate.quality > refined_[j - 1].estimate.quality; --j) {
      std::swap(refined_[j], refined_[j - 1]);
    }
  }
  if (refined_.size() > static_cast<std::size_t>(params_.max_hypotheses)) refined_.resize(params_.max_hypotheses);
  // Weights: the likelihood ratio of the fits' qualities, as if each observation were an
  // independent vote (quality is the mean per observation).
  double total = 0;
  const double best_quality = refined_.empty() ? 0 : refined_.front().estimate.quality;
  for (PoseHypothesis& h : refined_) {
    h.weight = std::exp(double(observations.size()) * (h.estimate.quality - best_quality));
    total += h.weight;
  }
  for (PoseHypothesis& h : refined_) {
    h.weight /= total;
    hypotheses.push_back(h);
  }
  if (timings) {
    timings->coarse_us = std::chrono::duration<double, std::micro>(coarse_done - start).count();
    timings->total_us = microseconds_since(start);
    timings->refine_us = timings->total_us - timings->coarse_us;
  }
}

}  // namespace fieldline
