// papertrack-monitor: what runs on a papertrack system, seen through DDS; reads, never writes
// (docs/services/monitor.md).
//
//   list                processes, hosts, topics, readers and writers (builtin topics)
//   echo TOPIC          every sample
//   hz TOPIC            rate, overall and per instance (camera)
//   delay TOPIC         capture time (or source timestamp) to arrival
//   bw TOPIC            serialized bytes per second
//
// Exit: 0 when done (--duration, --count, SIGINT/SIGTERM), 2 for a bad command line, 1 for any
// other error.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "papertrack/cli/args.hpp"
#include "papertrack/dds/discovery.hpp"
#include "papertrack/dds/message_json.hpp"
#include "papertrack/dds/paper2d.hpp"
#include "papertrack/dds/shutdown.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/dds/waitset.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/stats/percentile.hpp"

namespace {

using namespace papertrack;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr std::string_view kUsage = R"(Usage: papertrack-monitor VERB [TOPIC] [options]
Watches a running papertrack system over DDS; writes nothing.
Verbs:
  list            participants (host, pid, process, service), topics, readers and writers
  echo TOPIC      print every sample
  hz TOPIC        sample rate, overall and per instance (camera, robot, task)
  delay TOPIC     arrival minus capture time: Paper2D capture_time_ns, Paper3D data_time_ns,
                  others the writer's source timestamp
  bw TOPIC        serialized bytes per second and per sample
Topics: CameraInfo Paper2D Paper3D WorldState RobotCommand RobotState TaskState
Options:
  --json            machine-readable output (echo: one JSON object per line)
  --duration S      stop after S seconds (list: discovery time, default 1.5)
  --count N         stop after N samples (echo, hz, delay, bw)
  --domain ID       DDS domain id (default 0)
  --config FILE     Cyclone DDS configuration; default $CYCLONEDDS_URI, else loopback only
  --partition P     DDS partition(s), comma-separated (default: the default partition)
Stops cleanly on SIGINT/SIGTERM and prints its summary.
)";

struct Options {
  bool json = false;
  std::optional<double> duration_s;
  std::optional<long> count;
  std::vector<std::string> partitions;
};

json stats_ms(const std::vector<double>& v) {
  if (v.empty()) return json::object();
  double sum = 0;
  for (double x : v)
    sum += x;
  return {{"mean", sum / static_cast<double>(v.size())},
          {"median", stats::median(v)},
          {"p90", stats::percentile(v, 0.9)},
          {"p99", stats::percentile(v, 0.99)},
          {"min", *std::min_element(v.begin(), v.end())},
          {"max", *std::max_element(v.begin(), v.end())}};
}

// Rate of arrivals (ns): (n - 1) / (last - first).
double rate_hz(const std::vector<std::int64_t>& arrivals) {
  if (arrivals.size() < 2) return 0.0;
  const double span = static_cast<double>(arrivals.back() - arrivals.front()) * 1e-9;
  return span > 0 ? static_cast<double>(arrivals.size() - 1) / span : 0.0;
}

// The time a sample's latency is measured from.
std::int64_t reference_ns(const dds::Paper2DMsg& m, const dds::SampleInfo&) {
  return m.capture_time_ns;
}
std::int64_t reference_ns(const dds::Paper3DMsg& m, const dds::SampleInfo& i) {
  return m.data_time_ns ? m.data_time_ns : i.source_time_ns;
}
template <class T>
std::int64_t reference_ns(const T&, const dds::SampleInfo& i) {
  return i.source_time_ns;
}
template <class T>
const char* reference_name() {
  if constexpr (std::is_same_v<T, dds::Paper2DMsg>) return "capture_time_ns";
  if constexpr (std::is_same_v<T, dds::Paper3DMsg>) return "data_time_ns";
  return "source_timestamp";
}

// Samples of one topic, counted, for every verb but list.
template <class T>
class TopicWatch {
 public:
  TopicWatch(const dds::Participant& participant, const Options& options, std::string verb)
      : options_(options),
        verb_(std::move(verb)),
        subscriber_(participant, options.partitions),
        topic_(participant),
        reader_(subscriber_, topic_, reader_qos()),
        validator_(markers::SheetLayout::make({})) {}

