#pragma once
// What the DDS services (papertrack-capture, -modeller, -sim run, papertrack demo) share: the
// DDS flags every one of them takes, the rig and layout they load, and capture-time clocks.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/dds/domain.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::service {

/// The flags of DDS: --domain N, --config FILE, --partition P (docs/services/capture.md).
inline constexpr const char* kDomainFlag = "--domain";
inline constexpr const char* kConfigFlag = "--config";
inline constexpr const char* kPartitionFlag = "--partition";

struct DdsFlags {
  int domain_id = dds::kDefaultDomainId;
  std::optional<std::string> config_file;
  std::vector<std::string> partitions;  // empty: the default partition

  /// The configuration the flags name (dds::DomainConfig::resolve: the file, else
  /// $CYCLONEDDS_URI, else the built-in loopback configuration).
  dds::DomainConfig domain_config() const;
  /// The same flags as arguments, for a child process.
  std::vector<std::string> as_args() const;
};
/// Reads the DDS flags; a bad domain id is a cli::UsageError.
DdsFlags dds_flags(const cli::Args& args);

/// --rig DIR, or the built-in default rig (deploy/rig/default holds the same cameras). Throws
/// geometry::CalibrationError naming the folder or file when it cannot be loaded.
geometry::CameraRig load_rig(const std::optional<std::string>& folder);
/// --layout FILE (papertrack-sheet's layout.json), or the standard A4 5 x 6 sheet. Throws
/// std::runtime_error naming the file.
markers::SheetLayout load_layout(const std::optional<std::string>& file);

/// Cyclone's clock (ns since the UNIX epoch, what capture times are on the wire) for a moment
/// given on camera::steady_clock_s(), the clock frames are stamped with.
std::int64_t wire_time_ns(double steady_s);

/// A flag's seconds as the nanoseconds dds::WaitsetLoop's run_for and every take.
std::chrono::nanoseconds period_of(double s);

}  // namespace papertrack::service
