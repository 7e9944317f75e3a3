#include "papertrack/dds/domain.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "papertrack/dds/error.hpp"
#include "papertrack/dds/incarnation.hpp"

namespace papertrack::dds {
namespace {

#include "dds_configs.inc"

void check_domain_id(int id) {
  if (id < 0 || id > kMaxDomainId)
    throw ConfigError("DDS domain id " + std::to_string(id) + " is out of range 0.." +
                      std::to_string(kMaxDomainId));
}

void replace_all(std::string& text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
}

bool plain_address(const std::string& a) {
  if (a.empty()) return false;
  for (char c : a)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == ':' || c == '-' ||
          c == '_'))
      return false;
  return true;
}

}  // namespace

std::string loopback_config_xml() {
  return kLoopbackXml;
}
std::string unicast_config_template() {
  return kUnicastTemplate;
}

std::string render_unicast_config(const std::string& template_text,
                                  const std::string& interface_address,
                                  const std::vector<std::string>& peers) {
  if (!plain_address(interface_address))
    throw ConfigError("bad interface address \"" + interface_address + "\"");
  if (peers.empty()) throw ConfigError("a unicast configuration needs at least one peer");
  std::string peer_xml;
  for (const auto& p : peers) {
    if (!plain_address(p)) throw ConfigError("bad peer address \"" + p + "\"");
    peer_xml += "<Peer address=\"" + p + "\"/>";
  }
  std::string text = template_text;
  replace_all(text, "@INTERFACE_ADDRESS@", interface_address);
  replace_all(text, "@PEERS@", peer_xml);
  return text;
}

DomainConfig DomainConfig::loopback(int domain_id) {
  check_domain_id(domain_id);
  return {domain_id, kLoopbackXml, "built-in loopback (deploy/dds/loopback.xml)"};
}

DomainConfig DomainConfig::from_file(int domain_id, const std::filesystem::path& file) {
  check_domain_id(domain_id);
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(file, ec);
  std::ifstream in(absolute);
  if (ec || !in || std::filesystem::is_directory(absolute))
    throw ConfigError("cannot read DDS configuration " + file.string());
  return {domain_id, "file://" + absolute.string(), "file " + absolute.string()};
}

DomainConfig DomainConfig::unicast(int domain_id, const std::string& interface_address,
                                   const std::vector<std::string>& peers) {
  check_domain_id(domain_id);
  return {domain_id, render_unicast_config(kUnicastTemplate, interface_address, peers),
          "unicast on " + interface_address};
}

DomainConfig DomainConfig::resolve(int domain_id, const std::optional<std::string>& config_file) {
  if (config_file) return from_file(domain_id, *config_file);
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri && *uri) {
    check_domain_id(domain_id);
    return {domain_id, uri, std::string("CYCLONEDDS_URI=") + uri};
  }
  return loopback(domain_id);
}

Domain::Domain(const DomainConfig& config)
    : id_(config.domain_id), description_(config.description) {
  check_domain_id(id_);
  if (config.config.empty())
    throw ConfigError("DDS domain " + std::to_string(id_) + ": no configuration given");
  const dds_entity_t handle =
      dds_create_domain(static_cast<dds_domainid_t>(id_), config.config.c_str());
  if (handle < 0)
    throw DdsError("cannot create DDS domain " + std::to_string(id_) + " with " +
                   config.description + ": " + dds_strretcode(handle) +
                   (handle == DDS_RETCODE_PRECONDITION_NOT_MET
                        ? " (the domain exists in this process already)"
                        : ""));
  handle_ = handle;
}

Domain::~Domain() {
  dds_delete(handle_);
}

Participant::State::~State() {
  if (handle > 0) dds_delete(handle);
}

Participant::Participant(std::shared_ptr<Domain> domain, const std::string& service)
    : state_(std::make_shared<State>()) {
  if (!domain) throw std::invalid_argument("Participant: no domain");
  state_->domain = std::move(domain);
  // Who we are, for the monitor: Cyclone 0.10 sends neither its __Hostname/__Pid/__ProcessName
  // nor user properties to other processes, but USER_DATA travels with discovery, so the names
  // go there as "key=value" lines (discovery.cpp reads them back).
  const std::string& host = process_incarnation().host;
  std::string process;
  if (std::ifstream comm("/proc/self/comm"); comm) std::getline(comm, process);
  Qos q;
  q.entity_name(service).user_data(
      "papertrack.service=" + service + "\npapertrack.hostname=" + host +
      "\npapertrack.pid=" + std::to_string(::getpid()) + "\npapertrack.process=" + process + "\n");
  state_->handle = check(
      dds_create_participant(static_cast<dds_domainid_t>(state_->domain->id()), q.get(), nullptr),
      "creating a participant in domain " + std::to_string(state_->domain->id()));
}

Participant Participant::create(const DomainConfig& config, const std::string& service) {
  return Participant(std::make_shared<Domain>(config), service);
}

dds_instance_handle_t Participant::instance_handle() const {
  dds_instance_handle_t ih = 0;
  check(dds_get_instance_handle(handle(), &ih), "participant instance handle");
  return ih;
}

Entity::State::~State() {
  dds_delete(handle);
}

Entity::Entity(const Participant& participant, dds_entity_t handle)
    : state_(std::make_shared<State>(participant, handle)) {}

namespace {
dds_entity_t make_publisher(const Participant& p, const std::vector<std::string>& partitions) {
  Qos q;
  if (!partitions.empty()) q.partitions(partitions);
  return check(dds_create_publisher(p.handle(), q.get(), nullptr), "creating a publisher");
}
dds_entity_t make_subscriber(const Participant& p, const std::vector<std::string>& partitions) {
  Qos q;
  if (!partitions.empty()) q.partitions(partitions);
  return check(dds_create_subscriber(p.handle(), q.get(), nullptr), "creating a subscriber");
}
}  // namespace

Publisher::Publisher(const Participant& participant, const std::vector<std::string>& partitions)
    : entity_(participant, make_publisher(participant, partitions)) {}

Subscriber::Subscriber(const Participant& participant, const std::vector<std::string>& partitions)
    : entity_(participant, make_subscriber(participant, partitions)) {}

}  // namespace papertrack::dds