  int run(dds::WaitsetLoop& loop) {
    start_ = Clock::now();
    if (verb_ == "bw") {
      // Serialized samples: sizes as on the wire, no deserialization.
      raw_ = true;
      loop.every(std::chrono::milliseconds(5), [this, &loop] { take_raw(loop); });
    } else {
      loop.on_data(reader_, [this, &loop](const T& s, const dds::SampleInfo& i) {
        on_sample(s, i);
        if (options_.count && samples_ >= *options_.count) loop.stop();
      });
    }
    if (!options_.json && verb_ != "echo")
      loop.every(std::chrono::seconds(1), [this] { progress(); });
    if (options_.duration_s)
      loop.run_for(std::chrono::nanoseconds(static_cast<std::int64_t>(*options_.duration_s * 1e9)));
    else
      loop.run();
    if (verb_ != "echo") summary();
    return 0;
  }

 private:
  static dds::Qos reader_qos() {
    // The topic's own profile, so that memory topics hand a late monitor the latest at once,
    // with a deeper history so that no sample is overwritten before the loop takes it.
    dds::Qos q = dds::TopicTraits<T>::qos();
    q.keep_last(64);
    return q;
  }

  void on_sample(const T& s, const dds::SampleInfo& info) {
    ++samples_;
    arrivals_.push_back(info.arrival_ns);
    per_key_[dds::key_of(s)].push_back(info.arrival_ns);
    if constexpr (std::is_same_v<T, dds::Paper2DMsg>) validator_.accept(s, drops_);
    if (verb_ == "echo") {
      const json data = dds::to_json(s);
      if (options_.json) {
        std::cout << json{{"topic", topic_.name()},
                          {"source_time_ns", info.source_time_ns},
                          {"arrival_ns", info.arrival_ns},
                          {"data", data}}
                         .dump()
                  << '\n';
      } else {
        std::cout << "--- " << topic_.name() << " " << dds::key_of(s) << "\n"
                  << data.dump(2) << '\n';
      }
      std::cout.flush();
    } else if (verb_ == "delay") {
      delays_ms_.push_back(static_cast<double>(info.arrival_ns - reference_ns(s, info)) * 1e-6);
    }
  }

  void take_raw(dds::WaitsetLoop& loop) {
    const auto count = [&](std::size_t serialized_bytes, const dds::SampleInfo& info) {
      ++samples_;
      arrivals_.push_back(info.arrival_ns);
      bytes_ += serialized_bytes;
      sizes_.push_back(static_cast<std::uint32_t>(serialized_bytes));
    };
    while (reader_.take_serialized(count) > 0) {
      if (options_.count && samples_ >= *options_.count) {
        loop.stop();
        return;
      }
    }
  }

