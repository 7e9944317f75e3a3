// The sheet: layout (sizing, gaps, ids), layout.json, the rendered faces and sheet.pdf.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "papertrack/markers/codes.hpp"
#include "papertrack/markers/sheet_artwork.hpp"
#include "papertrack/markers/sheet_files.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/markers/sheet_pdf.hpp"
#include "papertrack/markers/sheet_render.hpp"
#include "support/scratch.hpp"

namespace pm = papertrack::markers;
namespace fs = std::filesystem;

namespace {

constexpr double kMmPerInch = 25.4;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The pixel of a face image whose square contains this paper point.
cv::Point pixel_at(const pm::SheetSpec& spec, pm::Face face, double dpi, pm::Point2 paper_mm) {
  const pm::Point2 p = pm::pixel_from_paper_mm(spec, face, dpi, paper_mm);
  return {static_cast<int>(std::floor(p.x + 0.5)), static_cast<int>(std::floor(p.y + 0.5))};
}

// Grey level at a paper point; 128 (and a test failure) for a point outside the image.
int grey_at(const cv::Mat& image, const pm::SheetSpec& spec, pm::Face face, double dpi,
            pm::Point2 paper_mm) {
  const cv::Point p = pixel_at(spec, face, dpi, paper_mm);
  if (!cv::Rect(0, 0, image.cols, image.rows).contains(p)) {
    ADD_FAILURE() << "paper point " << paper_mm.x << ", " << paper_mm.y << " is off the image";
    return 128;
  }
  return image.at<unsigned char>(p);
}

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

// The sizing rule of SheetLayout::make, restated: square units as large as fit with gaps of
// 1.5 units, rounded down to 0.1 mm.
double expected_unit_mm(const pm::SheetSpec& s) {
  const double fx = s.width_mm / (13.0 * s.cols + 1.5 * (s.cols + 1));
  const double fy = s.height_mm / (17.0 * s.rows + 1.5 * (s.rows + 1));
  return std::floor(std::min(fx, fy) * 10.0) / 10.0;
}

// Checks ids, sizes and the gaps of a layout against markers.md and the sizing rule.
void check_layout(const pm::SheetLayout& layout) {
  const pm::SheetSpec& spec = layout.spec();
  const double unit = layout.unit_mm();
  ASSERT_EQ(static_cast<int>(layout.markers().size()), spec.cols * spec.rows);
  EXPECT_NEAR(unit, expected_unit_mm(spec), 1e-9);
  EXPECT_NEAR(unit * 10, std::round(unit * 10), 1e-9) << "unit is a whole number of 0.1 mm";
  // The largest such unit: 0.1 mm more would not leave 1.5-unit gaps.
  const double u1 = unit + 0.1;
  EXPECT_TRUE(spec.width_mm < (13 * spec.cols + 1.5 * (spec.cols + 1)) * u1 ||
              spec.height_mm < (17 * spec.rows + 1.5 * (spec.rows + 1)) * u1);

  std::set<int> ids;
  for (const pm::PlacedMarker& m : layout.markers()) {
    EXPECT_TRUE(pm::is_valid_code(m.code)) << m.id;
    EXPECT_EQ(m.id, pm::marker_id(m.code));
    ids.insert(m.id);
    EXPECT_NEAR(m.width_mm, 13 * unit, 1e-9);
    EXPECT_NEAR(m.height_mm, 17 * unit, 1e-9);
    // Inside the paper with at least one unit (here 1.5) of white to every edge.
    EXPECT_GE(m.origin_mm.x, 1.5 * unit - 1e-9);
    EXPECT_GE(m.origin_mm.y, 1.5 * unit - 1e-9);
    EXPECT_LE(m.origin_mm.x + m.width_mm, spec.width_mm - 1.5 * unit + 1e-9);
    EXPECT_LE(m.origin_mm.y + m.height_mm, spec.height_mm - 1.5 * unit + 1e-9);
    EXPECT_EQ(static_cast<int>(m.dots.size()), m.code.total_dots());
    EXPECT_EQ(layout.find(m.id), &m);
    // Neighbours to the right and below: gaps of >= 1 unit (1.5 by the sizing rule).
    if (m.col + 1 < spec.cols) {
      const auto& right = layout.markers()[m.row * spec.cols + m.col + 1];
      EXPECT_GE(right.origin_mm.x - (m.origin_mm.x + m.width_mm), 1.5 * unit - 1e-9);
      EXPECT_NEAR(right.origin_mm.y, m.origin_mm.y, 1e-9);
    }
    if (m.row + 1 < spec.rows) {
      const auto& below = layout.markers()[(m.row + 1) * spec.cols + m.col];
      EXPECT_GE(below.origin_mm.y - (m.origin_mm.y + m.height_mm), 1.5 * unit - 1e-9);
      EXPECT_NEAR(below.origin_mm.x, m.origin_mm.x, 1e-9);
    }
  }
  EXPECT_EQ(static_cast<int>(ids.size()), spec.cols * spec.rows) << "ids are distinct";
  EXPECT_EQ(layout.find(1295), nullptr);
}

// Dots black, bars white, A bars black on the front; the inverse at the mirrored pixel of the back.
void check_faces_agree_with_layout(const pm::SheetLayout& layout, const cv::Mat& front,
                                   const cv::Mat& back, double dpi) {
  const pm::SheetSpec& spec = layout.spec();
  const auto f = [&](pm::Point2 p) { return grey_at(front, spec, pm::Face::kFront, dpi, p); };
  const auto b = [&](pm::Point2 p) { return grey_at(back, spec, pm::Face::kBack, dpi, p); };
  for (const pm::PlacedMarker& m : layout.markers()) {
    for (const pm::PlacedDot& d : m.dots) {
      EXPECT_EQ(f(d.center_mm), 0) << "dot of " << m.id;
      EXPECT_EQ(b(d.center_mm), 255) << "dot of " << m.id;
    }
    for (int bar = 0; bar < 4; ++bar) {
      // The bar's centre is white unless a dot sits there (odd dot counts have a dot at x = 6).
      const pm::Point2 centre = m.to_paper_mm(pm::bar_center_units(bar));
      const bool dot_at_centre = m.code.counts[bar] % 2 == 1;
      EXPECT_EQ(f(centre), dot_at_centre ? 0 : 255) << m.id << " bar " << bar;
      EXPECT_EQ(b(centre), dot_at_centre ? 255 : 0) << m.id << " bar " << bar;
      const pm::Point2 above_dots = m.to_paper_mm({6.5, 4.0 * bar + 1.5});
      EXPECT_EQ(f(above_dots), 255);
      EXPECT_EQ(b(above_dots), 0);
      const pm::Point2 a_bar = m.to_paper_mm({6.5, 4.0 * bar + 0.5});
      EXPECT_EQ(f(a_bar), 0);
      EXPECT_EQ(b(a_bar), 255);
    }
  }
  // The paper margin: white on the front, black on the back, all around.
  const double margin = 1.5 * layout.unit_mm() - 2 * kMmPerInch / dpi;
  for (int tenth = 1; tenth <= 9; ++tenth) {
    const double t = tenth / 10.0;
    for (const pm::Point2 p : {pm::Point2{margin / 2, t * spec.height_mm},
                               pm::Point2{spec.width_mm - margin / 2, t * spec.height_mm},
                               pm::Point2{t * spec.width_mm, margin / 2},
                               pm::Point2{t * spec.width_mm, spec.height_mm - margin / 2}}) {
      EXPECT_EQ(f(p), 255) << p.x << ", " << p.y;
      EXPECT_EQ(b(p), 0) << p.x << ", " << p.y;
    }
  }
}

}  // namespace

