// Endurance and faults (issue 12; docs/reliability.md, "Endurance and faults"), over real
// processes: the tracking system of tests/support/standby_system.hpp without its standby (the
// looped bend_grow sheet, five synthetic captures, one modeller), this program an independent
// subscriber of Paper3D. What a user of the tracked model sees, per 5-minute window of a soak and
// per fault: Paper3D's longest gap (the task controller gives up on a sheet older than 0.5 s), the
// age of each sample at arrival (capture of its newest frame to arrival), its surface error against
// the world's truth, and every service's resident memory.
//   endurance [--soak-minutes M] [--window S] [--faults F,...] [--fault-s S] [--model M]
//             [--rate HZ] [--domain D] [--out DIR]
// Faults: loss5, loss20 (Cyclone's own packet loss, Internal/Test/XmitLossiness, in every process:
// the kernel's netem is not on these machines), stop-camera (cam2 SIGSTOPped for --fault-s, then
// resumed), kill-modeller (SIGKILLed every 5 s and restarted), flap (the modeller's host cut off
// for 2 s and back, repeatedly; namespace hosts, root). Domain default 229, loopback.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/stats/percentile.hpp"
#include "support/machine_load.hpp"
#include "support/standby_system.hpp"

using namespace papertrack;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

constexpr double kStaleAfterMs = 500.0;  // papertrack-task --stale-after default

const std::vector<std::string> kServices = {"sim",          "capture-cam0", "capture-cam1",
                                            "capture-cam2", "capture-cam3", "capture-cam4",
                                            "modeller"};

/// Resident memory of a process, kB (VmRSS), or -1 when it cannot be read.
long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

std::map<std::string, long> rss_of_services(testing::StandbySystem& system) {
  std::map<std::string, long> out;
  for (const auto& name : kServices)
    if (process::ChildProcess* child = system.supervisor().child(name))
      out[name] = rss_kb(child->pid());
  return out;
}

double percentile_or_nan(std::vector<double> v, double p) {
  return v.empty() ? std::nan("") : stats::percentile(v, p);
}

/// Paper3D over [from_ns, to_ns): samples, the longest gap (from the last sample before the span,
/// and to its end), ages and surface errors.
struct Span {
  int samples = 0;
  double max_gap_ms = 0;
  int stale_gaps = 0;  // gaps longer than kStaleAfterMs
  std::vector<double> age_ms, rms_mm;
};

Span span_of(const std::vector<testing::Paper3DArrival>& all, std::int64_t from_ns,
             std::int64_t to_ns) {
  Span s;
  std::int64_t last = from_ns;
  for (const auto& a : all) {
    if (a.arrival_ns < from_ns) {
      last = a.arrival_ns;
      continue;
    }
    if (a.arrival_ns >= to_ns) break;
    const double gap_ms = 1e-6 * static_cast<double>(a.arrival_ns - last);
    s.max_gap_ms = std::max(s.max_gap_ms, gap_ms);
    s.stale_gaps += gap_ms > kStaleAfterMs ? 1 : 0;
    last = a.arrival_ns;
    ++s.samples;
    s.age_ms.push_back(1e-6 * static_cast<double>(a.arrival_ns - a.data_time_ns));
    if (std::isfinite(a.surface_rms_mm)) s.rms_mm.push_back(a.surface_rms_mm);
  }
  const double tail_ms = 1e-6 * static_cast<double>(to_ns - last);
  s.max_gap_ms = std::max(s.max_gap_ms, tail_ms);
  s.stale_gaps += tail_ms > kStaleAfterMs ? 1 : 0;
  return s;
}

std::string span_cells(const Span& s) {
  char cells[256];
  std::snprintf(cells, sizeof cells, "%d | %.0f | %d | %.0f / %.0f / %.0f / %.0f | %.2f / %.2f",
                s.samples, s.max_gap_ms, s.stale_gaps, percentile_or_nan(s.age_ms, 0.5),
                percentile_or_nan(s.age_ms, 0.9), percentile_or_nan(s.age_ms, 0.99),
                percentile_or_nan(s.age_ms, 1.0), percentile_or_nan(s.rms_mm, 0.5),
                percentile_or_nan(s.rms_mm, 0.9));
  return cells;
}

testing::StandbySystemOptions base_options(const cli::Args& args, const fs::path& out) {
  testing::StandbySystemOptions o;
  o.domain = args.integer("--domain", 229, 0, dds::kMaxDomainId);
  o.model = args.value("--model").value_or("physics");
  o.rate_hz = args.value("--rate").value_or("15");
  o.standby = false;
  o.log_dir = out;
  fs::create_directories(out);
  return o;
}

