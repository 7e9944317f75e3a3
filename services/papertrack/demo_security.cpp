#include "demo_security.hpp"

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "papertrack/process/child_process.hpp"

namespace papertrack::demo {
namespace {

namespace fs = std::filesystem;

fs::path identities_script() {
  if (const char* script = std::getenv("PAPERTRACK_SECURITY_SCRIPT"); script && *script)
    return script;
  return PAPERTRACK_SECURITY_SCRIPT;
}

void check_roles(const fs::path& dir) {
  for (const char* role : kSecureRoles)
    if (!fs::is_regular_file(dir / (std::string(role) + ".xml")))
      throw std::runtime_error("--secure-dir " + dir.string() + " has no " + role +
                               ".xml (make it with deploy/security/make_identities.sh " +
                               dir.string() + ")");
}

}  // namespace

fs::path prepare_security(const DemoOptions& options) {
  if (options.secure_dir) {
    check_roles(*options.secure_dir);
    return fs::absolute(*options.secure_dir);
  }
  const fs::path dir = fs::absolute(options.out / "security");
  const fs::path log = options.out / "logs" / "make_identities.log";
  fs::remove_all(dir);
  fs::create_directories(log.parent_path());
  const fs::path script = identities_script();
  process::SpawnOptions spawn;
  spawn.argv = {"bash", script.string(), dir.string()};
  spawn.stdout_path = log;
  spawn.stderr_path = log;
  auto child = process::ChildProcess::spawn(spawn);
  // Seven RSA keys and a few signatures: about 3 s here.
  const auto status = child.wait_for(std::chrono::seconds(60));
  if (!status || *status != 0)
    throw std::runtime_error("making the DDS Security identities with " + script.string() +
                             " failed (see " + log.string() + ")");
  check_roles(dir);
  return dir;
}

}  // namespace papertrack::demo
