#pragma once
// Renders the synthetic world (world_state.hpp) as one calibrated camera sees it: the 8-bit grey
// frames every service and every accuracy figure of the project is tested on (docs/renderer.md).
//
// What a frame shows: a plain table; the sheet, both faces textured with the layout's own face
// images (markers::render_face), the face that points at the camera; the hands' capsules in front
// of or behind the sheet; all seen through the camera's lens distortion. Light: Lambert shading
// from a direction plus ambient light, an illumination gradient across the frame, then optical
// blur, optional motion blur and sensor noise. The same world, camera, effects and seed always
// give the same frame, bit for bit.
//
// Method, briefly (the reasons and the measured accuracy are in docs/renderer.md):
// - The sheet: the world's node grid, its cells subdivided where they exceed
//   RenderOptions::max_cell_mm (new vertices on the bilinear surface, SheetMesh::point_m), two
//   triangles per cell, projected with the lens distortion and rasterised with a z-buffer in
//   distorted pixel space. Paper coordinates are interpolated perspective-correctly; over a 5 mm
//   cell the straight-edge approximation of the distortion stays below 0.002 px on the default
//   rig. Each triangle shows the face whose side the camera is on.
// - Texture: each face image is a summed-area table, so every pixel takes the exact mean of the
//   texture over a paper-space box as large as the pixel's footprint (a box filter, like a
//   camera pixel's, centred on the pixel's paper point: no aliasing and no centroid bias).
// - Capsules are ray-cast exactly through a per-camera table of the undistorted pixel rays;
//   their outlines are anti-aliased by coverage from the ray's distance to the silhouette.
// - Pixels that the sheet's outline or a fold's silhouette crosses are re-rendered from
//   edge_samples_per_axis^2 sub-pixel samples (anti-aliasing).
// - Everything outside the box around the sheet and the hands is table: only that box is
//   rendered and blurred in floating point; the noise pass writes the whole frame.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "papertrack/geometry/camera.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

/// How the renderer is built; fixed for its lifetime.
struct RenderOptions {
  /// Resolution of the face textures. Each texel's area is integrated exactly, so texels add a
  /// box blur of one texel (0.254 mm at 100 dpi: 0.4 px at 0.9 m, 0.7 px at 0.5 m from the
  /// default rig's cameras; centroid accuracy does not depend on it, docs/renderer.md).
  double texture_dpi = 100.0;
  /// Largest render-mesh cell side: larger cells of the world's mesh are subdivided. >= 0.5.
  double max_cell_mm = 5.0;
  /// n: the sheet's edge pixels average n x n sub-pixel samples (n^2 + 1 coverage levels).
  /// 1..16.
  int edge_samples_per_axis = 4;
  /// Grey levels of bare paper and ink where the face faces straight up (the light's reference).
  double paper_white_grey = 220.0;
  double ink_grey = 30.0;
  /// Cameras (distinct intrinsics) whose ray tables are kept; the oldest is dropped beyond.
  int max_cached_cameras = 8;
};

/// What the light, the lens and the sensor do to one frame.
struct FrameEffects {
  /// Direction towards the light in the world frame (any length > 0). A surface's grey is its
  /// grey facing straight up times (ambient + (1 - ambient) max(0, n.l)) / (ambient + (1 -
  /// ambient) max(0, z.l)): grey levels in the world (table, paper, hands) are those of a surface
  /// facing up; tilted parts turn darker or brighter, the underside of a lifted sheet is lit by
  /// the ambient share only. No shadows are cast.
  Eigen::Vector3d light_direction_world = Eigen::Vector3d(0.3, -0.2, 1.0);
  double ambient = 0.4;  // share of ambient light, in (0, 1]
  /// Light falling off across the frame: the same gain as apply_illumination() (image_effects.hpp).
  IlluminationGradient illumination;
  /// Optics: Gaussian blur of this standard deviation (none when 0).
  double blur_sigma_px = 0.0;
  /// Image motion during the exposure, pixels: the frame is averaged along this vector (centred),
  /// as if everything moved uniformly. Zero for none.
  Eigen::Vector2d motion_blur_px = Eigen::Vector2d::Zero();
  /// Defocus: the frame spread by a disc of this radius (pixels; none when below 0.1), one for
  /// the whole frame (geometry::PinholeCamera::defocus_radius_px of the sheet's depth).
  double defocus_radius_px = 0.0;
  /// Sensor noise, added last: a zero-mean, near-Gaussian deviate per pixel (a sum of 8 uniform
  /// deviates from a counter-based hash of seed and pixel), with variance noise_sigma_grey^2 +
  /// shot_noise_gain * grey (read noise and photon noise).
  double noise_sigma_grey = 0.0;
  double shot_noise_gain = 0.0;
};

