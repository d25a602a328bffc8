// Robust mode: grouping candidates into segments without the cubic search.
//
// Hypotheses are seeded from the strongest free candidate, in a fixed order (no randomness): the
// line through it along its own direction. Inliers are free candidates within a distance in
// pixels (not the raw determinant) and with an agreeing direction, gathered from a grid of cells
// visited along the line. Two least-squares refits, a split at gaps, and each run with enough
// support becomes a segment whose endpoints are its extreme inliers projected onto its fit.

#include <algorithm>
#include <cmath>
#include <numeric>

#include "robust_stages.hpp"

namespace fieldline::robust {

namespace {

// Side of the grid cells that index the candidates, px: a few scan-line spacings, so that a
// line's band crosses few cells and a cell holds few candidates.
constexpr int kGridCell = 16;
// A seed is tried only if its neighbourhood (this many cells each way) holds this many agreeing
// free candidates, itself included (or min_support, if smaller): most failing seeds are isolated.
constexpr int kSeedNeighbourhoodCells = 2;
constexpr std::size_t kSeedNeighbourhoodSupport = 3;
// Least-squares refits of a hypothesis, each on the inliers of the previous fit.
constexpr int kRefits = 2;
// A segment's confidence: (1 - exp(-support / kConfidenceSupport)) * exp(-rms / kConfidenceRms_px),
// i.e. near 1 from about 3 x 8 candidates on and a fit residual well below 1.5 px.
constexpr double kConfidenceSupport = 8.0;
constexpr double kConfidenceRmsPx = 1.5;
constexpr double kPi = 3.14159265358979323846;

struct Line {
  double px, py;  // a point on the line
  double dx, dy;  // unit direction
};

// Least-squares line (principal axis) through the given candidates.
Line fit(const std::vector<LineCandidate>& c, const std::vector<std::uint32_t>& members, double& rms) {
  double mx = 0, my = 0;
  for (std::uint32_t i : members) mx += c[i].at.x, my += c[i].at.y;
  const double n = static_cast<double>(members.size());
  mx /= n, my /= n;
  double sxx = 0, syy = 0, sxy = 0;
  for (std::uint32_t i : members) {
    const double dx = c[i].at.x - mx, dy = c[i].at.y - my;
    sxx += dx * dx, syy += dy * dy, sxy += dx * dy;
  }
  // The axis at half the angle of (sxx - syy, 2 sxy), by the half-angle formulas rather than atan2,
  // cos and sin (a third of the fit's time): the larger of cos and sin from its square root, the
  // other from sin 2a = 2 sin a cos a, for precision.
  const double r = std::sqrt((sxx - syy) * (sxx - syy) + 4 * sxy * sxy);
  Line line{mx, my, 1, 0};
  if (r > 0) {
    const double cos_2a = (sxx - syy) / r, half_sin_2a = sxy / r;
    if (cos_2a >= 0) {
      line.dx = std::sqrt((1 + cos_2a) / 2);
      line.dy = half_sin_2a / line.dx;
    } else {
      line.dy = std::copysign(std::sqrt((1 - cos_2a) / 2), sxy);
      line.dx = half_sin_2a / line.dy;
    }
  }
  double sum = 0;
  for (std::uint32_t i : members) {
    const double d = (c[i].at.x - mx) * -line.dy + (c[i].at.y - my) * line.dx;
    sum += d * d;
  }
  rms = std::sqrt(sum / n);
  return line;
}

// One frame's grouping: the candidates, the params and the buffers, with a member function per step.
class Grouping {
 public:
  Grouping(const std::vector<LineCandidate>& candidates, int width, int height, const GroupingParams& params,
           GroupingBuffers& buffers)
      : c_(candidates),
        p_(params),
        b_(buffers),
        width_(width),
        height_(height),
        columns_((width + kGridCell - 1) / kGridCell),
        rows_((height + kGridCell - 1) / kGridCell),
        cos_angle_(std::cos(params.angle_deg * kPi / 180)),
        min_support_(static_cast<std::size_t>(params.min_support)) {}

