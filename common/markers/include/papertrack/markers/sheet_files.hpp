#pragma once
// The sheet generator's output folder: front.png, back.png, sheet.pdf and layout.json
// (docs/services/sheet.md).

#include <filesystem>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/markers/sheet_render.hpp"

namespace papertrack::markers {

struct SheetFiles {
  std::filesystem::path front_png;
  std::filesystem::path back_png;
  std::filesystem::path sheet_pdf;
  std::filesystem::path layout_json;
};

/// The four paths inside `dir`.
SheetFiles sheet_file_paths(const std::filesystem::path& dir);

/// Creates `dir` (and parents) if needed and writes the four files. Throws std::invalid_argument
/// for a bad dpi or an image too large (face_image_size), std::runtime_error (including
/// std::filesystem::filesystem_error) when the folder or a file cannot be written.
SheetFiles write_sheet_files(const SheetLayout& layout, const std::filesystem::path& dir,
                             double dpi = kDefaultDpi);

}  // namespace papertrack::markers
