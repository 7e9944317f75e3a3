// Reading image files: complete JPEG and PNG files of every common form are read, truncated ones
// are refused with one line, whatever surrounds the image data.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "papertrack/vision/image_io.hpp"

namespace papertrack::vision {
namespace {

using Bytes = std::vector<unsigned char>;

cv::Mat test_picture(int width, int height) {
  cv::Mat noise(height, width, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, {0, 0}, 2.0);
  cv::rectangle(noise, {width / 4, height / 4}, {width / 2, height / 2}, {0, 0, 0}, cv::FILLED);
  return noise;
}

Bytes encode(const cv::Mat& image, const std::string& ext, const std::vector<int>& params = {}) {
  Bytes bytes;
  EXPECT_TRUE(cv::imencode(ext, image, bytes, params));
  return bytes;
}

// Every JPEG form OpenCV's encoder writes: qualities, progressive, optimised Huffman tables,
// restart markers, a chroma quality of its own, grey and colour.
TEST(DecodeGreyImage, ReadsEveryJpegFormOpenCvWrites) {
  const cv::Mat colour = test_picture(320, 240);
  cv::Mat grey;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  const std::vector<std::vector<int>> forms = {
      {cv::IMWRITE_JPEG_QUALITY, 10},
      {cv::IMWRITE_JPEG_QUALITY, 75},
      {cv::IMWRITE_JPEG_QUALITY, 100},
      {cv::IMWRITE_JPEG_PROGRESSIVE, 1},
      {cv::IMWRITE_JPEG_OPTIMIZE, 1},
      {cv::IMWRITE_JPEG_RST_INTERVAL, 1},
      {cv::IMWRITE_JPEG_PROGRESSIVE, 1, cv::IMWRITE_JPEG_RST_INTERVAL, 3},
      {cv::IMWRITE_JPEG_CHROMA_QUALITY, 40},
  };
  for (const cv::Mat& image : {grey, colour}) {
    for (const auto& form : forms) {
      const GreyImageResult r = decode_grey_image(encode(image, ".jpg", form));
      ASSERT_TRUE(r.ok()) << r.error << " (form " << form[0] << "=" << form[1] << ")";
      EXPECT_EQ(r.image.cols, 320);
      EXPECT_EQ(r.image.rows, 240);
      // The decoded picture is the picture (JPEG loss aside), not a partial decode.
      EXPECT_LT(cv::norm(r.image, grey, cv::NORM_L1) / static_cast<double>(grey.total()), 12.0);
    }
  }
}

TEST(DecodeGreyImage, RefusesTruncatedJpegAndPngAtAnyCut) {
  const cv::Mat image = test_picture(200, 150);
  for (const Bytes& whole :
       {encode(image, ".jpg"), encode(image, ".jpg", {cv::IMWRITE_JPEG_PROGRESSIVE, 1}),
        encode(image, ".png")}) {
    ASSERT_TRUE(decode_grey_image(whole).ok());
    for (const double keep : {0.1, 0.5, 0.9}) {
      const Bytes cut(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(
                                                         keep * static_cast<double>(whole.size())));
      const GreyImageResult r = decode_grey_image(cut);
      EXPECT_FALSE(r.ok()) << "kept " << keep;
      EXPECT_NE(r.error.find("truncated"), std::string::npos) << r.error;
    }
    // Only the final marker missing.
    const Bytes almost(whole.begin(), whole.end() - 2);
    EXPECT_FALSE(decode_grey_image(almost).ok());
  }
}

// Bytes after the end of the image (camera trailers, padding) are ignored, as decoders do.
TEST(DecodeGreyImage, ReadsFilesWithTrailingBytes) {
  const cv::Mat image = test_picture(200, 150);
  for (Bytes bytes : {encode(image, ".jpg"), encode(image, ".png")}) {
    bytes.insert(bytes.end(), 300, 0x00);
    EXPECT_TRUE(decode_grey_image(bytes).ok());
  }
}

// An EXIF block with a thumbnail holds a whole JPEG, end marker included: a main image cut short
// after it is still truncated, a complete one is read.
TEST(DecodeGreyImage, AnEmbeddedThumbnailsEndMarkerDoesNotHideATruncation) {
  const Bytes thumbnail = encode(test_picture(40, 30), ".jpg");
  const Bytes main = encode(test_picture(200, 150), ".jpg");
  Bytes app1 = {0xff, 0xe1, 0, 0, 'E', 'x', 'i', 'f', 0, 0};
  app1.insert(app1.end(), thumbnail.begin(), thumbnail.end());
  const std::size_t length = app1.size() - 2;
  app1[2] = static_cast<unsigned char>(length >> 8);
  app1[3] = static_cast<unsigned char>(length & 0xff);
  Bytes with_exif = main;  // APP1 right after SOI
  with_exif.insert(with_exif.begin() + 2, app1.begin(), app1.end());
  const GreyImageResult whole = decode_grey_image(with_exif);
  ASSERT_TRUE(whole.ok()) << whole.error;
  EXPECT_EQ(whole.image.cols, 200);
  const Bytes cut(with_exif.begin(),
                  with_exif.begin() + static_cast<std::ptrdiff_t>(app1.size() + 600));
  EXPECT_FALSE(decode_grey_image(cut).ok());
}

TEST(DecodeGreyImage, RefusesEmptyAndForeignBytes) {
  EXPECT_FALSE(decode_grey_image({}).ok());
  const Bytes text = {'n', 'o', 't', ' ', 'a', 'n', ' ', 'i', 'm', 'a', 'g', 'e'};
  EXPECT_FALSE(decode_grey_image(text).ok());
  const Bytes soi_only = {0xff, 0xd8};
  EXPECT_FALSE(decode_grey_image(soi_only).ok());
}

}  // namespace
}  // namespace papertrack::vision