  json result() const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    json r{{"topic", topic_.name()}, {"type", dds::TopicTraits<T>::descriptor().m_typename},
           {"verb", verb_},          {"samples", samples_},
           {"elapsed_s", elapsed},   {"writers", reader_.matched_writers()}};
    if (verb_ == "hz") {
      r["rate_hz"] = rate_hz(arrivals_);
      std::vector<double> intervals;
      for (std::size_t i = 1; i < arrivals_.size(); ++i)
        intervals.push_back(static_cast<double>(arrivals_[i] - arrivals_[i - 1]) * 1e-6);
      r["interval_ms"] = stats_ms(intervals);
      json keys = json::object();
      for (const auto& [k, a] : per_key_)
        if (!k.empty()) keys[k] = {{"samples", a.size()}, {"rate_hz", rate_hz(a)}};
      r["per_instance"] = keys;
    } else if (verb_ == "delay") {
      r["reference"] = reference_name<T>();
      r["delay_ms"] = stats_ms(delays_ms_);
    } else if (verb_ == "bw") {
      const double span = arrivals_.size() >= 2
                              ? static_cast<double>(arrivals_.back() - arrivals_.front()) * 1e-9
                              : 0.0;
      r["bytes"] = bytes_;
      r["mean_sample_bytes"] =
          samples_ ? static_cast<double>(bytes_) / static_cast<double>(samples_) : 0.0;
      r["max_sample_bytes"] = sizes_.empty() ? 0 : *std::max_element(sizes_.begin(), sizes_.end());
      // Over the span of arrivals, excluding the first sample's bytes (it opens the span).
      r["bytes_per_s"] = span > 0 ? static_cast<double>(bytes_ - sizes_.front()) / span : 0.0;
    }
    if constexpr (std::is_same_v<T, dds::Paper2DMsg>) {
      json drops = json::object();
      for (std::size_t i = 0; i < static_cast<std::size_t>(dds::DropReason::kCount); ++i) {
        const auto reason = static_cast<dds::DropReason>(i);
        if (drops_.count(reason)) drops[std::string(dds::to_string(reason))] = drops_.count(reason);
      }
      if (!raw_) r["invalid"] = drops;
    }
    return r;
  }

  void progress() const {
    const json r = result();
    std::cout << topic_.name() << ": " << r["samples"] << " samples";
    if (verb_ == "hz") std::cout << ", " << r["rate_hz"].get<double>() << " Hz";
    if (verb_ == "delay" && !delays_ms_.empty())
      std::cout << ", median delay " << r["delay_ms"]["median"].get<double>() << " ms";
    if (verb_ == "bw") std::cout << ", " << r["bytes_per_s"].get<double>() / 1e3 << " kB/s";
    std::cout << std::endl;
  }

  void summary() const {
    const json r = result();
    if (options_.json) {
      std::cout << r.dump() << std::endl;
      return;
    }
    std::cout << "summary: " << r.dump(2) << std::endl;
  }

  const Options& options_;
  std::string verb_;
  dds::Subscriber subscriber_;
  dds::Topic<T> topic_;
  dds::Reader<T> reader_;
  dds::Paper2DValidator validator_;
  dds::DropCounter drops_;
  bool raw_ = false;
  Clock::time_point start_;
  long samples_ = 0;
  std::uint64_t bytes_ = 0;
  std::vector<std::uint32_t> sizes_;
  std::vector<std::int64_t> arrivals_;
  std::map<std::string, std::vector<std::int64_t>> per_key_;
  std::vector<double> delays_ms_;
};

template <class T>
int watch(const dds::Participant& p, const Options& o, const std::string& verb) {
  dds::WaitsetLoop loop(p);
  TopicWatch<T> w(p, o, verb);
  dds::SignalShutdown shutdown(loop);
  return w.run(loop);
}

