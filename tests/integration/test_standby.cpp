// Paper 3D that never goes silent (issue 13), over real processes: a moving sheet, five captures,
// a primary modeller (ownership strength 100) and a hot standby (50), both tracking, and this test
// as an independent subscriber of Paper3D (tests/support/standby_system.hpp, paper3d_watch.hpp).
// The primary is SIGSTOPped and SIGKILLed on loopback, and its host's link is cut across network
// namespaces: Paper3D's longest silence stays within a lease and a little, the standby's first
// samples are as accurate as the primary's were, a late joiner still gets the newest sample at
// once, and the primary takes its place back when it returns. Few faults, to stay short:
// bench/standby_failover measures ten of each (docs/benchmarks.md). Domains 231 (loopback) and
// 232 (inside the test's own namespaces).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "papertrack/stats/percentile.hpp"
#include "support/standby_system.hpp"

namespace papertrack {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using testing::Fault;

/// The system on loopback or across namespace hosts; its logs in test_scratch/Standby.<where>.
testing::StandbySystemOptions options_for(int domain, bool hosts) {
  testing::StandbySystemOptions o;
  o.domain = domain;
  o.hosts = hosts;
  o.log_dir = std::filesystem::path(PAPERTRACK_BINARY_DIR) / "test_scratch" /
              (hosts ? "Standby.hosts" : "Standby.loopback");
  std::filesystem::remove_all(o.log_dir);
  std::filesystem::create_directories(o.log_dir);
  return o;
}

/// The standby took over from `primary` at once, and was tracking all along: the median surface
/// error of its first samples is within the spread of the primary's in the 2 s before the fault
/// (the sheet keeps bending and unbending: a standby that had stopped tracking would be off by
/// centimetres).
void expect_took_over(const testing::Failover& f, Fault fault, std::uint64_t primary) {
  std::printf(
      "%s: switch %.1f ms, longest silence %.1f ms, the standby's first sample %.1f ms "
      "after the fault\n",
      testing::fault_name(fault), f.switch_gap_ms, f.silence_ms, f.to_after_fault_ms);
  EXPECT_EQ(f.from, primary);
  EXPECT_NE(f.to, 0u) << "no Paper3D from the standby";
  EXPECT_NE(f.to, primary);
  // Target 100 ms (median of ten, docs/benchmarks.md); a loaded CI machine gets room. The switch
  // itself (the primary's last sample to the standby's first) is the lease and a little; the
  // longest silence in the 1.5 s also counts any stall of the standby under load.
  EXPECT_LT(f.switch_gap_ms, 300.0) << testing::fault_name(fault);
  EXPECT_LT(f.silence_ms, 600.0) << testing::fault_name(fault);
  ASSERT_FALSE(f.first_rms_mm.empty());
  ASSERT_FALSE(f.before_rms_mm.empty());
  const double first_mm = stats::median(f.first_rms_mm);
  const double before_p90_mm = stats::percentile(f.before_rms_mm, 0.9);
  std::printf(
      "  surface error: standby's first %.1f mm (median of %zu), primary's before %.1f mm "
      "(p90)\n",
      first_mm, f.first_rms_mm.size(), before_p90_mm);
  EXPECT_LT(first_mm, 2.0 * before_p90_mm + 2.0);
}

TEST(Standby, StoppedOrKilledPrimaryTheStandbyTakesOverAtOnce) {
  testing::StandbySystem system(options_for(231, false));
  const std::uint64_t primary = system.watch().wait_for_steady_owner(0, 30, 40s);
  ASSERT_NE(primary, 0u) << "no steady Paper3D (logs: test_scratch/Standby.loopback)";

  // Stopped (a hung PC, a debugger): the standby takes over; continued, the primary takes its
  // place back (it is stronger), with the same incarnation.
  const auto stopped = system.fault(Fault::kStop);
  expect_took_over(stopped, Fault::kStop, primary);
  EXPECT_EQ(system.recover(Fault::kStop, stopped), primary);

  // Killed: the standby takes over, and a late joiner gets its newest sample at once. (Each fault
  // starts from a steady primary: on a starved machine a false switch can hand the topic to the
  // standby for a moment, docs/dds.md "Hot standby".)
  ASSERT_EQ(system.watch().wait_for_steady_owner(0, 10, 5s), primary);
  const auto killed = system.fault(Fault::kKill);
  expect_took_over(killed, Fault::kKill, primary);
  {
    dds::Participant late(system.domain(), "late joiner");
    dds::Topic<dds::Paper3DMsg> topic(late);
    const auto joined = Clock::now();
    dds::Reader<dds::Paper3DMsg> reader(late, topic);
    const auto got = reader.take_one(2000ms);
    ASSERT_TRUE(got) << "the late joiner got nothing";
    EXPECT_LT(Clock::now() - joined, 500ms);
    EXPECT_TRUE(got->sample->initialised);
  }
  // Restarted (a new incarnation), it owns Paper3D again; killed again, the standby (still
  // tracking) takes over again.
  const std::uint64_t restarted = system.recover(Fault::kKill, killed);
  EXPECT_NE(restarted, 0u) << "the restarted primary did not take over again";
  EXPECT_NE(restarted, primary);
  EXPECT_NE(restarted, killed.to);
  ASSERT_EQ(system.watch().wait_for_steady_owner(0, 10, 5s), restarted);
  const auto again = system.fault(Fault::kKill);
  expect_took_over(again, Fault::kKill, restarted);
  EXPECT_EQ(again.to, killed.to);
}

TEST(Standby, PrimarysHostCutOffTheStandbyOnAnotherHostTakesOver) {
  if (!testing::VirtualHosts::available())
    GTEST_SKIP() << "network namespaces need root and iproute2";
  testing::StandbySystem system(options_for(232, true));
  const std::uint64_t primary = system.watch().wait_for_steady_owner(0, 30, 40s);
  ASSERT_NE(primary, 0u) << "no steady Paper3D across the hosts (logs: test_scratch/Standby.hosts)";
  const auto cut = system.fault(Fault::kCut);
  expect_took_over(cut, Fault::kCut, primary);
  // The link back: the primary (never restarted) owns Paper3D again.
  EXPECT_EQ(system.recover(Fault::kCut, cut), primary);
}

}  // namespace
}  // namespace papertrack
