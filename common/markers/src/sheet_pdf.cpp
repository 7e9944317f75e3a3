#include "papertrack/markers/sheet_pdf.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace papertrack::markers {
namespace {

constexpr double kPointsPerMm = 72.0 / 25.4;

// Locale-independent fixed-point number, trailing zeros trimmed ("12.5", "0", "-3.25").
std::string num(double value, int decimals = 4) {
  std::array<char, 64> buf{};
  const auto [end, ec] =
      std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::fixed, decimals);
  if (ec != std::errc()) throw std::runtime_error("sheet.pdf: number out of range");
  std::string s(buf.data(), end);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0')
      s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

// Builds the file object by object, remembering byte offsets for the xref table.
class PdfWriter {
 public:
  PdfWriter() {
    // The comment with bytes >= 128 marks the file as binary for transfer tools.
    out_ = "%PDF-1.4\n%\xE2\xE3\xCF\xD3\n";
  }

  /// Reserves the next object number.
  int reserve() {
    offsets_.push_back(0);
    return static_cast<int>(offsets_.size());
  }

  void object(int number, const std::string& body) {
    offsets_[number - 1] = out_.size();
    out_ += std::to_string(number) + " 0 obj\n" + body + "\nendobj\n";
  }

  void stream(int number, const std::string& data) {
    object(number,
           "<< /Length " + std::to_string(data.size()) + " >>\nstream\n" + data + "\nendstream");
  }

  std::string finish(int root, int info) {
    const std::size_t xref = out_.size();
    out_ += "xref\n0 " + std::to_string(offsets_.size() + 1) + "\n";
    out_ += "0000000000 65535 f \n";
    for (const std::size_t offset : offsets_) {
      std::array<char, 32> entry{};
      std::snprintf(entry.data(), entry.size(), "%010zu 00000 n \n", offset);
      out_ += entry.data();
    }
    out_ += "trailer\n<< /Size " + std::to_string(offsets_.size() + 1) + " /Root " +
            std::to_string(root) + " 0 R /Info " + std::to_string(info) + " 0 R >>\nstartxref\n" +
            std::to_string(xref) + "\n%%EOF\n";
    return std::move(out_);
  }

 private:
  std::string out_;
  std::vector<std::size_t> offsets_;  // of objects 1..n
};

}  // namespace

std::string pdf_page_content(const FaceArtwork& art) {
  std::string s;
  // View millimetres (y down from the top) -> points (y up from the bottom).
  s += "q\n" + num(kPointsPerMm, 9) + " 0 0 " + num(-kPointsPerMm, 9) + " 0 " +
       num(art.height_mm * kPointsPerMm, 6) + " cm\n";
  const auto colour = [&](bool dark) { s += dark ? "0 g\n" : "1 g\n"; };
  const auto rect = [&](const Rect2& r) {
    s += num(r.x0) + " " + num(r.y0) + " " + num(r.x1 - r.x0) + " " + num(r.y1 - r.y0) + " re\n";
  };
  // The background covers the whole page, white included: a viewer's page colour is not ours.
  colour(art.background_dark);
  rect({0, 0, art.width_mm, art.height_mm});
  s += "f\n";
  for (std::size_t k = 0; k < art.rects.size(); ++k) {
    const bool dark = art.rects[k].dark;
    if (k == 0 || art.rects[k - 1].dark != dark) colour(dark);
    rect(art.rects[k].rect_mm);
    if (k + 1 == art.rects.size() || art.rects[k + 1].dark != dark) s += "f\n";
  }
  s += "Q\n";
  return s;
}

std::string sheet_pdf(const SheetLayout& layout) {
  const SheetSpec& spec = layout.spec();
  PdfWriter pdf;
  const int catalog = pdf.reserve(), pages = pdf.reserve(), info = pdf.reserve();
  const std::string media_box =
      "[0 0 " + num(spec.width_mm * kPointsPerMm) + " " + num(spec.height_mm * kPointsPerMm) + "]";
  std::string kids;
  std::vector<std::pair<int, int>> page_objects;  // (page, contents)
  for (const Face face : {Face::kFront, Face::kBack}) {
    const int page = pdf.reserve(), contents = pdf.reserve();
    page_objects.emplace_back(page, contents);
    kids += (kids.empty() ? "" : " ") + std::to_string(page) + " 0 R";
    pdf.stream(contents, pdf_page_content(face_artwork(layout, face)));
  }
  for (const auto& [page, contents] : page_objects)
    pdf.object(page, "<< /Type /Page /Parent " + std::to_string(pages) + " 0 R /MediaBox " +
                         media_box + " /Resources << >> /Contents " + std::to_string(contents) +
                         " 0 R >>");
  pdf.object(catalog, "<< /Type /Catalog /Pages " + std::to_string(pages) + " 0 R >>");
  pdf.object(pages, "<< /Type /Pages /Kids [" + kids + "] /Count 2 >>");
  pdf.object(info,
             "<< /Title (papertrack marker sheet: page 1 front, page 2 back for long-edge "
             "duplex) /Producer (papertrack-sheet) >>");
  return pdf.finish(catalog, info);
}

void write_sheet_pdf(const SheetLayout& layout, const std::filesystem::path& path) {
  const std::string bytes = sheet_pdf(layout);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw std::runtime_error("cannot open " + path.string() + " for writing");
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.close();
  if (!file) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace papertrack::markers
