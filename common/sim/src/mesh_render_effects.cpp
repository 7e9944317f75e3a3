#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "mesh_render_internal.hpp"
#include "papertrack/sim/image_effects.hpp"

namespace papertrack::sim::detail {

// The gains of apply_illumination (image_effects.hpp), in the frame's single precision.
void illumination_gains(const IlluminationGradient& g, cv::Size size, std::vector<float>& column,
                        std::vector<float>& row) {
  const IlluminationGains gains = sim::illumination_gains(g, size.width, size.height);
  column.assign(gains.column.begin(), gains.column.end());
  row.assign(gains.row.begin(), gains.row.end());
}

// Optics, defocus and motion over the scene box; the buffer around it holds the table the kernel
// reads.
cv::Mat blur(Frame& f, const FrameEffects& effects, const cv::Rect& scene, int radius) {
  const double sigma = effects.blur_sigma_px;
  cv::Mat out = f.s.blurred(scene);  // of the output's size and type: OpenCV writes into it
  const double defocus = effects.defocus_radius_px >= 0.1 ? effects.defocus_radius_px : 0.0;
  if (effects.motion_blur_px.norm() > 1e-3 || defocus > 0) {
    // The exposure's mean over the motion (centred) of the defocus disc, spread by the optics.
    const cv::Mat kernel = point_spread_kernel(
        sigma, {effects.motion_blur_px.x(), effects.motion_blur_px.y()}, defocus);
    CV_Assert(kernel.rows == 2 * radius + 1);
    cv::filter2D(f.s.frame(scene), out, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  } else if (sigma > 0) {
    cv::GaussianBlur(f.s.frame(scene), out, cv::Size(2 * radius + 1, 2 * radius + 1), sigma, sigma,
                     cv::BORDER_REPLICATE);
  } else {
    out = f.s.frame(scene);
  }
  return out;
}

}  // namespace papertrack::sim::detail
