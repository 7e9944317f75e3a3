#include "service_support.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "papertrack/camera/frame_source.hpp"
#include "papertrack/geometry/default_rig.hpp"

namespace papertrack::service {

dds::DomainConfig DdsFlags::domain_config() const {
  return dds::DomainConfig::resolve(domain_id, config_file);
}

std::vector<std::string> DdsFlags::as_args() const {
  std::vector<std::string> args{kDomainFlag, std::to_string(domain_id)};
  if (config_file) args.insert(args.end(), {kConfigFlag, *config_file});
  for (const auto& p : partitions)
    args.insert(args.end(), {kPartitionFlag, p});
  return args;
}

DdsFlags dds_flags(const cli::Args& args) {
  DdsFlags flags;
  flags.domain_id = args.integer(kDomainFlag, dds::kDefaultDomainId, 0, dds::kMaxDomainId);
  if (const auto config = args.value(kConfigFlag)) {
    if (config->empty()) throw cli::UsageError("--config needs a file name");
    flags.config_file = *config;
  }
  if (const auto partition = args.value(kPartitionFlag)) {
    if (partition->empty()) throw cli::UsageError("--partition needs a name");
    flags.partitions.push_back(*partition);
  }
  return flags;
}

geometry::CameraRig load_rig(const std::optional<std::string>& folder) {
  return geometry::load_rig_or_default(folder);
}

markers::SheetLayout load_layout(const std::optional<std::string>& file) {
  return file ? markers::SheetLayout::read_file(*file) : markers::SheetLayout::make({});
}

std::int64_t wire_time_ns(double steady_s) {
  const double age_s = camera::steady_clock_s() - steady_s;
  return dds::now_ns() - static_cast<std::int64_t>(std::llround(age_s * 1e9));
}

std::chrono::nanoseconds period_of(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

}  // namespace papertrack::service
