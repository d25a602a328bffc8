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

constexpr int kCell = 16;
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
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  Line line{mx, my, std::cos(angle), std::sin(angle)};
  double sum = 0;
  for (std::uint32_t i : members) {
    const double d = (c[i].at.x - mx) * -line.dy + (c[i].at.y - my) * line.dx;
    sum += d * d;
  }
  rms = std::sqrt(sum / n);
  return line;
}

}  // namespace

void group_candidates(const std::vector<LineCandidate>& c, int width, int height, const GroupingParams& params,
                      std::size_t rejected_cap, GroupingBuffers& b, std::vector<RobustSegment>& segments,
                      std::vector<RejectedCandidate>& rejected) {
  segments.clear();
  const std::size_t n = c.size();
  if (n == 0) return;
  // The grid: candidates by cell (counting sort).
  const int columns = (width + kCell - 1) / kCell, rows = (height + kCell - 1) / kCell;
  const std::size_t cells = static_cast<std::size_t>(columns) * rows;
  const auto cell_of = [&](double x, double y) {
    const int cx = std::clamp(static_cast<int>(x) / kCell, 0, columns - 1);
    const int cy = std::clamp(static_cast<int>(y) / kCell, 0, rows - 1);
    return static_cast<std::size_t>(cy) * columns + cx;
  };
  b.cell_start.assign(cells + 1, 0);
  for (const LineCandidate& k : c) ++b.cell_start[cell_of(k.at.x, k.at.y) + 1];
  for (std::size_t i = 0; i < cells; ++i) b.cell_start[i + 1] += b.cell_start[i];
  b.cell_items.resize(n);
  b.run.assign(b.cell_start.begin(), b.cell_start.end() - 1);  // fill positions
  for (std::uint32_t i = 0; i < n; ++i) b.cell_items[b.run[cell_of(c[i].at.x, c[i].at.y)]++] = i;
  b.used.assign(n, 0);
  // Seeds: strongest first, ties by position (deterministic).
  b.order.resize(n);
  std::iota(b.order.begin(), b.order.end(), 0u);
  std::sort(b.order.begin(), b.order.end(), [&](std::uint32_t a, std::uint32_t d) {
    if (c[a].contrast != c[d].contrast) return c[a].contrast > c[d].contrast;
    return a < d;
  });
  const double cos_angle = std::cos(params.angle_deg * kPi / 180);
  const auto tolerance = [&](const LineCandidate& k) { return params.distance_px + params.width_factor * k.width; };

  // The band around a line that holds every possible inlier: the largest tolerance of any candidate.
  double band = params.distance_px;
  for (const LineCandidate& k : c) band = std::max(band, tolerance(k));

  // All free candidates near `line` that agree with its direction, in `b.inliers`, in index order.
  const auto gather = [&](const Line& line) {
    b.inliers.clear();
    const auto visit = [&](int cx, int cy) {
      const std::size_t cell = static_cast<std::size_t>(cy) * columns + cx;
      for (std::uint32_t k = b.cell_start[cell]; k < b.cell_start[cell + 1]; ++k) {
        const std::uint32_t i = b.cell_items[k];
        if (b.used[i]) continue;
        const double distance = std::abs((c[i].at.x - line.px) * -line.dy + (c[i].at.y - line.py) * line.dx);
        if (distance > tolerance(c[i])) continue;
        if (std::abs(c[i].dx * line.dx + c[i].dy * line.dy) < cos_angle) continue;
        b.inliers.push_back(i);
      }
    };
    // Along the line's main axis, cell by cell: in each column (or row) of cells, the cells that
    // the band crosses there. Each cell is visited at most once.
    const bool along_x = std::abs(line.dx) >= std::abs(line.dy);
    const double slope = along_x ? line.dy / line.dx : line.dx / line.dy;
    const double p_main = along_x ? line.px : line.py, p_cross = along_x ? line.py : line.px;
    const int main_cells = along_x ? columns : rows, cross_cells = along_x ? rows : columns;
    const double cross_limit = along_x ? height - 1 : width - 1;
    const double half = band / (along_x ? std::abs(line.dx) : std::abs(line.dy));  // band measured across the axis
    for (int m = 0; m < main_cells; ++m) {
      const double a = m * kCell, e = a + kCell - 1;
      const double ya = p_cross + (a - p_main) * slope, ye = p_cross + (e - p_main) * slope;
      const double lo = std::min(ya, ye) - half, hi = std::max(ya, ye) + half;
      if (hi < 0 || lo > cross_limit) continue;
      const int first = std::clamp(static_cast<int>(std::floor(lo / kCell)), 0, cross_cells - 1);
      const int last = std::clamp(static_cast<int>(std::floor(hi / kCell)), 0, cross_cells - 1);
      for (int k = first; k <= last; ++k) along_x ? visit(m, k) : visit(k, m);
    }
    std::sort(b.inliers.begin(), b.inliers.end());
  };

  b.pieces.clear();
  int hypotheses = 0;
  const std::size_t min_support = static_cast<std::size_t>(params.min_support);
  for (std::uint32_t seed : b.order) {
    if (b.used[seed]) continue;
    if (hypotheses++ >= params.max_hypotheses || static_cast<int>(b.pieces.size()) >= params.max_segments) break;
    Line line{c[seed].at.x, c[seed].at.y, c[seed].dx, c[seed].dy};
    // Most seeds that fail are isolated: count agreeing free neighbours in the seed's 5x5 cells
    // first, and walk the whole line only if there could be enough.
    {
      const int cx = std::clamp(static_cast<int>(c[seed].at.x) / kCell, 0, columns - 1);
      const int cy = std::clamp(static_cast<int>(c[seed].at.y) / kCell, 0, rows - 1);
      std::size_t near = 0;
      for (int oy = std::max(0, cy - 2); oy <= std::min(rows - 1, cy + 2) && near + 1 < min_support; ++oy) {
        for (int ox = std::max(0, cx - 2); ox <= std::min(columns - 1, cx + 2); ++ox) {
          const std::size_t cell = static_cast<std::size_t>(oy) * columns + ox;
          for (std::uint32_t k = b.cell_start[cell]; k < b.cell_start[cell + 1]; ++k) {
            const std::uint32_t i = b.cell_items[k];
            if (i == seed || b.used[i]) continue;
            const double distance = std::abs((c[i].at.x - line.px) * -line.dy + (c[i].at.y - line.py) * line.dx);
            if (distance <= tolerance(c[i]) && std::abs(c[i].dx * line.dx + c[i].dy * line.dy) >= cos_angle) ++near;
          }
        }
      }
      if (near + 1 < std::min<std::size_t>(min_support, 3)) continue;
    }
    gather(line);
    if (b.inliers.size() < min_support) continue;
    double rms = 0;
    for (int refit = 0; refit < 2; ++refit) {
      line = fit(c, b.inliers, rms);
      gather(line);
      if (b.inliers.size() < min_support) break;
    }
    if (b.inliers.size() < min_support) continue;
    // Split along the line at gaps; each long-enough run with enough support is a segment.
    b.projections.resize(b.inliers.size());
    std::sort(b.inliers.begin(), b.inliers.end(), [&](std::uint32_t a, std::uint32_t d) {
      const double ta = (c[a].at.x - line.px) * line.dx + (c[a].at.y - line.py) * line.dy;
      const double td = (c[d].at.x - line.px) * line.dx + (c[d].at.y - line.py) * line.dy;
      return ta != td ? ta < td : a < d;
    });
    for (std::size_t k = 0; k < b.inliers.size(); ++k) {
      const LineCandidate& m = c[b.inliers[k]];
      b.projections[k] = (m.at.x - line.px) * line.dx + (m.at.y - line.py) * line.dy;
    }
    std::size_t start = 0;
    for (std::size_t k = 1; k <= b.inliers.size(); ++k) {
      if (k < b.inliers.size() && b.projections[k] - b.projections[k - 1] <= params.max_gap_px) continue;
      if (k - start >= min_support && b.projections[k - 1] - b.projections[start] >= params.min_length_px) {
        b.run.assign(b.inliers.begin() + static_cast<std::ptrdiff_t>(start),
                     b.inliers.begin() + static_cast<std::ptrdiff_t>(k));
        double run_rms = 0;
        const Line run_line = fit(c, b.run, run_rms);
        double lo = 1e18, hi = -1e18;
        for (std::uint32_t i : b.run) {
          const double t = (c[i].at.x - run_line.px) * run_line.dx + (c[i].at.y - run_line.py) * run_line.dy;
          lo = std::min(lo, t), hi = std::max(hi, t);
          b.used[i] = 1;
        }
        // Median width, by a partial sort of the run's indices.
        std::nth_element(b.run.begin(), b.run.begin() + static_cast<std::ptrdiff_t>(b.run.size() / 2), b.run.end(),
                         [&](std::uint32_t a, std::uint32_t d) { return c[a].width < c[d].width; });
        // The extreme inliers lie on scan lines; the painted line goes on to the next scan line at
        // most, so the ends are extended by a part of that spacing.
        lo -= params.extend_px;
        hi += params.extend_px;
        RobustSegment segment;
        segment.start = {run_line.px + lo * run_line.dx, run_line.py + lo * run_line.dy};
        segment.end = {run_line.px + hi * run_line.dx, run_line.py + hi * run_line.dy};
        segment.width = c[b.run[b.run.size() / 2]].width;
        segment.support = static_cast<int>(b.run.size());
        segment.confidence = (1 - std::exp(-segment.support / 8.0)) * std::exp(-run_rms / 1.5);
        b.pieces.push_back(segment);
      }
      start = k;
    }
  }

  // Merge collinear pieces across gaps, longest first, until nothing changes (bounded by count).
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
  // By support, highest first, ties keeping their order: an insertion sort (at most max_segments
  // entries; std::stable_sort would allocate).
  segments.assign(b.pieces.begin(), b.pieces.end());
  for (std::size_t i = 1; i < segments.size(); ++i) {
    const RobustSegment moving = segments[i];
    std::size_t j = i;
    for (; j > 0 && segments[j - 1].support < moving.support; --j) segments[j] = segments[j - 1];
    segments[j] = moving;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!b.used[i] && rejected.size() < rejected_cap) rejected.push_back({c[i].at, RejectReason::not_on_a_line});
  }
}

}  // namespace fieldline::robust
