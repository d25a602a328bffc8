#include "fieldline/truth/scoring.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "segment_clip.hpp"

namespace fieldline {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double Score::precision() const { return detected_length > 0 ? correct_length / detected_length : kNaN; }
double Score::recall() const { return truth_length > 0 ? covered_length / truth_length : kNaN; }
double Score::f1() const {
  const double p = precision(), r = recall();
  if (!(p > 0) || !(r > 0)) return 0;
  return 2 * p * r / (p + r);
}
double Score::endpoint_error() const { return endpoints > 0 ? endpoint_error_sum / endpoints : kNaN; }
double Score::fragmentation() const {
  return matched_lines > 0 ? static_cast<double>(matched_segments) / matched_lines : kNaN;
}
Score& Score::operator+=(const Score& o) {
  detected_length += o.detected_length;
  correct_length += o.correct_length;
  truth_length += o.truth_length;
  covered_length += o.covered_length;
  endpoint_error_sum += o.endpoint_error_sum;
  endpoints += o.endpoints;
  segments += o.segments;
  matched_lines += o.matched_lines;
  matched_segments += o.matched_segments;
  return *this;
}

namespace {

struct Edge {
  double au, av, bu, bv, half_a, half_b;
  int line;  // index into the truth's lines, or -1 for the limits
};

// Distance from (u, v) to the edge and the half-width interpolated at the closest point.
std::pair<double, double> distance_to_edge(const Edge& e, double u, double v) {
  const double eu = e.bu - e.au, ev = e.bv - e.av;
  const double length2 = eu * eu + ev * ev;
  double t = length2 > 0 ? ((u - e.au) * eu + (v - e.av) * ev) / length2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  const double du = u - (e.au + t * eu), dv = v - (e.av + t * ev);
  return {std::sqrt(du * du + dv * dv), e.half_a + t * (e.half_b - e.half_a)};
}

double distance_to_segment(const DetectedSegment& s, double u, double v) {
  const double eu = s.x1 - s.x0, ev = s.y1 - s.y0;
  const double length2 = eu * eu + ev * ev;
  double t = length2 > 0 ? ((u - s.x0) * eu + (v - s.y0) * ev) / length2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(u - (s.x0 + t * eu), v - (s.y0 + t * ev));
}

// Undirected angle between two directions, degrees in [0, 90].
double angle_between(double au, double av, double bu, double bv) {
  const double na = std::hypot(au, av), nb = std::hypot(bu, bv);
  if (na <= 0 || nb <= 0) return 90;
  const double c = std::abs(au * bu + av * bv) / (na * nb);
  return std::acos(std::clamp(c, 0.0, 1.0)) * 180 / kPi;
}

// A uniform grid over the image holding, per cell, the edges whose tolerance band reaches it.
class EdgeGrid {
 public:
  EdgeGrid(const std::vector<Edge>& edges, int width, int height, double margin) : edges_(edges) {
    columns_ = std::max(1, (width + kCell - 1) / kCell) + 2;
    rows_ = std::max(1, (height + kCell - 1) / kCell) + 2;
    cells_.resize(static_cast<std::size_t>(columns_) * rows_);
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const Edge& e = edges[i];
      const double reach = std::max(e.half_a, e.half_b) + margin + 1;
      const int c0 = column(std::min(e.au, e.bu) - reach), c1 = column(std::max(e.au, e.bu) + reach);
      const int r0 = row(std::min(e.av, e.bv) - reach), r1 = row(std::max(e.av, e.bv) + reach);
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) cells_[static_cast<std::size_t>(r) * columns_ + c].push_back(i);
    }
  }
  const std::vector<std::size_t>& near(double u, double v) const {
    return cells_[static_cast<std::size_t>(row(v)) * columns_ + column(u)];
  }

 private:
  static constexpr int kCell = 16;
  // Clamped before the conversion: a coordinate of 1e308 (or NaN from inf - inf) must not reach
  // static_cast<int> (float-to-int overflow is undefined behaviour).
  static int index(double value, int last) {
    const double cell = std::floor(value / kCell) + 1;
    if (!(cell > 0)) return 0;
    return cell >= last ? last : static_cast<int>(cell);
  }
  int column(double u) const { return index(u, columns_ - 1); }
  int row(double v) const { return index(v, rows_ - 1); }
  const std::vector<Edge>& edges_;
  int columns_ = 0, rows_ = 0;
  std::vector<std::vector<std::size_t>> cells_;
};

