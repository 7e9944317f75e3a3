#include "papertrack/dds/convert_world_state.hpp"

#include <algorithm>
#include <stdexcept>

#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/convert_values.hpp"

namespace papertrack::dds {

Owned<WorldStateMsg> to_world_state(const sim::WorldState& w, std::uint64_t step,
                                    std::span<const robot::HandState> robot_hands) {
  Owned<WorldStateMsg> m;
  m->time_ns = to_ns(w.time_s);
  m->step = step;
  const auto& sh = w.sheet;
  m->sheet_width_mm = sh.width_mm;
  m->sheet_height_mm = sh.height_mm;
  if (sh.cols < 0 || sh.rows < 0 || sh.cols > 0xffff || sh.rows > 0xffff ||
      sh.nodes_m.size() != static_cast<std::size_t>(sh.cols) * sh.rows)
    throw std::invalid_argument("to_world_state: malformed sheet mesh");
  m->sheet_cols = static_cast<std::uint16_t>(sh.cols);
  m->sheet_rows = static_cast<std::uint16_t>(sh.rows);
  if (sh.nodes_m.size() > kMaxNodes) throw std::length_error("to_world_state: too many nodes");
  auto paper = resize(m->sheet_paper_mm, 2 * sh.nodes_m.size(), kMaxNodePaperCoords);
  auto world = resize(m->sheet_world_m, 3 * sh.nodes_m.size(), kMaxNodeCoords);
  for (int j = 0; j < sh.rows; ++j)
    for (int i = 0; i < sh.cols; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * sh.cols + i;
      paper[2 * k] = static_cast<float>(sh.cols > 1 ? i * sh.width_mm / (sh.cols - 1) : 0.0);
      paper[2 * k + 1] = static_cast<float>(sh.rows > 1 ? j * sh.height_mm / (sh.rows - 1) : 0.0);
      for (int c = 0; c < 3; ++c)
        world[3 * k + c] = sh.node(i, j)[c];
    }
  std::size_t capsules = 0;
  for (const auto& h : w.hands)
    capsules += h.parts.size();
  auto cs = resize(m->occluders, capsules, kMaxCapsules);
  std::size_t k = 0;
  for (std::size_t h = 0; h < w.hands.size(); ++h)
    for (const auto& c : w.hands[h].parts) {
      cs[k].occluder = static_cast<std::uint16_t>(h);
      cs[k].a_m = to_msg(c.a_m);
      cs[k].b_m = to_msg(c.b_m);
      cs[k].radius_m = c.radius_m;
      cs[k].grey = static_cast<float>(w.hands[h].grey);
      ++k;
    }
  m->table_grey = w.table_grey;
  auto hs = resize(m->robot_hands, robot_hands.size(), kMaxHands);
  for (std::size_t i = 0; i < hs.size(); ++i)
    fill_hand_state(hs[i], robot_hands[i]);
  return m;
}

sim::WorldState to_sim_world(const WorldStateMsg& m) {
  sim::WorldState w;
  w.time_s = to_seconds(m.time_ns);
  w.sheet.width_mm = m.sheet_width_mm;
  w.sheet.height_mm = m.sheet_height_mm;
  const auto world = elements(m.sheet_world_m);
  if (world.size() == 3 * static_cast<std::size_t>(m.sheet_cols) * m.sheet_rows) {
    w.sheet.cols = m.sheet_cols;
    w.sheet.rows = m.sheet_rows;
    for (std::size_t k = 0; k < world.size(); k += 3)
      w.sheet.nodes_m.emplace_back(world[k], world[k + 1], world[k + 2]);
  }
  for (const auto& c : elements(m.occluders)) {
    if (c.occluder >= kMaxCapsules) continue;  // a malformed index: no hand
    if (c.occluder >= w.hands.size()) w.hands.resize(c.occluder + 1u);
    auto& h = w.hands[c.occluder];
    h.grey = c.grey;
    h.parts.push_back({from_msg(c.a_m), from_msg(c.b_m), c.radius_m});
  }
  w.table_grey = m.table_grey;
  return w;
}

}  // namespace papertrack::dds