  // The grid: candidates by cell (counting sorts), cells row by row and column by column, so that
  // the cells a line's band crosses in one column (or row) of cells are one range; none used yet.
  void index_by_cell() {
    const std::size_t n = c_.size();
    const std::size_t cells = static_cast<std::size_t>(columns_) * rows_;
    const auto sort_into = [&](std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& items, auto cell) {
      start.assign(cells + 1, 0);
      for (const LineCandidate& k : c_) ++start[cell(k) + 1];
      for (std::size_t i = 0; i < cells; ++i) start[i + 1] += start[i];
      items.resize(n);
      b_.run.assign(start.begin(), start.end() - 1);  // fill positions
      for (std::uint32_t i = 0; i < n; ++i) items[b_.run[cell(c_[i])]++] = i;
    };
    sort_into(b_.cell_start, b_.cell_items, [&](const LineCandidate& k) { return cell_of(k.at.x, k.at.y); });
    sort_into(b_.column_start, b_.column_items, [&](const LineCandidate& k) {
      const std::size_t cell = cell_of(k.at.x, k.at.y);
      return (cell % static_cast<std::size_t>(columns_)) * static_cast<std::size_t>(rows_) +
             cell / static_cast<std::size_t>(columns_);
    });
    b_.used.assign(n, 0);
    // The band around a line that holds every possible inlier: the largest tolerance of any candidate.
    band_ = p_.distance_px;
    for (const LineCandidate& k : c_) band_ = std::max(band_, tolerance(k));
  }

  // Seeds: strongest first, ties by position (deterministic).
  void order_seeds() {
    b_.order.resize(c_.size());
    std::iota(b_.order.begin(), b_.order.end(), 0u);
    std::sort(b_.order.begin(), b_.order.end(), [&](std::uint32_t a, std::uint32_t d) {
      if (c_[a].contrast != c_[d].contrast) return c_[a].contrast > c_[d].contrast;
      return a < d;
    });
  }

  // From each free seed in order: a hypothesis along its direction, grown and split into pieces.
  void grow_pieces_from_seeds() {
    b_.pieces.clear();
    int hypotheses = 0;
    for (std::uint32_t seed : b_.order) {
      if (b_.used[seed]) continue;
      if (hypotheses++ >= p_.max_hypotheses || static_cast<int>(b_.pieces.size()) >= p_.max_segments) break;
      Line line{c_[seed].at.x, c_[seed].at.y, c_[seed].dx, c_[seed].dy};
      if (!seed_has_neighbours(seed, line)) continue;
      if (!grow(line)) continue;
      split_into_pieces(line);
    }
  }

 private:
  std::size_t cell_of(double x, double y) const {
    const int cx = std::clamp(static_cast<int>(x) / kGridCell, 0, columns_ - 1);
    const int cy = std::clamp(static_cast<int>(y) / kGridCell, 0, rows_ - 1);
    return static_cast<std::size_t>(cy) * columns_ + cx;
  }
  double tolerance(const LineCandidate& k) const { return p_.distance_px + p_.width_factor * k.width; }
  bool agrees(std::uint32_t i, const Line& line) const {
    const double distance = std::abs((c_[i].at.x - line.px) * -line.dy + (c_[i].at.y - line.py) * line.dx);
    return distance <= tolerance(c_[i]) && std::abs(c_[i].dx * line.dx + c_[i].dy * line.dy) >= cos_angle_;
  }

