#pragma once
// The system as DDS discovery sees it (builtin topics DCPSParticipant, DCPSPublication,
// DCPSSubscription): every participant with its host, pid and process, and every reader and
// writer with its topic, type, partitions and QoS. What papertrack-monitor list shows.

#include <dds/dds.h>

#include <cstdint>
#include <string>
#include <vector>

#include "papertrack/dds/domain.hpp"

namespace papertrack::dds {

struct ParticipantInfo {
  std::string guid;
  std::string hostname;      // property __Hostname
  std::string process_name;  // property __ProcessName
  std::int64_t pid = 0;      // property __Pid
  std::string service;       // property papertrack.service (our Participant's name)
  bool self = false;         // the observing participant itself
};

struct EndpointInfo {
  std::string guid;
  std::string participant_guid;
  std::string topic;
  std::string type;
  bool writer = false;
  std::vector<std::string> partitions;
  bool reliable = false;
  bool transient_local = false;
  int history_depth = 1;               // 0: keep-all
  dds_instance_handle_t instance = 0;  // as SampleInfo::publication names writers
};

struct SystemSnapshot {
  std::vector<ParticipantInfo> participants;
  std::vector<EndpointInfo> endpoints;  // writers and readers

  const ParticipantInfo* participant(const std::string& guid) const;
  std::vector<const EndpointInfo*> writers_of(const std::string& topic) const;
};

/// Reads the builtin topics of a participant's domain.
class Discovery {
 public:
  explicit Discovery(const Participant& participant);
  /// What is known now (alive participants and endpoints only).
  SystemSnapshot snapshot();

 private:
  Participant participant_;
  Entity participants_, publications_, subscriptions_;
};

std::string to_string(const dds_guid_t& guid);

}  // namespace papertrack::dds