std::uint64_t wait_until_tracking(testing::StandbySystem& system, const fs::path& logs) {
  const std::uint64_t owner = system.watch().wait_for_steady_owner(0, 30, 90s);
  if (owner == 0) throw std::runtime_error("no steady Paper3D; logs in " + logs.string());
  return owner;
}

// The soak: --soak-minutes of the system, one row per window, then each service's growth in
// resident memory from the end of the first window (the warm-up) to the end.
void soak(const cli::Args& args, const fs::path& out, double minutes, double window_s) {
  testing::StandbySystem system(base_options(args, out / "soak"));
  wait_until_tracking(system, out / "soak");
  std::printf("\n## Soak: %.0f min, windows of %.0f s (load average %s)\n\n", minutes, window_s,
              testing::load_average().c_str());
  std::printf(
      "| window | Paper3D samples | longest gap (ms) | gaps > 500 ms | age at arrival p50 / p90 / "
      "p99 / max (ms) | surface RMS median / p90 (mm) | resident memory, all services (MB) |\n"
      "|---:|---:|---:|---:|---:|---:|---:|\n");
  const auto start = std::chrono::steady_clock::now();
  const int windows = std::max(1, static_cast<int>(std::lround(minutes * 60.0 / window_s)));
  std::map<std::string, long> after_warmup, peak_after_warmup;
  for (int w = 0; w < windows; ++w) {
    const std::int64_t from_ns = dds::now_ns();
    const auto end = start + std::chrono::duration<double>((w + 1) * window_s);
    while (std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(1s);
      if (w == 0) continue;
      for (const auto& [name, kb] : rss_of_services(system))
        peak_after_warmup[name] = std::max(peak_after_warmup[name], kb);
    }
    const auto rss = rss_of_services(system);
    if (w == 0) after_warmup = rss;
    long total = 0;
    for (const auto& [name, kb] : rss)
      total += kb;
    const Span s = span_of(system.watch().arrivals(), from_ns, dds::now_ns());
    std::printf("| %d | %s | %.1f |\n", w + 1, span_cells(s).c_str(),
                static_cast<double>(total) / 1024.0);
    std::fflush(stdout);
  }
  const auto final_rss = rss_of_services(system);
  std::printf(
      "\n| service | resident after warm-up (MB) | at the end (MB) | growth (MB) | peak after "
      "warm-up (MB) |\n|---|---:|---:|---:|---:|\n");
  for (const auto& [name, kb] : final_rss) {
    const long before = after_warmup.count(name) ? after_warmup[name] : -1;
    std::printf("| %s | %.1f | %.1f | %+.2f | %.1f |\n", name.c_str(),
                static_cast<double>(before) / 1024.0, static_cast<double>(kb) / 1024.0,
                static_cast<double>(kb - before) / 1024.0,
                static_cast<double>(peak_after_warmup[name]) / 1024.0);
  }
  std::fflush(stdout);
}

