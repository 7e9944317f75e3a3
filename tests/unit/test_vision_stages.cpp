// The detector's stages against brute-force references on random and constructed images.
#include <gtest/gtest.h>

#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "papertrack/vision/local_threshold.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "papertrack/vision/median_filter.hpp"
#include "papertrack/vision/region_graph.hpp"

namespace papertrack::vision {
namespace {

cv::Mat random_grey(int w, int h, unsigned seed, double blur = 0) {
  cv::Mat m(h, w, CV_8U);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  if (blur > 0) cv::GaussianBlur(m, m, cv::Size(), blur);
  return m;
}

BitImage random_bits(int w, int h, unsigned seed, double p_light) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution light(p_light);
  BitImage b;
  b.resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      b.set(x, y, light(rng));
  return b;
}

double box_mean(const cv::Mat& integral, int x0, int y0, int x1, int y1) {
  const double sum = integral.at<double>(y1, x1) - integral.at<double>(y0, x1) -
                     integral.at<double>(y1, x0) + integral.at<double>(y0, x0);
  return sum / ((x1 - x0) * (y1 - y0));
}

// Region mean from an integral image, window clipped at the borders: the paper's definition,
// plus the flat-window fallback of local_threshold.hpp, written out pixel by pixel. `margin` is
// the distance to the deciding threshold.
bool reference_light(const cv::Mat& integral, const cv::Mat& image, int x, int y, int r,
                     double offset, double flat_offset, double& margin) {
  const int v = image.at<std::uint8_t>(y, x);
  constexpr int B = kFlatBlockPx;
  const int bw = (image.cols + B - 1) / B, bh = (image.rows + B - 1) / B, bx = x / B, by = y / B;
  auto block_mean = [&](int i, int j) {
    const int x1 = std::min(image.cols, i * B + B), y1 = std::min(image.rows, j * B + B);
    return std::floor(box_mean(integral, i * B, j * B, x1, y1) + 1e-9);
  };
  const int k = r >= 14 ? 1 : 0;
  double hi = 0, lo = 255;
  for (int j = std::max(0, by - k); j <= std::min(bh - 1, by + k); ++j)
    for (int i = std::max(0, bx - k); i <= std::min(bw - 1, bx + k); ++i) {
      hi = std::max(hi, block_mean(i, j));
      lo = std::min(lo, block_mean(i, j));
    }
  double mean, used_offset = offset;
  if (k < 1 || hi - lo >= kFlatRange) {
    const int x0 = std::max(0, x - r), x1 = std::min(image.cols, x + r + 1);
    const int y0 = std::max(0, y - r), y1 = std::min(image.rows, y + r + 1);
    mean = box_mean(integral, x0, y0, x1, y1);
  } else {
    // The wide window is laid out on cells of 4 x 4 blocks, centred on the pixel's cell.
    constexpr int C = 4 * B;
    const int cw = (bw + 3) / 4, chh = (bh + 3) / 4, cx = x / C, cy = y / C;
    const int wk = std::max(1, (wide_threshold_radius(r, image.cols, image.rows) + C / 2) / C);
    const int x0 = std::max(0, cx - wk) * C,
              x1 = std::min(image.cols, std::min(cw, cx + wk + 1) * C);
    const int y0 = std::max(0, cy - wk) * C,
              y1 = std::min(image.rows, std::min(chh, cy + wk + 1) * C);
    mean = box_mean(integral, x0, y0, x1, y1);
    used_offset = flat_offset;
  }
  margin = v - (mean + used_offset);
  return margin > 0;
}

struct ThresholdCase {
  int width, height, radius;
  double offset, flat_offset;
};

class ThresholdMatchesIntegralImage : public ::testing::TestWithParam<ThresholdCase> {};

TEST_P(ThresholdMatchesIntegralImage, EveryPixel) {
  const auto p = GetParam();
  const cv::Mat image = random_grey(p.width, p.height, 7u + p.width, 2.0);
  cv::Mat integral;
  cv::integral(image, integral, CV_64F);
  LocalThreshold threshold;
  BitImage out;
  threshold.apply(view_of(image), p.radius, p.offset, p.flat_offset, out);
  ASSERT_EQ(out.width(), p.width);
  ASSERT_EQ(out.height(), p.height);
  int mismatches = 0;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      double margin = 0;
      const bool expected =
          reference_light(integral, image, x, y, p.radius, p.offset, p.flat_offset, margin);
      // Float rounding may only flip pixels that sit on the threshold to within 1e-3.
      if (out.get(x, y) != expected && std::abs(margin) > 1e-3) ++mismatches;
    }
  EXPECT_EQ(mismatches, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Sizes, ThresholdMatchesIntegralImage,
    ::testing::Values(ThresholdCase{64, 48, 10, 0.0, 8.0}, ThresholdCase{130, 77, 5, 4.8, 8.0},
                      ThresholdCase{200, 150, 32, 8.0, 8.0},
                      ThresholdCase{31, 200, 40, -10.0, -10.0},  // window > image
                      ThresholdCase{1, 1, 3, 0.0, 8.0}, ThresholdCase{129, 3, 1, 2.5, 8.0},
                      ThresholdCase{333, 251, 16, 2.0, 8.0}));

// Large flat patches, so that the flat-window rule decides many pixels, with mild noise.
TEST(LocalThreshold, FlatWindowRuleMatchesTheReference) {
  cv::Mat image(240, 320, CV_8U, cv::Scalar(200));
  image(cv::Rect(20, 30, 150, 90)).setTo(40);
  image(cv::Rect(200, 20, 100, 200)).setTo(120);
  image(cv::Rect(40, 150, 60, 60)).setTo(235);
  cv::Mat noise(image.size(), CV_8U);
  cv::RNG(3).fill(noise, cv::RNG::UNIFORM, 0, 5);
  image += noise;
  cv::Mat integral;
  cv::integral(image, integral, CV_64F);
  for (const int r : {14, 16, 24}) {
    LocalThreshold threshold;
    BitImage out;
    threshold.apply(view_of(image), r, 2.0, 8.0, out);
    int mismatches = 0;
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols; ++x) {
        double margin = 0;
        const bool expected = reference_light(integral, image, x, y, r, 2.0, 8.0, margin);
        if (out.get(x, y) != expected && std::abs(margin) > 1e-3) ++mismatches;
      }
    EXPECT_EQ(mismatches, 0) << "r = " << r;
  }
}

