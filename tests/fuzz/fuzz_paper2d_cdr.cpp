// Paper2D as it arrives over the wire (CDR bytes, header first): Cyclone's deserializer, then the
// modeller's checks (dds::Paper2DValidator), then the conversion of what they accept to marker
// pixels and their lookup in the layout (as the tracker does it). Refused or converted, never a
// crash; an accepted sample converts without an exception.
#include "fuzz_support.hpp"
#include "papertrack/dds/cdr.hpp"
#include "papertrack/dds/convert_observations.hpp"
#include "papertrack/dds/paper2d.hpp"

using namespace papertrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dds::Paper2DValidator validator(markers::SheetLayout::make(markers::SheetSpec{}));
  const auto sample = dds::from_cdr<dds::Paper2DMsg>(fuzz::bytes_of(data, size));
  if (!sample || validator.check(**sample)) return 0;
  const auto pixels = dds::to_marker_pixels(**sample, 0);
  if (pixels.size() != dds::elements((*sample)->markers).size())
    fuzz::broken("not one marker's pixels per marker");
  // An accepted sample has only ids of the layout: every marker is observed.
  if (estimation::make_observations(validator.layout(), pixels).size() != pixels.size())
    fuzz::broken("an accepted marker the layout does not have");
  return 0;
}
