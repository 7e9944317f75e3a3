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

// Optics and motion over the scene box; the buffer around it holds the table the kernel reads.
cv::Mat blur(Frame& f, const FrameEffects& effects, const cv::Rect& scene, int radius) {
  const double sigma = effects.blur_sigma_px;
  cv::Mat out;
  if (effects.motion_blur_px.norm() > 1e-3) {
    // The exposure's mean over the motion (centred), each position spread by the optics'
    // Gaussian, or splatted bilinearly without it.
    cv::Mat kernel(2 * radius + 1, 2 * radius + 1, CV_32FC1, cv::Scalar(0));
    const double motion = effects.motion_blur_px.norm();
    const int samples = std::max(2, static_cast<int>(std::ceil(motion * 8)));
    for (int q = 0; q < samples; ++q) {
      const double k = (q + 0.5) / samples - 0.5;
      const double mx = k * effects.motion_blur_px.x() + radius;
      const double my = k * effects.motion_blur_px.y() + radius;
      if (sigma > 0) {
        for (int ky = 0; ky <= 2 * radius; ++ky)
          for (int kx = 0; kx <= 2 * radius; ++kx)
            kernel.at<float>(ky, kx) += static_cast<float>(
                std::exp(-((kx - mx) * (kx - mx) + (ky - my) * (ky - my)) / (2 * sigma * sigma)));
      } else {
        const int ix = static_cast<int>(std::floor(mx)), iy = static_cast<int>(std::floor(my));
        const float fx = static_cast<float>(mx - ix), fy = static_cast<float>(my - iy);
        kernel.at<float>(iy, ix) += (1 - fx) * (1 - fy);
        kernel.at<float>(iy, ix + 1) += fx * (1 - fy);
        kernel.at<float>(iy + 1, ix) += (1 - fx) * fy;
        kernel.at<float>(iy + 1, ix + 1) += fx * fy;
      }
    }
    kernel /= cv::sum(kernel)[0];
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