TEST(LocalThreshold, RejectsBadRadius) {
  const cv::Mat image = random_grey(16, 16, 1);
  LocalThreshold threshold;
  BitImage out;
  EXPECT_THROW(threshold.apply(view_of(image), 0, 0, 0, out), std::invalid_argument);
  EXPECT_THROW(threshold.apply(view_of(image), kMaxThresholdRadius + 1, 0, 0, out),
               std::invalid_argument);
  EXPECT_THROW(threshold.apply(view_of(image), 8, 0, 300, out), std::invalid_argument);
}

// A bar far wider than the window: its middle is flat for the local window, yet comes out light
// because the wide window sees the dark frame around it; so does the band where the local window
// only grazes the bar's edge.
TEST(LocalThreshold, FlatMiddleOfALargeBarStaysLight) {
  cv::Mat image(200, 300, CV_8U, cv::Scalar(30));
  image(cv::Rect(40, 70, 220, 60)).setTo(220);  // 60 px tall: flat for a 31 px window
  LocalThreshold threshold;
  BitImage out;
  threshold.apply(view_of(image), 14, 2.0, 8.0, out);
  for (int y = 72; y < 128; ++y)
    for (int x = 42; x < 258; ++x)
      ASSERT_TRUE(out.get(x, y)) << x << "," << y;
  EXPECT_FALSE(out.get(10, 10));
  EXPECT_FALSE(out.get(150, 180));
}

TEST(LocalThreshold, FlatAreasTurnDarkWithPositiveOffset) {
  cv::Mat image(60, 60, CV_8U, cv::Scalar(200));
  LocalThreshold threshold;
  BitImage out;
  threshold.apply(view_of(image), 20, 2.0, 4.0, out);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 60; ++x)
      ASSERT_FALSE(out.get(x, y));
}

bool reference_median(const BitImage& in, int x, int y) {
  int light = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      light +=
          in.get(std::clamp(x + dx, 0, in.width() - 1), std::clamp(y + dy, 0, in.height() - 1));
  return light >= 5;
}

TEST(Median3x3, MatchesBruteForce) {
  for (const auto& [w, h] : {std::pair{64, 10}, {65, 9}, {200, 33}, {1, 1}, {127, 2}, {3, 64}}) {
    for (const double p : {0.1, 0.5, 0.9}) {
      const BitImage in = random_bits(w, h, static_cast<unsigned>(w * 31 + h), p);
      BitImage out;
      MedianFilter median;
      median.apply(in, out);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          ASSERT_EQ(out.get(x, y), reference_median(in, x, y))
              << w << "x" << h << " at " << x << "," << y;
      for (int y = 0; y < h; ++y)  // padding is zero
        EXPECT_EQ(out.row(y)[out.words_per_row() - 1] & ~out.last_word_mask(), 0u);
    }
  }
}

cv::Mat to_mat(const BitImage& b) {
  cv::Mat m(b.height(), b.width(), CV_8U);
  for (int y = 0; y < b.height(); ++y)
    for (int x = 0; x < b.width(); ++x)
      m.at<std::uint8_t>(y, x) = b.get(x, y) ? 255 : 0;
  return m;
}

