#include "frame_sets.hpp"

#include <algorithm>
#include <set>

#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/text/natural_order.hpp"

namespace papertrack::reconstruct {
namespace {

namespace fs = std::filesystem;

}  // namespace

bool is_image_file(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const std::set<std::string> kImages = {".png", ".pgm",  ".jpg", ".jpeg",
                                                ".tif", ".tiff", ".bmp"};
  return kImages.count(ext) > 0;
}

std::vector<FrameSet> frame_sets_of(const fs::path& argument,
                                    const std::vector<std::string>& camera_ids) {
  std::error_code ec;
  if (!fs::is_directory(argument, ec))
    throw FrameSetError(argument.string() + ": not a folder (expected an image set or a sequence)");

  // A sequence: camera folders holding numbered frames.
  std::map<std::string, std::map<std::string, fs::path>> by_frame;  // stem -> camera -> file
  bool sequence = false;
  for (const auto& id : camera_ids) {
    const fs::path folder = argument / id;
    if (!fs::is_directory(folder, ec)) continue;
    sequence = true;
    for (const auto& entry : fs::directory_iterator(folder, ec))
      if (entry.is_regular_file() && is_image_file(entry.path()))
        by_frame[entry.path().stem().string()][id] = entry.path();
  }
  std::vector<FrameSet> frames;
  if (sequence) {
    std::vector<std::string> stems;
    for (const auto& [stem, images] : by_frame)
      stems.push_back(stem);
    std::sort(stems.begin(), stems.end(), text::natural_less);
    for (const auto& stem : stems)
      frames.push_back({(argument / stem).string(), by_frame[stem]});
  } else {
    FrameSet set{argument.string(), {}};
    for (const auto& entry : fs::directory_iterator(argument, ec)) {
      if (!entry.is_regular_file() || !is_image_file(entry.path())) continue;
      const std::string stem = entry.path().stem().string();
      if (std::find(camera_ids.begin(), camera_ids.end(), stem) != camera_ids.end())
        set.images[stem] = entry.path();
    }
    if (!set.images.empty()) frames.push_back(std::move(set));
  }
  if (frames.empty()) {
    std::string ids;
    for (const auto& id : camera_ids)
      ids += (ids.empty() ? "" : ", ") + id;
    throw FrameSetError(argument.string() + ": no image of any camera of the rig (" + ids +
                        "): expected <camera>.png files or <camera>/ folders");
  }
  return frames;
}

}  // namespace papertrack::reconstruct