  // Agreeing free neighbours of the seed in its neighbourhood of cells, counted before the whole
  // line is walked.
  bool seed_has_neighbours(std::uint32_t seed, const Line& line) const {
    const int cx = std::clamp(static_cast<int>(c_[seed].at.x) / kGridCell, 0, columns_ - 1);
    const int cy = std::clamp(static_cast<int>(c_[seed].at.y) / kGridCell, 0, rows_ - 1);
    const int reach = kSeedNeighbourhoodCells;
    std::size_t near = 0;
    const int first = std::max(0, cx - reach), last = std::min(columns_ - 1, cx + reach);
    for (int oy = std::max(0, cy - reach); oy <= std::min(rows_ - 1, cy + reach) && near + 1 < min_support_; ++oy) {
      const std::size_t row = static_cast<std::size_t>(oy) * columns_;
      for (std::uint32_t k = b_.cell_start[row + first]; k < b_.cell_start[row + last + 1]; ++k) {
        const std::uint32_t i = b_.cell_items[k];
        if (i == seed || b_.used[i]) continue;
        if (agrees(i, line)) ++near;
      }
    }
    return near + 1 >= std::min(min_support_, kSeedNeighbourhoodSupport);
  }

  // All free candidates near `line` that agree with its direction, in `b_.inliers`, in index order.
  void gather(const Line& line) {
    b_.inliers.clear();
    // Along the line's main axis, cell by cell: in each column (or row) of cells, the cells that
    // the band crosses there, one range of the index by columns (or rows). Each cell is visited
    // at most once.
    const bool along_x = std::abs(line.dx) >= std::abs(line.dy);
    const std::uint32_t* start = along_x ? b_.column_start.data() : b_.cell_start.data();
    const std::uint32_t* items = along_x ? b_.column_items.data() : b_.cell_items.data();
    const double slope = along_x ? line.dy / line.dx : line.dx / line.dy;
    const double p_main = along_x ? line.px : line.py, p_cross = along_x ? line.py : line.px;
    const int main_cells = along_x ? columns_ : rows_, cross_cells = along_x ? rows_ : columns_;
    const double cross_limit = along_x ? height_ - 1 : width_ - 1;
    const double half = band_ / (along_x ? std::abs(line.dx) : std::abs(line.dy));  // band measured across the axis
    for (int m = 0; m < main_cells; ++m) {
      const double a = m * kGridCell, e = a + kGridCell - 1;
      const double ya = p_cross + (a - p_main) * slope, ye = p_cross + (e - p_main) * slope;
      const double lo = std::min(ya, ye) - half, hi = std::max(ya, ye) + half;
      if (hi < 0 || lo > cross_limit) continue;
      const int first = std::clamp(static_cast<int>(std::floor(lo / kGridCell)), 0, cross_cells - 1);
      const int last = std::clamp(static_cast<int>(std::floor(hi / kGridCell)), 0, cross_cells - 1);
      const std::size_t base = static_cast<std::size_t>(m) * static_cast<std::size_t>(cross_cells);
      for (std::uint32_t k = start[base + first]; k < start[base + last + 1]; ++k) {
        const std::uint32_t i = items[k];
        if (!b_.used[i] && agrees(i, line)) b_.inliers.push_back(i);
      }
    }
    std::sort(b_.inliers.begin(), b_.inliers.end());
  }

  // The hypothesis' inliers, refitted kRefits times; false if it has too few.
  bool grow(Line& line) {
    gather(line);
    if (b_.inliers.size() < min_support_) return false;
    double rms = 0;
    for (int refit = 0; refit < kRefits; ++refit) {
      line = fit(c_, b_.inliers, rms);
      gather(line);
      if (b_.inliers.size() < min_support_) break;
    }
    return b_.inliers.size() >= min_support_;
  }

  // Split along the line at gaps; each long-enough run with enough support is a piece.
  void split_into_pieces(const Line& line) {
    b_.projections.resize(b_.inliers.size());
    std::sort(b_.inliers.begin(), b_.inliers.end(), [&](std::uint32_t a, std::uint32_t d) {
      const double ta = (c_[a].at.x - line.px) * line.dx + (c_[a].at.y - line.py) * line.dy;
      const double td = (c_[d].at.x - line.px) * line.dx + (c_[d].at.y - line.py) * line.dy;
      return ta != td ? ta < td : a < d;
    });
    for (std::size_t k = 0; k < b_.inliers.size(); ++k) {
      const LineCandidate& m = c_[b_.inliers[k]];
      b_.projections[k] = (m.at.x - line.px) * line.dx + (m.at.y - line.py) * line.dy;
    }
    std::size_t start = 0;
    for (std::size_t k = 1; k <= b_.inliers.size(); ++k) {
      if (k < b_.inliers.size() && b_.projections[k] - b_.projections[k - 1] <= p_.max_gap_px) continue;
      if (k - start >= min_support_ && b_.projections[k - 1] - b_.projections[start] >= p_.min_length_px) {
        b_.run.assign(b_.inliers.begin() + static_cast<std::ptrdiff_t>(start),
                      b_.inliers.begin() + static_cast<std::ptrdiff_t>(k));
        b_.pieces.push_back(piece_of_run());
      }
      start = k;
    }
  }

