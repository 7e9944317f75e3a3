#pragma once
// The order people expect of numbered names: "cam2" before "cam10", "frame_9.png" before
// "frame_10.png". Camera ids of a rig and the files of an image folder are sorted with it.

#include <string_view>

namespace papertrack::text {

/// "cam2" < "cam10": digit runs compare as numbers, the rest byte by byte; of equal numbers the
/// one with fewer leading zeros comes first ("1" < "01").
bool natural_less(std::string_view a, std::string_view b);

}  // namespace papertrack::text
