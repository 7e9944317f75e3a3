#pragma once
// Library papertrack::dds_camera_info: the CameraInfo topic and geometry::PinholeCamera.

#include "papertrack/dds/sample.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/geometry/camera.hpp"

namespace papertrack::dds {

Owned<CameraInfoMsg> to_camera_info(const geometry::PinholeCamera& camera);
/// Throws std::invalid_argument for a calibration PinholeCamera refuses (NaN, fx <= 0, ...).
geometry::PinholeCamera to_camera(const CameraInfoMsg& info);

}  // namespace papertrack::dds