TEST(SheetLayout, DefaultA4Has30DistinctMarkersWithGaps) {
  const pm::SheetLayout layout = pm::SheetLayout::make({});
  EXPECT_DOUBLE_EQ(layout.spec().width_mm, 210.0);
  EXPECT_DOUBLE_EQ(layout.spec().height_mm, 297.0);
  EXPECT_EQ(layout.spec().cols, 5);
  EXPECT_EQ(layout.spec().rows, 6);
  EXPECT_EQ(layout.markers().size(), 30u);
  check_layout(layout);
  // The first 30 codes of the preference order, row-major.
  const auto pref = pm::valid_codes_by_preference();
  for (std::size_t k = 0; k < 30; ++k)
    EXPECT_EQ(layout.markers()[k].code, pref[k]);
}

TEST(SheetLayout, OtherPapersAndGrids) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"letter", "5x6"}, {"a3", "5x6"}, {"a4", "4x5"},     {"200x250_mm", "5x6"},
      {"a3", "6x10"},    {"a4", "1x1"}, {"200x250", "3x2"}};
  for (const auto& [paper, grid] : cases) {
    SCOPED_TRACE(paper + " " + grid);
    const auto with_paper = pm::paper_from_name(paper);
    ASSERT_TRUE(with_paper.has_value());
    const auto spec = pm::grid_from_name(grid, *with_paper);
    ASSERT_TRUE(spec.has_value());
    const pm::SheetLayout layout = pm::SheetLayout::make(*spec);
    check_layout(layout);
    const double dpi = 60;
    const cv::Mat front = pm::render_face(layout, pm::Face::kFront, dpi);
    const cv::Mat back = pm::render_face(layout, pm::Face::kBack, dpi);
    EXPECT_EQ(front.cols, std::lround(spec->width_mm / kMmPerInch * dpi));
    EXPECT_EQ(front.rows, std::lround(spec->height_mm / kMmPerInch * dpi));
    EXPECT_EQ(back.size(), front.size());
    check_faces_agree_with_layout(layout, front, back, dpi);
  }
  EXPECT_NEAR(pm::paper_from_name("letter")->width_mm, 215.9, 1e-9);
  EXPECT_NEAR(pm::paper_from_name("letter")->height_mm, 279.4, 1e-9);
  EXPECT_NEAR(pm::paper_from_name("a3")->height_mm, 420.0, 1e-9);
}