/// Counts of one render, for benchmarks and tests.
struct RenderStats {
  int triangles = 0;        // render-mesh triangles in front of the camera
  int triangles_drawn = 0;  // of those, not degenerate and near the image
  int capsules_drawn = 0;   // capsules near the image
  int edge_pixels = 0;      // pixels on the sheet's outline and silhouettes, re-sampled
  cv::Rect scene_box;       // the part of the frame rendered in floating point
};

/// Renders WorldStates for any camera. Holds the face textures of one sheet layout (built once,
/// ~14 MB at 100 dpi, shared by copies) and a ray table per camera intrinsics (built on that
/// camera's first frame: ~10 MB and ~0.1 s for 1280 x 960). Copies are independent apart from
/// the shared, immutable textures and ray tables; one object must not render from two threads
/// at once (it reuses its scratch buffers), two objects may.
class MeshRenderer {
 public:
  /// Throws std::invalid_argument for options out of range or a texture too large for the
  /// summed-area table (more than 16 million texels: lower texture_dpi).
  explicit MeshRenderer(const markers::SheetLayout& layout, RenderOptions options = {});

  /// The camera's frame of the world, CV_8UC1 of the camera's image size (rounded, saturated).
  /// Throws std::invalid_argument when the world does not fit the layout (sheet size) or is
  /// malformed (see SheetMesh), a capsule has a radius <= 0 or a value is not finite, or the
  /// effects are out of range.
  cv::Mat render(const WorldState& world, const geometry::PinholeCamera& camera,
                 const FrameEffects& effects, std::uint32_t seed);
  /// The same into `out`: created as CV_8UC1 of the camera's size, its memory reused when it
  /// already is one (a frame source's own buffer: no image allocated per frame). `out` must not
  /// share its memory with an image anybody still reads.
  void render(const WorldState& world, const geometry::PinholeCamera& camera,
              const FrameEffects& effects, std::uint32_t seed, cv::Mat& out);
  /// The same frame before rounding: CV_32FC1 grey levels.
  cv::Mat render_f32(const WorldState& world, const geometry::PinholeCamera& camera,
                     const FrameEffects& effects, std::uint32_t seed);
  /// One exposure of a moving world (CV_8UC1): the mean of the sub-frames' scenes (the world at
  /// instants spread over the exposure), each rendered with `effects` but without noise, then the
  /// sensor's noise once. One sub-frame is render(). Throws like render() and
  /// std::invalid_argument for no sub-frame.
  cv::Mat render_exposure(std::span<const WorldState> sub_frames,
                          const geometry::PinholeCamera& camera, const FrameEffects& effects,
                          std::uint32_t seed);
  /// The same into `out`, as render(..., out).
  void render_exposure(std::span<const WorldState> sub_frames,
                       const geometry::PinholeCamera& camera, const FrameEffects& effects,
                       std::uint32_t seed, cv::Mat& out);

  const RenderOptions& options() const { return options_; }
  const markers::SheetSpec& sheet() const;
  /// Counts of the latest render.
  const RenderStats& last_stats() const { return stats_; }

  struct Textures;  // the two faces' summed-area tables
  struct RayTable;  // one camera's undistorted pixel rays
  struct Scratch;   // per-frame buffers, reused

 private:
  template <class Out>
  void render_impl(const WorldState& world, const geometry::PinholeCamera& camera,
                   const FrameEffects& effects, std::uint32_t seed, cv::Mat& out);
  const RayTable& rays_for(const geometry::PinholeCamera& camera);

  RenderOptions options_;
  std::shared_ptr<const Textures> textures_;
  std::vector<std::shared_ptr<const RayTable>> rays_;  // most recently used last
  std::unique_ptr<Scratch> scratch_;                   // a copy gets its own
  RenderStats stats_;

 public:
  MeshRenderer(const MeshRenderer& other);
  MeshRenderer& operator=(const MeshRenderer& other);
  MeshRenderer(MeshRenderer&&) noexcept;
  MeshRenderer& operator=(MeshRenderer&&) noexcept;
  ~MeshRenderer();
};

}  // namespace papertrack::sim