int list(const dds::Participant& participant, const Options& options) {
  dds::Discovery discovery(participant);
  dds::WaitsetLoop loop(participant);
  dds::SignalShutdown shutdown(loop);
  loop.run_for(
      std::chrono::nanoseconds(static_cast<std::int64_t>(options.duration_s.value_or(1.5) * 1e9)));
  const auto snap = discovery.snapshot();

  json participants = json::array();
  for (const auto& p : snap.participants) {
    if (p.self) continue;
    participants.push_back({{"guid", p.guid},
                            {"hostname", p.hostname},
                            {"pid", p.pid},
                            {"process", p.process_name},
                            {"service", p.service}});
  }
  std::map<std::string, json> topics;
  json endpoints = json::array();
  for (const auto& e : snap.endpoints) {
    const auto* owner = snap.participant(e.participant_guid);
    if (owner && owner->self) continue;
    json ej{{"guid", e.guid},
            {"kind", e.writer ? "writer" : "reader"},
            {"topic", e.topic},
            {"type", e.type},
            {"partitions", e.partitions},
            {"reliable", e.reliable},
            {"transient_local", e.transient_local},
            {"history_depth", e.history_depth},
            {"participant", e.participant_guid},
            {"pid", owner ? owner->pid : 0},
            {"hostname", owner ? owner->hostname : ""},
            {"process", owner ? owner->process_name : ""}};
    endpoints.push_back(ej);
    auto& t = topics[e.topic];
    if (t.is_null()) t = {{"name", e.topic}, {"type", e.type}, {"writers", 0}, {"readers", 0}};
    t[e.writer ? "writers" : "readers"] = t[e.writer ? "writers" : "readers"].get<int>() + 1;
  }
  json topic_list = json::array();
  for (auto& [name, t] : topics)
    topic_list.push_back(t);
  std::map<std::string, int> hosts;
  for (const auto& p : participants)
    ++hosts[p["hostname"].get<std::string>()];

  if (options.json) {
    json h = json::array();
    for (const auto& [name, n] : hosts)
      h.push_back({{"hostname", name}, {"participants", n}});
    std::cout << json{{"domain", participant.domain_id()},
                      {"hosts", h},
                      {"participants", participants},
                      {"topics", topic_list},
                      {"endpoints", endpoints}}
                     .dump()
              << std::endl;
    return 0;
  }
  std::cout << "domain " << participant.domain_id() << ": " << participants.size()
            << " participants on " << hosts.size() << " hosts\n";
  for (const auto& p : participants)
    std::cout << "  " << p["hostname"].get<std::string>() << " pid " << p["pid"] << " "
              << p["process"].get<std::string>() << " (" << p["service"].get<std::string>()
              << ")\n";
  std::cout << "topics:\n";
  for (const auto& t : topic_list)
    std::cout << "  " << t["name"].get<std::string>() << " [" << t["type"].get<std::string>()
              << "] writers " << t["writers"] << " readers " << t["readers"] << "\n";
  std::cout << "endpoints:\n";
  for (const auto& e : endpoints) {
    std::string parts;
    for (const auto& p : e["partitions"]) {
      if (!parts.empty()) parts += ',';
      parts += p.get<std::string>();
    }
    std::cout << "  " << e["kind"].get<std::string>() << " " << e["topic"].get<std::string>()
              << " pid " << e["pid"] << " " << e["process"].get<std::string>()
              << (e["reliable"].get<bool>() ? " reliable" : " best-effort")
              << (e["transient_local"].get<bool>() ? " transient-local" : " volatile")
              << (parts.empty() ? "" : " partitions " + parts) << "\n";
  }
  return 0;
}

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"--duration", "--count", "--domain", "--config", "--partition"},
                       {"--json"});
  if (args.help()) {
    std::cout << kUsage;
    return 0;
  }
  const auto& pos = args.positional();
  if (pos.empty()) throw cli::UsageError("missing verb (list, echo, hz, delay, bw)");
  const std::string verb = pos[0];
  const bool topic_verb = verb == "echo" || verb == "hz" || verb == "delay" || verb == "bw";
  if (verb != "list" && !topic_verb) throw cli::UsageError("unknown verb \"" + verb + "\"");
  if (topic_verb && pos.size() != 2) throw cli::UsageError(verb + " needs one TOPIC");
  if (verb == "list" && pos.size() != 1) throw cli::UsageError("list takes no TOPIC");
  std::string topic;
  if (topic_verb) {
    topic = pos[1];
    std::string known;
    bool found = false;
    for (const auto& t : dds::standard_topics()) {
      if (!known.empty()) known += ", ";
      known += t.name;
      found = found || t.name == topic;
    }
    if (!found) throw cli::UsageError("unknown topic \"" + topic + "\" (known: " + known + ")");
  }

  Options options;
  options.json = args.has("--json");
  if (args.value("--duration")) options.duration_s = args.number("--duration", 0, 0.0, 1e6);
  if (args.value("--count")) options.count = args.integer("--count", 1, 1, 1'000'000'000);
  if (const auto p = args.value("--partition")) options.partitions = cli::split_list(*p);
  const int domain = args.integer("--domain", dds::kDefaultDomainId, 0, dds::kMaxDomainId);
  const auto participant = dds::Participant::create(
      dds::DomainConfig::resolve(domain, args.value("--config")), "papertrack-monitor");

  if (verb == "list") return list(participant, options);
  if (topic == "CameraInfo") return watch<dds::CameraInfoMsg>(participant, options, verb);
  if (topic == "Paper2D") return watch<dds::Paper2DMsg>(participant, options, verb);
  if (topic == "Paper3D") return watch<dds::Paper3DMsg>(participant, options, verb);
  if (topic == "WorldState") return watch<dds::WorldStateMsg>(participant, options, verb);
  if (topic == "RobotCommand") return watch<dds::RobotCommandMsg>(participant, options, verb);
  if (topic == "RobotState") return watch<dds::RobotStateMsg>(participant, options, verb);
  return watch<dds::TaskStateMsg>(participant, options, verb);
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("papertrack-monitor", [&] { return run(argc, argv); });
}