TEST(SheetLayout, BadSpecsAreRejected) {
  EXPECT_THROW(pm::SheetLayout::make({210, 297, 8, 8}), std::invalid_argument);  // 64 > 60
  EXPECT_THROW(pm::SheetLayout::make({210, 297, 61, 1}), std::invalid_argument);
  EXPECT_THROW(pm::SheetLayout::make({210, 297, 100000, 100000}), std::invalid_argument);
  EXPECT_THROW(pm::SheetLayout::make({210, 297, 0, 6}), std::invalid_argument);
  EXPECT_THROW(pm::SheetLayout::make({20, 20, 5, 6}), std::invalid_argument);  // too small
  EXPECT_NO_THROW(pm::SheetLayout::make({420, 600, 6, 10}));                   // 60 is fine
  for (const char* bad : {"", "5", "5x", "x6", "5x6x", "0x6", "-1x6", "5.5x6", "axb", "1e12x1"})
    EXPECT_FALSE(pm::grid_from_name(bad).has_value()) << bad;
  for (const char* bad : {"", "a5", "A4x", "200", "200x", "0x250", "200x-1", "200x250mm", "nanx1"})
    EXPECT_FALSE(pm::paper_from_name(bad).has_value()) << bad;
}

TEST(SheetLayout, JsonRoundTrip) {
  const pm::SheetLayout layout = pm::SheetLayout::make({});
  const pm::SheetLayout back = pm::SheetLayout::from_json(layout.to_json());
  EXPECT_DOUBLE_EQ(back.spec().width_mm, 210.0);
  EXPECT_EQ(back.spec().cols, 5);
  EXPECT_EQ(back.spec().rows, 6);
  EXPECT_NEAR(back.unit_mm(), layout.unit_mm(), 1e-12);
  ASSERT_EQ(back.markers().size(), layout.markers().size());
  for (std::size_t k = 0; k < layout.markers().size(); ++k) {
    const auto &a = layout.markers()[k], &b = back.markers()[k];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.code, b.code);
    EXPECT_EQ(a.col, b.col);
    EXPECT_EQ(a.row, b.row);
    EXPECT_NEAR(a.origin_mm.x, b.origin_mm.x, 1e-9);
    EXPECT_NEAR(a.origin_mm.y, b.origin_mm.y, 1e-9);
    ASSERT_EQ(a.dots.size(), b.dots.size());
    for (std::size_t j = 0; j < a.dots.size(); ++j) {
      EXPECT_EQ(a.dots[j].bar, b.dots[j].bar);
      EXPECT_EQ(a.dots[j].index, b.dots[j].index);
      EXPECT_NEAR(a.dots[j].center_mm.x, b.dots[j].center_mm.x, 1e-9);
      EXPECT_NEAR(a.dots[j].center_mm.y, b.dots[j].center_mm.y, 1e-9);
    }
  }
  // The point query agrees on a fine grid of both faces (0.37 mm avoids landing on edges).
  int differ = 0, dark = 0, points = 0;
  for (double y = 0.1; y < 297; y += 0.37)
    for (double x = 0.1; x < 210; x += 0.37)
      for (const pm::Face face : {pm::Face::kFront, pm::Face::kBack}) {
        const bool d = layout.is_dark(face, {x, y});
        differ += d != back.is_dark(face, {x, y});
        dark += d;
        ++points;
      }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(dark, points / 10);
  EXPECT_LT(dark, points * 9 / 10);
}

