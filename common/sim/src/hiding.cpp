#include "papertrack/sim/hiding.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "world_random.hpp"

namespace papertrack::sim {
namespace {

using Bits = std::vector<std::uint64_t>;  // one bit per marker

void set_bit(Bits& b, std::size_t k) {
  b[k / 64] |= std::uint64_t{1} << (k % 64);
}
bool get_bit(const Bits& b, std::size_t k) {
  return (b[k / 64] >> (k % 64)) & 1u;
}
int popcount(const Bits& b) {
  int n = 0;
  for (std::uint64_t w : b)
    n += std::popcount(w);
  return n;
}

struct Box {
  Eigen::Vector3d lo, hi;
  bool meets(const Box& o) const {
    return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all();
  }
};

Box box_of(const HandShape& hand) {
  Box b{Eigen::Vector3d::Constant(1e300), Eigen::Vector3d::Constant(-1e300)};
  for (const Capsule& c : hand.parts) {
    b.lo = b.lo.cwiseMin(c.a_m.cwiseMin(c.b_m) - Eigen::Vector3d::Constant(c.radius_m));
    b.hi = b.hi.cwiseMax(c.a_m.cwiseMax(c.b_m) + Eigen::Vector3d::Constant(c.radius_m));
  }
  return b;
}

// What the world looks like at one sample time without the new hands.
struct Sample {
  double t_s = 0.0;
  WorldState state;
  FrameTruth truth;
  std::vector<Bits> full;  // per camera: markers it sees fully
  Bits seen;               // markers some camera sees fully
  int target = 0;
};

// One candidate hand at every sample time.
struct Candidate {
  HandOnSheet spec;
  bool valid = true;
  std::vector<HandShape> shapes;         // per sample
  std::vector<Box> boxes;                // per sample
  std::vector<std::vector<Bits>> spoil;  // per sample, per camera: fully seen markers it breaks
};

}  // namespace

HidingPlan plan_hands_to_hide(const Scenario& scenario, const markers::SheetLayout& layout,
                              const std::vector<geometry::PinholeCamera>& cameras, double fraction,
                              std::uint32_t seed, const HidingOptions& options) {
  if (!(fraction >= 0.0 && fraction <= 1.0)) {
    throw std::invalid_argument("plan_hands_to_hide: fraction must be in [0, 1]");
  }
  if (options.max_hands < 0 || options.candidates < 1 || options.beam_width < 1) {
    throw std::invalid_argument("plan_hands_to_hide: max_hands >= 0, candidates and beam >= 1");
  }
  std::vector<double> times = options.times_s;
  if (times.empty()) {
    const double d = scenario.duration_s();
    if (d > 0) {
      for (int k = 0; k < 5; ++k)
        times.push_back(d * k / 4.0);
    } else {
      times.push_back(0.0);
    }
  }
  const std::size_t n_markers = layout.markers().size();
  const std::size_t words = (n_markers + 63) / 64;
  const std::size_t n_cams = cameras.size();

  std::vector<Sample> samples(times.size());
  for (std::size_t t = 0; t < times.size(); ++t) {
    Sample& s = samples[t];
    s.t_s = times[t];
    s.state = scenario.at(times[t]);
    s.truth = compute_ground_truth(s.state, layout, cameras, options.truth);
    s.full.assign(n_cams, Bits(words, 0));
    s.seen.assign(words, 0);
    for (std::size_t c = 0; c < n_cams; ++c) {
      for (std::size_t m = 0; m < n_markers; ++m) {
        if (s.truth.cameras[c].markers[m].fully_visible) {
          set_bit(s.full[c], m);
          set_bit(s.seen, m);
        }
      }
    }
    s.target = static_cast<int>(std::lround(fraction * popcount(s.seen)));
  }

  auto hidden_counts = [&](const std::vector<int>& combo, const std::vector<Candidate>& cands) {
    std::vector<int> hidden(samples.size(), 0);
    for (std::size_t t = 0; t < samples.size(); ++t) {
      Bits seen(words, 0);
      for (std::size_t c = 0; c < n_cams; ++c) {
        for (std::size_t w = 0; w < words; ++w) {
          std::uint64_t broken = 0;
          for (int k : combo)
            broken |= cands[static_cast<std::size_t>(k)].spoil[t][c][w];
          seen[w] |= samples[t].full[c][w] & ~broken;
        }
      }
      for (std::size_t w = 0; w < words; ++w)
        seen[w] = samples[t].seen[w] & ~seen[w];
      hidden[t] = popcount(seen);
    }
    return hidden;
  };
  auto score_of = [&](const std::vector<int>& hidden) {
    int score = 0;
    for (std::size_t t = 0; t < samples.size(); ++t)
      score += std::abs(hidden[t] - samples[t].target);
    return score;
  };

  HidingPlan plan;
  plan.markers = static_cast<int>(n_markers);
  plan.times_s = times;
  for (const Sample& s : samples) {
    plan.seen_without.push_back(popcount(s.seen));
    plan.target_hidden.push_back(s.target);
  }
  std::vector<int> best_combo;
  std::vector<Candidate> cands;
  const bool any_target =
      std::any_of(samples.begin(), samples.end(), [](const Sample& s) { return s.target > 0; });
  if (any_target && options.max_hands > 0) {
    // Random hands over the sheet, arms leaving over the nearest edge (give or take 50 degrees).
    detail::WorldRandom rng(seed, "hiding");
    const double w = layout.spec().width_mm, h = layout.spec().height_mm;
    cands.resize(static_cast<std::size_t>(options.candidates));
    for (Candidate& cand : cands) {
      HandOnSheet& spec = cand.spec;
      spec.x_mm = rng.uniform(25.0, w - 25.0);
      spec.y_mm = rng.uniform(25.0, h - 25.0);
      const double to_edge[4] = {spec.y_mm, w - spec.x_mm, h - spec.y_mm, spec.x_mm};
      const double outward[4] = {-std::numbers::pi / 2, 0.0, std::numbers::pi / 2,
                                 std::numbers::pi};
      const int nearest = static_cast<int>(std::min_element(to_edge, to_edge + 4) - to_edge);
      spec.arm_angle_rad = outward[nearest] + rng.uniform(-50.0, 50.0) * std::numbers::pi / 180.0;
      spec.left_hand = rng.coin();
      spec.scale = rng.uniform(0.9, 1.15);
      spec.grey = rng.uniform(120.0, 175.0);
      for (std::size_t t = 0; t < samples.size() && cand.valid; ++t) {
        const Sample& s = samples[t];
        RestingHand rest = rest_hand_on_sheet(spec, s.state.sheet);
        // A hand the sheet pushed far off its paper point (under a curl, say) is not resting on it.
        if (!rest.clear || rest.lift_m > 0.02) cand.valid = false;
        HandShape shape = std::move(rest.shape);
        for (const HandShape& other : s.state.hands) {
          if (hands_overlap(shape, other)) cand.valid = false;
        }
        std::vector<Bits> spoil(n_cams, Bits(words, 0));
        for (std::size_t c = 0; c < n_cams && cand.valid; ++c) {
          const Eigen::Vector3d eye = cameras[c].position_world();
          for (std::size_t m = 0; m < n_markers; ++m) {
            if (!get_bit(s.full[c], m)) continue;
            const MarkerTruth& mt = s.truth.markers[m];
            for (std::size_t k = mt.first_point; k < mt.first_point + mt.point_count; ++k) {
              const Eigen::Vector3d& p = s.truth.points[k].world_m;
              if (std::any_of(shape.parts.begin(), shape.parts.end(), [&](const Capsule& cap) {
                    return segment_hits_capsule(eye, p, cap);
                  })) {
                set_bit(spoil[c], m);
                break;
              }
            }
          }
        }
        cand.boxes.push_back(box_of(shape));
        cand.shapes.push_back(std::move(shape));
        cand.spoil.push_back(std::move(spoil));
      }
    }
    auto overlap = [&](int a, int b) {
      const Candidate& ca = cands[static_cast<std::size_t>(a)];
      const Candidate& cb = cands[static_cast<std::size_t>(b)];
      for (std::size_t t = 0; t < samples.size(); ++t) {
        if (ca.boxes[t].meets(cb.boxes[t]) && hands_overlap(ca.shapes[t], cb.shapes[t]))
          return true;
      }
      return false;
    };

    // Beam search over combinations of 1..max_hands candidates; index lists kept sorted so that
    // each combination is met once.
    struct Scored {
      std::vector<int> combo;
      int score = 0;
    };
    auto better = [](const Scored& a, const Scored& b) {
      if (a.score != b.score) return a.score < b.score;
      if (a.combo.size() != b.combo.size()) return a.combo.size() < b.combo.size();
      return a.combo < b.combo;
    };
    Scored best{{}, score_of(hidden_counts({}, cands))};
    std::vector<Scored> beam = {Scored{{}, best.score}};
    for (int level = 1; level <= options.max_hands; ++level) {
      std::vector<Scored> next;
      for (const Scored& base : beam) {
        const int start = base.combo.empty() ? 0 : base.combo.back() + 1;
        for (int k = start; k < options.candidates; ++k) {
          if (!cands[static_cast<std::size_t>(k)].valid) continue;
          if (std::any_of(base.combo.begin(), base.combo.end(),
                          [&](int other) { return overlap(other, k); })) {
            continue;
          }
          Scored s{base.combo, 0};
          s.combo.push_back(k);
          s.score = score_of(hidden_counts(s.combo, cands));
          next.push_back(std::move(s));
        }
      }
      if (next.empty()) break;
      std::sort(next.begin(), next.end(), better);
      if (next.size() > static_cast<std::size_t>(options.beam_width)) {
        next.resize(static_cast<std::size_t>(options.beam_width));
      }
      if (better(next.front(), best)) best = next.front();
      if (best.score == 0) break;
      beam = std::move(next);
    }
    best_combo = best.combo;
    for (int k : best_combo)
      plan.hands.push_back(cands[static_cast<std::size_t>(k)].spec);
  }
  plan.hidden =
      cands.empty() ? std::vector<int>(samples.size(), 0) : hidden_counts(best_combo, cands);
  double sum = 0;
  for (std::size_t t = 0; t < samples.size(); ++t) {
    if (plan.seen_without[t] > 0) sum += static_cast<double>(plan.hidden[t]) / plan.seen_without[t];
  }
  plan.hidden_fraction = sum / static_cast<double>(samples.size());
  return plan;
}

namespace {
// One world state as a static scenario.
class FrozenState final : public Scenario {
 public:
  explicit FrozenState(const WorldState& state) : state_(state) {}
  std::string name() const override { return "state"; }
  double duration_s() const override { return 0.0; }
  WorldState at(double) const override { return state_; }

 private:
  const WorldState& state_;
};
}  // namespace

HidingPlan plan_hands_to_hide(const WorldState& state, const markers::SheetLayout& layout,
                              const std::vector<geometry::PinholeCamera>& cameras, double fraction,
                              std::uint32_t seed, const HidingOptions& options) {
  HidingOptions once = options;
  once.times_s = {state.time_s};
  return plan_hands_to_hide(FrozenState(state), layout, cameras, fraction, seed, once);
}

}  // namespace papertrack::sim
