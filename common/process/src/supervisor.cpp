#include "papertrack/process/supervisor.hpp"

#include <algorithm>
#include <csignal>

namespace papertrack::process {

Supervisor::Supervisor(std::vector<ServiceSpec> services, SupervisorOptions options)
    : options_(std::move(options)) {
  for (auto& spec : services) {
    const auto program = find_program(spec.program);
    if (!program)
      throw SpawnError("service " + spec.name + ": program '" + spec.program + "' not found");
    Slot slot;
    slot.status.name = spec.name;
    slot.spec = std::move(spec);
    slot.program = *program;
    slots_.push_back(std::move(slot));
  }
}

Supervisor::~Supervisor() {
  stop();
}

void Supervisor::launch(Slot& slot) {
  SpawnOptions spawn;
  spawn.argv.push_back(slot.program.string());
  spawn.argv.insert(spawn.argv.end(), slot.spec.args.begin(), slot.spec.args.end());
  spawn.env = options_.env;
  if (!options_.log_dir.empty()) {
    std::filesystem::create_directories(options_.log_dir);
    spawn.stdout_path = spawn.stderr_path = options_.log_dir / (slot.spec.name + ".log");
  }
  slot.child = ChildProcess::spawn(spawn);
  slot.status.pid = slot.child.pid();
  slot.status.running = true;
  slot.restart_at.reset();
}

void Supervisor::start() {
  try {
    for (auto& slot : slots_)
      launch(slot);
  } catch (...) {
    stop();
    throw;
  }
}

std::vector<std::string> Supervisor::poll() {
  std::vector<std::string> events;
  const auto now = std::chrono::steady_clock::now();
  for (auto& slot : slots_) {
    ServiceStatus& s = slot.status;
    if (s.running && !slot.child.running()) {
      s.running = false;
      s.pid = -1;
      s.last_exit = slot.child.exit_status();
      const int code = s.last_exit.value_or(-1);
      const bool wanted = slot.spec.restart == RestartPolicy::kAlways ||
                          (slot.spec.restart == RestartPolicy::kOnFailure && code != 0);
      std::string line = s.name + " exited with " + std::to_string(code);
      if (wanted && s.restarts < options_.max_restarts) {
        slot.restart_at = now + options_.restart_delay;
        line += "; restart " + std::to_string(s.restarts + 1) + " of " +
                std::to_string(options_.max_restarts) + " in " +
                std::to_string(options_.restart_delay.count()) + " ms";
      } else {
        s.given_up = true;
        if (wanted) line += "; restarted too often, left down";
      }
      events.push_back(std::move(line));
    }
    if (!s.running && slot.restart_at && now >= *slot.restart_at) {
      ++s.restarts;
      try {
        launch(slot);
        events.push_back(s.name + " restarted (pid " + std::to_string(s.pid) + ")");
      } catch (const SpawnError& e) {
        slot.restart_at.reset();
        s.given_up = true;
        events.push_back(s.name + ": " + e.what());
      }
    }
  }
  return events;
}

bool Supervisor::active() const {
  return std::any_of(slots_.begin(), slots_.end(), [](const Slot& slot) {
    return slot.status.running || slot.restart_at.has_value();
  });
}

void Supervisor::stop() {
  // Ask every service at once, then wait: stopping one by one would add up the grace periods.
  for (auto it = slots_.rbegin(); it != slots_.rend(); ++it)
    it->child.signal(SIGTERM);
  for (auto it = slots_.rbegin(); it != slots_.rend(); ++it) {
    it->child.stop(options_.stop_grace);
    if (it->status.running) it->status.last_exit = it->child.exit_status();
    it->status.running = false;
    it->status.pid = -1;
    it->restart_at.reset();
  }
}

std::vector<ServiceStatus> Supervisor::status() const {
  std::vector<ServiceStatus> out;
  for (const auto& slot : slots_)
    out.push_back(slot.status);
  return out;
}

void Supervisor::restart(const std::string& name) {
  for (auto& slot : slots_) {
    if (slot.spec.name != name) continue;
    slot.child.stop(options_.stop_grace);
    launch(slot);
    return;
  }
  throw SpawnError("no service named '" + name + "'");
}

ChildProcess* Supervisor::child(const std::string& name) {
  for (auto& slot : slots_)
    if (slot.spec.name == name && slot.status.running) return &slot.child;
  return nullptr;
}

}  // namespace papertrack::process