TEST(SheetLayout, MalformedJsonIsRejected) {
  EXPECT_THROW(pm::SheetLayout::from_json("not json"), std::runtime_error);
  EXPECT_THROW(pm::SheetLayout::from_json("{}"), std::runtime_error);
  EXPECT_THROW(pm::SheetLayout::from_json(R"({"paper_mm":[210,297],"grid":[5,6],"markers":[]})"),
               std::runtime_error);
  // A 1 x 1 sheet whose grid says -1 x -1: the cell count matches, the grid does not.
  const std::string one = pm::SheetLayout::make({210, 297, 1, 1}).to_json();
  EXPECT_NO_THROW(pm::SheetLayout::from_json(one));
  const std::string bad =
      std::regex_replace(one, std::regex(R"("grid": \[\s*1,\s*1\s*\])"), R"("grid": [-1, -1])");
  ASSERT_NE(bad, one);
  try {
    pm::SheetLayout::from_json(bad);
    ADD_FAILURE() << "a negative grid was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad grid"), std::string::npos) << e.what();
  }
}

TEST(SheetRender, FilesAgreeWithLayoutJson) {
  const fs::path dir = papertrack::testing::scratch_dir("files");
  const pm::SheetLayout made = pm::SheetLayout::make({});
  const pm::SheetFiles files = pm::write_sheet_files(made, dir / "out");  // default 300 dpi
  for (const fs::path& p : {files.front_png, files.back_png, files.sheet_pdf, files.layout_json})
    ASSERT_TRUE(fs::is_regular_file(p)) << p;

  const pm::SheetLayout layout = pm::SheetLayout::from_json(read_text(files.layout_json));
  const cv::Mat front = cv::imread(files.front_png.string(), cv::IMREAD_UNCHANGED);
  const cv::Mat back = cv::imread(files.back_png.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(front.type(), CV_8UC1);
  ASSERT_EQ(back.type(), CV_8UC1);
  EXPECT_EQ(front.cols, std::lround(210 / kMmPerInch * 300));  // 2480
  EXPECT_EQ(front.rows, std::lround(297 / kMmPerInch * 300));  // 3508
  EXPECT_EQ(back.size(), front.size());
  check_faces_agree_with_layout(layout, front, back, 300);
}

TEST(SheetRender, PureColourWhereverThePixelIsUniform) {
  // Every pixel whose square is uniformly dark or light (checked by the point query at its centre
  // and near its corners) is exactly 0 or 255, and every 0 or 255 pixel is that colour at its
  // centre: the renderer and SheetLayout::is_dark agree everywhere.
  const pm::SheetLayout layout = pm::SheetLayout::make({});
  const double dpi = 100, s = kMmPerInch / dpi, e = 1e-6;
  for (const pm::Face face : {pm::Face::kFront, pm::Face::kBack}) {
    SCOPED_TRACE(std::string(pm::to_string(face)));
    const cv::Mat image = pm::render_face(layout, face, dpi);
    int mixed = 0, wrong = 0;
    for (int v = 0; v < image.rows; ++v)
      for (int u = 0; u < image.cols; ++u) {
        const unsigned char g = image.at<unsigned char>(v, u);
        const pm::Point2 c = pm::paper_mm_from_pixel(layout.spec(), face, dpi, {1.0 * u, 1.0 * v});
        const bool dark = layout.is_dark(face, c);
        bool uniform = true;
        for (const double dx : {-0.5 * s + e, 0.5 * s - e})
          for (const double dy : {-0.5 * s + e, 0.5 * s - e})
            uniform = uniform && layout.is_dark(face, {c.x + dx, c.y + dy}) == dark;
        if (uniform) wrong += g != (dark ? 0 : 255);
        if (g == 0 || g == 255) wrong += (g == 0) != dark;
        mixed += g != 0 && g != 255;
      }
    EXPECT_EQ(wrong, 0);
    EXPECT_GT(mixed, 1000) << "anti-aliased edges";
  }
}

TEST(SheetRender, AntiAliasingIsExactAreaCoverage) {
  const pm::SheetLayout layout = pm::SheetLayout::make({});
  const pm::SheetSpec& spec = layout.spec();
  const double dpi = 300, px_per_mm = dpi / kMmPerInch;
  const cv::Mat front = pm::render_face(layout, pm::Face::kFront, dpi);
  const cv::Mat back = pm::render_face(layout, pm::Face::kBack, dpi);

  // Total ink area: sum over markers of A - B + C, against the image's summed darkness.
  double ink_mm2 = 0;
  for (const auto& m : layout.markers()) {
    const double u2 = layout.unit_mm() * layout.unit_mm();
    ink_mm2 += (13 * 17 - 4 * 11 * 3 + m.code.total_dots()) * u2;
  }
  const double front_dark_px = cv::sum(255.0 - front)[0] / 255.0;
  const double back_light_px = cv::sum(back)[0] / 255.0;
  EXPECT_NEAR(front_dark_px / (px_per_mm * px_per_mm), ink_mm2, ink_mm2 * 1e-4);
  EXPECT_NEAR(back_light_px / (px_per_mm * px_per_mm), ink_mm2, ink_mm2 * 1e-4);

  // Edge pixels of every marker's A: the grey level is the uncovered fraction of the pixel.
  int intermediate = 0;
  for (const auto& m : layout.markers()) {
    const double x0 = m.origin_mm.x * px_per_mm, y0 = m.origin_mm.y * px_per_mm;
    const int u = static_cast<int>(std::floor(x0)), v = static_cast<int>(std::floor(y0));
    const double fx = u + 1 - x0, fy = v + 1 - y0;  // covered fraction along x and y
    const int row = static_cast<int>(std::floor(m.center_mm.y * px_per_mm));
    const int col = static_cast<int>(std::floor(m.center_mm.x * px_per_mm));
    EXPECT_NEAR(front.at<unsigned char>(row, u), 255 * (1 - fx), 0.51) << m.id;     // left edge
    EXPECT_NEAR(front.at<unsigned char>(v, col), 255 * (1 - fy), 0.51) << m.id;     // top edge
    EXPECT_NEAR(front.at<unsigned char>(v, u), 255 * (1 - fx * fy), 0.51) << m.id;  // corner
    const unsigned char g = front.at<unsigned char>(row, u);
    intermediate += g > 0 && g < 255;
  }
  EXPECT_GT(intermediate, 0) << "A edges of this layout fall inside pixels";
  (void)spec;
}

TEST(SheetRender, BackIsTheInvertedMirrorOfTheFront) {
  // At 127 dpi a pixel is 0.2 mm: A4's width is a whole number of pixels, so each back pixel
  // covers exactly the paper of one front pixel.
  const pm::SheetLayout layout = pm::SheetLayout::make({});
  const cv::Mat front = pm::render_face(layout, pm::Face::kFront, 127);
  const cv::Mat back = pm::render_face(layout, pm::Face::kBack, 127);
  ASSERT_EQ(front.cols, 1050);
  cv::Mat mirrored;
  cv::flip(255 - front, mirrored, 1);
  cv::Mat diff;
  cv::absdiff(mirrored, back, diff);
  double max_diff = 0;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);
}

