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

}  // namespace

void RegionGraph::build(const BitImage& image) {
  if (image.width() > 65535 || image.height() > 65535)
    throw std::invalid_argument("RegionGraph: image larger than 65535 pixels");
  width_ = image.width();
  height_ = image.height();
  extract_runs(image);
  join_rows();
  collect_regions();
}

void RegionGraph::extract_runs(const BitImage& image) {
  const int w = image.width(), h = image.height(), n = image.words_per_row();
  row_begin_.resize(h + 1);
  first_light_.resize(h);
  // A row has at most w runs; room for one more row is made before each row, written through a
  // pointer, and the vectors are cut to size at the end.
  std::size_t count = 0;
  const std::uint64_t last_mask = image.last_word_mask();
  const int last_bit = (w - 1) & 63;
  for (int y = 0; y < h; ++y) {
    if (runs_.size() < count + w) {
      // Up to the capacity first: after the first frames this never allocates.
      runs_.resize(std::max(runs_.capacity(), count + w));
      run_row_.resize(runs_.size());
    }
    Run* out = runs_.data() + count;
    const Run* const row_start = out;
    row_begin_[y] = static_cast<std::uint32_t>(count);
    const std::uint64_t* row = image.row(y);
    const bool first = row[0] & 1u;
    first_light_[y] = first;
    // A run ends where bit x differs from bit x - 1; walk those transitions word by word.
    int start = 0;
    std::uint64_t carry_in = first ? 1u : 0u;  // value of the pixel before bit 0 of this word
    for (int i = 0; i < n; ++i) {
      std::uint64_t word = row[i];
      if (i == n - 1)  // extend the last pixel into the padding: no transition appears there
        word = (word & last_mask) | (((word >> last_bit) & 1u) ? ~last_mask : 0);
      std::uint64_t changes = word ^ ((word << 1) | carry_in);
      carry_in = word >> 63;
      if (i == 0) changes &= ~std::uint64_t{1};  // x = 0 starts the first run, ends none
      while (changes) {
        const int x = 64 * i + std::countr_zero(changes);
        changes &= changes - 1;
        *out++ = {static_cast<std::uint16_t>(start), static_cast<std::uint16_t>(x)};
        start = x;
      }
    }
    *out++ = {static_cast<std::uint16_t>(start), static_cast<std::uint16_t>(w)};
    const std::size_t row_runs = static_cast<std::size_t>(out - row_start);
    std::fill_n(run_row_.data() + count, row_runs, static_cast<std::uint16_t>(y));
    count += row_runs;
  }
  runs_.resize(count);
  run_row_.resize(count);
  row_begin_[h] = static_cast<std::uint32_t>(count);
}

void RegionGraph::join_rows() {
  const std::uint32_t total = static_cast<std::uint32_t>(runs_.size());
  parent_run_.resize(total);
  for (std::uint32_t k = 0; k < total; ++k)
    parent_run_[k] = k;
  const int h = static_cast<int>(first_light_.size());
  for (int y = 1; y < h; ++y) {
    std::uint32_t a = row_begin_[y - 1];
    const std::uint32_t a_end = row_begin_[y];
    std::uint32_t b = row_begin_[y];
    const std::uint32_t b_end = row_begin_[y + 1];
    // Colours alternate along a row: a and b have the same colour when their parities (counted
    // from each row's first run) differ exactly as the rows' first colours do.
    bool same_colour = first_light_[y - 1] == first_light_[y];
    std::uint32_t b_root = b;  // b's set so far (b itself until it meets a run above)
    while (a < a_end && b < b_end) {
      if (same_colour) {
        const std::uint32_t ra = find_root(parent_run_, a);
        if (b_root == b) {
          parent_run_[b] = ra;  // ra < b: the earliest run stays the root
          b_root = ra;
        } else if (ra != b_root) {
          const std::uint32_t lo = std::min(ra, b_root), hi = std::max(ra, b_root);
          parent_run_[hi] = lo;
          b_root = lo;
        }
      }
      // Advance whichever run ends first; each step flips that row's parity.
      const std::uint16_t a1 = runs_[a].x1, b1 = runs_[b].x1;
      if (a1 <= b1) {
        ++a;
        same_colour = !same_colour;
      }
      if (b1 <= a1) {
        ++b;
        same_colour = !same_colour;
        b_root = b;
      }
    }
  }
  // Flatten: every run points straight at its root. Parents precede children, so one forward
  // pass suffices.
  for (std::uint32_t k = 0; k < total; ++k)
    parent_run_[k] = parent_run_[parent_run_[k]];
}

void RegionGraph::collect_regions() {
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
      r.min_y = static_cast<std::uint16_t>(y);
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
    r.area_px += runs_[k].x1 - runs_[k].x0;
    r.max_y = static_cast<std::uint16_t>(y);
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

RegionShape RegionGraph::shape(std::int32_t id) const {
  const Region& r = regions_[id];
  RegionShape s;
  s.min_x = width_, s.max_x = -1;
  s.min_y = r.min_y, s.max_y = r.max_y;
  double sx = 0, sy = 0;
  for (std::uint32_t k = r.first_run; k != kEndOfRuns; k = next_run_[k]) {
    const Run run = runs_[k];
    const int len = run.x1 - run.x0;
    s.min_x = std::min(s.min_x, static_cast<int>(run.x0));
    s.max_x = std::max(s.max_x, run.x1 - 1);
    sx += 0.5 * len * (run.x0 + run.x1 - 1);
    sy += static_cast<double>(len) * run_row_[k];
  }
  s.centroid_x = sx / r.area_px;
  s.centroid_y = sy / r.area_px;
  s.touches_border =
      s.min_x == 0 || s.max_x == width_ - 1 || s.min_y == 0 || s.max_y == height_ - 1;
  return s;
}

bool RegionGraph::touches_border(std::int32_t id) const {
  const Region& r = regions_[id];
  if (r.min_y == 0 || r.max_y == height_ - 1) return true;
  for (std::uint32_t k = r.first_run; k != kEndOfRuns; k = next_run_[k])
    if (runs_[k].x0 == 0 || runs_[k].x1 == width_) return true;
  return false;
}

std::size_t RegionGraph::capacity_bytes() const {
  return runs_.capacity() * sizeof(Run) + run_row_.capacity() * sizeof(std::uint16_t) +
         row_begin_.capacity() * sizeof(std::uint32_t) + first_light_.capacity() +
         parent_run_.capacity() * sizeof(std::uint32_t) +
         next_run_.capacity() * sizeof(std::uint32_t) +
         last_run_.capacity() * sizeof(std::uint32_t) + regions_.capacity() * sizeof(Region);
}

}  // namespace papertrack::vision
