#pragma once
// What a real camera adds to a rendered frame: occluders in front of the sheet, uneven light,
// optical blur and sensor noise. Every effect works in place on CV_32FC1 grey levels (preferred:
// no rounding between effects) or on CV_8UC1 (each effect rounds and saturates), and is
// deterministic: the only randomness is the noise, drawn from std::mt19937 seeded by the caller.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "papertrack/markers/marker_geometry.hpp"

namespace papertrack::sim {

using markers::Point2;

/// Rounds and saturates grey levels to CV_8UC1 (a CV_8UC1 input is copied).
cv::Mat to_grey8(const cv::Mat& image);

/// Gaussian blur of standard deviation sigma_px (none for sigma_px <= 0), borders replicated.
void gaussian_blur(cv::Mat& image, double sigma_px);

/// A camera's point-spread function: a defocus disc of radius defocus_radius_px (exact area
/// coverage per pixel; a point for radius 0) averaged over a straight motion `motion_px` centred
/// on the kernel (the exposure's middle is the image the detector must find), then a Gaussian of
/// sigma_px. Normalised to sum 1; square, odd size, CV_32FC1. Throws std::invalid_argument for a
/// negative or non-finite argument or a kernel over 1023 px.
cv::Mat point_spread_kernel(double sigma_px, Point2 motion_px, double defocus_radius_px);
/// The half size of point_spread_kernel(): ceil(4 sigma + motion / 2 + defocus radius) + 1.
int point_spread_radius_px(double sigma_px, Point2 motion_px, double defocus_radius_px);
/// Convolves with point_spread_kernel() (borders replicated); nothing for an identity kernel.
void camera_blur(cv::Mat& image, double sigma_px, Point2 motion_px, double defocus_radius_px);

/// Adds independent zero-mean Gaussian noise to every pixel, of variance sigma_grey^2 +
/// shot_noise_gain * max(grey, 0) (read noise and photon noise). The normal deviates come from
/// std::mt19937(seed) by the Box-Muller transform (not std::normal_distribution, whose output
/// differs between standard libraries).
void add_gaussian_noise(cv::Mat& image, double sigma_grey, std::uint32_t seed,
                        double shot_noise_gain = 0.0);

/// Light falling off across the frame: pixels are multiplied by a gain that is 1 at the brightest
/// corner and 1 / ratio at the opposite one, falling exponentially along `direction_deg` (the
/// direction from bright to dark, from image x towards image y), so that any two points a
/// fraction t of the frame's extent apart along it differ by ratio^t.
struct IlluminationGradient {
  double ratio = 1.0;  // >= 1
  double direction_deg = 0.0;
};
void apply_illumination(cv::Mat& image, const IlluminationGradient& gradient);
/// The gains apply_illumination multiplies by, separable: gain(x, y) = column[x] * row[y] (all 1
/// for ratio 1 or a single pixel); for renderers that light the frame while they draw it.
struct IlluminationGains {
  std::vector<double> column;  // width_px
  std::vector<double> row;     // height_px
};
IlluminationGains illumination_gains(const IlluminationGradient& gradient, int width_px,
                                     int height_px);

/// Something between camera and sheet: the union of polygons (pixel coordinates, any
/// orientation), of one grey level, drawn with exact area anti-aliasing.
struct Occluder {
  std::vector<std::vector<Point2>> polygons_px;
  double grey = 0.0;
};
/// A disc, as a regular polygon with vertices at most about a pixel apart and the disc's area.
Occluder disc_occluder(Point2 center_px, double radius_px, double grey);
/// A hand-like blob: an elliptic palm `palm_width_px` wide, four rounded fingers and a thumb,
/// the fingers pointing along `pointing_deg` (0 = image up, positive turning towards image x).
Occluder hand_occluder(Point2 palm_center_px, double palm_width_px, double pointing_deg,
                       double grey);
void draw_occluder(cv::Mat& image, const Occluder& occluder);

/// A camera's effects in their physical order: occluders (in the scene), illumination (on the
/// scene), blur (motion, defocus and optics: camera_blur), noise (sensor).
struct ImageEffects {
  std::vector<Occluder> occluders;
  IlluminationGradient illumination;
  double blur_sigma_px = 0.0;
  Point2 motion_blur_px{0.0, 0.0};  // image motion during the exposure
  double defocus_radius_px = 0.0;   // radius of the defocus disc
  double noise_sigma_grey = 0.0;
  double shot_noise_gain = 0.0;  // photon noise: variance grows by this times the grey level
  std::uint32_t noise_seed = 1;
};
void apply_effects(cv::Mat& image, const ImageEffects& effects);

}  // namespace papertrack::sim