TEST(SheetRender, PixelMappingContract) {
  const pm::SheetSpec spec{210, 297, 5, 6};
  const double dpi = 300, s = kMmPerInch / dpi;
  const pm::Point2 f = pm::paper_mm_from_pixel(spec, pm::Face::kFront, dpi, {10, 20});
  EXPECT_NEAR(f.x, 10.5 * s, 1e-12);
  EXPECT_NEAR(f.y, 20.5 * s, 1e-12);
  const pm::Point2 b = pm::paper_mm_from_pixel(spec, pm::Face::kBack, dpi, {10, 20});
  EXPECT_NEAR(b.x, 210 - 10.5 * s, 1e-12);
  EXPECT_NEAR(b.y, 20.5 * s, 1e-12);
  const pm::Point2 px = pm::pixel_from_paper_mm(spec, pm::Face::kBack, dpi, b);
  EXPECT_NEAR(px.x, 10, 1e-9);
  EXPECT_NEAR(px.y, 20, 1e-9);
  EXPECT_THROW(pm::face_image_size(spec, 0), std::invalid_argument);
  EXPECT_THROW(pm::face_image_size(spec, -300), std::invalid_argument);
  EXPECT_THROW(pm::face_image_size(spec, std::nan("")), std::invalid_argument);
  EXPECT_THROW(pm::face_image_size({1e6, 1e6, 1, 1}, 300), std::invalid_argument);
  EXPECT_EQ(pm::face_image_size({297, 420, 1, 1}, 2400), cv::Size(28063, 39685));
}

