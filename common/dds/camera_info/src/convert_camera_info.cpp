#include "papertrack/dds/convert_camera_info.hpp"

#include <stdexcept>

#include "papertrack/dds/convert_values.hpp"

namespace papertrack::dds {

Owned<CameraInfoMsg> to_camera_info(const geometry::PinholeCamera& camera) {
  Owned<CameraInfoMsg> m;
  assign(m->camera_id, camera.id());
  const auto& in = camera.intrinsics();
  m->width_px = static_cast<std::uint32_t>(in.width_px);
  m->height_px = static_cast<std::uint32_t>(in.height_px);
  const Eigen::Matrix3d k = in.camera_matrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m->camera_matrix[3 * r + c] = k(r, c);
  const auto& d = in.distortion;
  m->distortion[0] = d.k1;
  m->distortion[1] = d.k2;
  m->distortion[2] = d.p1;
  m->distortion[3] = d.p2;
  m->distortion[4] = d.k3;
  m->world_T_camera = to_msg(camera.world_T_camera());
  m->frame_rate_hz = camera.frame_rate_hz();
  return m;
}

geometry::PinholeCamera to_camera(const CameraInfoMsg& m) {
  geometry::CameraIntrinsics in;
  in.fx = m.camera_matrix[0];
  in.skew = m.camera_matrix[1];
  in.cx = m.camera_matrix[2];
  in.fy = m.camera_matrix[4];
  in.cy = m.camera_matrix[5];
  in.distortion = {m.distortion[0], m.distortion[1], m.distortion[2], m.distortion[3],
                   m.distortion[4]};
  if (m.width_px > 1u << 20 || m.height_px > 1u << 20)
    throw std::invalid_argument("CameraInfo: image size out of range");
  in.width_px = static_cast<int>(m.width_px);
  in.height_px = static_cast<int>(m.height_px);
  return geometry::PinholeCamera(std::string(text(m.camera_id)), in, from_msg(m.world_T_camera),
                                 m.frame_rate_hz);
}

}  // namespace papertrack::dds
