// Paper3D as it arrives over the wire: Cyclone's deserializer, then the task controller's check
// (dds::why_malformed, one line); what it accepts converts to a PaperState and back to a sample.
#include "fuzz_support.hpp"
#include "papertrack/dds/cdr.hpp"
#include "papertrack/dds/convert_paper3d.hpp"

using namespace papertrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto sample = dds::from_cdr<dds::Paper3DMsg>(fuzz::bytes_of(data, size));
  if (!sample) return 0;
  if (const auto why = dds::why_malformed(**sample)) {
    fuzz::expect_one_line(*why);
    return 0;
  }
  const models::PaperState state = dds::to_paper_state(**sample);
  const std::vector<dds::FrameRef> frames = dds::frames_of(**sample);
  (void)dds::to_paper3d(state, frames);  // what was accepted fits the type again
  return 0;
}
