#include "papertrack/dds/shutdown.hpp"

namespace papertrack::dds {

SignalShutdown::SignalShutdown(std::function<void(int)> on_signal)
    : on_signal_(std::move(on_signal)) {
  watcher_ = std::thread([this] {
    while (!stop_.wait_for(std::chrono::milliseconds(1000))) {
    }
    if (quitting_) return;
    signal_ = stop_.signal_number();
    if (on_signal_) on_signal_(signal_);
  });
}

SignalShutdown::SignalShutdown(WaitsetLoop& loop) : SignalShutdown([&loop](int) { loop.stop(); }) {}

SignalShutdown::~SignalShutdown() {
  quitting_ = true;
  stop_.request();
  watcher_.join();
}

}  // namespace papertrack::dds