  // The run in `b_.run` as a piece (its candidates now used): its own fit, ends at the extreme
  // inliers plus extend_px, its median width.
  RobustSegment piece_of_run() {
    double run_rms = 0;
    const Line run_line = fit(c_, b_.run, run_rms);
    double lo = 1e18, hi = -1e18;
    for (std::uint32_t i : b_.run) {
      const double t = (c_[i].at.x - run_line.px) * run_line.dx + (c_[i].at.y - run_line.py) * run_line.dy;
      lo = std::min(lo, t), hi = std::max(hi, t);
      b_.used[i] = 1;
    }
    // Median width, by a partial sort of the run's indices.
    std::nth_element(b_.run.begin(), b_.run.begin() + static_cast<std::ptrdiff_t>(b_.run.size() / 2), b_.run.end(),
                     [&](std::uint32_t a, std::uint32_t d) { return c_[a].width < c_[d].width; });
    // The extreme inliers lie on scan lines; the painted line goes on to the next scan line at
    // most, so the ends are extended by a part of that spacing.
    lo -= p_.extend_px;
    hi += p_.extend_px;
    RobustSegment segment;
    segment.start = {run_line.px + lo * run_line.dx, run_line.py + lo * run_line.dy};
    segment.end = {run_line.px + hi * run_line.dx, run_line.py + hi * run_line.dy};
    segment.width = c_[b_.run[b_.run.size() / 2]].width;
    segment.support = static_cast<int>(b_.run.size());
    segment.confidence = (1 - std::exp(-segment.support / kConfidenceSupport)) * std::exp(-run_rms / kConfidenceRmsPx);
    return segment;
  }

