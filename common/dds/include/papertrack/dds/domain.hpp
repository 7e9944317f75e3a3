#pragma once
// Domains and participants, always on an explicit configuration (docs/dds.md, "Configs").
//
// Cyclone DDS picks a network interface by itself when it is given no configuration; papertrack
// never lets it. A DomainConfig is either the built-in loopback configuration (the default of
// every program and test: bound to 127.0.0.1, unicast discovery, nothing leaves the machine), a
// file (--config FILE, e.g. deploy/dds/multihost-unicast.xml rendered for a host), or XML made
// by unicast().

#include <dds/dds.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/dds/qos.hpp"

namespace papertrack::dds {

/// Domain ids: 0..232 (Cyclone's port mapping, 7400 + 250 * id, must stay below 65536).
inline constexpr int kMaxDomainId = 232;
/// The domain every program uses unless told otherwise (--domain).
inline constexpr int kDefaultDomainId = 0;
/// Participants per host the unicast configurations can discover (ParticipantIndex auto).
inline constexpr int kMaxParticipantsPerHost = 64;

/// A configuration that cannot be used: a missing file, a bad domain id, bad addresses.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct DomainConfig {
  int domain_id = kDefaultDomainId;
  /// What Cyclone is given: XML, or file:// URIs (comma-separated, Cyclone's syntax).
  std::string config;
  /// For messages: "built-in loopback", "file /path", ...
  std::string description;

  /// The built-in loopback configuration (identical to deploy/dds/loopback.xml).
  static DomainConfig loopback(int domain_id);
  /// A configuration file. Throws ConfigError when it cannot be read; its XML is checked by
  /// Cyclone when the Domain is created.
  static DomainConfig from_file(int domain_id, const std::filesystem::path& file);
  /// Unicast discovery over one interface (multi-host): deploy/dds/multihost-unicast.xml.in
  /// rendered with this address and peers. Throws ConfigError on an empty address or peer list.
  static DomainConfig unicast(int domain_id, const std::string& interface_address,
                              const std::vector<std::string>& peers);
  /// What programs use: --config FILE when given, else $CYCLONEDDS_URI when set (the launcher
  /// sets it), else loopback(). Never Cyclone's own interface selection.
  static DomainConfig resolve(int domain_id, const std::optional<std::string>& config_file);
};

/// deploy/dds/loopback.xml, as text.
std::string loopback_config_xml();
/// deploy/dds/multihost-unicast.xml.in, as text (placeholders @INTERFACE_ADDRESS@ and @PEERS@).
std::string unicast_config_template();
/// The template with its placeholders replaced (each peer becomes <Peer address="..."/>).
std::string render_unicast_config(const std::string& template_text,
                                  const std::string& interface_address,
                                  const std::vector<std::string>& peers);

/// One DDS domain of this process, created with its configuration. Cyclone allows one per id
/// per process: participants of one process share it (hold it by shared_ptr).
class Domain {
 public:
  /// Throws ConfigError on a bad id, DdsError when Cyclone rejects the configuration (it prints
  /// its reason on stderr) or the domain already exists in this process.
  explicit Domain(const DomainConfig& config);
  ~Domain();
  Domain(const Domain&) = delete;
  Domain& operator=(const Domain&) = delete;

  int id() const { return id_; }
  const std::string& description() const { return description_; }

 private:
  dds_entity_t handle_;
  int id_;
  std::string description_;
};

/// A participant. Copies share it; it is deleted with its last copy and with it every entity it
/// made (topics, readers, writers, which keep it alive while they live).
class Participant {
 public:
  /// A participant named `service` (shown by the monitor as property papertrack.service).
  Participant(std::shared_ptr<Domain> domain, const std::string& service);
  /// Its own domain: what a program with one participant uses.
  static Participant create(const DomainConfig& config, const std::string& service);

  dds_entity_t handle() const { return state_->handle; }
  int domain_id() const { return state_->domain->id(); }
  /// This participant's instance handle (to tell its own endpoints in the builtin topics).
  dds_instance_handle_t instance_handle() const;

 private:
  struct State {
    std::shared_ptr<Domain> domain;
    dds_entity_t handle = 0;
    ~State();
  };
  std::shared_ptr<State> state_;
};

/// An entity owned by a participant (publisher, subscriber, topic, reader, writer, condition):
/// deleted with its last copy, keeps its participant alive.
class Entity {
 public:
  Entity() = default;
  Entity(const Participant& participant, dds_entity_t handle);
  dds_entity_t handle() const { return state_ ? state_->handle : 0; }
  explicit operator bool() const { return state_ != nullptr; }
  const Participant& participant() const { return state_->participant; }

 private:
  struct State {
    State(const Participant& p, dds_entity_t h) : participant(p), handle(h) {}
    ~State();
    State(const State&) = delete;
    State& operator=(const State&) = delete;
    Participant participant;
    dds_entity_t handle;
  };
  std::shared_ptr<State> state_;
};

/// A publisher in some partitions (empty: the default partition ""). Writers created on it
/// publish there only; two systems on one network in different partitions never mix.
class Publisher {
 public:
  explicit Publisher(const Participant& participant,
                     const std::vector<std::string>& partitions = {});
  dds_entity_t handle() const { return entity_.handle(); }
  const Participant& participant() const { return entity_.participant(); }

 private:
  Entity entity_;
};

class Subscriber {
 public:
  explicit Subscriber(const Participant& participant,
                      const std::vector<std::string>& partitions = {});
  dds_entity_t handle() const { return entity_.handle(); }
  const Participant& participant() const { return entity_.participant(); }

 private:
  Entity entity_;
};

/// Cyclone's clock (UNIX epoch, ns): what capture times and source timestamps are in.
inline std::int64_t now_ns() {
  return dds_time();
}

}  // namespace papertrack::dds
