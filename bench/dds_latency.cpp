// Round-trip latency of Paper2D- and Paper3D-sized samples through papertrack::dds, beside
// ddsperf (cyclonedds-tools) on the same loopback configuration and payload size, in the same run
// (docs/benchmarks.md, "DDS transport"). Two processes each: this program pings, a child of it
// (--pong) echoes on the waitset thread; ddsperf ping/pong in waitset mode likewise.
//
//   dds_latency [--round-trips N] [--seconds S] [--repeat R] [--domain D] [--ddsperf PATH]
//
// Nothing leaves the machine: both use deploy/dds/loopback.xml. Domains D (ours) and D + 1.

#include <cstdio>
#include <fstream>
#include <iostream>
#include <regex>
#include <thread>

#include "papertrack/cli/args.hpp"
#include "papertrack/dds/convert_detections.hpp"
#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/shutdown.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/waitset.hpp"
#include "papertrack/models/surface_grid.hpp"
#include "papertrack/process/child_process.hpp"
#include "papertrack/stats/percentile.hpp"

namespace {

using namespace papertrack;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const std::string kConfig = std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml";

// A whole sheet seen by one camera: 30 markers with all their dots.
dds::Owned<dds::Paper2DMsg> sheet_frame() {
  const auto layout = markers::SheetLayout::make({});
  std::vector<vision::DetectedMarker> ms;
  for (const auto& p : layout.markers()) {
    vision::DetectedMarker d;
    d.id = p.id;
    d.code = p.code;
    d.quality = 0.9;
    d.center_px = {p.center_mm.x * 4, p.center_mm.y * 3};
    for (const auto& dot : p.dots)
      d.dot_storage[d.dot_count++] = {
          dot.bar, dot.index, {dot.center_mm.x * 4, dot.center_mm.y * 3}};
    ms.push_back(d);
  }
  return dds::to_paper2d({"cam0", 1, dds::now_ns(), 1280, 960, 1.0}, ms);
}

// The model of a 21 x 25 node grid (4 x 4 quads per marker, the models' default) with 30 marker
// poses.
dds::Owned<dds::Paper3DMsg> sheet_model() {
  models::PaperState s;
  s.surface = models::make_paper_grid(markers::SheetSpec{}, 21, 25);
  for (int id = 0; id < 30; ++id)
    s.markers.push_back({id, true, Eigen::Isometry3d::Identity()});
  return dds::to_paper3d(s);
}

template <class T>
void pong(const dds::Participant& p, const std::string& name, dds::WaitsetLoop& loop,
          std::vector<std::unique_ptr<void, void (*)(void*)>>& keep) {
  auto* ping_reader = new dds::Reader<T>(p, dds::Topic<T>(p, "bench_ping_" + name));
  auto* pong_writer = new dds::Writer<T>(p, dds::Topic<T>(p, "bench_pong_" + name));
  keep.emplace_back(ping_reader, [](void* x) { delete static_cast<dds::Reader<T>*>(x); });
  keep.emplace_back(pong_writer, [](void* x) { delete static_cast<dds::Writer<T>*>(x); });
  loop.on_data(*ping_reader,
               [pong_writer](const T& s, const dds::SampleInfo&) { pong_writer->write(s); });
}

int run_pong(int domain) {
  const auto p = dds::Participant::create(dds::DomainConfig::from_file(domain, kConfig), "pong");
  dds::WaitsetLoop loop(p);
  std::vector<std::unique_ptr<void, void (*)(void*)>> keep;
  pong<dds::Paper2DMsg>(p, "2d", loop, keep);
  pong<dds::Paper3DMsg>(p, "3d", loop, keep);
  dds::SignalShutdown shutdown(loop);
  loop.run_for(120s);
  return 0;
}

struct Figures {
  double median_us = 0, p90_us = 0, p99_us = 0;
  std::size_t count = 0;
};

Figures figures(std::vector<double> v) {
  Figures f;
  if (v.empty()) return f;
  f.median_us = stats::median(v);
  f.p90_us = stats::percentile(v, 0.9);
  f.p99_us = stats::percentile(v, 0.99);
  f.count = v.size();
  return f;
}

// Our round trips: ping on the loop's thread when the previous pong arrives (as ddsperf does).
template <class T>
Figures ping(const dds::Participant& p, const std::string& name, const T& sample, int round_trips,
             std::uint32_t& serialized_bytes) {
  dds::Topic<T> ping_t(p, "bench_ping_" + name), pong_t(p, "bench_pong_" + name);
  dds::Writer<T> writer(p, ping_t);
  dds::Reader<T> reader(p, pong_t);
  if (!writer.wait_for_readers(1, 10s) || !reader.wait_for_writers(1, 10s))
    throw std::runtime_error("the pong process did not match");
  // The size on the wire, from a raw reader of our own pings.
  {
    dds::Reader<T> raw(p, ping_t);
    writer.write(sample);
    raw.wait_for_data(2s);
    raw.take_serialized(
        [&](std::size_t bytes, const dds::SampleInfo&) {
          serialized_bytes = static_cast<std::uint32_t>(bytes);
        },
        1);
    reader.take_one(2s);  // its pong
  }
  constexpr int kWarmUp = 200;
  std::vector<double> rtts;
  int sent = 0;
  Clock::time_point t0;
  dds::WaitsetLoop loop(p);
  auto send = [&] {
    t0 = Clock::now();
    writer.write(sample);
    ++sent;
  };
  loop.on_data(reader, [&](const T&, const dds::SampleInfo&) {
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (sent > kWarmUp) rtts.push_back(us);
    if (sent >= kWarmUp + round_trips) {
      loop.stop();
      return;
    }
    send();
  });
  send();
  loop.run_for(120s);
  return figures(rtts);
}

// ddsperf ping/pong on the same configuration; figures of its per-second reports after the first.
// ddsperf reports half the round trip ((now - ping's source timestamp) / 2, its "latency"): the
// figures are doubled here into round trips, like ours.
Figures ddsperf(const std::string& program, int domain, std::uint32_t size_bytes, double seconds,
                const std::filesystem::path& dir) {
  const std::vector<std::pair<std::string, std::string>> env = {
      {"CYCLONEDDS_URI", "file://" + kConfig}};
  auto pong_proc =
      process::ChildProcess::spawn({{program, "-i", std::to_string(domain), "pong", "waitset"},
                                    env,
                                    dir / "pong.out",
                                    dir / "pong.err"});
  std::this_thread::sleep_for(300ms);
  const auto out = dir / ("ping-" + std::to_string(size_bytes) + ".out");
  std::filesystem::remove(out);
  auto ping_proc = process::ChildProcess::spawn(
      {{program, "-D", std::to_string(static_cast<int>(seconds)), "-i", std::to_string(domain),
        "ping", "size", std::to_string(size_bytes), "waitset"},
       env,
       out,
       dir / "ping.err"});
  ping_proc.wait_for(std::chrono::milliseconds(static_cast<int>(seconds * 1000) + 10000));
  ping_proc.stop();
  pong_proc.stop();
  std::ifstream in(out);
  const std::regex line(
      R"(size (\d+) mean [\d.]+us min [\d.]+us 50% ([\d.]+)us 90% ([\d.]+)us 99% ([\d.]+)us .* cnt (\d+))");
  std::string text;
  std::vector<Figures> seconds_figures;
  while (std::getline(in, text)) {
    std::smatch m;
    if (std::regex_search(text, m, line))
      seconds_figures.push_back(
          {std::stod(m[2]), std::stod(m[3]), std::stod(m[4]), std::stoul(m[5])});
  }
  if (seconds_figures.size() > 1) seconds_figures.erase(seconds_figures.begin());  // warm-up
  Figures f;
  if (seconds_figures.empty()) return f;
  // Count-weighted mean of the per-second percentiles.
  for (const auto& s : seconds_figures) {
    f.median_us += s.median_us * static_cast<double>(s.count);
    f.p90_us += s.p90_us * static_cast<double>(s.count);
    f.p99_us += s.p99_us * static_cast<double>(s.count);
    f.count += s.count;
  }
  const double n = static_cast<double>(f.count);
  f.median_us *= 2 / n;
  f.p90_us *= 2 / n;
  f.p99_us *= 2 / n;
  return f;
}

int run(int argc, char** argv) {
  const cli::Args args(
      argc, argv, {"--round-trips", "--domain", "--ddsperf", "--seconds", "--repeat"}, {"--pong"});
  const int domain = args.integer("--domain", 198, 0, dds::kMaxDomainId - 1);
  if (args.has("--pong")) return run_pong(domain);
  const int round_trips = args.integer("--round-trips", 5000, 10, 10'000'000);
  const double seconds = args.number("--seconds", 4, 2, 600);
  const int repeats = args.integer("--repeat", 3, 1, 100);
  const std::string ddsperf_program = args.value("--ddsperf").value_or("/usr/bin/ddsperf");
  const auto dir =
      std::filesystem::temp_directory_path() / ("dds_latency_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);

  char self[4096] = {};
  if (::readlink("/proc/self/exe", self, sizeof self - 1) <= 0)
    throw std::runtime_error("no /proc/self/exe");
  auto pong_proc =
      process::ChildProcess::spawn({{self, "--pong", "--domain", std::to_string(domain)},
                                    {},
                                    dir / "ours-pong.out",
                                    dir / "ours-pong.err"});
  const auto p = dds::Participant::create(dds::DomainConfig::from_file(domain, kConfig), "ping");

  struct Row {
    std::string payload;
    std::uint32_t bytes = 0;
    Figures ours, theirs;
  };
  // Ours and ddsperf alternate, payload by payload, so that both see the same load.
  std::vector<Row> rows;
  for (int rep = 0; rep < repeats; ++rep) {
    for (int kind = 0; kind < 2; ++kind) {
      Row r;
      if (kind == 0) {
        r.payload = "Paper2D (30 markers, all dots)";
        r.ours = ping(p, "2d", *sheet_frame(), round_trips, r.bytes);
      } else {
        r.payload = "Paper3D (21x25 nodes, 30 poses)";
        r.ours = ping(p, "3d", *sheet_model(), round_trips, r.bytes);
      }
      r.theirs = ddsperf(ddsperf_program, domain + 1, r.bytes, seconds, dir);
      rows.push_back(r);
    }
  }
  pong_proc.stop();
  std::filesystem::remove_all(dir);

  std::printf("Round trips in us (ddsperf prints half a round trip; doubled here).\n");
  std::printf(
      "| payload | bytes | papertrack::dds median / p90 / p99 (us) | ddsperf median / p90 / p99 "
      "(us) | ratio (median) |\n");
  std::printf("|---|---:|---:|---:|---:|\n");
  std::vector<double> ratios[2];
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const double ratio = r.theirs.median_us > 0 ? r.ours.median_us / r.theirs.median_us : 0.0;
    ratios[i % 2].push_back(ratio);
    std::printf("| %s | %u | %.1f / %.1f / %.1f (n=%zu) | %.1f / %.1f / %.1f (n=%zu) | %.2f |\n",
                r.payload.c_str(), r.bytes, r.ours.median_us, r.ours.p90_us, r.ours.p99_us,
                r.ours.count, r.theirs.median_us, r.theirs.p90_us, r.theirs.p99_us, r.theirs.count,
                ratio);
  }
  for (int k = 0; k < 2; ++k) {
    if (!ratios[k].empty())
      std::printf("median ratio %s over %zu runs: %.2f\n", k == 0 ? "Paper2D" : "Paper3D",
                  ratios[k].size(), stats::median(ratios[k]));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("dds_latency", [&] { return run(argc, argv); });
}
