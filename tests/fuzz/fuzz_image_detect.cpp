// Image bytes as a camera folder or `papertrack-detect` gives them: decoded to grey (PNG, JPEG,
// PGM, TIFF, BMP, ...), then detected. Every outcome is an image or a one-line error; every
// detection names a marker the codes allow, with finite centres inside the image.
#include <opencv2/core.hpp>
#include <vector>

#include "fuzz_support.hpp"
#include "papertrack/markers/codes.hpp"
#include "papertrack/vision/image_io.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

using namespace papertrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // One thread: OpenCV's pool would run decoding and filtering beside libFuzzer's one thread.
  static const bool single_threaded = (cv::setNumThreads(1), true);
  (void)single_threaded;
  const vision::GreyImageResult grey =
      vision::decode_grey_image(std::vector<unsigned char>(data, data + size));
  if (!grey.ok()) {
    fuzz::expect_one_line(grey.error);
    return 0;
  }
  if (grey.image.type() != CV_8UC1 || grey.image.empty()) fuzz::broken("decoded image not grey");
  static vision::MarkerDetector detector;
  for (const vision::DetectedMarker& m : detector.detect(vision::view_of(grey.image))) {
    if (m.id < 0 || m.id >= markers::kIdCount) fuzz::broken("marker id out of range");
    const bool inside = m.center_px.x >= -1 && m.center_px.y >= -1 &&
                        m.center_px.x <= grey.image.cols && m.center_px.y <= grey.image.rows;
    if (!inside) fuzz::broken("marker centre outside the image");
  }
  return 0;
}
