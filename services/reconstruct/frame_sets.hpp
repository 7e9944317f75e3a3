#pragma once
// The inputs of papertrack-reconstruct: frames, each one image per camera of the rig, from image
// sets (a folder with <camera>.<ext> files) or sequence folders (papertrack-sim render:
// <camera>/<frame:06d>.png under the folder).

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace papertrack::reconstruct {

/// One frame: for each camera id that has an image, its file.
struct FrameSet {
  std::string name;  // "<folder>" for an image set, "<folder>/<frame file stem>" in a sequence
  std::map<std::string, std::filesystem::path> images;
};

struct FrameSetError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// True for a file name that an image set or sequence may hold: .png .pgm .jpg .jpeg .tif .tiff
/// .bmp, any case (papertrack-reconstruct and papertrack-calibrate read the same layouts).
bool is_image_file(const std::filesystem::path& path);

/// The frames of one argument, in order. A folder with a sub-folder named after one of the
/// cameras is a sequence: its frames are the file names found in the camera folders (sorted
/// naturally), each with the cameras that have that file. Otherwise the folder is one image set:
/// files named <camera>.png|.pgm|.jpg|.jpeg|.tif|.tiff|.bmp. Throws FrameSetError naming the
/// argument when it is not a folder or holds no image of any camera.
std::vector<FrameSet> frame_sets_of(const std::filesystem::path& argument,
                                    const std::vector<std::string>& camera_ids);

}  // namespace papertrack::reconstruct
