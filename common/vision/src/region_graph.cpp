#include "papertrack/vision/region_graph.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>

namespace papertrack::vision {
namespace {

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t k) {
  while (parent[k] != k) {
    parent[k] = parent[parent[k]];  // path halving
    k = parent[k];
  }
  return k;
}

// Joins two sets; the smaller run index becomes the root, so a root is always its set's first run.
void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a < b)
    parent[b] = a;
  else if (b < a)
    parent[a] = b;
}

}  // namespace

void RegionGraph::build(const BitImage& image) {
  if (image.width() > 65535 || image.height() > 65535)
    throw std::invalid_argument("RegionGraph: image larger than 65535 pixels");
  extract_runs(image);
  join_rows();
  collect_regions(image.width(), image.height());
}

void RegionGraph::extract_runs(const BitImage& image) {
  const int w = image.width(), h = image.height(), n = image.words_per_row();
  runs_.clear();
  run_row_.clear();
  row_begin_.resize(h + 1);
  first_light_.resize(h);
  for (int y = 0; y < h; ++y) {
    row_begin_[y] = static_cast<std::uint32_t>(runs_.size());
    const std::uint64_t* row = image.row(y);
    const bool first = row[0] & 1u;
    first_light_[y] = first;
    // A run ends where bit x differs from bit x+1; walk those transitions word by word.
    int start = 0;
    std::uint64_t carry_in = first ? 1u : 0u;  // value of the pixel before bit 0 of this word
    for (int i = 0; i < n; ++i) {
      std::uint64_t word = row[i];
      if (i == n - 1) {
        // Extend the last pixel into the padding so that no transition appears there.
        const int last = (w - 1) & 63;
        const std::uint64_t mask = image.last_word_mask();
        word = (word & mask) | (((word >> last) & 1u) ? ~mask : 0);
      }
      std::uint64_t changes = word ^ ((word << 1) | carry_in);
      carry_in = word >> 63;
      while (changes) {
        const int x = 64 * i + std::countr_zero(changes);
        changes &= changes - 1;
        if (x == 0) continue;
        runs_.push_back({static_cast<std::uint16_t>(start), static_cast<std::uint16_t>(x)});
        run_row_.push_back(static_cast<std::uint16_t>(y));
        start = x;
      }
    }
    runs_.push_back({static_cast<std::uint16_t>(start), static_cast<std::uint16_t>(w)});
    run_row_.push_back(static_cast<std::uint16_t>(y));
  }
  row_begin_[h] = static_cast<std::uint32_t>(runs_.size());
}

void RegionGraph::join_rows() {
  const std::uint32_t total = static_cast<std::uint32_t>(runs_.size());
  parent_run_.resize(total);
  for (std::uint32_t k = 0; k < total; ++k) parent_run_[k] = k;
  const int h = static_cast<int>(first_light_.size());
  for (int y = 1; y < h; ++y) {
    std::uint32_t a = row_begin_[y - 1], a_end = row_begin_[y];
    std::uint32_t b = row_begin_[y], b_end = row_begin_[y + 1];
    // Colours alternate along a row, so run k's colour is the row's first colour flipped k times.
    const bool same_start = first_light_[y - 1] == first_light_[y];
    while (a < a_end && b < b_end) {
      const bool a_odd = (a - row_begin_[y - 1]) & 1u, b_odd = (b - row_begin_[y]) & 1u;
      if ((a_odd == b_odd) == same_start) unite(parent_run_, a, b);  // overlap, same colour
      if (runs_[a].x1 < runs_[b].x1)
        ++a;
      else if (runs_[b].x1 < runs_[a].x1)
        ++b;
      else
        ++a, ++b;
    }
  }
  // Flatten: every run points straight at its root. Parents precede children, so one forward
  // pass suffices.
  for (std::uint32_t k = 0; k < total; ++k) parent_run_[k] = parent_run_[parent_run_[k]];
}

void RegionGraph::collect_regions(int width, int height) {
  const std::uint32_t total = static_cast<std::uint32_t>(runs_.size());
  regions_.clear();
  next_run_.resize(total);
  last_run_.clear();
  std::uint32_t row_first = 0;
  for (std::uint32_t k = 0; k < total; ++k) {
    const int y = run_row_[k];
    if (k == row_begin_[y]) row_first = k;
    std::uint32_t id;
    if (parent_run_[k] == k) {
      // First run of a new region; its parent is the region to the left, or above at x = 0.
      id = static_cast<std::uint32_t>(regions_.size());
      Region r;
      r.light = first_light_[y] ^ ((k - row_first) & 1u);
      r.first_run = k;
      r.min_x = runs_[k].x0;
      r.max_x = static_cast<std::uint16_t>(runs_[k].x1 - 1);
      r.min_y = r.max_y = static_cast<std::uint16_t>(y);
      if (k > row_first)
        r.parent = static_cast<std::int32_t>(parent_run_[k - 1]);
      else if (y > 0)
        r.parent = static_cast<std::int32_t>(parent_run_[row_begin_[y - 1]]);
      regions_.push_back(r);
      last_run_.push_back(k);
    } else {
      // parent_run_[root] already holds the root's region id: roots precede their members.
      id = parent_run_[parent_run_[k]];
      next_run_[last_run_[id]] = k;
      last_run_[id] = k;
    }
    next_run_[k] = kEndOfRuns;
    Region& r = regions_[id];
    const Run run = runs_[k];
    const std::uint32_t len = run.x1 - run.x0;
    r.area_px += len;
    r.sum_x += 0.5 * len * (run.x0 + run.x1 - 1);
    r.sum_y += static_cast<double>(len) * y;
    r.min_x = std::min(r.min_x, run.x0);
    r.max_x = std::max(r.max_x, static_cast<std::uint16_t>(run.x1 - 1));
    r.max_y = static_cast<std::uint16_t>(y);
    if (run.x0 == 0 || run.x1 == width || y == 0 || y == height - 1) r.touches_border = true;
    // From here on the run's slot names its region: the parent lookups above read earlier runs.
    parent_run_[k] = id;
  }
  // Children lists (newest first; order is irrelevant to the tree).
  for (std::int32_t id = 0; id < static_cast<std::int32_t>(regions_.size()); ++id) {
    Region& r = regions_[id];
    if (r.parent == kNoRegion) continue;
    Region& p = regions_[r.parent];
    r.next_sibling = p.first_child;
    p.first_child = id;
    if (p.child_count < 0xffff) ++p.child_count;
  }
}

std::size_t RegionGraph::capacity_bytes() const {
  return runs_.capacity() * sizeof(Run) + run_row_.capacity() * sizeof(std::uint16_t) +
         row_begin_.capacity() * sizeof(std::uint32_t) + first_light_.capacity() +
         parent_run_.capacity() * sizeof(std::uint32_t) +
         next_run_.capacity() * sizeof(std::uint32_t) +
         last_run_.capacity() * sizeof(std::uint32_t) + regions_.capacity() * sizeof(Region);
}

}  // namespace papertrack::vision
