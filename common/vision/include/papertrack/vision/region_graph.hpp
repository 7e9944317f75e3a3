#pragma once
// Connected regions of a binary image from its run-length encoding, with the containment tree.
//
// Every row is cut into maximal runs of one colour; runs of the same colour that overlap in
// neighbouring rows (4-neighbourhood, for light and dark alike) are joined with a union-find whose
// root is always the earliest run, so regions are numbered in raster order of their first pixel.
// The parent of a region is the region just left of its first pixel (or just above, at the left
// image border): for a region's top-left pixel that neighbour cannot lie inside the region, so it
// is the region that surrounds it. Regions touching the image border may be cut off and are never
// complete markers (touches_border()).

#include <cstdint>
#include <vector>

#include "papertrack/vision/binary_image.hpp"

namespace papertrack::vision {

struct Run {
  std::uint16_t x0 = 0;  // first pixel
  std::uint16_t x1 = 0;  // one past the last pixel
};

inline constexpr std::int32_t kNoRegion = -1;

/// What every region carries; the rest (extent, centroid, border contact) is computed on demand
/// from its runs, for the few regions whose topology makes them candidates.
struct Region {
  std::uint32_t area_px = 0;
  bool light = false;
  std::uint16_t child_count = 0;
  std::int32_t parent = kNoRegion;
  std::int32_t first_child = kNoRegion;
  std::int32_t next_sibling = kNoRegion;
  std::uint32_t first_run = 0;         // runs of a region chain through RegionGraph::next_run()
  std::uint16_t min_y = 0, max_y = 0;  // first and last row
};

/// Inclusive bounding box and pixel-centre centroid of a region.
struct RegionShape {
  int min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  double centroid_x = 0, centroid_y = 0;
  bool touches_border = false;
};

class RegionGraph {
 public:
  /// Rebuilds the graph of `image` (buffers are reused). Widths up to 65535.
  void build(const BitImage& image);

  const std::vector<Region>& regions() const { return regions_; }
  const Region& region(std::int32_t id) const { return regions_[id]; }
  /// Extent, centroid and border contact of a region, from its runs.
  RegionShape shape(std::int32_t id) const;
  /// True when the region reaches the image border (it may be cut off there).
  bool touches_border(std::int32_t id) const;

  // Run access: run k, its row, and the next run of the same region (or kEndOfRuns).
  static constexpr std::uint32_t kEndOfRuns = 0xffffffffu;
  const Run& run(std::uint32_t k) const { return runs_[k]; }
  std::uint16_t run_row(std::uint32_t k) const { return run_row_[k]; }
  std::uint32_t next_run(std::uint32_t k) const { return next_run_[k]; }
  std::size_t run_count() const { return runs_.size(); }

  std::size_t capacity_bytes() const;

 private:
  void extract_runs(const BitImage& image);
  void join_rows();
  void collect_regions();

  std::vector<Run> runs_;
  std::vector<std::uint16_t> run_row_;
  std::vector<std::uint32_t> row_begin_;   // first run of each row, plus one past the end
  std::vector<std::uint8_t> first_light_;  // colour of the first run of each row
  std::vector<std::uint32_t> parent_run_;  // union-find over runs; later: region id per run
  std::vector<std::uint32_t> next_run_;
  std::vector<std::uint32_t> last_run_;  // per region, while chaining
  std::vector<Region> regions_;
  int width_ = 0, height_ = 0;
};

}  // namespace papertrack::vision
