#include "papertrack/sim/recent_world.hpp"

#include <cstddef>

namespace papertrack::sim {

namespace {
bool comparable(const WorldState& a, const WorldState& b) {
  if (a.sheet.cols != b.sheet.cols || a.sheet.rows != b.sheet.rows ||
      a.sheet.nodes_m.size() != b.sheet.nodes_m.size() || a.hands.size() != b.hands.size())
    return false;
  for (std::size_t h = 0; h < a.hands.size(); ++h)
    if (a.hands[h].parts.size() != b.hands[h].parts.size()) return false;
  return b.time_s > a.time_s;
}
}  // namespace

void RecentWorld::push(const WorldState& state) {
  if (newest_ && state.time_s > newest_->time_s) before_ = std::move(newest_);
  newest_ = state;
}

bool RecentWorld::has_motion() const {
  return before_ && newest_ && comparable(*before_, *newest_);
}

std::optional<WorldState> RecentWorld::at(double t_s) const {
  if (!newest_) return std::nullopt;
  WorldState w = *newest_;
  if (!has_motion()) return w;
  // p(t) = newest + (t - t_newest) * (newest - before) / (t_newest - t_before)
  const double s = (t_s - newest_->time_s) / (newest_->time_s - before_->time_s);
  for (std::size_t i = 0; i < w.sheet.nodes_m.size(); ++i)
    w.sheet.nodes_m[i] += s * (newest_->sheet.nodes_m[i] - before_->sheet.nodes_m[i]);
  for (std::size_t h = 0; h < w.hands.size(); ++h)
    for (std::size_t k = 0; k < w.hands[h].parts.size(); ++k) {
      const Capsule& a = before_->hands[h].parts[k];
      const Capsule& b = newest_->hands[h].parts[k];
      w.hands[h].parts[k].a_m += s * (b.a_m - a.a_m);
      w.hands[h].parts[k].b_m += s * (b.b_m - a.b_m);
    }
  w.time_s = t_s;
  return w;
}

}  // namespace papertrack::sim
