// RobotCommand as it arrives over the wire at a robot driver: Cyclone's deserializer, then
// dds::why_malformed (one line) and to_robot_command, which throws std::invalid_argument exactly
// when why_malformed refuses; an accepted command is one the writer side would send again.
#include <stdexcept>

#include "fuzz_support.hpp"
#include "papertrack/dds/cdr.hpp"
#include "papertrack/dds/convert_robot.hpp"

using namespace papertrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto sample = dds::from_cdr<dds::RobotCommandMsg>(fuzz::bytes_of(data, size));
  if (!sample) return 0;
  const auto why = dds::why_malformed(**sample);
  if (why) {
    fuzz::expect_one_line(*why);
    try {
      (void)dds::to_robot_command(**sample);
      fuzz::broken("a malformed command converted");
    } catch (const std::invalid_argument&) {
    }
    return 0;
  }
  const robot::RobotCommand command = dds::to_robot_command(**sample);
  (void)dds::to_robot_command_msg(dds::text((*sample)->robot_id), command);
  return 0;
}
