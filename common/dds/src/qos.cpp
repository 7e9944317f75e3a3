#include "papertrack/dds/qos.hpp"

#include <utility>

namespace papertrack::dds {

Qos::Qos() : qos_(dds_create_qos()) {}
Qos::~Qos() {
  if (qos_) dds_delete_qos(qos_);
}
Qos::Qos(const Qos& other) : qos_(dds_create_qos()) {
  dds_copy_qos(qos_, other.qos_);
}
Qos& Qos::operator=(const Qos& other) {
  if (this != &other) dds_copy_qos(qos_, other.qos_);
  return *this;
}
Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}
Qos& Qos::operator=(Qos&& other) noexcept {
  std::swap(qos_, other.qos_);
  return *this;
}

Qos& Qos::reliable(std::chrono::milliseconds max_blocking) {
  dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(max_blocking.count()));
  return *this;
}
Qos& Qos::best_effort() {
  dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}
Qos& Qos::volatile_durability() {
  dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
  return *this;
}
Qos& Qos::transient_local() {
  dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}
Qos& Qos::keep_last(int depth) {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}
Qos& Qos::keep_all() {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::partitions(const std::vector<std::string>& names) {
  std::vector<const char*> ps;
  for (const auto& n : names)
    ps.push_back(n.c_str());
  dds_qset_partition(qos_, static_cast<uint32_t>(ps.size()), ps.empty() ? nullptr : ps.data());
  return *this;
}
Qos& Qos::property(const std::string& name, const std::string& value) {
  dds_qset_prop(qos_, name.c_str(), value.c_str());
  return *this;
}
Qos& Qos::entity_name(const std::string& name) {
  dds_qset_entity_name(qos_, name.c_str());
  return *this;
}

Qos& Qos::user_data(const std::string& bytes) {
  dds_qset_userdata(qos_, bytes.data(), bytes.size());
  return *this;
}

Qos& Qos::exclusive_ownership() {
  dds_qset_ownership(qos_, DDS_OWNERSHIP_EXCLUSIVE);
  return *this;
}
Qos& Qos::ownership_strength(int strength) {
  dds_qset_ownership_strength(qos_, strength);
  return *this;
}
Qos& Qos::automatic_liveliness(std::chrono::milliseconds lease) {
  dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(lease.count()));
  return *this;
}
Qos& Qos::manual_liveliness(std::chrono::milliseconds lease) {
  dds_qset_liveliness(qos_, DDS_LIVELINESS_MANUAL_BY_PARTICIPANT, DDS_MSECS(lease.count()));
  return *this;
}

bool Qos::is_reliable() const {
  dds_reliability_kind_t kind;
  return dds_qget_reliability(qos_, &kind, nullptr) && kind == DDS_RELIABILITY_RELIABLE;
}
bool Qos::is_transient_local() const {
  dds_durability_kind_t kind;
  return dds_qget_durability(qos_, &kind) && kind == DDS_DURABILITY_TRANSIENT_LOCAL;
}
bool Qos::is_exclusive() const {
  dds_ownership_kind_t kind;
  return dds_qget_ownership(qos_, &kind) && kind == DDS_OWNERSHIP_EXCLUSIVE;
}
int Qos::strength() const {
  int32_t value = 0;
  return dds_qget_ownership_strength(qos_, &value) ? value : 0;
}
int Qos::history_depth() const {
  dds_history_kind_t kind;
  int32_t depth = 1;
  if (!dds_qget_history(qos_, &kind, &depth)) return 1;
  return kind == DDS_HISTORY_KEEP_ALL ? 0 : depth;
}

namespace qos {

Qos memory_state() {
  Qos q;
  q.reliable().transient_local().keep_last(1);
  return q;
}

Qos paper3d() {
  Qos q = memory_state();
  q.exclusive_ownership().automatic_liveliness(kPaper3DLease);
  return q;
}

Qos stream() {
  Qos q;
  q.reliable().volatile_durability().keep_last(1);
  return q;
}

Qos command() {
  Qos q;
  q.reliable().volatile_durability().keep_last(8);
  return q;
}

Qos robot_command() {
  return command();
}
Qos robot_state() {
  return memory_state();
}
Qos task_state() {
  return memory_state();
}

}  // namespace qos
}  // namespace papertrack::dds
