// The hot standby's failover, measured over real processes (docs/benchmarks.md, "Hot standby"):
// the system of tests/support/standby_system.hpp (a moving sheet, five captures, a primary and a
// standby modeller), this program an independent subscriber of Paper3D. Each fault (SIGKILL,
// SIGSTOP, the primary host's link cut) is done --count times; per fault the longest silence of
// Paper3D the subscriber saw in the 1.5 s from the last sample before it, the switch (that last
// sample to the standby's first) and the surface error of the standby's first five samples,
// against the primary's just before. Then a quiet spell counts owner changes without a fault
// (a busy primary dropped by mistake). Prints a table.
//   standby_failover [--faults kill,stop,cut] [--count N] [--model M] [--rate HZ] [--domain D]
//                    [--hosts] [--quiet S] [--out DIR]
// --hosts runs across network namespaces (root; needed for "cut"). Domain default 232 (loopback
// or inside its own namespaces); do not run beside the test that uses it (test_standby).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/stats/percentile.hpp"
#include "support/machine_load.hpp"
#include "support/standby_system.hpp"

using namespace papertrack;
using testing::Fault;

namespace {

struct Row {
  Fault fault;
  std::vector<double> silence_ms, switch_ms, takeover_ms, first_rms_mm, before_mm;
  int missed = 0;  // no standby sample came
};

void print(const Row& r) {
  auto stat = [](const std::vector<double>& v, double p) {
    return v.empty() ? -1.0 : stats::percentile(v, p);
  };
  std::printf(
      "| %s | %zu | %.0f | %.0f | %.0f | %.0f / %.0f | %.0f | %.1f / %.1f | %.1f / %.1f | %d |\n",
      testing::fault_name(r.fault), r.silence_ms.size(), stat(r.silence_ms, 0.5),
      stat(r.silence_ms, 0.0), stat(r.silence_ms, 1.0), stat(r.switch_ms, 0.5),
      stat(r.switch_ms, 1.0), stat(r.takeover_ms, 0.5), stat(r.first_rms_mm, 0.5),
      stat(r.first_rms_mm, 0.9), stat(r.before_mm, 0.5), stat(r.before_mm, 0.9), r.missed);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("standby_failover", [&] {
    const cli::Args args(
        argc, argv, {"--faults", "--count", "--model", "--rate", "--domain", "--quiet", "--out"},
        {"--hosts"});
    testing::StandbySystemOptions o;
    o.domain = args.integer("--domain", 232, 0, dds::kMaxDomainId);
    o.model = args.value("--model").value_or("physics");
    o.rate_hz = args.value("--rate").value_or("15");
    o.hosts = args.has("--hosts");
    const int count = args.integer("--count", 10, 1, 1000);
    const double quiet_s = args.number("--quiet", 20.0, 0.0, 3600.0);
    std::vector<Fault> faults;
    for (const auto& name : cli::split_list(
             args.value("--faults").value_or(o.hosts ? "kill,stop,cut" : "kill,stop"))) {
      if (name == "kill")
        faults.push_back(Fault::kKill);
      else if (name == "stop")
        faults.push_back(Fault::kStop);
      else if (name == "cut" && o.hosts)
        faults.push_back(Fault::kCut);
      else
        throw cli::UsageError("unknown fault '" + name + "' (kill, stop; cut with --hosts)");
    }
    o.log_dir = args.value("--out").value_or("out/standby_failover");
    std::filesystem::create_directories(o.log_dir);
    if (o.hosts && !testing::VirtualHosts::available())
      throw std::runtime_error("--hosts needs root and iproute2 (network namespaces)");

    testing::StandbySystem system(o);
    using namespace std::chrono_literals;
    std::uint64_t primary = system.watch().wait_for_steady_owner(0, 30, 60s);
    if (primary == 0) throw std::runtime_error("no steady Paper3D; logs in " + o.log_dir.string());
    std::printf("# %s model, %s Hz cameras, %s; the primary is %016llx; load average %s\n",
                o.model.c_str(), o.rate_hz.c_str(), o.hosts ? "four namespace hosts" : "loopback",
                static_cast<unsigned long long>(primary), testing::load_average().c_str());

    // A quiet spell first: owner changes without a fault.
    if (quiet_s > 0) {
      const std::size_t before = system.watch().count();
      std::this_thread::sleep_for(std::chrono::duration<double>(quiet_s));
      const auto all = system.watch().arrivals();
      int switches = 0;
      for (std::size_t k = before + 1; k < all.size(); ++k)
        switches += all[k].incarnation != all[k - 1].incarnation ? 1 : 0;
      std::printf("# quiet %.0f s: %zu samples, %d owner changes without a fault\n", quiet_s,
                  all.size() - before, switches);
    }

    std::printf(
        "| fault | n | silence median (ms) | min | max | switch (ms, median / max) | standby's "
        "first sample after the fault (ms, median) | standby's first 5: surface error (mm, "
        "median / p90) | primary's 2 s before (mm, median / p90) | missed "
        "|\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (Fault fault : faults) {
      Row row{fault, {}, {}, {}, {}, {}, 0};
      for (int i = 0; i < count; ++i) {
        const auto f = system.fault(fault);
        if (f.to == 0) ++row.missed;
        row.silence_ms.push_back(f.silence_ms);
        row.switch_ms.push_back(f.switch_gap_ms);
        row.takeover_ms.push_back(f.to_after_fault_ms);
        row.first_rms_mm.insert(row.first_rms_mm.end(), f.first_rms_mm.begin(),
                                f.first_rms_mm.end());
        row.before_mm.insert(row.before_mm.end(), f.before_rms_mm.begin(), f.before_rms_mm.end());
        primary = system.recover(fault, f);
        if (primary == 0) throw std::runtime_error("the primary did not take over again");
        std::this_thread::sleep_for(1s);
      }
      print(row);
    }
    std::printf("# load average at the end %s\n", testing::load_average().c_str());
    return 0;
  });
}
