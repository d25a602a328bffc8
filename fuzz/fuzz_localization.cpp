// Localization inputs: a short program of calls into PoseRefiner::refine, GlobalLocalizer::search
// and a PoseTracker (reset, reset_global, add_odometry, add_observations, current) on the SPL
// field. Observations (up to the caps), their sigmas, start poses, priors (covariances included),
// odometry increments and times come from the input; a per-input hostility byte sets how often a
// number is a special value (NaN, +-inf, +-1e308, 0, -0, denormals, raw bit patterns) instead of
// a plausible one, and out-of-order times are as likely as ordered ones. Once the input's bytes
// run out, the numbers continue from a PRNG seeded by the input, so a short input can still ask
// for 64 observations. The oracle: no crash, no sanitizer report (UBSan includes
// float-cast-overflow), no exception (these calls document none), and bounded time (-timeout);
// and, while every pose, prior, odometry increment and time so far was a plausible number, finite
// results (poses and covariances) whatever the observations hold: observations come from outside
// (a detector, another robot's files), and one bad point must not poison the track.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <vector>

#include "fieldline/geometry/field_model.hpp"
#include "fieldline/localization/distance_map.hpp"
#include "fieldline/localization/global_search.hpp"
#include "fieldline/localization/pose_refinement.hpp"
#include "fieldline/localization/tracker.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace fieldline;

// Bytes of the input, then a PRNG (splitmix64) seeded by the input's hash.
class Source {
 public:
  Source(const std::uint8_t* data, std::size_t size)
      : data_(data), size_(size), hash_(fuzz::hash(data, size)), state_(hash_) {
    hostility_ = byte();
  }
  std::uint64_t hash() const { return hash_; }  ///< of the whole input (fuzz::hash)
  std::uint8_t byte() {
    if (position_ < size_) return data_[position_++];
    state_ += 0x9e3779b97f4a7c15ull;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return static_cast<std::uint8_t>(z ^ (z >> 31));
  }
  bool exhausted() const { return position_ >= size_; }
  int specials = 0;  ///< special numbers handed out so far
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | byte() << 8); }
  // A plausible value in [-scale, scale] or, with probability hostility/256, a special one.
  double number(double scale) {
    if (byte() >= hostility_) return (static_cast<double>(u16()) / 32767.5 - 1.0) * scale;
    ++specials;
    switch (byte() % 12) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return std::numeric_limits<double>::infinity();
      case 2: return -std::numeric_limits<double>::infinity();
      case 3: return 1e308;
      case 4: return -1e308;
      case 5: return 0.0;
      case 6: return -0.0;
      case 7: return std::numeric_limits<double>::denorm_min();
      case 8: return 1e-300;
      case 9: return (byte() & 1 ? -1 : 1) * std::ldexp(1.0, byte() % 128 + 20);  // 2^20..2^147
      case 10: return -static_cast<double>(u16()) / 1000;                         // negative (sigmas, variances)
      default: {
        std::uint64_t bits = 0;
        for (int k = 0; k < 8; ++k) bits = bits << 8 | byte();
        double value;
        std::memcpy(&value, &bits, sizeof value);
        return value;
      }
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_, position_ = 0;
  std::uint64_t hash_, state_;
  std::uint8_t hostility_;
};

int observation_specials = 0;  // of Source::specials, those that went into observations

void make_observations(Source& in, std::vector<GroundObservation>& out) {
  const int before = in.specials;
  out.clear();
  // Mostly up to 24, one in eight up to 64. Not the 400 of the observation caps
  // (ObservationParams, GroundPointNoise): every loop over the observations runs the same code for
  // the 65th as for the 9th, and the only branch on their number above the minimums (6 for a
  // refinement, 8 for a tracker update) is the global search's even subsample above
  // max_search_observations (40), which 41..64 reach; a refinement's time grows with the count, and
  // 400 held the target to tens of inputs per second.
  const std::uint8_t size_class = in.byte();
  const int count = size_class < 224 ? size_class % 25 : in.u16() % 65;
  for (int k = 0; k < count; ++k) {
    GroundObservation ob;
    ob.point = {in.number(10), in.number(10)};
    ob.sigma = in.number(0.5);
    if (in.byte() < 224) ob.sigma = std::abs(ob.sigma);  // mostly positive; 0, NaN and inf stay
    out.push_back(ob);
  }
  observation_specials += in.specials - before;
}

bool finite(const RobotPose& pose, const PoseCovariance& covariance) {
  bool ok = std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.theta);
  for (const auto& row : covariance)
    for (double value : row) ok = ok && std::isfinite(value);
  return ok;
}

// Plausible controls (start, prior, odometry, times) gave a non-finite result.
void check_finite(Source& in, const char* call, const RobotPose& pose, const PoseCovariance& covariance) {
  if (in.specials == observation_specials && !finite(pose, covariance)) {
    std::fprintf(stderr, "localization: %s gave a non-finite pose or covariance from plausible controls\n", call);
    std::abort();
  }
}

RobotPose make_pose(Source& in) { return {in.number(6), in.number(4), in.number(4)}; }

