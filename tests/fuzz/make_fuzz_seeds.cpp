// Writes the seed corpora of tests/fuzz (run once; the output is committed, docs/reliability.md):
//   make_fuzz_seeds <repository folder> <corpus folder>
// Seeds are what the programs meet in use: rendered sheets in each image format, the default
// rig's camera files and the repository's rig folder and launch plans, the standard layout, and
// samples of each fuzzed topic as the converters build them (CDR bytes as on the wire).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "papertrack/dds/cdr.hpp"
#include "papertrack/dds/convert_detections.hpp"
#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/geometry/calibration_io.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "support/paper_states.hpp"

using namespace papertrack;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}
void write(const fs::path& file, const std::vector<std::uint8_t>& bytes) {
  write(file, std::string(bytes.begin(), bytes.end()));
}
std::string read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "make_fuzz_seeds: cannot read %s\n", file.string().c_str());
    std::exit(1);
  }
  return {std::istreambuf_iterator<char>(in), {}};
}

cv::Mat rendered_sheet(const markers::SheetLayout& layout, const sim::PinholeCamera& camera,
                       double tilt_deg) {
  sim::SheetView view;
  view.in_plane_deg = 8;
  view.tilt_deg = tilt_deg;
  view = sim::with_min_marker_height(camera, view, layout, 28);
  sim::PlanarRenderOptions options;
  options.image_size = camera.image_size;
  return sim::render_planar(layout, markers::Face::kFront,
                            sim::homography_for_view(camera, view, layout.spec()), options);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_fuzz_seeds <repository folder> <corpus folder>\n");
    return 2;
  }
  const fs::path repo = argv[1], out = argv[2];
  const markers::SheetLayout layout = markers::SheetLayout::make({});

  // Images: a small frame in every format the decoder meets (baseline and progressive JPEG).
  sim::PinholeCamera small;
  small.image_size = {320, 240};
  small.focal_px = 300;
  small.principal_point_px = {159.5, 119.5};
  const cv::Mat image = rendered_sheet(layout, small, 25);
  const fs::path images = out / "image_detect";
  fs::create_directories(images);
  cv::imwrite((images / "sheet.png").string(), image);
  cv::imwrite((images / "sheet.pgm").string(), image);
  cv::imwrite((images / "sheet.bmp").string(), image);
  cv::imwrite((images / "sheet.tiff").string(), image);
  cv::imwrite((images / "sheet_q90.jpg").string(), image, {cv::IMWRITE_JPEG_QUALITY, 90});
  cv::imwrite((images / "sheet_progressive.jpg").string(), image,
              {cv::IMWRITE_JPEG_QUALITY, 75, cv::IMWRITE_JPEG_PROGRESSIVE, 1});

  // Calibration files and a rig folder ("--- NAME" separates its files, fuzz_rig_folder.cpp).
  const geometry::CameraRig rig = geometry::make_default_rig();
  for (const auto& camera : rig.cameras())
    write(out / "camera_yaml" / (camera.id() + ".yaml"), geometry::camera_to_yaml(camera));
  write(out / "camera_yaml" / "cam0_rodrigues.yaml",
        geometry::camera_to_yaml(rig[0], geometry::RotationFormat::kRodrigues));
  std::string folder = read(repo / "deploy/rig/default/rig.yaml");
  for (int c = 0; c < 2; ++c) {
    const std::string name = "cam" + std::to_string(c) + ".yaml";
    folder += "\n--- " + name + "\n" + read(repo / "deploy/rig/default" / name);
  }
  write(out / "rig_folder" / "deploy_rig", "--- rig.yaml\n" + folder);

  for (const char* plan : {"demo.json", "multihost.json"})
    write(out / "launch_plan" / plan, read(repo / "deploy/launch" / plan));
  write(out / "layout_json" / "standard.json", layout.to_json());
  write(out / "layout_json" / "a3_6x8.json",
        markers::SheetLayout::make({.width_mm = 297, .height_mm = 420, .cols = 6, .rows = 8})
            .to_json());

  // Topics as on the wire.
  vision::MarkerDetector detector;
  const sim::PinholeCamera camera;
  const cv::Mat frame = rendered_sheet(layout, camera, 30);
  const auto found = detector.detect(vision::view_of(frame));
  dds::Paper2DHeader header{"cam0", 41, 1'700'000'000'000'000'000, frame.cols, frame.rows, 2.5};
  write(out / "paper2d_cdr" / "detections", dds::to_cdr(*dds::to_paper2d(header, found)));
  write(out / "paper2d_cdr" / "empty", dds::to_cdr(*dds::to_paper2d(header, {})));

  const std::vector<dds::FrameRef> frames{{"cam0", 41, 1'700'000'000'000'000'000},
                                          {"cam3", 40, 1'699'999'999'990'000'000}};
  write(out / "paper3d_cdr" / "flat",
        dds::to_cdr(*dds::to_paper3d(
            testing::make_paper_state(testing::SheetPlacement{}, testing::flat_sheet(), 1.0),
            frames)));
  write(out / "paper3d_cdr" / "ridge",
        dds::to_cdr(*dds::to_paper3d(
            testing::make_paper_state({{0.45, 0.05}, 0.3, true},
                                      testing::raised_cosine_ridge(148, 60, 0.04), 2.0),
            frames)));

  robot::RobotCommand command;
  command.sequence_number = 12;
  command.time_s = 3.5;
  robot::HandCommand right;
  right.world_T_wrist_target.translation() = Eigen::Vector3d(0.4, 0.0, 0.2);
  robot::HandCommand left = right;
  left.hand = robot::HandSide::kLeft;
  left.finger_opening_m = 0.07;
  left.stiffness = 0.3;
  left.max_speed_m_s = 0.1;
  command.hands = {right, left};
  write(out / "robot_command_cdr" / "two_hands",
        dds::to_cdr(*dds::to_robot_command_msg("robot", command)));
  command.hands = {left};
  write(out / "robot_command_cdr" / "left_hand",
        dds::to_cdr(*dds::to_robot_command_msg("robot", command)));
  std::printf("make_fuzz_seeds: %zu markers in the Paper2D seed; corpora in %s\n", found.size(),
              out.string().c_str());
  return 0;
}