TEST(SheetRender, A4At300DpiRendersWellUnderASecond) {
#ifdef NDEBUG
  constexpr double kLimitS = 1.0;
#else
  constexpr double kLimitS = 5.0;  // unoptimised (and sanitised) builds: only a sanity bound
#endif
  const pm::SheetLayout layout = pm::SheetLayout::make({});
  for (const pm::Face face : {pm::Face::kFront, pm::Face::kBack}) {
    const auto t0 = std::chrono::steady_clock::now();
    const cv::Mat image = pm::render_face(layout, face, 300);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    RecordProperty(std::string(pm::to_string(face)) + "_ms", std::to_string(s * 1e3));
    std::cout << pm::to_string(face) << " 300 dpi A4: " << s * 1e3 << " ms\n";
    EXPECT_LT(s, kLimitS);
    EXPECT_EQ(image.cols, 2480);
  }
}

TEST(SheetPdf, StructureIsValid) {
  const pm::SheetLayout layout = pm::SheetLayout::make({});
  const std::string pdf = pm::sheet_pdf(layout);
  ASSERT_EQ(pdf.rfind("%PDF-1.4\n", 0), 0u);
  ASSERT_GE(pdf.size(), 6u);
  EXPECT_EQ(pdf.substr(pdf.size() - 6), "%%EOF\n");
  // startxref points at the xref table, and each entry at its "N 0 obj".
  const std::size_t sx = pdf.rfind("startxref\n");
  ASSERT_NE(sx, std::string::npos);
  const std::size_t xref = std::stoul(pdf.substr(sx + 10));
  ASSERT_EQ(pdf.compare(xref, 5, "xref\n"), 0);
  std::istringstream table(pdf.substr(xref + 5));
  int first = -1, count = 0;
  table >> first >> count;
  EXPECT_EQ(first, 0);
  EXPECT_EQ(count, 8);  // free entry, catalog, pages, info, 2 x (page, contents)
  std::string line;
  std::getline(table, line);
  for (int n = 0; n < count; ++n) {
    std::getline(table, line);
    EXPECT_EQ(line.size(), 19u) << "entries are 20 bytes with their newline";
    if (n == 0) continue;
    const std::size_t offset = std::stoul(line.substr(0, 10));
    EXPECT_EQ(pdf.compare(offset, 0, ""), 0);
    const std::string head = std::to_string(n) + " 0 obj\n";
    EXPECT_EQ(pdf.substr(offset, head.size()), head);
  }
  // Two A4 pages in points, vector rectangles only (no images).
  EXPECT_NE(pdf.find("/MediaBox [0 0 595.2756 841.8898]"), std::string::npos);
  EXPECT_NE(pdf.find("/Count 2"), std::string::npos);
  EXPECT_EQ(pdf.find("/Image"), std::string::npos);
  const std::regex re_op(" re\n");
  const auto rects =
      std::distance(std::sregex_iterator(pdf.begin(), pdf.end(), re_op), std::sregex_iterator());
  std::size_t expected = 0;
  for (const pm::Face face : {pm::Face::kFront, pm::Face::kBack})
    expected += pm::face_artwork(layout, face).rects.size() + 1;  // + background
  EXPECT_EQ(static_cast<std::size_t>(rects), expected);
}

