#include "papertrack/dds/discovery.hpp"

#include <cstdio>
#include <cstdlib>
#include <map>

#include "papertrack/dds/error.hpp"

namespace papertrack::dds {

std::string to_string(const dds_guid_t& guid) {
  std::string s;
  char b[3];
  for (int i = 0; i < 16; ++i) {
    std::snprintf(b, sizeof b, "%02x", guid.v[i]);
    s += b;
    if (i == 3 || i == 7 || i == 11) s += ':';
  }
  return s;
}

const ParticipantInfo* SystemSnapshot::participant(const std::string& guid) const {
  for (const auto& p : participants)
    if (p.guid == guid) return &p;
  return nullptr;
}

std::vector<const EndpointInfo*> SystemSnapshot::writers_of(const std::string& topic) const {
  std::vector<const EndpointInfo*> out;
  for (const auto& e : endpoints)
    if (e.writer && e.topic == topic) out.push_back(&e);
  return out;
}

namespace {

Qos builtin_reader_qos() {
  Qos q;
  q.reliable().transient_local().keep_last(1);
  return q;
}

std::string prop(const dds_qos_t* qos, const char* name) {
  char* value = nullptr;
  if (!qos || !dds_qget_prop(qos, name, &value) || !value) return {};
  std::string s = value;
  dds_free(value);
  return s;
}

// "key=value" lines of a participant's USER_DATA (domain.cpp writes them).
std::map<std::string, std::string> user_data_fields(const dds_qos_t* qos) {
  std::map<std::string, std::string> fields;
  void* data = nullptr;
  size_t size = 0;
  if (!qos || !dds_qget_userdata(qos, &data, &size) || !data) return fields;
  const std::string text(static_cast<const char*>(data), size);
  dds_free(data);
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(at, end - at);
    if (const auto eq = line.find('='); eq != std::string::npos)
      fields[line.substr(0, eq)] = line.substr(eq + 1);
    at = end + 1;
  }
  return fields;
}

template <class F>
void read_alive(dds_entity_t reader, F f) {
  constexpr std::uint32_t kBatch = 64;
  // read (not take): the builtin readers keep the current state of the system.
  void* buffers[kBatch] = {};
  dds_sample_info_t infos[kBatch];
  const dds_return_t n =
      dds_read_mask(reader, buffers, infos, kBatch, kBatch,
                    DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ALIVE_INSTANCE_STATE);
  if (n < 0) throw DdsError(std::string("reading a builtin topic: ") + dds_strretcode(n));
  for (dds_return_t i = 0; i < n; ++i)
    if (infos[i].valid_data) f(buffers[i], infos[i]);
  dds_return_loan(reader, buffers, n);
}

EndpointInfo endpoint(const dds_builtintopic_endpoint_t& e, bool writer,
                      dds_instance_handle_t instance) {
  EndpointInfo info;
  info.guid = to_string(e.key);
  info.participant_guid = to_string(e.participant_key);
  info.topic = e.topic_name ? e.topic_name : "";
  info.type = e.type_name ? e.type_name : "";
  info.writer = writer;
  info.instance = instance;
  if (e.qos) {
    uint32_t n = 0;
    char** ps = nullptr;
    if (dds_qget_partition(e.qos, &n, &ps)) {
      for (uint32_t i = 0; i < n; ++i) {
        info.partitions.emplace_back(ps[i]);
        dds_free(ps[i]);
      }
      dds_free(ps);
    }
    dds_reliability_kind_t rel;
    if (dds_qget_reliability(e.qos, &rel, nullptr)) info.reliable = rel == DDS_RELIABILITY_RELIABLE;
    dds_durability_kind_t dur;
    if (dds_qget_durability(e.qos, &dur))
      info.transient_local = dur == DDS_DURABILITY_TRANSIENT_LOCAL;
    dds_history_kind_t hk;
    int32_t depth = 1;
    if (dds_qget_history(e.qos, &hk, &depth))
      info.history_depth = hk == DDS_HISTORY_KEEP_ALL ? 0 : depth;
  }
  return info;
}

}  // namespace

Discovery::Discovery(const Participant& participant)
    : participant_(participant),
      participants_(participant,
                    check(dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT,
                                            builtin_reader_qos().get(), nullptr),
                          "reading DCPSParticipant")),
      publications_(participant,
                    check(dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION,
                                            builtin_reader_qos().get(), nullptr),
                          "reading DCPSPublication")),
      subscriptions_(participant, check(dds_create_reader(participant.handle(),
                                                          DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION,
                                                          builtin_reader_qos().get(), nullptr),
                                        "reading DCPSSubscription")) {}

SystemSnapshot Discovery::snapshot() {
  SystemSnapshot snap;
  dds_guid_t self_guid;
  std::string self;
  if (dds_get_guid(participant_.handle(), &self_guid) == DDS_RETCODE_OK)
    self = to_string(self_guid);
  read_alive(participants_.handle(), [&](void* sample, const dds_sample_info_t&) {
    const auto& p = *static_cast<const dds_builtintopic_participant_t*>(sample);
    ParticipantInfo info;
    info.guid = to_string(p.key);
    const auto ours = user_data_fields(p.qos);
    auto either = [&](const char* cyclone, const char* key) {
      auto v = prop(p.qos, cyclone);
      if (!v.empty()) return v;
      const auto it = ours.find(key);
      return it == ours.end() ? std::string() : it->second;
    };
    info.hostname = either("__Hostname", "papertrack.hostname");
    info.process_name = either("__ProcessName", "papertrack.process");
    const std::string pid = either("__Pid", "papertrack.pid");
    info.pid = pid.empty() ? 0 : std::strtoll(pid.c_str(), nullptr, 10);
    info.service = either("papertrack.service", "papertrack.service");
    info.self = info.guid == self;
    snap.participants.push_back(std::move(info));
  });
  read_alive(publications_.handle(), [&](void* sample, const dds_sample_info_t& si) {
    snap.endpoints.push_back(endpoint(*static_cast<const dds_builtintopic_endpoint_t*>(sample),
                                      true, si.instance_handle));
  });
  read_alive(subscriptions_.handle(), [&](void* sample, const dds_sample_info_t& si) {
    snap.endpoints.push_back(endpoint(*static_cast<const dds_builtintopic_endpoint_t*>(sample),
                                      false, si.instance_handle));
  });
  return snap;
}

}  // namespace papertrack::dds
