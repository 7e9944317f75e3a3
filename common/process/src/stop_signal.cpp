#include "papertrack/process/stop_signal.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <csignal>
#include <stdexcept>

namespace papertrack::process {
namespace {

// Signal handlers can only reach statics; these belong to the one live StopSignal.
std::atomic<bool> g_installed{false};
std::atomic<bool> g_requested{false};
std::atomic<int> g_signal{0};
int g_wake[2] = {-1, -1};  // self-pipe: a handler writes a byte, wait_for() polls the read end
struct sigaction g_previous_int, g_previous_term;

void on_signal(int signal_number) {
  g_signal.store(signal_number);
  g_requested.store(true);
  const char byte = 1;
  [[maybe_unused]] const auto n = ::write(g_wake[1], &byte, 1);
}

}  // namespace

StopSignal::StopSignal() {
  if (g_installed.exchange(true)) throw std::logic_error("only one StopSignal per process");
  if (::pipe2(g_wake, O_CLOEXEC | O_NONBLOCK) != 0) {
    g_installed = false;
    throw std::runtime_error("cannot create the stop signal's pipe");
  }
  g_requested = false;
  g_signal = 0;
  struct sigaction action = {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, &g_previous_int);
  ::sigaction(SIGTERM, &action, &g_previous_term);
}

StopSignal::~StopSignal() {
  ::sigaction(SIGINT, &g_previous_int, nullptr);
  ::sigaction(SIGTERM, &g_previous_term, nullptr);
  ::close(g_wake[0]);
  ::close(g_wake[1]);
  g_wake[0] = g_wake[1] = -1;
  g_installed = false;
}

bool StopSignal::requested() const {
  return g_requested.load();
}

int StopSignal::signal_number() const {
  return g_signal.load();
}

void StopSignal::request() {
  g_requested = true;
  const char byte = 1;
  [[maybe_unused]] const auto n = ::write(g_wake[1], &byte, 1);
}

bool StopSignal::wait_for(std::chrono::milliseconds timeout) const {
  if (requested()) return true;
  pollfd fd = {g_wake[0], POLLIN, 0};
  ::poll(&fd, 1, static_cast<int>(timeout.count()));
  return requested();
}

}  // namespace papertrack::process
