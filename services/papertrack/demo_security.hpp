#pragma once
// `papertrack demo --secure`: the folder of DDS Security identities and per-role configurations
// the demo's processes use (docs/security.md).

#include <filesystem>

#include "demo_options.hpp"

namespace papertrack::demo {

/// The configurations every role of the demo needs: the roles whose .xml a security folder holds.
inline constexpr const char* kSecureRoles[] = {"capture", "modeller", "task", "robot", "demo"};

/// With --secure-dir DIR: DIR, checked to hold every role's configuration. Otherwise runs
/// deploy/security/make_identities.sh (its path: $PAPERTRACK_SECURITY_SCRIPT, else the source
/// tree's, fixed at build time) into OUT/security, made afresh, its output in
/// OUT/logs/make_identities.log. Throws std::runtime_error with a one-line reason.
std::filesystem::path prepare_security(const DemoOptions& options);

}  // namespace papertrack::demo
