#include "launch.hpp"

#include <unistd.h>

#include <iostream>

#include "papertrack/process/launch_plan.hpp"
#include "papertrack/process/stop_signal.hpp"
#include "papertrack/process/supervisor.hpp"

namespace papertrack::launcher {

int launch(const cli::Args& args) {
  if (args.positional().size() != 1) throw cli::UsageError("launch needs one plan file");
  const auto plan = process::read_launch_plan(args.positional()[0]);
  const std::string host = args.value("--host").value_or("local");
  const double duration_s = args.number("--duration", 0.0, 0.0, 1e9);
  auto services = plan.for_host(host);
  if (services.empty())
    throw std::runtime_error(args.positional()[0] + ": no services for host '" + host + "'");

  process::SupervisorOptions options;
  options.env.assign(plan.env.begin(), plan.env.end());
  if (const auto dir = args.value("--log-dir")) options.log_dir = *dir;
  process::StopSignal stop;  // before any child exists, so that Ctrl-C always stops them
  process::Supervisor supervisor(std::move(services), options);
  supervisor.start();
  for (const auto& s : supervisor.status())
    std::cout << "started " << s.name << " (pid " << s.pid << ")\n" << std::flush;

  const auto start = std::chrono::steady_clock::now();
  while (!stop.wait_for(std::chrono::milliseconds(100))) {
    for (const auto& event : supervisor.poll())
      std::cout << event << "\n" << std::flush;
    if (!supervisor.active()) break;
    if (duration_s > 0 &&
        std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(duration_s))
      break;
  }
  supervisor.stop();
  int failed = 0;
  for (const auto& s : supervisor.status()) {
    const bool ok = !s.given_up || s.last_exit.value_or(0) == 0;
    failed += ok ? 0 : 1;
    std::cout << "stopped " << s.name << ": restarts " << s.restarts << ", last exit "
              << (s.last_exit ? std::to_string(*s.last_exit) : "-") << "\n";
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace papertrack::launcher