TEST(SheetPdf, QpdfAcceptsTheFile) {
  if (!have_program("qpdf")) GTEST_SKIP() << "qpdf not installed (scripts/setup.sh installs it)";
  const fs::path dir = papertrack::testing::scratch_dir("qpdf");
  pm::write_sheet_pdf(pm::SheetLayout::make({}), dir / "sheet.pdf");
  const std::string cmd = "qpdf --check '" + (dir / "sheet.pdf").string() + "' >/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

TEST(SheetPdf, RasterisedPagesMatchThePngRenderer) {
  if (!have_program("pdftoppm"))
    GTEST_SKIP() << "pdftoppm not installed (poppler-utils; scripts/setup.sh installs it)";
  const fs::path dir = papertrack::testing::scratch_dir("pdftoppm");
  for (const auto& [paper, grid] :
       std::vector<std::pair<std::string, std::string>>{{"a4", "5x6"}, {"letter", "4x5"}}) {
    SCOPED_TRACE(paper);
    const pm::SheetLayout layout =
        pm::SheetLayout::make(*pm::grid_from_name(grid, *pm::paper_from_name(paper)));
    const fs::path pdf = dir / (paper + ".pdf");
    pm::write_sheet_pdf(layout, pdf);
    const double dpi = 127;
    for (const pm::Face face : {pm::Face::kFront, pm::Face::kBack}) {
      const int page = face == pm::Face::kFront ? 1 : 2;
      const fs::path prefix = dir / (paper + "_page" + std::to_string(page));
      const std::string cmd = "pdftoppm -gray -r 127 -f " + std::to_string(page) + " -l " +
                              std::to_string(page) + " -singlefile '" + pdf.string() + "' '" +
                              prefix.string() + "'";
      ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
      const cv::Mat raster = cv::imread(prefix.string() + ".pgm", cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(raster.empty());
      const cv::Mat png = pm::render_face(layout, face, dpi);
      // Poppler rounds the page size its own way and leaves a pixel past the page's edge white,
      // where the PNG counts it as background: compare the pixels wholly on the page.
      EXPECT_LE(std::abs(raster.cols - png.cols), 1);
      EXPECT_LE(std::abs(raster.rows - png.rows), 1);
      const auto whole = [&](double mm) {
        return static_cast<int>(std::floor(mm / kMmPerInch * dpi + 1e-9));
      };
      const cv::Rect common(0, 0, std::min({raster.cols, png.cols, whole(layout.spec().width_mm)}),
                            std::min({raster.rows, png.rows, whole(layout.spec().height_mm)}));
      cv::Mat diff;
      cv::absdiff(raster(common), png(common), diff);
      const double mean = cv::mean(diff)[0];
      double max_diff = 0;
      cv::minMaxLoc(diff, nullptr, &max_diff);
      std::cout << paper << " page " << page << ": |pdf - png| mean " << mean << ", max "
                << max_diff << "\n";
      // Poppler's anti-aliasing samples coverage where the PNG computes it exactly, so edge
      // pixels differ somewhat; a misplaced rectangle would differ by 255 over many pixels.
      EXPECT_LT(mean, 2.0);
      EXPECT_LT(max_diff, 128);
      // And page 2 is the back as seen from behind: a dot centre is white there.
      const auto& dot = layout.markers().front().dots.front();
      EXPECT_EQ(grey_at(raster, layout.spec(), face, dpi, dot.center_mm),
                face == pm::Face::kFront ? 0 : 255);
    }
  }
}
