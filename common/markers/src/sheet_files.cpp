#include "papertrack/markers/sheet_files.hpp"

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

#include "papertrack/markers/sheet_pdf.hpp"

namespace papertrack::markers {
namespace {

void write_png(const cv::Mat& image, const std::filesystem::path& path) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write " + path.string() + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

SheetFiles sheet_file_paths(const std::filesystem::path& dir) {
  return {dir / "front.png", dir / "back.png", dir / "sheet.pdf", dir / "layout.json"};
}

SheetFiles write_sheet_files(const SheetLayout& layout, const std::filesystem::path& dir,
                             double dpi) {
  face_image_size(layout.spec(), dpi);  // reject a bad dpi before touching the disk
  std::filesystem::create_directories(dir);
  if (!std::filesystem::is_directory(dir))
    throw std::runtime_error(dir.string() + " is not a directory");
  const SheetFiles files = sheet_file_paths(dir);

  {
    std::ofstream json(files.layout_json, std::ios::trunc);
    json << layout.to_json() << '\n';
    json.close();
    if (!json) throw std::runtime_error("cannot write " + files.layout_json.string());
  }
  write_sheet_pdf(layout, files.sheet_pdf);
  // One face at a time: a large image is only held once.
  write_png(render_face(layout, Face::kFront, dpi), files.front_png);
  write_png(render_face(layout, Face::kBack, dpi), files.back_png);
  return files;
}

}  // namespace papertrack::markers
