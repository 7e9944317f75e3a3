#pragma once
// Library papertrack::dds_paper3d: the Paper3D topic and models::PaperState.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "papertrack/dds/sample.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/models/node_confidence.hpp"
#include "papertrack/models/paper_model.hpp"

namespace papertrack::dds {

papertrack_msg_ModelKind to_msg(models::ModelKind kind);
models::ModelKind from_msg(papertrack_msg_ModelKind kind);

/// A camera frame (its Paper2D) that a model update took in.
struct FrameRef {
  std::string camera_id;
  std::uint64_t frame_number = 0;
  std::int64_t capture_time_ns = 0;
};
/// The state, the frames the update took in and each node's confidence (models::node_confidence;
/// empty: not said, or one per node of the grid). Throws std::length_error when the grid, the
/// marker list or the frames (kMaxCameras) exceed the bounds, or a camera id is too long, and
/// std::invalid_argument when the confidence is neither empty nor one per node.
Owned<Paper3DMsg> to_paper3d(const models::PaperState& state, std::span<const FrameRef> frames = {},
                             std::span<const models::NodeConfidence> confidence = {});
/// Why a received Paper3D cannot be trusted, one line (an unknown model or face, a non-finite
/// sheet pose, marker pose, node or normal, paper size not positive, node or normal count not
/// 3 x cols x rows, a node confidence that is neither absent nor one per node, an unknown support,
/// or an uncertainty that is negative or NaN), or nothing when it can. For a consumer that acts on
/// the model (the task controller); to_paper_state itself never throws.
std::optional<std::string> why_malformed(const Paper3DMsg& message);
/// Nodes come back in single precision (the wire's); paper_mm is rebuilt as the regular grid.
models::PaperState to_paper_state(const Paper3DMsg& message);
std::vector<FrameRef> frames_of(const Paper3DMsg& message);
/// Each node's support and uncertainty, as written (data_distance_mm is not on the wire: 0);
/// empty when the writer did not say (an older modeller) or the two sequences disagree in length.
std::vector<models::NodeConfidence> node_confidence_of(const Paper3DMsg& message);

}  // namespace papertrack::dds
