// Paper2D as it arrives over the wire (CDR bytes, header first): Cyclone's deserializer, then the
// modeller's checks (dds::Paper2DValidator), then the conversion of what they accept. Refused or
// converted, never a crash; an accepted sample converts without an exception.
#include "fuzz_support.hpp"
#include "papertrack/dds/cdr.hpp"
#include "papertrack/dds/convert_observations.hpp"
#include "papertrack/dds/paper2d.hpp"

using namespace papertrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dds::Paper2DValidator validator(markers::SheetLayout::make(markers::SheetSpec{}));
  const auto sample = dds::from_cdr<dds::Paper2DMsg>(fuzz::bytes_of(data, size));
  if (!sample || validator.check(**sample)) return 0;
  const auto observations = dds::to_observations(**sample, validator.layout(), 0);
  if (observations.size() > dds::elements((*sample)->markers).size())
    fuzz::broken("more observations than markers");
  return 0;
}