  const std::vector<LineCandidate>& c_;
  const GroupingParams& p_;
  GroupingBuffers& b_;
  int width_, height_, columns_, rows_;
  double cos_angle_;
  std::size_t min_support_;
  double band_ = 0;
};

}  // namespace

void group_into_pieces(const std::vector<LineCandidate>& candidates, int width, int height,
                       const GroupingParams& params, GroupingBuffers& buffers) {
  buffers.pieces.clear();
  buffers.used.assign(candidates.size(), 0);
  if (candidates.empty()) return;
  Grouping grouping(candidates, width, height, params, buffers);
  grouping.index_by_cell();
  grouping.order_seeds();
  grouping.grow_pieces_from_seeds();
}

void merge_collinear_pieces(const GroupingParams& params, GroupingBuffers& b, std::vector<RobustSegment>& segments) {
  // Collinear pieces across gaps, longest first, until nothing changes (bounded by count).
  const auto length = [](const RobustSegment& s) { return std::hypot(s.end.x - s.start.x, s.end.y - s.start.y); };
  std::sort(b.pieces.begin(), b.pieces.end(),
            [&](const RobustSegment& a, const RobustSegment& d) { return length(a) > length(d); });
  const double cos_merge = std::cos(params.merge_angle_deg * kPi / 180);
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < b.pieces.size() && !merged; ++i) {
      RobustSegment& a = b.pieces[i];
      const double la = length(a);
      if (la <= 0) continue;
      const double ux = (a.end.x - a.start.x) / la, uy = (a.end.y - a.start.y) / la;
      for (std::size_t j = i + 1; j < b.pieces.size(); ++j) {
        const RobustSegment& o = b.pieces[j];
        const double lo = length(o);
        if (lo <= 0) continue;
        const double vx = (o.end.x - o.start.x) / lo, vy = (o.end.y - o.start.y) / lo;
        if (std::abs(ux * vx + uy * vy) < cos_merge) continue;
        const auto offset = [&](const SubpixelPoint& p) {
          return std::abs((p.x - a.start.x) * -uy + (p.y - a.start.y) * ux);
        };
        if (offset(o.start) > params.merge_distance_px || offset(o.end) > params.merge_distance_px) continue;
        const auto along = [&](const SubpixelPoint& p) { return (p.x - a.start.x) * ux + (p.y - a.start.y) * uy; };
        const double s0 = std::min(along(o.start), along(o.end)), s1 = std::max(along(o.start), along(o.end));
        const double gap = std::max(s0 - la, -s1);
        if (gap > params.merge_gap_px) continue;
        const double lo_t = std::min(0.0, s0), hi_t = std::max(la, s1);
        RobustSegment joined = a;
        joined.start = {a.start.x + lo_t * ux, a.start.y + lo_t * uy};
        joined.end = {a.start.x + hi_t * ux, a.start.y + hi_t * uy};
        joined.support = a.support + o.support;
        joined.width = a.support >= o.support ? a.width : o.width;
        joined.confidence = std::max(a.confidence, o.confidence);
        a = joined;
        b.pieces.erase(b.pieces.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
        break;
      }
    }
  }
  segments.assign(b.pieces.begin(), b.pieces.end());
  insert_by_support(segments, 1);
}

void insert_by_support(std::vector<RobustSegment>& segments, std::size_t first) {
  for (std::size_t i = std::max<std::size_t>(first, 1); i < segments.size(); ++i) {
    const RobustSegment moving = segments[i];
    std::size_t j = i;
    for (; j > 0 && segments[j - 1].support < moving.support; --j) segments[j] = segments[j - 1];
    segments[j] = moving;
  }
}

bool clip_segment(SubpixelPoint& a, SubpixelPoint& b, double right, double bottom) {
  // The segment is a + t (b - a), t in [0, 1]; each border cuts t.
  const double dx = b.x - a.x, dy = b.y - a.y;
  double t0 = 0, t1 = 1;
  const auto cut = [&](double p, double q) {  // keep where p t <= q
    if (p == 0) return q >= 0;
    if (p < 0) {
      t0 = std::max(t0, q / p);
    } else {
      t1 = std::min(t1, q / p);
    }
    return true;
  };
  if (!cut(-dx, a.x) || !cut(dx, right - a.x) || !cut(-dy, a.y) || !cut(dy, bottom - a.y) || t0 > t1) return false;
  // Clamped as well: a + t dx can land a rounding error past the border (with fused multiply-adds,
  // as on arm64, 199 + 3e-14 for a cut at x = 199).
  const SubpixelPoint from = a;
  a = {std::clamp(from.x + t0 * dx, 0.0, right), std::clamp(from.y + t0 * dy, 0.0, bottom)};
  b = {std::clamp(from.x + t1 * dx, 0.0, right), std::clamp(from.y + t1 * dy, 0.0, bottom)};
  return true;
}

void clip_to_image(std::vector<RobustSegment>& segments, int width, int height) {
  const double right = width - 1, bottom = height - 1;
  std::size_t kept = 0;  // a write index: remove_if's predicate may not change what it tests
  for (RobustSegment& s : segments) {
    if (clip_segment(s.start, s.end, right, bottom)) segments[kept++] = s;
  }
  segments.resize(kept);
}

void record_free_candidates(const std::vector<LineCandidate>& c, const std::vector<std::uint8_t>& used, std::size_t cap,
                            std::vector<RejectedCandidate>& rejected) {
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!used[i] && rejected.size() < cap) rejected.push_back({c[i].at, RejectReason::not_on_a_line});
  }
}

}  // namespace fieldline::robust