// A loopback configuration that drops `per_thousand` of every process's outgoing packets.
fs::path lossy_config(const fs::path& dir, int per_thousand) {
  std::ifstream in(std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml");
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const std::string tag = "</Domain>";
  const auto at = xml.find(tag);
  if (at == std::string::npos) throw std::runtime_error("deploy/dds/loopback.xml has no </Domain>");
  xml.insert(at, "  <Internal><Test><XmitLossiness>" + std::to_string(per_thousand) +
                     "</XmitLossiness></Test></Internal>\n  ");
  fs::create_directories(dir);
  const fs::path file = dir / ("loopback_loss" + std::to_string(per_thousand) + ".xml");
  std::ofstream(file) << xml;
  return file;
}

void print_fault_header() {
  std::printf(
      "\n## Faults\n\n| fault | for (s) | Paper3D samples | longest gap (ms) | gaps > 500 ms | age "
      "at arrival p50 / p90 / p99 / max (ms) | surface RMS median / p90 (mm) | recovery | "
      "memory |\n|---|---:|---:|---:|---:|---:|---:|---|---|\n");
}

void print_fault(const std::string& fault, double seconds, const Span& s,
                 const std::string& recovery, const std::string& memory) {
  std::printf("| %s | %.0f | %s | %s | %s |\n", fault.c_str(), seconds, span_cells(s).c_str(),
              recovery.c_str(), memory.c_str());
  std::fflush(stdout);
}

std::string memory_change(const std::map<std::string, long>& before,
                          const std::map<std::string, long>& after) {
  long worst = 0;
  std::string who = "-";
  for (const auto& [name, kb] : after) {
    const auto it = before.find(name);
    if (it == before.end()) continue;
    if (kb - it->second > worst) worst = kb - it->second, who = name;
  }
  char text[128];
  std::snprintf(text, sizeof text, "largest growth %+.2f MB (%s)",
                static_cast<double>(worst) / 1024.0, who.c_str());
  return text;
}

void loss(const cli::Args& args, const fs::path& out, int per_thousand, double seconds) {
  testing::StandbySystemOptions o =
      base_options(args, out / ("loss" + std::to_string(per_thousand)));
  o.loopback_config = lossy_config(o.log_dir, per_thousand);
  testing::StandbySystem system(o);
  wait_until_tracking(system, o.log_dir);
  std::this_thread::sleep_for(5s);  // warm-up
  const auto before = rss_of_services(system);
  const std::int64_t from = dds::now_ns();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const Span s = span_of(system.watch().arrivals(), from, dds::now_ns());
  print_fault("packet loss " + std::to_string(per_thousand / 10) + " % (every process)", seconds, s,
              "-", memory_change(before, rss_of_services(system)));
}

/// Waits up to `timeout` for the first Paper3D that arrived at or after `after_ns` and satisfies
/// `wanted`; its delay after `after_ns`, ms, or nothing.
template <class Wanted>
std::optional<double> first_arrival_after(const testing::Paper3DWatch& watch, std::int64_t after_ns,
                                          std::chrono::milliseconds timeout, Wanted wanted) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  do {
    for (const auto& a : watch.arrivals_since(after_ns))
      if (wanted(a)) return 1e-6 * static_cast<double>(a.arrival_ns - after_ns);
    std::this_thread::sleep_for(20ms);
  } while (std::chrono::steady_clock::now() < end);
  return std::nullopt;
}

void stop_camera(testing::StandbySystem& system, double seconds) {
  const auto before = rss_of_services(system);
  process::ChildProcess* camera = system.supervisor().child("capture-cam2");
  if (camera == nullptr) throw std::runtime_error("capture-cam2 is not running");
  const std::int64_t from = dds::now_ns();
  camera->signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const std::int64_t resumed = dds::now_ns();
  camera->signal(SIGCONT);
  const Span s = span_of(system.watch().arrivals(), from, resumed);
  // Recovery: the first Paper3D after SIGCONT that took in a frame of cam2.
  const auto back = first_arrival_after(system.watch(), resumed, 10000ms, [](const auto& a) {
    return std::find(a.cameras.begin(), a.cameras.end(), "cam2") != a.cameras.end();
  });
  char recovery[96];
  if (back)
    std::snprintf(recovery, sizeof recovery, "cam2 in Paper3D %.0f ms after SIGCONT", *back);
  else
    std::snprintf(recovery, sizeof recovery, "cam2 not back within 10 s");
  print_fault("cam2 SIGSTOP, then SIGCONT", seconds, s, recovery,
              memory_change(before, rss_of_services(system)));
}

/// How often a fault repeated for a while was recovered from, and how soon.
struct Recoveries {
  std::vector<double> back_ms;  // per repetition: the fault's start (or its undoing) to Paper3D
  int missed = 0;               // repetitions with no Paper3D back within 15 s

  std::string describe(const std::string& what) const {
    char text[200];
    std::snprintf(text, sizeof text,
                  "%zu %s: Paper3D back after median %.0f ms, max %.0f ms; %d "
                  "not back",
                  back_ms.size(), what.c_str(), percentile_or_nan(back_ms, 0.5),
                  percentile_or_nan(back_ms, 1.0), missed);
    return text;
  }
};

/// `fault` on the primary over and over for `seconds`: held for `held`, undone without waiting
/// (recover: the restart, the link back), then the first Paper3D `back` accepts (given the owner
/// before the fault), timed from the fault's start or from its undoing; `pause` between.
template <class Back>
Recoveries repeat_fault(testing::StandbySystem& system, testing::Fault fault, double seconds,
                        std::chrono::milliseconds held, bool from_start,
                        std::chrono::milliseconds pause, Back back) {
  Recoveries r;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    const std::uint64_t owner = system.watch().owner();
    const std::int64_t started = dds::now_ns();
    const auto f = system.fault(fault, held);
    const std::int64_t undone = dds::now_ns();
    system.recover(fault, f, 0ms);  // no wait for a steady owner: the wait is below
    const auto delay = first_arrival_after(system.watch(), from_start ? started : undone, 15000ms,
                                           [&](const auto& a) { return back(a, owner); });
    if (delay)
      r.back_ms.push_back(*delay);
    else
      ++r.missed;
    std::this_thread::sleep_for(pause);
  }
  return r;
}

