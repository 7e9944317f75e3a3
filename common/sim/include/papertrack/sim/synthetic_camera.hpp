#pragma once
// The synthetic camera: a camera::FrameSource that films the simulated world with MeshRenderer,
// for one calibrated camera, at its frame rate, with the ground truth of every frame (docs/sim.md,
// "Camera sources"). Frame k shows the world at simulated time t = k / rate; the same world,
// camera, options and seed give the same frames, bit for bit, on every run.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/camera/frame_source.hpp"
#include "papertrack/camera/pacing.hpp"
#include "papertrack/geometry/camera.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/recent_world.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

/// Where a synthetic camera's world comes from: the state at simulated time t_s, or nothing to
/// end the stream. A scenario answers scenario.at(t_s); a live feed (the simulator's
/// WorldState topic) may ignore t_s and return the latest state it has.
using WorldFeed = std::function<std::optional<WorldState>(double t_s)>;

/// What a plain, decent camera adds: optical blur of 0.7 px, read noise of 2 grey levels and light
/// falling off by 1.5x across the frame (the renderer benchmark's conditions).
FrameEffects typical_camera_effects();

/// One exposure of a camera: the world at instants spread over it and the effects to render
/// them with (render_exposure()).
struct Exposure {
  std::vector<WorldState> sub_frames;
  FrameEffects effects;
};
/// Plans the exposure of `camera` centred on t_s (the capture time: its middle), whose world is
/// `middle`. Motion: the sheet's nodes are projected at t_s -+ exposure_s / 2 (from `feed`, a
/// world known over time: a scenario, or a live feed's RecentWorld; none: the frame shows the
/// instant). A motion that is nearly one image vector over the sheet (all
/// nodes within 1 px of the mean) is the renderer's motion kernel in one render; a sheet that
/// bends or turns fast is split into sub-frames (at most 8, each within 1 px of the mean motion's
/// share), each smeared along its share of the mean motion. Focus: the frame is spread by
/// the camera's defocus disc at the sheet's mean depth (PinholeCamera::defocus_radius_px).
Exposure plan_exposure(const WorldFeed* feed, double t_s, const WorldState& middle,
                       const geometry::PinholeCamera& camera, const FrameEffects& base);
/// The exposure of a live feed's newest state `now` (a feed that knows only the present): `now`
/// goes into `recent`, and the exposure is centred on now.time_s with the motion the last two
/// states show (an instant until there are two).
Exposure plan_live_exposure(RecentWorld& recent, const WorldState& now,
                            const geometry::PinholeCamera& camera, const FrameEffects& base);

struct SyntheticCameraOptions {
  /// Noise seed; frame k uses synthetic_frame_seed(seed, camera id, k).
  std::uint32_t seed = 1;
  FrameEffects effects = typical_camera_effects();
  /// Frames per second; 0 takes the camera's frame_rate_hz (which must then be > 0).
  double rate_hz = 0.0;
  /// Frames to deliver before the end of the stream; 0: no limit (a scenario then stays at its
  /// last state after its duration, as Scenario::at clamps t).
  std::int64_t frame_count = 0;
  /// Deliver frame k no earlier than k / rate after the first (real time, camera::Pacer).
  bool paced = false;
  /// Compute last_truth() for every frame (about 1-2 ms per frame on the 54 x 76 mesh).
  bool with_truth = true;
  GroundTruthOptions truth;
  /// Integrate the camera's exposure and blur by its depth of field (camera.optics(),
  /// plan_exposure()); false renders instants in perfect focus, as before issue 15.
  bool exposure = true;
  /// A feed (the WorldFeed constructor) whose states follow one another in time: the exposure's
  /// motion is what its last two states show (RecentWorld). False: each state is a still (the
  /// calibration board's placements), filmed without motion.
  bool live_motion = true;
  /// The renderer's build options, when the source builds its own renderer.
  RenderOptions render;
};

/// The noise seed of frame `frame` of camera `camera_id`: a hash of the three, so that cameras
/// and frames get independent noise and a run is reproducible.
std::uint32_t synthetic_frame_seed(std::uint32_t seed, const std::string& camera_id,
                                   std::int64_t frame);

class SyntheticCameraSource final : public camera::FrameSource {
 public:
  /// Films a scenario. `renderer`: one built for the same layout to share (copies share its face
  /// textures, which take a while to build); none: the source builds its own from
  /// options.render. Throws camera::FrameSourceError when there is no frame rate, the rate or
  /// frame count is negative or not finite, or the renderer's sheet differs from the layout's;
  /// std::invalid_argument from MeshRenderer for bad render options.
  SyntheticCameraSource(std::shared_ptr<const Scenario> scenario, markers::SheetLayout layout,
                        geometry::PinholeCamera camera, SyntheticCameraOptions options = {},
                        std::optional<MeshRenderer> renderer = std::nullopt);
  /// Films whatever `feed` returns; `feed_name` says what it is in describe() ("live world").
  SyntheticCameraSource(WorldFeed feed, std::string feed_name, markers::SheetLayout layout,
                        geometry::PinholeCamera camera, SyntheticCameraOptions options = {},
                        std::optional<MeshRenderer> renderer = std::nullopt);

  /// Renders the next frame (CV_8UC1 of the camera's size; Frame::stream_time_s is the world's
  /// time_s, capture_time_s the end of the render: its read-out), into a buffer of the source's
  /// own that no earlier frame still holds (a frame's image stays its own while any copy of it
  /// lives; once all are gone its buffer is reused: no image allocated per frame). Nothing after
  /// frame_count frames or when the feed ends. Throws camera::FrameSourceError when the world
  /// cannot be rendered (a malformed state from a live feed, a sheet of another size than the
  /// layout's).
  std::optional<camera::Frame> next() override;
  /// "synthetic:<scenario or feed name> (camera cam0, 1280x960, 15 Hz, seed 1, unpaced)".
  std::string describe() const override;
  double nominal_rate_hz() const override { return rate_hz_; }

  /// The ground truth of the last frame for this camera (FrameTruth::cameras holds it alone);
  /// nullptr before the first frame or without options.with_truth.
  const FrameTruth* last_truth() const { return last_truth_ ? &*last_truth_ : nullptr; }
  /// The world the last frame shows; nullptr before the first frame.
  const WorldState* last_world() const { return last_world_ ? &*last_world_ : nullptr; }

  const geometry::PinholeCamera& camera() const { return camera_; }
  const markers::SheetLayout& layout() const { return layout_; }
  const SyntheticCameraOptions& options() const { return options_; }
  /// The renderer, for sharing its textures with other cameras' sources.
  const MeshRenderer& renderer() const { return renderer_; }

 private:
  WorldFeed feed_;
  bool timed_feed_ = false;  // a scenario: the world at any time, for the exposure's sub-frames
  RecentWorld recent_;       // a live feed: its last two states, for the motion over an exposure
  std::string feed_name_;
  markers::SheetLayout layout_;
  geometry::PinholeCamera camera_;
  SyntheticCameraOptions options_;
  MeshRenderer renderer_;
  double rate_hz_ = 0.0;
  std::int64_t next_frame_ = 0;
  camera::Pacer pacer_;
  std::optional<FrameTruth> last_truth_;
  std::optional<WorldState> last_world_;
  /// The frames' images; as many as were ever held at once (three behind a ReadAheadSource: the
  /// consumer's, the one read ahead, the one being rendered).
  std::vector<cv::Mat> frame_buffers_;
  cv::Mat free_frame_buffer();
};

}  // namespace papertrack::sim
