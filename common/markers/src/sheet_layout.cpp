#include "papertrack/markers/sheet_layout.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "papertrack/text/one_line.hpp"

namespace papertrack::markers {
namespace {

constexpr double kMinGapUnits = 1.5;

std::optional<std::pair<double, double>> parse_pair(std::string_view text) {
  const auto x = text.find_first_of("xX");
  if (x == std::string_view::npos) return std::nullopt;
  double a = 0, b = 0;
  const auto first = text.substr(0, x), second = text.substr(x + 1);
  auto [pa, ea] = std::from_chars(first.data(), first.data() + first.size(), a);
  auto [pb, eb] = std::from_chars(second.data(), second.data() + second.size(), b);
  if (ea != std::errc() || eb != std::errc() || pa != first.data() + first.size() ||
      pb != second.data() + second.size())
    return std::nullopt;
  if (!(a > 0) || !(b > 0) || !std::isfinite(a) || !std::isfinite(b)) return std::nullopt;
  return std::pair{a, b};
}

PlacedMarker place(const MarkerCode& code, int col, int row, Point2 origin_mm, double unit_mm) {
  PlacedMarker m;
  m.id = marker_id(code);
  m.code = code;
  m.col = col;
  m.row = row;
  m.origin_mm = origin_mm;
  m.width_mm = kMarkerWidthUnits * unit_mm;
  m.height_mm = kMarkerHeightUnits * unit_mm;
  m.center_mm = {origin_mm.x + m.width_mm / 2, origin_mm.y + m.height_mm / 2};
  for (const DotPlacement& d : dot_placements(code))
    m.dots.push_back({d.bar, d.index, m.to_paper_mm(d.center_units)});
  return m;
}

}  // namespace

std::string_view to_string(Face face) {
  return face == Face::kFront ? "front" : "back";
}

std::optional<SheetSpec> paper_from_name(std::string_view name, SheetSpec base) {
  if (name == "a4") {
    base.width_mm = 210, base.height_mm = 297;
  } else if (name == "a3") {
    base.width_mm = 297, base.height_mm = 420;
  } else if (name == "letter") {
    base.width_mm = 215.9, base.height_mm = 279.4;
  } else {
    if (name.ends_with("_mm")) name.remove_suffix(3);
    const auto wh = parse_pair(name);
    if (!wh) return std::nullopt;
    base.width_mm = wh->first, base.height_mm = wh->second;
  }
  return base;
}

std::optional<SheetSpec> grid_from_name(std::string_view name, SheetSpec base) {
  const auto cr = parse_pair(name);
  if (!cr || cr->first != std::floor(cr->first) || cr->second != std::floor(cr->second))
    return std::nullopt;
  // Anything beyond int is malformed; SheetLayout::make rejects grids above the code count.
  constexpr double kMaxCount = 1e6;
  if (cr->first > kMaxCount || cr->second > kMaxCount) return std::nullopt;
  base.cols = static_cast<int>(cr->first);
  base.rows = static_cast<int>(cr->second);
  return base;
}

Point2 PlacedMarker::to_paper_mm(Point2 local_units) const {
  const double unit = width_mm / kMarkerWidthUnits;
  return {origin_mm.x + local_units.x * unit, origin_mm.y + local_units.y * unit};
}

SheetLayout SheetLayout::make(const SheetSpec& spec) {
  if (spec.cols < 1 || spec.rows < 1)
    throw std::invalid_argument("sheet grid must have at least one column and one row");
  const long long cells = static_cast<long long>(spec.cols) * spec.rows;  // no int overflow
  if (cells > kValidCodeCount)
    throw std::invalid_argument("a sheet holds at most " + std::to_string(kValidCodeCount) +
                                " distinct markers, the grid asks for " + std::to_string(cells));
  const double fit_x =
      spec.width_mm / (kMarkerWidthUnits * spec.cols + kMinGapUnits * (spec.cols + 1));
  const double fit_y =
      spec.height_mm / (kMarkerHeightUnits * spec.rows + kMinGapUnits * (spec.rows + 1));
  const double unit = std::floor(std::min(fit_x, fit_y) * 10.0) / 10.0;
  if (unit < 0.5)
    throw std::invalid_argument("paper too small for the grid: marker units below 0.5 mm");

  SheetLayout layout;
  layout.spec_ = spec;
  layout.unit_mm_ = unit;
  const double w = kMarkerWidthUnits * unit, h = kMarkerHeightUnits * unit;
  const double gap_x = (spec.width_mm - w * spec.cols) / (spec.cols + 1);
  const double gap_y = (spec.height_mm - h * spec.rows) / (spec.rows + 1);
  layout.first_origin_mm_ = {gap_x, gap_y};
  layout.pitch_mm_ = {w + gap_x, h + gap_y};
  const auto codes = valid_codes_by_preference();
  for (int row = 0; row < spec.rows; ++row)
    for (int col = 0; col < spec.cols; ++col) {
      const Point2 origin{gap_x + col * layout.pitch_mm_.x, gap_y + row * layout.pitch_mm_.y};
      layout.markers_.push_back(place(codes[row * spec.cols + col], col, row, origin, unit));
    }
  return layout;
}

const PlacedMarker* SheetLayout::find(int id) const {
  for (const auto& m : markers_)
    if (m.id == id) return &m;
  return nullptr;
}

bool SheetLayout::is_dark(Face face, Point2 p) const {
  bool ink = false;
  const double fc = std::floor((p.x - first_origin_mm_.x) / pitch_mm_.x);
  const double fr = std::floor((p.y - first_origin_mm_.y) / pitch_mm_.y);
  if (fc >= 0 && fr >= 0 && fc < spec_.cols && fr < spec_.rows) {
    const auto& m =
        markers_[static_cast<std::size_t>(fr) * spec_.cols + static_cast<std::size_t>(fc)];
    const double lx = (p.x - m.origin_mm.x) / unit_mm_, ly = (p.y - m.origin_mm.y) / unit_mm_;
    if (lx >= 0 && ly >= 0 && lx < kMarkerWidthUnits && ly < kMarkerHeightUnits) {
      ink = true;  // inside A
      const double in_bar = ly - 1.0;
      const int bar = static_cast<int>(std::floor(in_bar / 4.0));
      if (lx >= 1.0 && lx < 12.0 && bar >= 0 && bar < kBarCount && in_bar - 4.0 * bar < 3.0) {
        ink = false;  // inside B_bar
        const int n = m.code.counts[bar];
        const double dy = ly - (4.0 * bar + 2.0);
        if (dy >= 0 && dy < kDotSizeUnits)
          for (int j = 0; j < n; ++j) {
            const double dx = lx - dot_left_units(n, j);
            if (dx >= 0 && dx < kDotSizeUnits) ink = true;  // inside C_bar,j
          }
      }
    }
  }
  return face == Face::kFront ? ink : !ink;
}

std::string SheetLayout::to_json() const {
  using nlohmann::json;
  json markers = json::array();
  for (const auto& m : markers_) {
    json dots = json::array();
    for (const auto& d : m.dots)
      dots.push_back(
          {{"bar", d.bar}, {"index", d.index}, {"center_mm", {d.center_mm.x, d.center_mm.y}}});
    markers.push_back({{"id", m.id},
                       {"code", m.code.counts},
                       {"center_mm", {m.center_mm.x, m.center_mm.y}},
                       {"size_mm", {m.width_mm, m.height_mm}},
                       {"dots", dots}});
  }
  json doc = {{"paper_mm", {spec_.width_mm, spec_.height_mm}},
              {"grid", {spec_.cols, spec_.rows}},
              {"unit_mm", unit_mm_},
              {"markers", markers}};
  return doc.dump(1);
}

SheetLayout SheetLayout::from_json(std::string_view text) {
  using nlohmann::json;
  const json doc = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) throw std::runtime_error("layout.json is not valid JSON");
  try {
    SheetSpec spec;
    spec.width_mm = doc.at("paper_mm").at(0).get<double>();
    spec.height_mm = doc.at("paper_mm").at(1).get<double>();
    spec.cols = doc.at("grid").at(0).get<int>();
    spec.rows = doc.at("grid").at(1).get<int>();
    SheetLayout layout;
    layout.spec_ = spec;
    const auto& markers = doc.at("markers");
    if (!markers.is_array() || markers.empty())
      throw std::runtime_error("layout.json has no markers");
    if (spec.cols < 1 || spec.rows < 1 || spec.cols > kValidCodeCount ||
        spec.rows > kValidCodeCount)
      throw std::runtime_error("layout.json: bad grid");
    if (static_cast<int>(markers.size()) != spec.cols * spec.rows)
      throw std::runtime_error("layout.json: grid and marker count disagree");
    for (std::size_t k = 0; k < markers.size(); ++k) {
      const auto& jm = markers[k];
      MarkerCode code;
      for (int i = 0; i < kBarCount; ++i)
        code.counts[i] = jm.at("code").at(i).get<int>();
      if (!is_valid_code(code) || marker_id(code) != jm.at("id").get<int>())
        throw std::runtime_error("layout.json: marker " + std::to_string(k) +
                                 " has an invalid code");
      const double w = jm.at("size_mm").at(0).get<double>();
      const double cx = jm.at("center_mm").at(0).get<double>();
      const double cy = jm.at("center_mm").at(1).get<double>();
      const double unit = w / kMarkerWidthUnits;
      const Point2 origin{cx - w / 2, cy - kMarkerHeightUnits * unit / 2};
      const int col = static_cast<int>(k) % spec.cols, row = static_cast<int>(k) / spec.cols;
      layout.markers_.push_back(place(code, col, row, origin, unit));
    }
    // Grid parameters for the point query, from the first markers.
    const auto& m0 = layout.markers_.front();
    layout.unit_mm_ = m0.width_mm / kMarkerWidthUnits;
    layout.first_origin_mm_ = m0.origin_mm;
    layout.pitch_mm_ = {
        spec.cols > 1 ? layout.markers_[1].origin_mm.x - m0.origin_mm.x : spec.width_mm,
        spec.rows > 1 ? layout.markers_[spec.cols].origin_mm.y - m0.origin_mm.y : spec.height_mm};
    return layout;
  } catch (const json::exception& e) {
    throw std::runtime_error(text::one_line(std::string("layout.json: ") + e.what()));
  }
}

}  // namespace papertrack::markers

namespace papertrack::markers {

SheetLayout SheetLayout::read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return from_json(text.str());
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
}

}  // namespace papertrack::markers
