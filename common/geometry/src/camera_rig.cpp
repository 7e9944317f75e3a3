#include "papertrack/geometry/camera_rig.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <sstream>

#include "papertrack/text/natural_order.hpp"
#include "yaml_storage.hpp"

namespace papertrack::geometry {
namespace {

bool is_camera_file(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  return (ext == ".yaml" || ext == ".yml") && path.stem() != "rig";
}

// Reads rig.yaml: world_frame and an optional workspace.
void read_rig_fields(const YAML::Node& root, const std::string& source,
                     std::optional<Workspace>& workspace, std::string& world_frame) {
  if (const auto frame = internal::field_of(root, "world_frame")) {
    if (!frame->IsScalar()) throw CalibrationError(source + ": world_frame: expected a string");
    world_frame = frame->Scalar();
  }
  auto range = [&](const char* field) -> std::optional<std::pair<double, double>> {
    const std::optional<YAML::Node> n = internal::field_of(root, field);
    if (!n) return std::nullopt;
    const std::string where = source + ": " + field + ": ";
    if (!n->IsSequence() || n->size() != 2) throw CalibrationError(where + "expected [min, max]");
    const std::optional<double> first = internal::number_of((*n)[0]),
                                second = internal::number_of((*n)[1]);
    if (!first || !second) throw CalibrationError(where + "expected [min, max]");
    const double lo = *first, hi = *second;
    if (!std::isfinite(lo) || !std::isfinite(hi)) throw CalibrationError(where + "not finite");
    if (!(lo < hi)) throw CalibrationError(where + "min must be < max");
    return std::make_pair(lo, hi);
  };
  const auto x = range("workspace_x_m");
  const auto y = range("workspace_y_m");
  if (x.has_value() != y.has_value()) {
    throw CalibrationError(source + ": " + (x ? "workspace_y_m" : "workspace_x_m") +
                           ": missing (give both workspace_x_m and workspace_y_m or neither)");
  }
  if (x) workspace = Workspace{x->first, x->second, y->first, y->second};
}

void read_rig_file(const std::filesystem::path& path, std::optional<Workspace>& workspace,
                   std::string& world_frame) {
  const std::string source = path.string();
  internal::read_yaml_map(
      internal::read_file_text(source), source, "rig fields",
      [&](const YAML::Node& root) { read_rig_fields(root, source, workspace, world_frame); });
}

std::string rig_to_yaml(const CameraRig& rig) {
  cv::FileStorage out(
      ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  out.writeComment("papertrack camera rig (docs/rig.md): one <camera_id>.yaml per camera.");
  out << "world_frame" << rig.world_frame();
  if (const auto& w = rig.workspace()) {
    // "[:" asks for a one-line (flow) sequence.
    out << "workspace_x_m"
        << "[:" << w->x_min_m << w->x_max_m << "]";
    out << "workspace_y_m"
        << "[:" << w->y_min_m << w->y_max_m << "]";
  }
  return out.releaseAndGetString();
}

}  // namespace

CameraRig::CameraRig(std::vector<PinholeCamera> cameras, std::optional<Workspace> workspace,
                     std::string world_frame)
    : cameras_(std::move(cameras)),
      workspace_(std::move(workspace)),
      world_frame_(std::move(world_frame)) {
  if (cameras_.empty()) throw CalibrationError("camera rig: no cameras");
  std::stable_sort(cameras_.begin(), cameras_.end(),
                   [](const PinholeCamera& a, const PinholeCamera& b) {
                     return text::natural_less(a.id(), b.id());
                   });
  for (std::size_t i = 1; i < cameras_.size(); ++i) {
    if (cameras_[i].id() == cameras_[i - 1].id()) {
      throw CalibrationError("camera rig: duplicate camera id '" + cameras_[i].id() + "'");
    }
  }
  if (workspace_) {
    const Workspace& w = *workspace_;
    const bool finite = std::isfinite(w.x_min_m) && std::isfinite(w.x_max_m) &&
                        std::isfinite(w.y_min_m) && std::isfinite(w.y_max_m);
    if (!finite || !(w.x_min_m < w.x_max_m) || !(w.y_min_m < w.y_max_m)) {
      throw CalibrationError("camera rig: workspace is empty or not finite");
    }
  }
}

const PinholeCamera* CameraRig::find(std::string_view id) const {
  for (const PinholeCamera& camera : cameras_) {
    if (camera.id() == id) return &camera;
  }
  return nullptr;
}

CameraRig load_rig(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    throw CalibrationError(folder.string() + ": not a folder");
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (is_camera_file(entry.path())) files.push_back(entry.path());
  }
  if (ec) throw CalibrationError(folder.string() + ": cannot list: " + ec.message());
  if (files.empty()) throw CalibrationError(folder.string() + ": no camera files (*.yaml, *.yml)");
  std::sort(files.begin(), files.end());

  std::vector<PinholeCamera> cameras;
  std::map<std::string, std::filesystem::path> file_of_id;
  for (const auto& file : files) {
    PinholeCamera camera = read_camera_file(file);
    const auto [it, inserted] = file_of_id.emplace(camera.id(), file);
    if (!inserted) {
      throw CalibrationError(file.string() + ": camera_id: '" + camera.id() +
                             "' is also the id in " + it->second.string());
    }
    cameras.push_back(std::move(camera));
  }

  std::optional<Workspace> workspace;
  std::string world_frame(kDefaultWorldFrame);
  for (const char* name : {"rig.yaml", "rig.yml"}) {
    if (std::filesystem::exists(folder / name, ec)) {
      read_rig_file(folder / name, workspace, world_frame);
      break;
    }
  }
  return CameraRig(std::move(cameras), workspace, world_frame);
}

void save_rig(const CameraRig& rig, const std::filesystem::path& folder,
              RotationFormat rotation_format) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (!std::filesystem::is_directory(folder, ec)) {
    throw CalibrationError(folder.string() + ": cannot create folder");
  }
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const auto& path = entry.path();
    if (!is_camera_file(path)) continue;
    const std::string stem = path.stem().string();
    if (path.extension() != ".yaml" || rig.find(stem) == nullptr) {
      throw CalibrationError(path.string() +
                             ": holds a camera that is not in the rig being saved; remove it "
                             "or save into another folder");
    }
  }
  for (const PinholeCamera& camera : rig.cameras()) {
    write_camera_file(folder / (camera.id() + ".yaml"), camera, rotation_format);
  }
  const std::filesystem::path rig_file = folder / kRigFileName;
  std::ofstream out(rig_file, std::ios::binary | std::ios::trunc);
  out << rig_to_yaml(rig);
  out.close();
  if (!out) throw CalibrationError(rig_file.string() + ": cannot write");
}

}  // namespace papertrack::geometry