void kill_modeller(testing::StandbySystem& system, double seconds) {
  const std::int64_t from = dds::now_ns();
  // Back: the first sample of another incarnation than the killed one, timed from the kill.
  const Recoveries r =
      repeat_fault(system, testing::Fault::kKill, seconds, 0ms, true, 5s,
                   [](const auto& a, std::uint64_t killed) { return a.incarnation != killed; });
  const Span s = span_of(system.watch().arrivals(), from, dds::now_ns());
  print_fault("modeller SIGKILLed every 5 s, restarted", seconds, s,
              r.describe("kills (from the kill)"), "-");
}

void flap(const cli::Args& args, const fs::path& out, double seconds) {
  testing::StandbySystemOptions o = base_options(args, out / "flap");
  o.hosts = true;
  testing::StandbySystem system(o);
  wait_until_tracking(system, o.log_dir);
  std::this_thread::sleep_for(5s);
  const auto before = rss_of_services(system);
  const std::int64_t from = dds::now_ns();
  // Back: any sample after the link is back (the modeller was never restarted).
  const Recoveries r = repeat_fault(system, testing::Fault::kCut, seconds, 2000ms, false, 2s,
                                    [](const auto&, std::uint64_t) { return true; });
  const Span s = span_of(system.watch().arrivals(), from, dds::now_ns());
  print_fault("the modeller's link down 2 s / up 2 s", seconds, s,
              r.describe("cuts of 2 s (from the link back)"),
              memory_change(before, rss_of_services(system)));
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("endurance", [&] {
    const cli::Args args(argc, argv,
                         {"--soak-minutes", "--window", "--faults", "--fault-s", "--model",
                          "--rate", "--domain", "--out"});
    if (args.help()) {
      std::printf(
          "usage: endurance [--soak-minutes M] [--window S] [--faults F,...] [--fault-s S]\n"
          "                 [--model M] [--rate HZ] [--domain D] [--out DIR]\n"
          "Faults: loss5, loss20, stop-camera, kill-modeller, flap (root: namespace hosts).\n");
      return 0;
    }
    const double minutes = args.number("--soak-minutes", 30.0, 0.0, 24 * 60.0);
    const double window_s = args.number("--window", 300.0, 10.0, 3600.0);
    const double fault_s = args.number("--fault-s", 30.0, 5.0, 3600.0);
    const auto faults = cli::split_list(
        args.value("--faults").value_or("loss5,loss20,stop-camera,kill-modeller,flap"));
    for (const auto& f : faults)
      if (f != "loss5" && f != "loss20" && f != "stop-camera" && f != "kill-modeller" &&
          f != "flap")
        throw cli::UsageError("unknown fault '" + f +
                              "' (loss5, loss20, stop-camera, kill-modeller, flap)");
    const fs::path out = args.value("--out").value_or("out/endurance");
    fs::create_directories(out);
    std::printf("# endurance: %s model, %s Hz cameras, load average %s\n",
                args.value("--model").value_or("physics").c_str(),
                args.value("--rate").value_or("15").c_str(), testing::load_average().c_str());
    if (minutes > 0) soak(args, out, minutes, window_s);
    if (faults.empty()) return 0;
    print_fault_header();
    const auto has = [&](const std::string& f) {
      return std::find(faults.begin(), faults.end(), f) != faults.end();
    };
    if (has("loss5")) loss(args, out, 50, fault_s);
    if (has("loss20")) loss(args, out, 200, fault_s);
    if (has("stop-camera") || has("kill-modeller")) {
      testing::StandbySystem system(base_options(args, out / "processes"));
      wait_until_tracking(system, out / "processes");
      std::this_thread::sleep_for(5s);
      if (has("stop-camera")) stop_camera(system, fault_s);
      if (has("kill-modeller")) kill_modeller(system, fault_s);
    }
    if (has("flap")) {
      if (!testing::VirtualHosts::available())
        std::printf(
            "| the modeller's link down 2 s / up 2 s | - | not run: needs root and "
            "iproute2 (network namespaces) |||||||\n");
      else
        flap(args, out, fault_s);
    }
    std::printf("# load average at the end %s\n", testing::load_average().c_str());
    return 0;
  });
}