void add_edges(const std::vector<TruthPiece>& pieces, int line_base, bool limits, std::vector<Edge>& edges) {
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    const auto& s = pieces[p].samples;
    for (std::size_t i = 1; i < s.size(); ++i) {
      edges.push_back({s[i - 1].u, s[i - 1].v, s[i].u, s[i].v, s[i - 1].half_width, s[i].half_width,
                       limits ? -1 : line_base + static_cast<int>(p)});
    }
  }
}

}  // namespace

Score score_segments(const GroundTruth& truth, const std::vector<DetectedSegment>& segments,
                     const ScoreParams& params) {
  Score score;
  score.segments = static_cast<int>(segments.size());
  // Pieces of the same field line share one identity for fragmentation and endpoint error.
  std::map<std::string, int> line_ids;
  std::vector<int> piece_line(truth.lines.size());
  for (std::size_t p = 0; p < truth.lines.size(); ++p) {
    piece_line[p] = line_ids.emplace(truth.lines[p].line, static_cast<int>(line_ids.size())).first->second;
  }
  std::vector<Edge> edges;
  add_edges(truth.lines, 0, false, edges);
  for (Edge& e : edges) e.line = piece_line[static_cast<std::size_t>(e.line)];
  add_edges(truth.limits, 0, true, edges);
  const EdgeGrid grid(edges, truth.width, truth.height, params.margin_px);

  // Detections are sampled only over the image plus the widest tolerance band of the truth
  // (rendered truth lies inside the image): length beyond it counts as detected, never as correct.
  double widest = 0;
  for (const Edge& e : edges) widest = std::max({widest, e.half_a, e.half_b});
  const double pad =
      std::min(std::max(0.0, params.margin_px) + std::min(widest, double(kMaxImageSide)) + 1, 4.0 * kMaxImageSide);

  // Precision, and each segment's line: the true line most of its correct samples lie on.
  std::vector<int> segments_per_line(line_ids.size(), 0);
  for (const DetectedSegment& s : segments) {
    score.detected_length += detail::segment_length(s);
    const detail::ClippedSegment c = detail::clip_segment(s, truth.width, truth.height, pad);
    if (!c.inside) continue;  // nothing near the image: false, no line
    const double length = c.length;
    const int n = detail::sample_count(length, params.sample_step_px);
    std::map<int, int> votes;
    for (int i = 0; i < n; ++i) {
      const double t = (i + 0.5) / n;
      const double u = c.x0 + t * (c.x1 - c.x0), v = c.y0 + t * (c.y1 - c.y0);
      double best = std::numeric_limits<double>::infinity();
      int best_line = -2;
      for (std::size_t e : grid.near(u, v)) {
        const auto [distance, half] = distance_to_edge(edges[e], u, v);
        const double slack = distance - (half + params.margin_px);
        if (slack <= 0 && slack < best) {
          best = slack;
          best_line = edges[e].line;
        }
      }
      if (best_line != -2) {
        score.correct_length += length / n;
        ++votes[best_line];
      }
    }
    int line = -2, most = 0;
    for (const auto& [id, count] : votes) {
      if (count > most) line = id, most = count;
    }
    if (line < 0) continue;  // false, or on the field limits
    ++segments_per_line[static_cast<std::size_t>(line)];
    ++score.matched_segments;
    for (const auto& [u, v] : {std::pair{s.x0, s.y0}, std::pair{s.x1, s.y1}}) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const Edge& e : edges) {
        if (e.line == line) nearest = std::min(nearest, distance_to_edge(e, u, v).first);
      }
      score.endpoint_error_sum += nearest;
      ++score.endpoints;
    }
  }
  for (int count : segments_per_line) score.matched_lines += count > 0;

  // Recall over the painted lines' edges thick enough to be required.
  for (const Edge& e : edges) {
    if (e.line < 0 || e.half_a + e.half_b < params.min_width_px) continue;
    const double length = std::hypot(e.bu - e.au, e.bv - e.av);
    score.truth_length += length;
    const double mu = (e.au + e.bu) / 2, mv = (e.av + e.bv) / 2, half = (e.half_a + e.half_b) / 2;
    for (const DetectedSegment& s : segments) {
      if (distance_to_segment(s, mu, mv) <= half + params.margin_px &&
          angle_between(e.bu - e.au, e.bv - e.av, s.x1 - s.x0, s.y1 - s.y0) <= params.angle_tolerance_deg) {
        score.covered_length += length;
        break;
      }
    }
  }
  return score;
}

}  // namespace fieldline