// Region of pixel (x, y): walk runs of its row.
std::int32_t region_at(const RegionGraph& g, int x, int y) {
  for (std::int32_t id = 0; id < static_cast<std::int32_t>(g.regions().size()); ++id)
    for (std::uint32_t k = g.region(id).first_run; k != RegionGraph::kEndOfRuns; k = g.next_run(k))
      if (g.run_row(k) == y && g.run(k).x0 <= x && x < g.run(k).x1) return id;
  return kNoRegion;
}

TEST(RegionGraph, LabelsMatchOpenCvFourConnectivity) {
  for (const double p : {0.3, 0.5, 0.7}) {
    const BitImage bits = random_bits(97, 61, static_cast<unsigned>(p * 100), p);
    RegionGraph graph;
    graph.build(bits);
    const cv::Mat m = to_mat(bits);
    cv::Mat light_labels, dark_labels;
    const int n_light = cv::connectedComponents(m, light_labels, 4, CV_32S) - 1;
    const int n_dark = cv::connectedComponents(255 - m, dark_labels, 4, CV_32S) - 1;
    ASSERT_EQ(static_cast<int>(graph.regions().size()), n_light + n_dark);
    // Same partition: every OpenCV label maps to exactly one region and back.
    std::map<std::pair<bool, int>, std::int32_t> seen;
    std::set<std::int32_t> used;
    std::uint64_t area_total = 0;
    for (const Region& r : graph.regions())
      area_total += r.area_px;
    EXPECT_EQ(area_total, 97u * 61u);
    std::vector<std::int32_t> label_of(97 * 61);
    for (std::int32_t id = 0; id < static_cast<std::int32_t>(graph.regions().size()); ++id)
      for (std::uint32_t k = graph.region(id).first_run; k != RegionGraph::kEndOfRuns;
           k = graph.next_run(k))
        for (int x = graph.run(k).x0; x < graph.run(k).x1; ++x)
          label_of[graph.run_row(k) * 97 + x] = id;
    for (int y = 0; y < 61; ++y)
      for (int x = 0; x < 97; ++x) {
        const bool light = bits.get(x, y);
        const int cv_label = light ? light_labels.at<int>(y, x) : dark_labels.at<int>(y, x);
        const std::int32_t id = label_of[y * 97 + x];
        ASSERT_EQ(graph.region(id).light, light);
        auto [it, inserted] = seen.emplace(std::pair{light, cv_label}, id);
        ASSERT_EQ(it->second, id);
        if (inserted) {
          ASSERT_TRUE(used.insert(id).second);
        }
      }
  }
}

// Nested squares: background > ring A > hole B > dot C, plus a sibling hole.
TEST(RegionGraph, ContainmentTreeOfNestedShapes) {
  BitImage bits;
  bits.resize(80, 60);
  auto fill = [&](int x0, int y0, int x1, int y1, bool light) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x)
        bits.set(x, y, light);
  };
  fill(0, 0, 80, 60, true);     // light background
  fill(10, 10, 70, 50, false);  // dark A
  fill(15, 15, 35, 45, true);   // light B1
  fill(40, 15, 65, 45, true);   // light B2
  fill(20, 20, 25, 25, false);  // dark C in B1
  fill(28, 30, 31, 33, false);  // dark C in B1
  RegionGraph g;
  g.build(bits);
  ASSERT_EQ(g.regions().size(), 6u);
  const std::int32_t bg = region_at(g, 0, 0), a = region_at(g, 10, 10), b1 = region_at(g, 16, 16),
                     b2 = region_at(g, 50, 20), c1 = region_at(g, 21, 21),
                     c2 = region_at(g, 29, 31);
  EXPECT_EQ(g.region(bg).parent, kNoRegion);
  EXPECT_TRUE(g.touches_border(bg));
  EXPECT_EQ(g.region(a).parent, bg);
  EXPECT_EQ(g.region(b1).parent, a);
  EXPECT_EQ(g.region(b2).parent, a);
  EXPECT_EQ(g.region(c1).parent, b1);
  EXPECT_EQ(g.region(c2).parent, b1);
  EXPECT_EQ(g.region(a).child_count, 2);
  EXPECT_EQ(g.region(b1).child_count, 2);
  EXPECT_EQ(g.region(b2).child_count, 0);
  EXPECT_FALSE(g.touches_border(a));
  EXPECT_FALSE(g.shape(a).touches_border);
  EXPECT_EQ(g.region(a).area_px, 60u * 40u - 20u * 30u - 25u * 30u);
  const RegionShape dot = g.shape(c1);
  EXPECT_NEAR(dot.centroid_x, 22.0, 1e-12);
  EXPECT_NEAR(dot.centroid_y, 22.0, 1e-12);
  EXPECT_EQ(dot.min_x, 20);
  EXPECT_EQ(dot.max_x, 24);
  EXPECT_EQ(dot.min_y, 20);
  EXPECT_EQ(dot.max_y, 24);
}

}  // namespace
}  // namespace papertrack::vision