PoseCovariance make_covariance(Source& in) {
  PoseCovariance c{};
  switch (in.byte() % 4) {
    case 0:  // diagonal (possibly zero, negative or non-finite)
      for (int k = 0; k < 3; ++k) c[k][k] = in.number(1);
      break;
    case 1:  // all zero: a degenerate prior
      break;
    case 2:  // rank one: v v^T
    {
      const double v[3] = {in.number(1), in.number(1), in.number(1)};
      for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col) c[r][col] = v[r] * v[col];
      break;
    }
    default:  // anything, not even symmetric
      for (auto& row : c)
        for (double& value : row) value = in.number(1);
  }
  return c;
}

struct Fixture {
  FieldModel field = field_preset("spl");
  FieldDistanceMap map{field};
  // 6 iterations instead of 30: the same code, a fifth of the worst-case time per call (a hostile
  // observation set rejects every step, 8 attempts per iteration). Six still take the robust scale
  // from its start (1 m) down to its floor (0.15 m, the 4th iteration) and leave room for the
  // converged exit after it, and two iterations of rejected steps already reach lambda's cap.
  RefinementParams refinement() const {
    RefinementParams p;
    p.max_iterations = 6;
    return p;
  }
  PoseRefiner refiner{map, refinement()};
  // The default search and a coarse one (the same code with fewer grid poses and candidates). The
  // default one takes 10 to 20 times as long, so only one input in 64 uses it, chosen by the
  // input's hash rather than by a byte: libFuzzer keeps inputs that reach new code, and with a byte
  // to choose it the corpus filled with default searches (a third of all search calls).
  GlobalSearchParams coarse_params() const {
    GlobalSearchParams p;
    // 20 positions (half the field) times 6 headings, against the default's 13 x 19 times 36.
    p.position_step = 1.5;
    p.heading_step_deg = 60;
    // Wider than one grid step, so that neighbouring grid poses are the same candidate and the
    // coarse search also reaches the branch where a better one replaces it.
    p.distinct_distance = 2;
    p.distinct_angle_deg = 70;
    p.refined_candidates = 2;
    p.max_hypotheses = 4;
    return p;
  }
  GlobalLocalizer coarse{refiner, coarse_params()};
  GlobalLocalizer standard{refiner};
  TrackerParams tracker_params() const {
    TrackerParams p;
    p.global = coarse_params();
    // A coarser score map than the standalone searches' 0.1 m: each input copies this tracker, and
    // copying the 0.1 m map cost more than the rest of a short input.
    p.global.coarse_resolution = 0.5;
    // Two tracked (a mirror pair; each is refined every frame), up to four more from a search
    // before the pruning: merging, pruning and the tie rule all need no more.
    p.max_hypotheses = 2;
    p.odometry_buffer = 8;  // small, so that a full buffer (the oldest applied) is reached
    p.lost_frames = 2;
    p.research_frames = 2;
    return p;
  }
  // Each input starts from a copy of this fresh tracker: building one (its global search's grid and
  // score map) per input took longer than most inputs' calls.
  PoseTracker fresh_tracker{refiner, tracker_params()};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fixture;
  static std::vector<GroundObservation> observations;
  static std::vector<PoseHypothesis> hypotheses;
  Source in(data, size);
  const bool default_search = in.hash() % 64 == 0;
  observation_specials = 0;
  try {
    PoseTracker tracker = fixture.fresh_tracker;
    double time = 0;
    // At most 12 calls, and no more once the input is used up (the PRNG tail only fills numbers).
    for (int call = 0; call < 12 && !in.exhausted(); ++call) {
      const int op = in.byte() % 8;
      // Times: mostly forward by up to ~0.65 s, sometimes backwards, repeated or special.
      const std::uint8_t t = in.byte();
      if (t < 160) {
        time += t / 256.0;
      } else if (t < 200) {
        time -= (t - 160) / 16.0;
      } else if (t < 230) {
        time = in.number(100);
      }
      switch (op) {
        case 0: {
          make_observations(in, observations);
          const RobotPose start = make_pose(in);
          if (in.byte() & 1) {
            const PosePrior prior{make_pose(in), make_covariance(in)};
            const PoseEstimate e = fixture.refiner.refine(observations, start, &prior);
            check_finite(in, "refine (prior)", e.pose, e.covariance);
          } else {
            const PoseEstimate e = fixture.refiner.refine(observations, start);
            check_finite(in, "refine", e.pose, e.covariance);
          }
          (void)fixture.refiner.quality(observations, start);
          break;
        }
        case 1:
          make_observations(in, observations);
          (default_search ? fixture.standard : fixture.coarse).search(observations, hypotheses);
          for (const PoseHypothesis& h : hypotheses) check_finite(in, "search", h.estimate.pose, h.estimate.covariance);
          break;
        case 2:
        case 3: tracker.add_odometry(time, {in.number(1), in.number(1), in.number(1)}); break;
        case 4:
        case 5:
          make_observations(in, observations);
          {
            const TrackerUpdate update = tracker.add_observations(time, observations);
            check_finite(in, "add_observations", update.pose, update.covariance);
            for (const TrackedHypothesis& h : tracker.hypotheses())
              check_finite(in, "tracker bank", h.pose, h.covariance);
          }
          break;
        case 6:
          if (in.byte() & 1) {
            const RobotPose pose = make_pose(in);
            tracker.reset(pose, make_covariance(in), time);
          } else {
            tracker.reset_global(time);
          }
          break;
        default: {
          const TrackedHypothesis h = tracker.current();
          check_finite(in, "current", h.pose, h.covariance);
        }
      }
    }
  } catch (const std::exception& error) {
    fieldline::fuzz::unexpected("localization", error);
  }
  return 0;
}
