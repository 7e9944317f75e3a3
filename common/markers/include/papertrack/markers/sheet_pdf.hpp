#pragma once
// sheet.pdf: the print file of a sheet, written directly (PDF 1.4, vector rectangles only).
//
// Page 1 is the front face. Page 2 is the back face pre-mirrored for a long-edge duplex print:
// it shows exactly what back.png shows (the back seen from behind, colours inverted), so that
// each back dot lands behind its front dot. Page size is the paper size (points = mm / 25.4 * 72).
// Print at 100 % ("actual size"), never "fit to page".

#include <filesystem>
#include <string>

#include "papertrack/markers/sheet_artwork.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::markers {

/// The page content stream of one face: rectangles in view millimetres under a transform to
/// PDF points with y up; runs of one colour are filled as one path (`re` ... `f`).
std::string pdf_page_content(const FaceArtwork& art);

/// The complete two-page file, as bytes.
std::string sheet_pdf(const SheetLayout& layout);

/// Writes sheet_pdf(layout) to `path`; throws std::runtime_error if the file cannot be written.
void write_sheet_pdf(const SheetLayout& layout, const std::filesystem::path& path);

}  // namespace papertrack::markers
